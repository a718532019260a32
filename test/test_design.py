"""The design carried out on an identified model (study/design.py) and its loading."""

import math

import numpy as np
from p15035_autopilot.cli.common import config_from_args
from p15035_autopilot.cli.main import build_parser
from p15035_autopilot.control.autopilot import apply_model_design, AutopilotConfig, design_names
from p15035_autopilot.laws import pid
from p15035_autopilot.laws.lqr import LQRIntegral, LQRParams
from p15035_autopilot.model.plant import get_model, model_design, printed_model
from p15035_autopilot.model.references import parse_reference
from p15035_autopilot.params import tables as P
from p15035_autopilot.sim.simulation import simulate
from p15035_autopilot.study import design as dz
from p15035_autopilot.study import identify as ident
import pytest
from support.flight_logs import paper_form_log
import yaml


@pytest.fixture(scope='module')
def model_file(tmp_path_factory):
    t, phi, psi, u, _, _ = paper_form_log()
    rng = np.random.default_rng(5)
    # Some unmodelled roll so that the residual (rule 3) is not zero.
    phi = phi + 0.05 * np.cumsum(rng.standard_normal(t.size)) * 0.1
    result = ident.identify(ident.FlightLog(t, phi, psi, u, 'synthetic'))
    path = ident.write_model(result, tmp_path_factory.mktemp('design') / 'model.yaml')
    return str(path), result


def test_rules_on_the_identified_model(model_file):
    path, result = model_file
    model = get_model(path)
    design = model_design(path)
    assert set(design) <= set(design_names())
    p0 = dz.heading_pole(model)
    assert p0 is not None and 0.99 < p0 < 1.0
    assert design['sliding_poles'] == pytest.approx([p0, 0.5, 0.5])
    assert design['reference_poles'] == pytest.approx([p0, 0.6, 0.6, 0.6])
    # Rule 2: the reaching pole lambda^2 for both reaching laws.
    assert design['phi_r'] == pytest.approx(0.25)
    assert 1 - design['q_per_s'] * model.tau_s == pytest.approx(0.25)
    assert design['eps'] == pytest.approx(0.3)
    # Rule 4: the PID's loop gain kept: gains x effectiveness equal the core's on (5).
    k_model = dz.roll_rate_gain(model)
    k_printed = dz.roll_rate_gain(printed_model())
    core = pid.PIDParams()
    for name, value in (('pid_kp_s', core.pid_kp_s), ('pid_ki', core.pid_ki),
                        ('pid_ff_s', core.pid_ff_s)):
        assert design[name] * k_model == pytest.approx(value * k_printed, rel=1e-9)


def test_roll_rate_gain_is_the_steepest_slope_of_the_step_response():
    m = printed_model()
    x, phi = np.zeros(4), []
    for _ in range(150):
        phi.append(m.C[0] @ x)
        x = m.A @ x + m.b
    assert dz.roll_rate_gain(m) == pytest.approx(np.max(np.diff(phi)) / 0.2)
    assert 1.5 < dz.roll_rate_gain(m) < 2.0          # "about 1.7 deg/s per deg" (pid.py)


def test_lqr_weights_meet_their_pole_conditions(model_file):
    path, _ = model_file
    model = get_model(path)
    d = model_design(path)
    assert d['lqr_q_state'] == 0.0
    law = LQRIntegral(model.A, model.b, model.C, 0.2,
                      LQRParams(lqr_q_roll=d['lqr_q_roll'], lqr_q_int=d['lqr_q_int'],
                                lqr_q_state=0.0))
    poles = sorted(np.abs(law.closed_loop_poles()), reverse=True)
    p0 = dz.heading_pole(model)
    poles.pop(int(np.argmin([abs(p - p0) for p in poles])))    # the heading mode stays
    assert poles[0] <= dz.slowest_roll_pole(model) + 1e-12       # the integral mode
    assert max(poles[1:]) <= 0.6 + 1e-12
    # The smallest weights on the grid: a quarter decade less misses the condition.
    weaker = LQRIntegral(model.A, model.b, model.C, 0.2,
                         LQRParams(lqr_q_roll=d['lqr_q_roll'] / 10 ** 0.25, lqr_q_int=1e-3,
                                   lqr_q_state=0.0))
    rest = sorted(np.abs(weaker.closed_loop_poles()), reverse=True)
    rest.pop(int(np.argmin([abs(p - p0) for p in rest])))
    assert max(rest[1:]) > 0.6


def test_filter_pole_minimises_the_one_step_prediction_error(model_file):
    path, result = model_file
    model = get_model(path)
    a = model_design(path)['de_filter_pole']
    upper = dz.slowest_roll_pole(model)
    assert 0.0 <= a <= upper
    d = dz.input_residual(model, result.estimation['phi'], result.estimation['u'])
    from scipy.signal import lfilter

    def rms(pole):
        f = lfilter([1 - pole], [1, -pole], d)
        return np.sqrt(np.mean((d[1:] - f[:-1]) ** 2))
    for other in np.linspace(0.0, upper, 23):
        assert rms(a) <= rms(other) + 1e-12


def test_input_residual_is_zero_on_data_of_the_model_itself():
    t, phi, psi, u, den, num = paper_form_log()
    model = ident.shift_register(num, den, 'exact', 0.2)
    d = dz.input_residual(model, phi, u)
    assert d.size > 800 and np.max(np.abs(d)) < 1e-9


