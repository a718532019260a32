"""Shared fixtures: core models, child logs, and the session reaper of every process.

Helpers live in test/support/.
"""

import sys
import warnings

import numpy as np
from p15035_autopilot.model.plant import factored_model, printed_model
from p15035_autopilot.runners import processes
import pytest
from support import reaper


@pytest.fixture(scope='session', autouse=True)
def reap_every_child():
    """Leave no process behind, whatever the tests did or how they failed.

    This test process is the subreaper of all it starts (orphans come back to it);
    at the end of the session every descendant still alive is stopped (SIGINT, then
    SIGTERM, then SIGKILL) and reaped, and named on stderr.
    """
    reaper.become_subreaper()
    yield
    left = reaper.stop_all()
    if left:
        print(f'\nreaper: stopped {len(left)} process(es) the tests left running:',
              *left, sep='\n  ', file=sys.stderr)
        warnings.warn(f'tests left {len(left)} process(es) running: {left}')


def pytest_configure(config):
    # The ament linter markers (test_lint.py), registered also where the ament_lint
    # pytest plugins are not installed.
    for name in ('linter', 'flake8', 'pep257', 'xmllint'):
        config.addinivalue_line('markers', f'{name}: ament {name} check')


@pytest.fixture(scope='session', autouse=True)
def child_logs(tmp_path_factory):
    """Send the logs of child processes started without a log path to pytest's temp tree."""
    processes.LOG_DIR = tmp_path_factory.mktemp('child-logs')
    yield processes.LOG_DIR
    processes.LOG_DIR = None


@pytest.fixture
def printed():
    return printed_model()


@pytest.fixture
def factored():
    return factored_model()


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture
def cleanup():
    """Stop the processes (SIGINT) and close the probes appended, whatever happens."""
    from support.ros import NodeProcess
    items = []
    yield items
    for item in reversed(items):
        if isinstance(item, NodeProcess):
            item.sigint()
        else:
            item.close()
