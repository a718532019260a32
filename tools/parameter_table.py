"""Write docs/parameters.md's tables and config/controller.yaml from the declarations.

    .venv/bin/python tools/parameter_table.py           # rewrite both
    .venv/bin/python tools/parameter_table.py --check   # exit 1 if either is out of date

The tables go between the lines ``<!-- parameter-table:begin -->`` and
``<!-- parameter-table:end -->``; the text around them is written by hand and kept.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import sys
import tempfile

from p15035_autopilot.params.tables import defaults_yaml, markdown_all

BEGIN = '<!-- parameter-table:begin -->'
END = '<!-- parameter-table:end -->'
ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / 'docs' / 'parameters.md'
CONTROLLER_YAML = ROOT / 'config' / 'controller.yaml'


def render(text: str) -> str:
    """Return ``text`` with the tables between the markers replaced by the current ones."""
    if text.count(BEGIN) != 1 or text.count(END) != 1 or text.index(BEGIN) > text.index(END):
        raise ValueError(f'the file needs one {BEGIN} line followed by one {END} line')
    head, rest = text.split(BEGIN)
    _, tail = rest.split(END)
    return f'{head}{BEGIN}\n{markdown_all()}\n{END}{tail}'


def _write(path: Path, text: str) -> None:
    # A temporary name in the same folder, renamed once complete.
    fd, tmp = tempfile.mkstemp(prefix=f'.{path.name}.', dir=path.parent)
    try:
        with os.fdopen(fd, 'w') as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--check', action='store_true', help='only check, write nothing')
    parser.add_argument('--file', type=Path, default=DOC,
                        help=f'markdown file with the markers (default {DOC.name} in docs/)')
    parser.add_argument('--config', type=Path, default=None,
                        help='controller defaults file to write (default config/controller.yaml '
                             'with the default --file, none otherwise)')
    args = parser.parse_args(argv)
    config = args.config or (CONTROLLER_YAML if args.file == DOC else None)
    try:
        text = args.file.read_text()
        new = render(text)
    except (OSError, ValueError) as exc:
        parser.error(f'{args.file}: {exc}')
    outputs = [(args.file, text, new)]
    if config is not None:
        outputs.append((config, config.read_text() if config.exists() else '',
                        defaults_yaml('controller')))
    stale = [(path, fresh) for path, old, fresh in outputs if fresh != old]
    if args.check:
        for path, _ in stale:
            print(f'{path}: out of date; run tools/parameter_table.py', file=sys.stderr)
        return 1 if stale else 0
    for path, fresh in stale:
        _write(path, fresh)
        print(f'{path}: written')
    return 0


if __name__ == '__main__':
    sys.exit(main())