def test_simulate_fly_node_and_scenario_load_the_design(model_file, tmp_path):
    path, _ = model_file
    design = model_design(path)
    for law in ('mrsmc', 'dsmc', 'dsmc-de', 'pid', 'lqr'):
        config = config_from_args(build_parser().parse_args(['simulate', '--law', law,
                                                             '--model', path]))
        for name, value in design.items():
            if name not in config.values():
                continue                    # a parameter of another law
            got = getattr(config, name)
            assert (list(got) if isinstance(got, tuple) else got) == pytest.approx(value)
        # The node's parameters give the same controller.
        node = P.autopilot_config({'law': law, 'model': path})
        assert node == config.with_changes(elevon_limit_deg=node.elevon_limit_deg)
    # Explicit options win, even when they equal the core's default.
    config = config_from_args(build_parser().parse_args(
        ['simulate', '--law', 'mrsmc', '--model', path, '--phi-r', '0.5']))
    assert config.phi_r == 0.5
    config = config_from_args(build_parser().parse_args(
        ['simulate', '--law', 'dsmc', '--model', path, '--q-per-s', '1']))
    assert config.q_per_s == 1.0
    assert config.eps == design['eps'] and config.sliding_poles == tuple(
        design['sliding_poles'])
    assert P.autopilot_config({'law': 'mrsmc', 'model': path, 'phi_r': 0.3}).phi_r == 0.3
    # A scenario's controller keys are explicit; the others come from the design.
    from p15035_autopilot.sim.scenarios import load_scenario
    scen = tmp_path / 's.yaml'
    scen.write_text(yaml.safe_dump({'name': 's', 'steps': 100, 'reference': 'step:5',
                                    'seed': 1, 'controller': {'model': path, 'q_per_s': 2.0},
                                    'plant': {'model': path}}))
    cfg = load_scenario(scen).config('dsmc')
    assert cfg.q_per_s == 2.0 and cfg.sliding_poles == tuple(design['sliding_poles'])
    # Named models have no design.
    assert apply_model_design(AutopilotConfig.of(law='mrsmc')) == AutopilotConfig.of(law='mrsmc')


def test_simulate_with_the_file_equals_simulate_with_its_values(model_file):
    path, _ = model_file
    design = model_design(path)
    ref = parse_reference('square:10:20')
    via_file = config_from_args(build_parser().parse_args(['simulate', '--law', 'mrsmc',
                                                           '--model', path]))
    by_hand = AutopilotConfig.of(law='mrsmc', model=path, **{
        k: tuple(v) if isinstance(v, list) else v for k, v in design.items()})
    a = simulate(via_file, steps=200, reference=ref)
    b = simulate(by_hand, steps=200, reference=ref)
    assert np.array_equal(a.phi, b.phi) and np.array_equal(a.dD, b.dD)
    # ... and differs from the core's phi_r = 0.5, so the design is what made it.
    c = simulate(by_hand.with_changes(phi_r=0.5), steps=200, reference=ref)
    assert not np.array_equal(a.dD, c.dD)


def test_fly_uses_the_design(model_file, tmp_path):
    pytest.importorskip('jsbsim', reason='the flight studies need the jsbsim package')
    from p15035_autopilot.flight.aircraft import find_aircraft
    from p15035_autopilot.cli.fly import flight_config
    path, _ = model_file
    design = model_design(path)
    args = build_parser().parse_args(['fly', '--law', 'dsmc-de', '--model', path,
                                      '--out', str(tmp_path)])
    config = flight_config(args, find_aircraft('x8'))
    assert (config.q_per_s, config.de_filter_pole) == (
        design['q_per_s'], design['de_filter_pole'])


def test_a_design_with_an_unknown_field_is_refused(model_file, tmp_path):
    path, _ = model_file
    data = yaml.safe_load(open(path))
    data['design']['gain_margin'] = 2.0
    bad = tmp_path / 'bad.yaml'
    bad.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match="unknown parameter 'gain_margin'"):
        apply_model_design(AutopilotConfig.of(law='dsmc', model=str(bad)))


def test_design_without_a_log_leaves_the_filter_pole(model_file):
    _, result = model_file
    values, basis = dz.design(result.model)
    assert 'de_filter_pole' not in values and math.isfinite(basis['reaching_pole'])


def test_tune_keeps_the_heading_pole_of_an_identified_model(model_file, tmp_path):
    from p15035_autopilot.sim.scenarios import load_scenario
    from p15035_autopilot.study.tune import Objective, point_of, SPACES
    path, _ = model_file
    p0 = dz.heading_pole(get_model(path))
    scen = tmp_path / 's.yaml'
    scen.write_text(yaml.safe_dump({'name': 's', 'steps': 100, 'reference': 'step:5',
                                    'seed': 1, 'controller': {'model': path},
                                    'plant': {'model': path}}))
    scenario = load_scenario(scen)
    base = scenario.config('mrsmc')
    x = point_of('mrsmc', base)
    assert x[[d.name for d in SPACES['mrsmc']].index('sliding_poles')] == pytest.approx(0.5)
    from p15035_autopilot.study.tune import changes_of
    changes = changes_of('mrsmc', x, p0)
    assert changes['sliding_poles'] == pytest.approx((p0, 0.5, 0.5))
    assert changes['reference_poles'] == pytest.approx((p0, 0.6, 0.6, 0.6))
    # The objective of the design's own point is finite (the design flies its model).
    assert Objective(scenario, 'mrsmc', 4)(x) < 1e6
