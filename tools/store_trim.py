"""Write the stored trim of shipped aircraft (data/aircraft/NAME/trim.json).

Each entry is the bounded least-squares trim at the aircraft's operating point
(:data:`p15035_autopilot.flight.stored_trim.LEAST_SQUARES`) on a freshly loaded JSBSim
model at one FDM rate, with the key ``p15035 fly`` matches before it flies the stored
trim (see flight/stored_trim.py). Run it after changing an aircraft's XML, its trim
airspeed, altitude or elevon limit, or the JSBSim version; test/test_stored_trim.py
fails until then.

    .venv/bin/python tools/store_trim.py [AIRCRAFT ...] [--fdm-rate-hz 100]
"""

from __future__ import annotations

import argparse
import sys

from p15035_autopilot.flight.aircraft import AircraftError, available, find_aircraft
from p15035_autopilot.flight.jsbsim_plant import JSBSimPlant, TrimError
from p15035_autopilot.flight.stored_trim import entry, write_entries


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('aircraft', nargs='*', help='aircraft names (default: every shipped one)')
    p.add_argument('--fdm-rate-hz', type=float, action='append', default=None,
                   help="FDM rate of an entry [Hz] (repeatable; default 100, fly's default)")
    args = p.parse_args(argv)
    rates = args.fdm_rate_hz or [100.0]
    try:
        for name in args.aircraft or available():
            aircraft = find_aircraft(name)
            entries = []
            for rate in rates:
                plant = JSBSimPlant(aircraft, rate)
                trim = plant.trim(method='least_squares')
                entries.append(entry(aircraft, rate, plant.jsbsim_version, trim,
                                     plant.trim_evaluations))
                print(f'{aircraft.name} at {rate:g} Hz: alpha {trim.alpha_deg!r} deg, dA '
                      f'{trim.dA_deg!r} deg, throttle {trim.throttle!r}, residual '
                      f'{trim.residual:.3g}')
            print(f'wrote {write_entries(aircraft, entries)}')
    except (AircraftError, TrimError, ValueError) as exc:
        print(f'store_trim: {exc}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
