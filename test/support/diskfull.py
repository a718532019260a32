"""Run a command with one folder on a tiny tmpfs (a private mount namespace; needs root)."""

from __future__ import annotations

import os
from pathlib import Path
import shlex
import shutil
import subprocess


def can_mount_tmpfs() -> bool:
    """Tell whether ``unshare -m`` and ``mount -t tmpfs`` work here (root, no seccomp)."""
    if shutil.which('unshare') is None or os.geteuid() != 0:
        return False
    probe = subprocess.run(['unshare', '-m', 'sh', '-c', 'mount -t tmpfs -o size=8k t /mnt'],
                           capture_output=True, timeout=10)
    return probe.returncode == 0


def run_on_tmpfs(argv: list[str], folder: Path, size: str, *, network: bool = False,
                 env: dict | None = None, timeout_s: float = 120.0,
                 fill: int = 0) -> subprocess.CompletedProcess:
    """Run ``argv`` with ``folder`` a fresh tmpfs of ``size`` (e.g. '8k'); its result.

    ``network``: also a private network namespace with loopback up (ROS tests).
    ``fill``: bytes written to ``folder/filler`` first (to leave less room than ``size``).
    After the run the folder's listing is printed on stdout after a line ``--ls--``.
    """
    folder.mkdir(parents=True, exist_ok=True)
    script = (f'mount -t tmpfs -o size={size} tmpfs {shlex.quote(str(folder))} && '
              + ('ip link set lo up && ' if network else '')
              + (f'head -c {fill} /dev/zero > {shlex.quote(str(folder / "filler"))} 2>/dev/null;'
                 if fill else '')
              + f'{shlex.join(argv)}; rc=$?; echo --ls--; '
              f'find {shlex.quote(str(folder))} -type f -printf "%P %s\\n"; exit $rc')
    unshare = ['unshare', '-m'] + (['-n'] if network else [])
    return subprocess.run(unshare + ['sh', '-c', script], capture_output=True, text=True,
                          timeout=timeout_s, env=env)


def listing(stdout: str) -> dict[str, int]:
    """Files left on the tmpfs (name -> size) from a :func:`run_on_tmpfs` stdout."""
    tail = stdout.rpartition('--ls--\n')[2]
    return {name: int(size) for name, _, size in
            (line.rpartition(' ') for line in tail.splitlines() if line)}
