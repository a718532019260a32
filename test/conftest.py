"""Shared fixtures for the core tests."""

import numpy as np
from p15035_autopilot.plant import factored_model, printed_model
import pytest


def pytest_configure(config):
    # The ament linter markers (test_lint.py), registered also where the ament_lint
    # pytest plugins are not installed.
    for name in ('linter', 'flake8', 'pep257', 'xmllint'):
        config.addinivalue_line('markers', f'{name}: ament {name} check')


@pytest.fixture
def printed():
    return printed_model()


@pytest.fixture
def factored():
    return factored_model()


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
