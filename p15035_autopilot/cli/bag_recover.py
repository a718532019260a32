"""``p15035 bag-recover``: make the bag of a killed recorder readable again."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``bag-recover`` to the p15035 subcommands."""
    p = subparsers.add_parser(
        'bag-recover', help='rebuild the bag directory of a recorder that was killed '
        '(summary, footer, metadata.yaml) from every message it wrote')
    p.add_argument('bag', type=Path, metavar='DIR', help='rosbag2 bag directory (MCAP)')
    p.add_argument('--json', action='store_true', help='print the counts as JSON')
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``p15035 bag-recover``."""
    from msg_adapters.rosbag2 import recover
    result = recover(args.bag)
    if args.json:
        print(json.dumps(result, indent=2))
    elif result['recovered']:
        print(f'recovered {result["messages"]} messages into {result["file"]} '
              f'(the original kept as {result["file"]}.orig)')
    else:
        print(f'{result["file"]} is complete ({result["messages"]} messages): left as it is')
    return 0
