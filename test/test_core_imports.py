"""The control core is plain Python: no rclpy, no pymavlink."""

import subprocess
import sys

CORE = ('plant', 'surface', 'dsmc', 'mrsmc', 'estimators', 'mixer', 'autopilot',
        'simulation', 'references', 'cli')


def test_core_imports_no_ros_or_mavlink():
    code = ('import sys\n'
            + ''.join(f'import p15035_autopilot.{m}\n' for m in CORE)
            + "bad = [m for m in sys.modules if m.split('.')[0] in ('rclpy', 'pymavlink')]\n"
            + 'assert not bad, bad\n')
    proc = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
