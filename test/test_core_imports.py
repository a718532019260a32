"""The control core is plain Python: it imports with ROS and pymavlink blocked.

Every module outside nodes/, runners/ and mavlink/ imports with rclpy, the ROS message
packages, pymavlink and msg_adapters blocked. The modules are found by walking the
package (pkgutil), not from a hand-made list, so a new core module is checked as soon as
it exists.
"""

import json
from pathlib import Path
import pkgutil
import subprocess
import sys

import p15035_autopilot

OUTSIDE_CORE = ('nodes', 'runners', 'mavlink', 'cli')
"""Subpackages that may import rclpy, ROS messages or pymavlink."""

BLOCKER = r"""
import importlib.abc, json, sys

def blocked(name):
    top = name.split('.')[0]
    return (top in ('rclpy', 'pymavlink', 'msg_adapters', 'mcap_ros2')
            or top.startswith(('rcl', 'rosidl', 'rmw', 'ament'))
            or top.endswith(('_msgs', '_interfaces')))

class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if blocked(name):
            raise ImportError(f'{name} is blocked: the core must not import it')
        return None

sys.meta_path.insert(0, Block())
failed = {}
for module in json.loads(sys.argv[1]):
    try:
        __import__(module)
    except Exception as exc:
        failed[module] = f'{type(exc).__name__}: {exc}'
leaked = sorted(m for m in sys.modules if blocked(m))
try:
    import rclpy  # noqa: F401
    blocker_works = False
except ImportError:
    blocker_works = True
print(json.dumps({'failed': failed, 'leaked': leaked, 'blocker_works': blocker_works}))
"""


def core_modules() -> list[str]:
    """Every module of p15035_autopilot outside the ROS and MAVLink subpackages."""
    prefix = p15035_autopilot.__name__ + '.'
    found = [prefix[:-1]]
    for info in pkgutil.walk_packages(p15035_autopilot.__path__, prefix):
        if (info.name[len(prefix):].split('.')[0] not in OUTSIDE_CORE
                and not info.name.endswith('.__main__')):
            found.append(info.name)
    return sorted(found)


def _import_blocked(modules: list[str]) -> dict:
    proc = subprocess.run([sys.executable, '-c', BLOCKER, json.dumps(modules)],
                          capture_output=True, text=True, timeout=300,
                          cwd=Path(__file__).resolve().parents[1])
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.splitlines()[-1])


def test_the_walk_finds_the_core_and_leaves_out_ros_and_mavlink():
    modules = core_modules()
    for name in ('control.autopilot', 'model.angles', 'model.heading', 'params.tables',
                 'sim.simulation', 'model.plant', 'control.failsafe', 'control.mixer',
                 'sim.batch', 'study.identify'):
        assert f'p15035_autopilot.{name}' in modules
    assert not any(m.split('.')[1] in OUTSIDE_CORE for m in modules if m.count('.'))
    package = Path(p15035_autopilot.__file__).parent
    files = {p.stem for p in package.glob('*.py')} - {'__init__'}
    subpackages = {p.parent.name for p in package.glob('*/__init__.py')} - set(OUTSIDE_CORE)
    assert files | subpackages == {m.split('.')[1] for m in modules if m.count('.') == 1}
    assert 'p15035_autopilot.flight.fly' in modules       # subpackages are walked too


def test_every_core_module_imports_with_ros_and_pymavlink_blocked():
    report = _import_blocked(core_modules())
    assert report['blocker_works']
    assert report['failed'] == {}, report['failed']
    assert report['leaked'] == [], report['leaked']


def test_the_blocker_catches_a_module_that_imports_ros():
    report = _import_blocked(['p15035_autopilot.nodes.params', 'msg_adapters.ros'])
    assert set(report['failed']) == {'p15035_autopilot.nodes.params', 'msg_adapters.ros'}
    assert all('blocked' in why for why in report['failed'].values()), report['failed']
