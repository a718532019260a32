"""Stored trims of the shipped aircraft: current, least_squares' own, and what fly flies.

data/aircraft/NAME/trim.json holds the bounded least-squares trim and every point that
solve evaluated (flight/stored_trim.py). Each entry must match today's files, be what
least_squares computes now (bit for bit), and ``JSBSimPlant.trim()`` must fly it with
the same first state as the solve itself left; a changed aircraft or a stored residual
that JSBSim does not reproduce falls back to Newton's method.
"""

import math
from pathlib import Path
import shutil

from p15035_autopilot.flight import stored_trim
from p15035_autopilot.flight.aircraft import available, find_aircraft
from p15035_autopilot.flight.jsbsim_plant import JSBSimPlant
import pytest

jsbsim = pytest.importorskip('jsbsim', reason='the stored trims are JSBSim trims')

RATE_HZ = 100.0


@pytest.fixture(params=available())
def aircraft(request):
    return find_aircraft(request.param)


def test_every_shipped_aircraft_has_a_current_trim(aircraft):
    found = stored_trim.lookup(aircraft, RATE_HZ, jsbsim.__version__)
    assert found is not None, (f'{stored_trim.trim_path(aircraft)} does not match the '
                               'aircraft: run tools/store_trim.py')


def test_stored_trim_is_least_squares_own(aircraft):
    plant = JSBSimPlant(aircraft, RATE_HZ)
    solved = plant.trim(method='least_squares')
    fresh = stored_trim.entry(aircraft, RATE_HZ, plant.jsbsim_version, solved,
                              plant.trim_evaluations)
    stored = [e for e in stored_trim.read_entries(aircraft) if e['key'] == fresh['key']]
    assert stored == [fresh]            # every point, residual and field, bit for bit


def test_fly_flies_the_stored_trim_from_the_same_first_state(aircraft):
    reference = JSBSimPlant(aircraft, RATE_HZ)
    solved = reference.trim(method='least_squares')
    plant = JSBSimPlant(aircraft, RATE_HZ)
    trim = plant.trim()
    assert trim == solved
    # The replay leaves JSBSim's initial condition as the solve left it: the first state
    # (airspeed to the last bit) is the one of a flight trimmed by least_squares.
    assert plant.start(trim) == reference.start(solved)
    # Newton's method alone starts 1 ulp elsewhere: the replay is what makes it equal.
    newton = JSBSimPlant(aircraft, RATE_HZ)
    n_trim = newton.trim(method='newton')
    assert n_trim.alpha_deg == pytest.approx(solved.alpha_deg, abs=1e-9)
    assert n_trim.throttle == pytest.approx(solved.throttle, abs=1e-9)


def _copy(aircraft, tmp_path: Path) -> Path:
    folder = tmp_path / 'aircraft' / aircraft.name
    shutil.copytree(aircraft.xml.parent, folder)
    return folder / aircraft.xml.name


def test_changed_aircraft_is_trimmed_by_newton(tmp_path):
    x8 = find_aircraft('x8')
    xml = _copy(x8, tmp_path)
    xml.write_text(xml.read_text() + '\n<!-- changed -->\n')
    copy = find_aircraft(str(xml))
    assert stored_trim.lookup(copy, RATE_HZ, jsbsim.__version__) is None
    plant = JSBSimPlant(copy, RATE_HZ)
    trim = plant.trim()
    stored = stored_trim.read_entries(x8)[0]
    assert len(plant.trim_evaluations) != len(stored['evaluations'])      # Newton's own
    assert trim.residual < 1e-9
    assert math.isclose(trim.dA_deg, stored['dA_deg'], abs_tol=1e-9)


def test_a_residual_jsbsim_does_not_reproduce_is_not_flown(tmp_path):
    x8 = find_aircraft('x8')
    xml = _copy(x8, tmp_path)
    entries = stored_trim.read_entries(x8)
    entries[0]['evaluations'][-1]['residual'][0] += 1e-12
    copy = find_aircraft(str(xml))
    stored_trim.write_entries(copy, entries)
    assert stored_trim.lookup(copy, RATE_HZ, jsbsim.__version__) is not None
    plant = JSBSimPlant(copy, RATE_HZ)
    trim = plant.trim()
    # Newton's method after the refused replay (its own points; the replay's history
    # moves its last bits, 1e-14 deg).
    assert len(plant.trim_evaluations) != len(entries[0]['evaluations'])
    assert trim.residual < 1e-9
    assert math.isclose(trim.alpha_deg, entries[0]['alpha_deg'], abs_tol=1e-9)


def test_other_condition_or_fdm_rate_is_not_looked_up():
    x8 = find_aircraft('x8')
    assert stored_trim.lookup(x8, 200.0, jsbsim.__version__) is None
    assert stored_trim.lookup(x8, RATE_HZ, '0.0.0') is None
    plant = JSBSimPlant(x8, 200.0)
    trim = plant.trim()
    assert trim.residual < 1e-9
    assert len(plant.trim_evaluations) != len(stored_trim.read_entries(x8)[0]['evaluations'])
