"""The MAVLink loop around the JSBSim aircraft, and the same flight through ``p15035 fly``.

sim_vehicle (``--plant jsbsim``: the X8 with its longitudinal hold and turbulence) <->
signed MAVLink 2 <-> mavlink_bridge <-> ROS 2 <-> controller + reference, at the design
model's rate (ATTITUDE streamed at that rate, the controller stepping on each sample),
run by :func:`p15035_autopilot.runners.mavlink_demo.run`; then :func:`fly` flies the
same law, model, turbulence, seed and reference in-process (the same controller
configuration: :func:`~p15035_autopilot.params.tables.autopilot_config` of the same
parameters), and the report puts the two roll RMS errors side by side.

The reference node runs on its own clock, so the square wave's phase relative to the
vehicle's start (and so to the seeded turbulence) is whatever the start-up made it, and
the RMS depends on it (x8, dsmc, light, seed 1, 60 s: 1.47 deg with the edges at 10 s,
1.87 with the chain's at 5.8 s). fly therefore flies the reference the chain flew,
sample by sample: the runner's record (one row per ATTITUDE sample) is placed on the
vehicle's steps by the first row's roll, found in the vehicle's log.
"""

from __future__ import annotations

import csv
from pathlib import Path

from . import mavlink_demo
from ..flight.aircraft import find_aircraft
from ..flight.fly import flight_variances, fly, metrics
from ..model.plant import get_model
from ..model.references import parse_reference
from ..params.tables import autopilot_config

TOLERANCE = 0.15
"""Largest relative difference of the chain's roll RMS from ``p15035 fly``'s."""


def controller_values(model: str, law: str) -> dict:
    """Return the flight's controller parameters: law, model and the Kalman variances of fly."""
    tau_s = get_model(model).tau_s
    return {'law': law, 'model': model, **flight_variances(tau_s, law)}


def run(model: str, out: Path, *, law: str, turbulence: str = 'light', seed: int = 1,
        duration_s: float = 120.0, reference: str = 'square:15:20', aircraft: str = 'x8',
        mode: str = 'rc_override', fdm_rate_hz: float = 100.0,
        domain_id: int | None = None) -> dict:
    """Fly the chain and the in-process flight; the report (see the module notes)."""
    tau_s = get_model(model).tau_s
    rate = 1.0 / tau_s
    values = controller_values(model, law)
    vehicle = ('--plant', 'jsbsim', '--aircraft', aircraft, '--rate-hz', repr(rate),
               '--fdm-rate-hz', repr(float(fdm_rate_hz)), '--turbulence', turbulence,
               '--seed', str(seed), '--attitude-rate-hz', repr(rate), '--wait-for-command')
    controller = tuple(f'{k}:={v!r}' if isinstance(v, float) else f'{k}:={v}'
                       for k, v in values.items())
    report = mavlink_demo.run(duration_s, out, law, mode, reference, domain_id,
                              vehicle=vehicle, bridge=(f'attitude_rate_hz:={rate!r}',),
                              controller=controller)
    report.update({'plant': f'jsbsim {aircraft}', 'model': model, 'rate_hz': rate,
                   'turbulence': turbulence, 'seed': seed})
    report['max_abs_dD_deg'] = _max_abs_dD(out / 'vehicle.csv')
    signal = parse_reference(reference)
    flown_reference = chain_reference(out / 'tracking.csv', out / 'vehicle.csv', tau_s, signal)
    report['reference_steps_matched'] = flown_reference is not None
    flight = fly(find_aircraft(aircraft), autopilot_config(values), flown_reference or signal,
                 duration_s=(flown_reference.duration_s if flown_reference else duration_s),
                 turbulence=turbulence, seed=seed, fdm_rate_hz=fdm_rate_hz)
    flown = metrics(flight)
    report['fly'] = {k: flown[k] for k in ('rms_tracking_error_deg', 'max_abs_dD_deg',
                                           'altitude_band_m', 'diverged', 'duration_s')}
    chain, alone = report.get('rms_error_deg'), flown['rms_tracking_error_deg']
    report['rms_ratio'] = chain / alone if chain is not None and alone else None
    report['within_tolerance'] = (report['rms_ratio'] is not None
                                  and abs(report['rms_ratio'] - 1.0) <= TOLERANCE)
    report['tolerance'] = TOLERANCE
    mavlink_demo.write_report(out, report)
    return report


class SampledReference:
    """A reference given sample by sample (the value at t = k tau), for :func:`fly`."""

    def __init__(self, values, tau_s: float, like) -> None:
        self.values = [float(v) for v in values]
        self.tau_s = tau_s
        self.shape, self.amplitude_deg, self.period_s = (like.shape, like.amplitude_deg,
                                                         like.period_s)
        self.duration_s = len(self.values) * tau_s

    def __call__(self, t_s: float) -> float:
        """Roll reference [deg] at t_s."""
        k = int(round(t_s / self.tau_s))
        return self.values[min(max(k, 0), len(self.values) - 1)]


def chain_reference(tracking_csv: Path, vehicle_csv: Path, tau_s: float, like):
    """Return the reference of each vehicle step as the chain flew it (None: not placed).

    The vehicle's log has one row per step (the state after it); the runner's record one
    per ATTITUDE sample it received (the first ones while the vehicle waits for its first
    command; a best-effort sample may be missing). Each record row is placed on the first
    later step whose logged roll equals its roll (float32 precision); a step without a
    row takes the reference of the step before, the steps before the first placed row
    that row's. None when fewer than half the steps get a row.
    """
    try:
        with open(tracking_csv, newline='') as f:
            rows = [(float(r['roll_deg']), float(r['roll_reference_deg']))
                    for r in csv.DictReader(f)]
        with open(vehicle_csv, newline='') as f:
            phi = [float(r['phi_deg']) for r in csv.DictReader(f)]
    except (OSError, KeyError, ValueError):
        return None
    if not rows or not phi:
        return None
    # Vehicle row j is the state after step j + 1, the flight's sample j + 1.
    placed: list = [None] * (len(phi) + 1)
    j = 0
    for roll, ref in rows:
        k = j
        while k < len(phi) and abs(phi[k] - roll) >= 1e-4:
            k += 1
        if k < len(phi) and k - j <= 50:     # a gap of a few lost samples at most
            placed[k + 1] = ref
            j = k + 1
    found = [v for v in placed if v is not None]
    if len(found) < len(placed) / 2:
        return None
    values, last = [], found[0]
    for v in placed:
        last = last if v is None else v
        values.append(last)
    return SampledReference(values, tau_s, like)


def _max_abs_dD(path: Path) -> float | None:
    try:
        with open(path, newline='') as f:
            values = [abs(float(row['dD_deg'])) for row in csv.DictReader(f)]
    except (OSError, KeyError, ValueError):
        return None
    return max(values) if values else None
