"""identify -> design -> fly at 5 Hz gives the numbers it gave before issue 21 (its line 3).

The reference, test/data/pipeline_5hz_a12b325.json, was written by
``bench/pipeline_equality.py a12b325 --law-args 'dsmc-kf=--disturbance-var-deg2 0.001'
--law-args 'dsmc-hold=--disturbance-var-deg2 0.001' --write-reference FILE`` from a12b325:
7207d2f (before issue 21) plus issue 16's parameter declarations only, which moved the
control step's floats by an ulp (the step as fused rows; bench/equality.py: 5e-12 on the
linear plant) and so, through the 300 s identification flight and identify's output-error
fit, the pipeline's numbers by up to 3e-5 against 7207d2f itself (docs/flight.md, "5 Hz
equality"). Everything issue 21 changed at 5 Hz (rates, continuous-time design rules,
the trim) must leave these numbers as they are: the identification flight, identify's
report, the model file and each law's flight (light and moderate turbulence, seed 1),
every reported number and every 20th row of roll, yaw, dD and sigma, to 1e-9 relative.
dsmc-kf and dsmc-hold fly with the disturbance variance they had then (the flag: the
flight rule of FLIGHT_DISTURBANCE_VAR_DEG2 changed them on purpose); dsmc-hold's release
on a persistent error (8e28fc6) moves its trajectory by 2e-8, so for it only the
reported numbers are held to 1e-9.
"""

import json
from pathlib import Path
import sys

import pytest

pytest.importorskip('jsbsim', reason='the pipeline flies JSBSim')

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'bench'))
REFERENCE = ROOT / 'test' / 'data' / 'pipeline_5hz_a12b325.json'
TOLERANCE = 1e-9
TRAJECTORY_CHANGED = ('dsmc-hold',)
"""Laws whose trajectory changed on purpose after the reference (reported numbers held)."""

pytestmark = pytest.mark.slow


@pytest.fixture(scope='module')
def compared(tmp_path_factory):
    import pipeline_equality as pe
    ref = json.loads(REFERENCE.read_text())
    this = pe.pipeline(ROOT, tmp_path_factory.mktemp('pipeline'), ref['laws'],
                       ref['turbulence'], ref['seeds'], ref['law_args'])
    return pe.compare(pe.reference_items(this), ref['items']), ref


def test_reference_covers_the_path(compared):
    result, ref = compared
    assert {'identification flight', 'identify report', 'model file'} <= set(result)
    assert len(result) == 3 + len(ref['laws']) * len(ref['turbulence']) * len(ref['seeds'])
    assert {'pid', 'dsmc', 'mrsmc', 'lqr'} <= set(ref['laws'])


def test_every_number_as_before(compared):
    result, _ = compared
    for item, (reported, where, rows, where_rows, _) in result.items():
        assert reported <= TOLERANCE, f'{item}: {where} differs by {reported:.3g}'
        if item.split(' ')[0] not in TRAJECTORY_CHANGED:
            assert rows <= TOLERANCE, f'{item}: {where_rows} differs by {rows:.3g}'
