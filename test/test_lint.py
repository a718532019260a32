"""Run the ament linters over the whole package, and check the colcon build.

As in ros2/examples: ament_flake8 and ament_pep257 over every Python file of the
package (core, nodes, msg_adapters, launch files, tests, bench scripts, setup.py),
ament_xmllint over package.xml, and a colcon build in a scratch workspace.
No file carries a license header, so there is no ament_copyright check.
"""

import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

# slow: takes more than about 20 s
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
# Virtualenv, colcon workspace folders and run output are not the package's sources;
# like ament, skip folders whose name starts with '.' or '_' (.git, __pycache__).
SKIP_DIRS = {'.venv', 'build', 'install', 'log', 'out'}
# numpydoc style: summary on the first line (D213 off), no blank line after the last
# section (D413 off); the rest is ament_pep257's 'ament' convention.
PEP257_ADD_IGNORE = 'D213,D413'


def python_files() -> list[str]:
    """Return every Python file of the package, sorted, with the skipped folders pruned."""
    found = []
    for dirpath, dirnames, filenames in os.walk(ROOT):
        dirnames[:] = sorted(
            d for d in dirnames
            if d not in SKIP_DIRS and d[0] not in '._' and not d.endswith('.egg-info')
            and not (Path(dirpath) / d / 'AMENT_IGNORE').exists())
        found.extend(str(Path(dirpath) / f) for f in filenames if f.endswith('.py'))
    return sorted(found)


def test_the_lint_glob_covers_the_package():
    files = {Path(f).relative_to(ROOT).as_posix() for f in python_files()}
    for expected in ('setup.py', 'launch/closed_loop.launch.py', 'p15035_autopilot/laws/dsmc.py',
                     'p15035_autopilot/nodes/controller.py', 'msg_adapters/ros.py',
                     'bench/common.py', 'test/test_lint.py'):
        assert expected in files
    assert not any(f.split('/')[0] in SKIP_DIRS or '/.' in f or f.startswith('.')
                   for f in files)


@pytest.mark.linter
@pytest.mark.flake8
def test_flake8(monkeypatch, tmp_path):
    main = pytest.importorskip('ament_flake8.main', reason='ros-ament-flake8/flake8 missing')
    # ament_flake8 walks the whole working directory looking for AMENT_IGNORE files: run
    # it from an empty folder so that walk skips .venv (the files are passed explicitly).
    monkeypatch.chdir(tmp_path)
    rc, errors = main.main_with_errors(argv=python_files())
    assert rc == 0, f'{len(errors)} flake8 errors:\n' + '\n'.join(map(str, errors))


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257(capsys):
    main = pytest.importorskip('ament_pep257.main', reason='ros-ament-pep257/pydocstyle missing')
    rc = main.main(argv=[*python_files(), '--add-ignore', PEP257_ADD_IGNORE])
    out = capsys.readouterr()
    found = [line for line in out.out.splitlines() if not line.startswith('checking ')]
    assert rc == 0, 'pep257 errors:\n' + '\n'.join(found) + out.err


@pytest.mark.linter
@pytest.mark.xmllint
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
    for exe in ('controller', 'plant_sim', 'reference', 'recorder', 'live_view'):
        assert f'ok: install/p15035_autopilot/lib/p15035_autopilot/{exe}' in out.stdout
    assert 'ok: source install/setup.bash' in out.stdout  # colcon-bash: the README's command


PYTHON_KEYS = {'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
               'matplotlib': 'python3-matplotlib', 'pymavlink': 'python3-pymavlink',
               'mcap': 'python3-mcap', 'mcap_ros2': 'python3-mcap-ros2-support',
               'foxglove': 'python3-foxglove-sdk', 'pytest': 'python3-pytest',
               'control': 'python3-control', 'hypothesis': 'python3-hypothesis',
               'mavsdk': 'python3-mavsdk', 'rosbags': 'python3-rosbags',
               'websockets': 'python3-websockets', 'colcon_core': 'python3-colcon-core',
               'colcon_ros': 'python3-colcon-ros', 'catkin_pkg': 'python3-catkin-pkg',
               'MAVProxy': 'python3-mavproxy', 'jsbsim': 'python3-jsbsim',
               'pyulog': 'python3-pyulog', 'tqdm': 'python3-tqdm',
               'distributed': 'python3-distributed',
               'dask': 'python3-dask', 'orjson': 'python3-orjson'}
"""rosdep-style key of each third-party Python module (the others are ROS packages)."""
OWN = ({'p15035_autopilot', 'msg_adapters', 'setuptools', 'support', '__future__'}
       | {p.stem for folder in ('test', 'tools', 'bench') for p in (ROOT / folder).glob('*.py')})
"""Our own modules: the packages, and scripts of test/, tools/ and bench/ imported by name."""


def _imported(folders) -> set[str]:
    """Top-level modules imported by the Python files under ``folders`` (not stdlib, not ours)."""
    import ast
    found = set()
    for f in python_files():
        rel = Path(f).relative_to(ROOT).parts
        if rel[0] not in folders:
            continue
        for node in ast.walk(ast.parse(Path(f).read_text())):
            if isinstance(node, ast.Import):
                found.update(a.name.split('.')[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                found.add(node.module.split('.')[0])
            elif (isinstance(node, ast.Call) and getattr(node.func, 'attr', '') == 'importorskip'
                  and node.args and isinstance(node.args[0], ast.Constant)):
                found.add(str(node.args[0].value).split('.')[0])
    return {m for m in found if m not in sys.stdlib_module_names and m not in OWN}


def test_package_xml_lists_exactly_what_the_code_imports():
    import xml.etree.ElementTree as ET
    root = ET.parse(ROOT / 'package.xml').getroot()
    declared = {tag: {e.text for e in root.iter(tag)} for tag in ('exec_depend', 'test_depend')}
    runtime = {PYTHON_KEYS.get(m, m) for m in _imported({'p15035_autopilot', 'msg_adapters',
                                                        'launch'})}
    assert declared['exec_depend'] == runtime
    tests = {PYTHON_KEYS.get(m, m) for m in _imported({'test'})} - runtime
    linters = {'ament_flake8', 'ament_pep257', 'ament_xmllint'}  # run by test_lint.py
    assert declared['test_depend'] == tests | linters
