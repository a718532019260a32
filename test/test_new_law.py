"""A law written inside this test, registered with one line, reaches every derived place.

The super-twisting law below declares two parameters (``k1_per_s``, ``k2_per_s2``) in its
own dataclass and nothing else of the package is touched: the controller's table and
ROS descriptors, ``p15035 simulate --k1-per-s``, ``p15035 tune --laws st`` and the docs
generator all pick them up from the declaration.
"""

from dataclasses import dataclass
import json
from pathlib import Path
import sys
from typing import ClassVar

import numpy as np
from p15035_autopilot.cli.main import main
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot, LAWS
from p15035_autopilot.laws.law import AffineLaw
from p15035_autopilot.model.declare import Declared, param
from p15035_autopilot.params import tables as P
from p15035_autopilot.study.tune import SPACES
import pytest

ROOT = Path(__file__).resolve().parents[1]
ROBUST = ROOT / 'config' / 'scenarios' / 'robust.yaml'


@dataclass(frozen=True)
class SuperTwistingParams(Declared):
    """Gains of the discrete super-twisting roll law."""

    k1_per_s: float = param(1.0, unit='1/s', low=0.0, low_open=True, tune=(0.2, 3.0),
                            why='gain on |e|^(1/2) sgn(e) of the roll error')
    k2_per_s2: float = param(0.2, unit='1/s^2', low=0.0, high=5.0, high_open=True,
                             tune=(0.01, 1.0), why='gain of the integral of sgn(e)')


@dataclass(frozen=True, eq=False)
class SuperTwistingRoll(AffineLaw):
    """u = -k1 |e|^(1/2) sgn(e) - v,  v(k+1) = v(k) + tau k2 sgn(e), e the roll error."""

    name: ClassVar[str] = 'st'
    Params: ClassVar[type] = SuperTwistingParams
    sliding: ClassVar[bool] = False
    memory: ClassVar[tuple] = (('v', None),)
    A: np.ndarray
    C: np.ndarray
    tau_s: float
    gains: SuperTwistingParams

    @classmethod
    def from_config(cls, config, model):
        return cls(model.A, model.C, config.tau_s, config.gains)

    def linear(self, x, memory, r):
        return self.C[0] @ x - r, r, 0.0 * r

    def control(self, lin, memory, r, ops):
        e = lin.sigma
        return -self.gains.k1_per_s * ops.abs(e) ** 0.5 * ops.sign(e) - memory.v, None

    def advance(self, lin, memory, pending, demanded, applied, ops):
        return (memory.v + self.tau_s * self.gains.k2_per_s2 * ops.sign(lin.sigma),)


@pytest.fixture
def st(monkeypatch):
    monkeypatch.setitem(LAWS, 'st', SuperTwistingRoll)   # the registry line
    return 'st'


NAMES = ('k1_per_s', 'k2_per_s2')


def test_the_core_builds_checks_and_flies_it(st):
    config = AutopilotConfig.of(law=st, k1_per_s=2.0)
    assert config.gains == SuperTwistingParams(k1_per_s=2.0)
    ap = LateralAutopilot(config)
    first = ap.step([5.0, 0.0])
    e = first.sigma                              # estimated roll error (reference 0)
    assert e > 0.5
    assert first.command.dD_deg == pytest.approx(-2.0 * e ** 0.5, rel=1e-12)
    second = ap.step([5.0, 0.0])                 # v(1) = tau k2 sgn(e(0)) = 0.04
    assert second.command.dD_deg == pytest.approx(-2.0 * second.sigma ** 0.5 - 0.04,
                                                  rel=1e-12)
    with pytest.raises(ValueError, match=r'0 < k1_per_s failed'):
        AutopilotConfig.of(law=st, k1_per_s=0.0)
    with pytest.raises(ValueError, match=r'0 <= k2_per_s2 < 5 failed'):
        AutopilotConfig.of(law='dsmc', k2_per_s2=5.0)   # refused whatever the law


def test_the_controller_table_and_descriptors_carry_both(st):
    for name in NAMES:
        p = P.CONTROLLER[name]
        assert p.sets == f'AutopilotConfig.{name}' and p.kind == 'float'
    assert P.CONTROLLER['k1_per_s'].constraints() == '0 < k1_per_s'
    assert P.CONTROLLER['k2_per_s2'].constraints() == '0 <= k2_per_s2 < 5'
    assert st in P.CONTROLLER['law'].choices
    P.check_values('controller', {'k1_per_s': 0.5})
    with pytest.raises(ValueError, match='0 < k1_per_s failed'):
        P.check_values('controller', {'k1_per_s': 0.0})
    pytest.importorskip('rcl_interfaces', reason='ROS 2 interfaces (rcl_interfaces) missing')
    from p15035_autopilot.nodes.params import descriptors
    d = descriptors('controller')
    k1, k2 = d['k1_per_s'].floating_point_range[0], d['k2_per_s2'].floating_point_range[0]
    assert (k1.from_value, k1.to_value) == (0.0, sys.float_info.max)
    assert (k2.from_value, k2.to_value) == (0.0, 5.0)
    assert '[1/s]' in d['k1_per_s'].description
    assert d['k2_per_s2'].additional_constraints == '0 <= k2_per_s2 < 5'


def test_simulate_runs_it_with_its_flag(st, capsys):
    assert main(['simulate', '--law', st, '--k1-per-s', '2', '--steps', '60', '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert report['law'] == st and report['k1_per_s'] == 2.0 and report['k2_per_s2'] == 0.2
    # From the default x0 the roll error shrinks (the law flies, it does not just run).
    assert abs(report['phi_final_deg']) < 2.0


def test_tune_searches_both(st, tmp_path, capsys):
    assert [d.name for d in SPACES[st]] == list(NAMES)
    out = tmp_path / 'tune'
    assert main(['tune', '--scenario', str(ROBUST), '--laws', st, '--budget', '8',
                 '--train-runs', '8', '--out', str(out), '--json']) == 0
    report = json.loads(capsys.readouterr().out)['laws'][st]
    assert set(report['changes']) == set(NAMES)
    assert report['evaluations'] >= 4 and report['budget'] == 8
    assert report['training']['objective'] <= report['start']['training']['objective']
    assert main(['simulate', '--params', str(out / f'{st}.yaml'), '--steps', '20']) == 0


def test_the_docs_generator_lists_both(st):
    sys.path.insert(0, str(ROOT / 'tools'))
    try:
        import parameter_table
    finally:
        sys.path.pop(0)
    text = parameter_table.render(f'{parameter_table.BEGIN}\n{parameter_table.END}\n')
    for name in NAMES:
        assert f'| `{name}` | float |' in text
    assert '0 <= k2_per_s2 < 5' in text and 'gain of the integral of sgn(e)' in text
