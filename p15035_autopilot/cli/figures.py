"""``p15035 figures``: the paper's Fig. 3-7."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add this subcommand to ``p15035``."""
    p = subparsers.add_parser('figures', help="reproduce the paper's Fig. 3-7")
    p.add_argument('--out', type=Path, required=True, metavar='DIR')
    return p


def run(args: argparse.Namespace) -> int:
    from ..study.figures import paper_figures
    for path in paper_figures(args.out):
        print(path)
    return 0
