"""Write config/foxglove_layout.json: roll tracking, elevons, sliding surface, diagnostics.

The layout is built with foxglove-sdk's layout types (``foxglove.layouts``); its message
paths are those of the live view (``live_view``) and of a recording (``recorder``), so
the same layout shows both. Roll comes from the imu quaternion (FoxQL ``@rpy``)::

    .venv/bin/python tools/foxglove_layout.py [--check]

``--check`` exits 1 when the file differs from what this script writes.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

import foxglove.layouts as fl

OUT = Path(__file__).resolve().parents[1] / 'config' / 'foxglove_layout.json'


def _plot(title: str, series: list[tuple[str, str, str]], y_label: str) -> fl.PlotPanel:
    """Plot panel of (FoxQL path, label, interpolation) series against receive time."""
    return fl.PlotPanel(title=title, config=fl.PlotConfig(
        y_axis_label=y_label,
        paths=[fl.PlotSeries(value=value, label=label, line_interpolation=interp,
                             timestamp_method='receiveTime')
               for value, label, interp in series]))


def layout() -> fl.Layout:
    """Return the layout: three plots on the left, diagnostics on the right."""
    roll = _plot('Roll tracking [deg]', [
        ('/roll_reference.data.@degrees', 'roll command', 'step'),
        ('/reference_model_roll.vector.x.@degrees', 'reference model roll (MR-SMC)', 'linear'),
        ('/imu.orientation.@rpy.roll.@degrees', 'roll phi (imu)', 'linear'),
    ], 'deg')
    elevons = _plot('Elevons [deg]', [
        ('/elevons.position[0].@degrees', 'left elevon', 'step'),
        ('/elevons.position[1].@degrees', 'right elevon', 'step'),
        ('/elevon_difference.vector.x.@degrees', 'dD = dL - dR', 'step'),
    ], 'deg')
    surface = _plot('Sliding surface', [('/sliding_surface.vector.x', 'sigma', 'linear')], 'sigma')
    diagnostics = fl.SplitContainer(direction='column', items=[
        fl.SplitItem(content=fl.DiagnosticsSummaryPanel(title='Diagnostics')),
        fl.SplitItem(content=fl.DiagnosticsDetailPanel(title='Diagnostic detail')),
    ])
    return fl.Layout(content=fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=2, content=fl.SplitContainer(direction='column', items=[
            fl.SplitItem(proportion=2, content=roll), fl.SplitItem(content=elevons),
            fl.SplitItem(content=surface)])),
        fl.SplitItem(proportion=1, content=diagnostics),
    ]))


def render() -> str:
    """Return the layout JSON text (indented, newline at the end)."""
    return json.dumps(json.loads(layout().to_json()), indent=2) + '\n'


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--check', action='store_true', help='exit 1 if the file is stale')
    args = parser.parse_args(argv)
    text = render()
    if args.check:
        current = OUT.read_text() if OUT.exists() else ''
        print(f'{OUT}: {"current" if current == text else "stale"}')
        return 0 if current == text else 1
    OUT.write_text(text)
    print(f'{OUT}: written')
    return 0


if __name__ == '__main__':
    sys.exit(main())
