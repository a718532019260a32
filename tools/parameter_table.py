"""Write the node parameter tables of docs/parameters.md from p15035_autopilot.params.tables.

    .venv/bin/python tools/parameter_table.py           # rewrite docs/parameters.md's tables
    .venv/bin/python tools/parameter_table.py --check   # exit 1 if they are out of date

The tables go between the lines ``<!-- parameter-table:begin -->`` and
``<!-- parameter-table:end -->``; the text around them is written by hand and kept.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import sys
import tempfile

from p15035_autopilot.params.tables import markdown_all

BEGIN = '<!-- parameter-table:begin -->'
END = '<!-- parameter-table:end -->'
DOC = Path(__file__).resolve().parents[1] / 'docs' / 'parameters.md'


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
    args = parser.parse_args(argv)
    try:
        text = args.file.read_text()
        new = render(text)
    except (OSError, ValueError) as exc:
        parser.error(f'{args.file}: {exc}')
    if args.check:
        if new != text:
            print(f'{args.file}: parameter tables out of date; run tools/parameter_table.py',
                  file=sys.stderr)
            return 1
        return 0
    if new != text:
        _write(args.file, new)
        print(f'{args.file}: parameter tables written')
    return 0


if __name__ == '__main__':
    sys.exit(main())
