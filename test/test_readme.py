"""The README as a new user reads it: its commands run, its links resolve, it stays short.

Every ``sh`` code block of README.md is run on this checkout, command by command, with the
checkout's ``.venv/bin`` first on PATH, in a temporary directory that links the checkout's
folders (so ``config/...`` resolves) and takes the outputs (``out/...``). A ``text`` block
right after a ``sh`` block lists lines the README promises in that block's output; each
must appear in it (whitespace runs count as one space). Blocks of long commands are
skipped with their reason (``LONG``); blocks that start DDS run in a private network
namespace when one can be made. Relative links in README.md and docs/*.md must point to
files (and headings) that exist.
"""

from __future__ import annotations

import os
from pathlib import Path
import re
import shlex
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / 'README.md'
MAX_LINES = 300

# Commands the test does not run, with the reason (matched as a prefix of the command).
LONG = {
    'make demo': 'sets up .venv and runs the main job (minutes); its parts run below',
    'make test': 'runs the whole suite, this test included',
    'make mavlink-demo': 'a 45 s loop plus start-up; test/test_mavlink_chain.py runs the chain',
    'make study': '1000 runs x 7 laws on 9 scenarios (minutes); test/test_montecarlo.py',
    'make flight-demo': 'identification flight, identify and a DDS flight (minutes); '
                        'test/test_jsbsim_node.py runs the DDS part',
}
# Commands that start DDS participants.
ROS = ('python -m p15035_autopilot.cli.closed_loop --out',)
# Commands that take more than about 20 s on a loaded 2-core machine.
SLOW = ROS + ('p15035 fly',)
# A command (substring) that reads what another README command (substring) writes.
REQUIRES = {'--from-bag out/closed_loop/bag': 'python -m p15035_autopilot.cli.closed_loop --out'}
TIMEOUT_S = 600


def _commands(code: str) -> list[str]:
    """Commands of a shell block: continuation lines joined, comments dropped."""
    commands, current = [], ''
    for raw in code.splitlines():
        line = raw.strip()
        if current:
            line = current + ' ' + line
            current = ''
        if line.endswith('\\'):
            current = line[:-1].strip()
            continue
        line = re.split(r'\s+#', line, maxsplit=1)[0].strip()
        if line and not line.startswith('#'):
            commands.append(line)
    return commands


def blocks(text: str) -> list[tuple[list[str], list[str]]]:
    """(commands, promised output lines) of every ``sh`` block of ``text``."""
    found = []
    fences = list(re.finditer(r'^```(\w*)\n(.*?)^```\s*$', text, flags=re.S | re.M))
    for i, fence in enumerate(fences):
        if fence.group(1) != 'sh':
            continue
        promised = []
        nxt = fences[i + 1] if i + 1 < len(fences) else None
        if nxt is not None and nxt.group(1) == 'text' and \
                not text[fence.end():nxt.start()].strip():
            promised = [ln.strip() for ln in nxt.group(2).splitlines() if ln.strip()]
        found.append((_commands(fence.group(2)), promised))
    return found


def _long_reason(command: str) -> str | None:
    for prefix, reason in LONG.items():
        if command == prefix or command.startswith(prefix + ' '):
            return reason
    return None


def _params():
    params = []
    for index, (commands, promised) in enumerate(blocks(README.read_text())):
        reasons = [_long_reason(c) for c in commands]
        label = f'{index}:{commands[0][:40]}' if commands else f'{index}:empty'
        marks = []
        if any(reasons):
            assert all(reasons), f'README block {index} mixes long and short commands'
            marks.append(pytest.mark.skip(
                reason='; '.join(f'`{c}`: {r}' for c, r in zip(commands, reasons))))
        needs = [dep for c in commands for key, dep in REQUIRES.items() if key in c]
        every = commands + needs
        if any(r in c for c in every for r in ROS):
            marks.append(pytest.mark.ros)
        if any(c.startswith(s) or s in c for c in every for s in SLOW):
            marks.append(pytest.mark.slow)
        params.append(pytest.param(commands, promised, id=label, marks=marks))
    return params


def _netns_works() -> bool:
    try:
        return subprocess.run(['unshare', '-n', 'true'], capture_output=True,
                              timeout=10).returncode == 0
    except (OSError, subprocess.SubprocessError):
        return False


