"""ament linters (flake8, pep257, xmllint) on the ROS side of the package, and colcon build."""

from pathlib import Path
import shutil
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
FILES = [str(ROOT / p) for p in (
    'msg_adapters/ros.py', 'p15035_autopilot/failsafe.py', 'p15035_autopilot/heading.py',
    'p15035_autopilot/nodes/controller.py', 'p15035_autopilot/nodes/plant_sim.py',
    'p15035_autopilot/nodes/reference.py', 'p15035_autopilot/nodes/params.py',
    'p15035_autopilot/nodes/spin.py', 'p15035_autopilot/recording.py',
    'p15035_autopilot/closed_loop.py', 'launch/closed_loop.launch.py',
    'test/test_ros_adapters.py', 'test/test_ros_logic.py', 'test/test_ros_nodes.py',
    'test/test_ros_lint.py', 'test/ros_support.py')]


def test_flake8():
    main = pytest.importorskip('ament_flake8.main', reason='ros-ament-flake8/flake8 missing')
    rc, errors = main.main_with_errors(argv=FILES)
    assert rc == 0, f'{len(errors)} flake8 errors:\n' + '\n'.join(map(str, errors))


def test_pep257():
    main = pytest.importorskip('ament_pep257.main', reason='ros-ament-pep257/pydocstyle missing')
    # D213/D413 off: numpydoc style, summary on the first line, no blank after sections.
    assert main.main(argv=[*FILES, '--add-ignore', 'D213,D413']) == 0


def test_xmllint_package_xml(tmp_path):
    main = pytest.importorskip('ament_xmllint.main', reason='ament-xmllint missing')
    if shutil.which('xmllint') is None:
        pytest.skip('xmllint executable missing (Debian package libxml2-utils)')
    # Validating against the format-3 schema needs its URL (no network here): check
    # well-formedness with xmllint and the format-3 rules with catkin_pkg.
    text = (ROOT / 'package.xml').read_text()
    stripped = '\n'.join(line for line in text.splitlines() if '<?xml-model' not in line)
    (tmp_path / 'package.xml').write_text(stripped + '\n')
    assert main.main(argv=[str(tmp_path / 'package.xml')]) == 0
    catkin_pkg = pytest.importorskip('catkin_pkg.package', reason='catkin_pkg missing')
    package = catkin_pkg.parse_package(str(ROOT / 'package.xml'))
    assert package.package_format == 3 and package.name == 'p15035_autopilot'
    assert package.get_build_type() == 'ament_python'


def test_colcon_build_installs_the_executables():
    pytest.importorskip('colcon_core', reason='colcon-core missing')
    pytest.importorskip('colcon_ros', reason='colcon-ros missing')
    if shutil.which('git') is None:
        pytest.skip('git missing')
    out = subprocess.run(['bash', str(ROOT / 'tools' / 'colcon_check.sh'),
                          str(Path(sys.executable).parents[1])],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    assert '(ros.ament_python)' in out.stdout
    for exe in ('controller', 'plant_sim', 'reference'):
        assert f'ok: install/p15035_autopilot/lib/p15035_autopilot/{exe}' in out.stdout
