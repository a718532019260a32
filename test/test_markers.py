"""The pytest markers: registered once in setup.cfg, ``ros`` on every module that starts DDS.

``-m "not ros"`` must leave out every test that starts rclpy nodes or DDS participants;
a module is taken to start them when it uses the test helpers that do (``support.ros``,
``support.mavlink_ros``, ``NodeProcess``), calls ``rclpy.init`` or starts an installed
executable or a runner.
"""

import configparser
from pathlib import Path
import re

ROOT = Path(__file__).resolve().parents[1]
STARTS_DDS = re.compile(
    r'from support(\.ros| import ros)|support\.mavlink_ros|rclpy\.init|NodeProcess'
    r'|cli\.mavlink_demo import|runners\.(closed_loop|flight_demo)|executable\(')
MODULE_MARK = re.compile(r'^pytestmark = .*pytest\.mark\.ros\b', flags=re.M)


def test_markers_are_registered_in_setup_cfg():
    config = configparser.ConfigParser()
    config.read(ROOT / 'setup.cfg')
    names = [line.split(':')[0].strip()
             for line in config['tool:pytest']['markers'].splitlines() if line.strip()]
    assert names == ['ros', 'slow']


def test_every_module_that_starts_dds_is_marked_ros():
    unmarked, found = [], 0
    for path in sorted((ROOT / 'test').glob('test_*.py')):
        text = path.read_text()
        if path.name == 'test_markers.py' or not STARTS_DDS.search(text):
            continue
        found += 1
        if not MODULE_MARK.search(text):
            unmarked.append(path.name)
    assert found >= 9, 'the pattern still finds the ROS test modules'
    assert not unmarked, f'add pytestmark = pytest.mark.ros to {unmarked}'
