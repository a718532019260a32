"""Shared fixtures for the core tests."""

import numpy as np
from p15035_autopilot.plant import factored_model, printed_model
import pytest


@pytest.fixture
def printed():
    return printed_model()


@pytest.fixture
def factored():
    return factored_model()


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
