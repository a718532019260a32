"""Write docs/parameters.md's tables and config/controller.yaml from the declarations.

    .venv/bin/python tools/parameter_table.py           # rewrite both
    .venv/bin/python tools/parameter_table.py --check   # exit 1 if either is out of date

The tables go between the lines ``<!-- parameter-table:begin -->`` and
``<!-- parameter-table:end -->``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

from p15035_autopilot.params.tables import defaults_yaml, markdown_all

BEGIN = '<!-- parameter-table:begin -->'
END = '<!-- parameter-table:end -->'
ROOT = Path(__file__).resolve().parents[1]
README = ROOT / 'docs' / 'parameters.md'
CONTROLLER_YAML = ROOT / 'config' / 'controller.yaml'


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
    parser.add_argument('--readme', type=Path, default=README,
                        help='markdown file with the table markers (default docs/parameters.md)')
    parser.add_argument('--config', type=Path, default=None,
                        help='also write the controller defaults here (default '
                             'config/controller.yaml when --readme is the default)')
    args = parser.parse_args(argv)
    config = args.config or (CONTROLLER_YAML if args.readme == README else None)
    text = args.readme.read_text()
    try:
        new = render(text)
    except ValueError as exc:
        parser.error(str(exc))
    outputs = [(args.readme, text, new)]
    if config is not None:
        old = config.read_text() if config.exists() else ''
        outputs.append((config, old, defaults_yaml('controller')))
    stale = [path for path, old, fresh in outputs if fresh != old]
    if args.check:
        for path in stale:
            print(f'{path}: out of date; run tools/parameter_table.py', file=sys.stderr)
        return 1 if stale else 0
    for path, _, fresh in outputs:
        if path in stale:
            tmp = path.with_suffix(path.suffix + '.tmp')
            tmp.write_text(fresh)
            tmp.replace(path)
            print(f'{path}: written')
    return 0


if __name__ == '__main__':
    sys.exit(main())
