"""Write the README's parameter tables from p15035_autopilot.params.tables.

    .venv/bin/python tools/parameter_table.py           # rewrite README.md between the markers
    .venv/bin/python tools/parameter_table.py --check   # exit 1 if README.md is out of date

The tables go between the lines ``<!-- parameter-table:begin -->`` and
``<!-- parameter-table:end -->``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

from p15035_autopilot.params.tables import markdown_all

BEGIN = '<!-- parameter-table:begin -->'
END = '<!-- parameter-table:end -->'
README = Path(__file__).resolve().parents[1] / 'README.md'


def render(text: str) -> str:
    """Return ``text`` with the tables between the markers replaced by the current ones."""
    if text.count(BEGIN) != 1 or text.count(END) != 1 or text.index(BEGIN) > text.index(END):
        raise ValueError(f'README needs one {BEGIN} line followed by one {END} line')
    head, rest = text.split(BEGIN)
    _, tail = rest.split(END)
    return f'{head}{BEGIN}\n{markdown_all()}\n{END}{tail}'


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--check', action='store_true', help='only check, write nothing')
    parser.add_argument('--readme', type=Path, default=README)
    args = parser.parse_args(argv)
    text = args.readme.read_text()
    try:
        new = render(text)
    except ValueError as exc:
        parser.error(str(exc))
    if args.check:
        if new != text:
            print(f'{args.readme}: parameter tables out of date; run tools/parameter_table.py',
                  file=sys.stderr)
            return 1
        return 0
    if new != text:
        args.readme.write_text(new)
        print(f'{args.readme}: parameter tables written')
    return 0


if __name__ == '__main__':
    sys.exit(main())