class Shell:
    """Runs README commands in one work directory, each at most once."""

    def __init__(self, work: Path):
        self.work = work
        self.done: dict[str, subprocess.CompletedProcess] = {}
        self.netns = _netns_works()
        bin_dir = ROOT / '.venv' / 'bin'
        if not (bin_dir / 'python').exists():
            bin_dir = Path(sys.executable).parent
        self.env = dict(os.environ, PATH=f'{bin_dir}{os.pathsep}{os.environ.get("PATH", "")}',
                        MPLBACKEND='Agg', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                        ROS_DOMAIN_ID='58', PYTHONUNBUFFERED='1')
        for entry in ROOT.iterdir():
            if entry.name not in ('out', '.git') and not (work / entry.name).exists():
                (work / entry.name).symlink_to(entry)

    def run(self, command: str) -> subprocess.CompletedProcess:
        if command in self.done:
            return self.done[command]
        args = ['bash', '-c', command]
        if self.netns and any(r in command for r in ROS):
            args = ['unshare', '-n', 'sh', '-c',
                    'ip link set lo up && exec bash -c ' + shlex.quote(command)]
        result = subprocess.run(args, cwd=self.work, env=self.env, capture_output=True,
                                text=True, timeout=TIMEOUT_S, stdin=subprocess.DEVNULL)
        self.done[command] = result
        return result


@pytest.fixture(scope='module')
def shell(tmp_path_factory):
    return Shell(tmp_path_factory.mktemp('readme'))


def _normal(text: str) -> str:
    return ' '.join(text.split())


@pytest.mark.parametrize('commands,promised', _params())
def test_readme_block_runs(shell, commands, promised):
    output = ''
    for command in commands:
        for key, dependency in REQUIRES.items():
            if key in command:
                found = [c for cs, _ in blocks(README.read_text()) for c in cs
                         if dependency in c]
                assert found, f'{command!r} needs a README command with {dependency!r}'
                before = shell.run(found[0])
                assert before.returncode == 0, (found[0], before.stderr[-2000:])
        result = shell.run(command)
        assert result.returncode == 0, (
            f'{command!r} exited {result.returncode}:\n{result.stderr[-3000:]}')
        output += result.stdout + result.stderr
    lines = [_normal(line) for line in output.splitlines()]
    for want in promised:
        assert any(_normal(want) in line for line in lines), (
            f'README promises {want!r} from {commands}; output:\n{output[-3000:]}')


def test_readme_is_a_front_door():
    text = README.read_text()
    assert len(text.splitlines()) <= MAX_LINES
    commands = [c for cs, _ in blocks(text) for c in cs]
    assert 'make demo' in commands and 'make test' in commands
    assert 'make test' in (ROOT / '.ci' / 'run').read_text(), 'CI runs the README command'
    # The README promises output for the tour's short commands: a promise that can fail.
    assert sum(1 for _, promised in blocks(text) if promised) >= 4


def test_block_parser_joins_continuations_and_drops_comments():
    text = ('```sh\n# a comment\np15035 a \\\n    --b 1   # why\n\nmake demo\n```\n\n'
            '```text\nline one\n```\n```sh\nx\n```\n')
    assert blocks(text) == [(['p15035 a --b 1', 'make demo'], ['line one']), (['x'], [])]
    assert _long_reason('make demo') and _long_reason('make demo OUT=x')
    assert _long_reason('make demolition') is None and _long_reason('p15035 --help') is None


def _slug(heading: str) -> str:
    """Return the GitHub anchor of a heading (lower case, no punctuation, hyphens)."""
    text = re.sub(r'[`*_]', '', heading.strip().lower())
    text = re.sub(r'[^\w\- ]', '', text)
    return text.replace(' ', '-')


def _anchors(path: Path) -> set[str]:
    text = re.sub(r'^```.*?^```', '', path.read_text(), flags=re.S | re.M)
    return {_slug(m.group(1)) for m in re.finditer(r'^#+\s+(.+)$', text, flags=re.M)}


def _doc_files() -> list[Path]:
    return [README] + sorted((ROOT / 'docs').glob('*.md'))


@pytest.mark.parametrize('doc', _doc_files(), ids=lambda p: p.name)
def test_relative_links_point_to_existing_files(doc):
    text = re.sub(r'^```.*?^```', '', doc.read_text(), flags=re.S | re.M)
    bad = []
    for target in re.findall(r'\]\(([^)\s]+)\)', text):
        if re.match(r'[a-z]+:', target):
            continue                      # http:, https:, mailto:
        path, _, anchor = target.partition('#')
        file = (doc.parent / path).resolve() if path else doc
        if not file.exists():
            bad.append(f'{target}: no file {file}')
        elif anchor and file.suffix == '.md' and anchor not in _anchors(file):
            bad.append(f'{target}: no heading #{anchor} in {file.name}')
    assert not bad, f'{doc.name}: ' + '; '.join(bad)


def test_ros_page_lists_every_console_script():
    scripts = re.findall(r"'([\w-]+) = p15035_autopilot\.[\w.]+:\w+'",
                         (ROOT / 'setup.py').read_text())
    assert len(scripts) >= 9 and 'controller' in scripts and 'jsbsim_sim' in scripts
    text = (ROOT / 'docs' / 'ros.md').read_text()
    missing = [s for s in scripts if f'| `{s}` |' not in text]
    assert not missing, f'docs/ros.md does not list {missing}'
