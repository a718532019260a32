"""Stop and reap every process a test run started, even the orphans of failed tests.

The test process makes itself a *child subreaper* (Linux ``PR_SET_CHILD_SUBREAPER``):
a process whose parent died (``bash -c 'EXE &'``, a runner killed mid-run, a test that
failed before its cleanup) is re-parented to it instead of to init, so it can still be
found (as a descendant in /proc) and its exit status collected.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path
import signal
import time

PR_SET_CHILD_SUBREAPER = 36


def become_subreaper() -> bool:
    """Make this process the subreaper of its descendants (False if not supported)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _parent_of(pid: int) -> int | None:
    try:
        stat = Path(f'/proc/{pid}/stat').read_text()
    except OSError:
        return None
    # pid (comm) state ppid ...: comm may hold spaces and parentheses.
    fields = stat[stat.rindex(')') + 2:].split()
    return int(fields[1]) if fields[0] != 'Z' else -int(fields[1])


def descendants(root: int | None = None) -> dict[int, bool]:
    """Live descendants of ``root`` (default: this process): pid -> is a zombie."""
    root = os.getpid() if root is None else root
    parents = {}
    for entry in Path('/proc').iterdir():
        if entry.name.isdigit():
            ppid = _parent_of(int(entry.name))
            if ppid is not None:
                parents[int(entry.name)] = ppid
    found, frontier = {}, [root]
    while frontier:
        parent = frontier.pop()
        for pid, ppid in parents.items():
            if abs(ppid) == parent and pid not in found:
                found[pid] = ppid < 0
                frontier.append(pid)
    return found


def command_line(pid: int) -> str:
    """Return the command line of ``pid`` ('' if it is gone)."""
    try:
        return Path(f'/proc/{pid}/cmdline').read_bytes().replace(b'\0', b' ').decode().strip()
    except OSError:
        return ''


def reap_zombies() -> None:
    """Collect the exit status of every child that has ended."""
    while True:
        try:
            pid, _ = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return


def stop_all(grace_s: float = 3.0) -> list[str]:
    """SIGINT, then SIGTERM, then SIGKILL every live descendant; reap; what was running."""
    running = {pid: command_line(pid) for pid, zombie in descendants().items() if not zombie}
    for sig, wait_s in ((signal.SIGINT, grace_s), (signal.SIGTERM, grace_s),
                        (signal.SIGKILL, grace_s)):
        live = [pid for pid, zombie in descendants().items() if not zombie]
        if not live:
            break
        for pid in live:
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        end = time.monotonic() + wait_s
        while time.monotonic() < end:
            reap_zombies()
            if not any(not z for z in descendants().values()):
                break
            time.sleep(0.05)
    reap_zombies()
    return [f'{pid}: {cmd}' for pid, cmd in running.items() if cmd]
