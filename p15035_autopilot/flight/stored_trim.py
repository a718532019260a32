"""The trim of a shipped aircraft at its operating point, stored beside the aircraft.

A flight stack keeps an aircraft's trim as parameters; here ``data/aircraft/NAME/trim.json``
holds the steady level flight of ``NAME`` at the airspeed and altitude of its
``p15035.yaml`` as the bounded least-squares solve of the trim (:data:`LEAST_SQUARES`, the
call ``p15035 fly`` made before issue 21) found it: every point it evaluated, in its
order, with JSBSim's residual there, and which one it returned. ``fly`` replays those
points when the entry's key matches (the aircraft XML, the condition, the FDM rate and
the JSBSim version: :func:`condition_key`) and flies the stored solution if every
residual is the stored one bit for bit; otherwise it solves by Newton's method.

Why stored: least_squares is the only solver that reproduces its own last bits, and
importing scipy.optimize costs 0.3-0.7 s of every flight (issue 19); Newton's trim agrees
with it to 1e-13 deg, which the turbulent sliding-mode flights amplify to 6e-6 relative
(issue 21's 5 Hz equality). Why every point: JSBSim's initial-condition object keeps its
velocity vector from one set to the next, so the first state of a flight depends, in the
last bits, on every point the trim tried before it (replaying the solution alone, or the
last four points, leaves the start airspeed 1 ulp off and the flight 1e-8 off). Floats
are written with repr (JSON): they read back bit for bit.

Regenerate with ``.venv/bin/python tools/store_trim.py [AIRCRAFT ...]``;
test/test_stored_trim.py recomputes every entry with least_squares and requires equality.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from .aircraft import Aircraft

TRIM_FILE = 'trim.json'
"""Name of the stored trim beside the aircraft's XML."""

LEAST_SQUARES = ('scipy.optimize.least_squares(residual, [0.1, 0.0, 0.5], bounds=([-0.3, '
                 '-lim, 0.0], [0.45, lim, 1.0]), xtol=1e-12, ftol=1e-12, gtol=1e-12)')
"""The solve whose result is stored (part of the key: another call is another trim)."""


def condition_key(aircraft: Aircraft, fdm_rate_hz: float, jsbsim_version: str) -> str:
    """Return the SHA-256 of what the trim depends on.

    The aircraft's XML (bytes), its trim airspeed, altitude and elevon limit (the solve's
    bounds), the FDM rate, the JSBSim version and :data:`LEAST_SQUARES`.
    """
    op = aircraft.operating
    h = hashlib.sha256(aircraft.xml.read_bytes())
    h.update(json.dumps({'airspeed_m_s': float(op.airspeed_m_s),
                         'altitude_m': float(op.altitude_m),
                         'elevon_limit_deg': float(op.elevon_limit_deg),
                         'fdm_rate_hz': float(fdm_rate_hz), 'jsbsim': jsbsim_version,
                         'solver': LEAST_SQUARES}, sort_keys=True).encode())
    return h.hexdigest()


def trim_path(aircraft: Aircraft) -> Path:
    """Return the path of the aircraft's stored trim file."""
    return aircraft.xml.parent / TRIM_FILE


def read_entries(aircraft: Aircraft) -> list[dict]:
    """Return the stored entries ([] when there is no file or it is not readable)."""
    try:
        data = json.loads(trim_path(aircraft).read_text())
    except (OSError, ValueError):
        return []
    entries = data.get('entries') if isinstance(data, dict) else None
    return [e for e in entries or [] if isinstance(e, dict)]


def _evaluations(entry: dict) -> list[tuple[tuple, tuple]] | None:
    try:
        out = [(tuple(map(float, e['z'])), tuple(map(float, e['residual'])))
               for e in entry['evaluations']]
        index = entry['solution_index']
    except (KeyError, TypeError, ValueError):
        return None
    ok = (isinstance(index, int) and 0 <= index < len(out)
          and all(len(z) == 3 and len(f) == 3 for z, f in out))
    return out if ok else None


def lookup(aircraft: Aircraft, fdm_rate_hz: float, jsbsim_version: str) -> dict | None:
    """Return the stored solve for this condition, or None.

    Returns
    -------
    dict or None
        ``evaluations``: the solve's points z = (alpha [rad], dA [rad], throttle) and
        residuals (udot, wdot [m/s^2], qdot [rad/s^2]) in its order; ``solution_index``:
        the evaluation the solve returned.
    """
    key = condition_key(aircraft, fdm_rate_hz, jsbsim_version)
    for entry in read_entries(aircraft):
        if entry.get('key') == key:
            evaluations = _evaluations(entry)
            if evaluations is not None:
                return {'evaluations': evaluations, 'solution_index': entry['solution_index']}
    return None


def entry(aircraft: Aircraft, fdm_rate_hz: float, jsbsim_version: str, trim,
          evaluations: list) -> dict:
    """Return the entry that stores a least-squares ``trim`` and its ``evaluations``.

    ``evaluations``: the solve's (z, residual) pairs in order (``JSBSimPlant.
    trim_evaluations``); the solution is the last one at the trim's point.
    """
    import math
    point = (math.radians(trim.alpha_deg), math.radians(trim.dA_deg), trim.throttle)
    found = [i for i, (z, _) in enumerate(evaluations)
             if (math.degrees(z[0]), math.degrees(z[1]), z[2])
             == (trim.alpha_deg, trim.dA_deg, trim.throttle)]
    if not found:
        raise ValueError(f"the trim {point} is none of the solve's evaluations")
    return {'key': condition_key(aircraft, fdm_rate_hz, jsbsim_version),
            'fdm_rate_hz': float(fdm_rate_hz), 'jsbsim': jsbsim_version,
            'airspeed_m_s': float(trim.airspeed_m_s), 'altitude_m': float(trim.altitude_m),
            'alpha_deg': trim.alpha_deg, 'dA_deg': trim.dA_deg, 'throttle': trim.throttle,
            'residual': trim.residual, 'solution_index': found[-1],
            'evaluations': [{'z': list(z), 'residual': list(f)} for z, f in evaluations]}


def write_entries(aircraft: Aircraft, entries: list[dict]) -> Path:
    """Write the aircraft's trim file (temporary name, then renamed)."""
    from ..system.files import atomic_write
    text = json.dumps({'about': f'steady level trim of {aircraft.name} by {LEAST_SQUARES} '
                                'and every point it evaluated, in order; written by '
                                'tools/store_trim.py, read by p15035 fly '
                                '(flight/stored_trim.py)',
                       'entries': entries}, indent=1)
    path = trim_path(aircraft)
    atomic_write(path, text + '\n')
    return path
