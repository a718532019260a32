"""The ``p15035`` command: simulate, study, tune, identify and fly, offline.

One module per subcommand in this folder, each with ``add_parser(subparsers)`` and
``run(args)``; no library module imports this package. Bad arguments print a usage line
and exit 2 (argparse), never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

# BLAS on one thread unless the user says otherwise, set before numpy loads OpenBLAS:
# every product here is small (the batch's (rows x 10) @ (10 x runs), 5 x 5 Riccati
# solves), and on a shared 2-core machine a second BLAS thread only spins (measured: one
# tuning evaluation 0.54 s with the default threads, 0.25 s with one, at load 8). Dask
# workers started from here inherit it.
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

COMMANDS = ('simulate', 'figures', 'montecarlo', 'identify', 'fly', 'tune', 'bag_recover', 'study')
"""Subcommands, each a module of this package."""


def _modules(names=COMMANDS) -> dict:
    return {name: importlib.import_module(f'{__package__}.{name}') for name in names}


def _build(names) -> tuple[argparse.ArgumentParser, argparse.Action]:
    parser = argparse.ArgumentParser(
        prog='p15035', description='P15035 lateral autopilot: DSMC and MR-SMC, offline.')
    sub = parser.add_subparsers(dest='command', required=True)
    for module in _modules(names).values():
        module.add_parser(sub)
    return parser, sub


def build_parser() -> argparse.ArgumentParser:
    """Return the ``p15035`` parser with every subcommand."""
    return _build(COMMANDS)[0]


def _parser_for(argv: list[str]) -> argparse.ArgumentParser:
    # A named subcommand builds its own parser alone: the other commands' modules (and
    # what they import at parse time) are not loaded for it (issue 19: fly's start-up).
    # Anything else (--help, a typo) gets the whole parser and its list of choices.
    name = argv[0].replace('-', '_') if argv else ''
    if name in COMMANDS:
        parser, sub = _build((name,))
        if argv[0] in sub.choices:
            return parser
    return build_parser()


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = _parser_for(argv)
    args = parser.parse_args(argv)
    try:
        name = args.command.replace('-', '_')
        return _modules((name,))[name].run(args)
    except ValueError as exc:
        # A design the core refuses (poles outside the unit circle, 1 - q*tau <= 0, ...).
        # With the whole parser's usage line, as before the named-command parser.
        build_parser().error(str(exc))
    except OSError as exc:
        # A full disk, an I/O error, an unusable output path: one line, exit 1 (the
        # outputs are written through a temporary name: no partial file is left).
        from ..system.files import is_output_error, output_error
        if not is_output_error(exc):
            raise
        print(f'{parser.prog} {args.command}: {output_error(exc)}', file=sys.stderr)
        return 1
    except MemoryError:
        print(f'{parser.prog} {args.command}: out of memory (use fewer runs, steps or a '
              'smaller --chunk-runs)', file=sys.stderr)
        return 1
    except RuntimeError as exc:
        # A Dask scheduler that cannot be reached (SchedulerError): one line, exit 2.
        from ..study.montecarlo import SchedulerError
        if not isinstance(exc, SchedulerError):
            raise
        print(f'{parser.prog}: error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
