"""The JSBSim flying wing: aircraft files, trim, hold, surfaces, turbulence, p15035 fly."""

import json
import math

import numpy as np
from p15035_autopilot.cli.main import main
from p15035_autopilot.control.autopilot import AutopilotConfig
from p15035_autopilot.flight import aircraft as ac
from p15035_autopilot.flight.excitation import Excitation, parse_excitation
from p15035_autopilot.flight.fly import fly, metrics, rms_tracking_error, tracking_mask
from p15035_autopilot.flight.hold import LongitudinalHold
from p15035_autopilot.flight.jsbsim_plant import JSBSimPlant
from p15035_autopilot.flight.prior import prior_model
from p15035_autopilot.model.plant import check_designable
from p15035_autopilot.model.references import parse_reference
import pytest

# The flight modules import jsbsim only when a plant is built.
jsbsim = pytest.importorskip('jsbsim', reason='the flight studies need the jsbsim package')


@pytest.fixture(scope='module')
def x8():
    return ac.find_aircraft('x8')


@pytest.fixture
def prior_yaml(x8, tmp_path):
    from p15035_autopilot.flight.fly import write_prior
    return str(write_prior(x8, tmp_path / 'prior.yaml'))


def test_aircraft_errors(tmp_path):
    with pytest.raises(ac.AircraftError, match="unknown aircraft 'nope'"):
        ac.find_aircraft('nope')
    with pytest.raises(ac.AircraftError, match='does not exist'):
        ac.find_aircraft(str(tmp_path / 'aircraft' / 'a' / 'a.xml'))
    folder = tmp_path / 'aircraft' / 'a'
    folder.mkdir(parents=True)
    (folder / 'a.xml').write_text('<fdm_config><metrics></fdm_config>')
    with pytest.raises(ac.AircraftError, match='malformed XML'):
        ac.find_aircraft(str(folder / 'a.xml'))
    (folder / 'a.xml').write_text('<fdm_config name="a"><property>fcs/left-elevon-cmd-rad'
                                  '</property></fdm_config>')
    with pytest.raises(ac.AircraftError, match='lacks the properties fcs/right-elevon-cmd-rad'):
        ac.find_aircraft(str(folder / 'a.xml'))
    x8 = ac.find_aircraft('x8')
    (folder / 'a.xml').write_text(x8.xml.read_text())
    with pytest.raises(ac.AircraftError, match='p15035.yaml: missing'):
        ac.find_aircraft(str(folder / 'a.xml'))
    (folder / 'p15035.yaml').write_text('airspeed_m_s: 18\n')
    with pytest.raises(ac.AircraftError, match='missing altitude_m'):
        ac.find_aircraft(str(folder / 'a.xml'))


def test_trim_is_steady_level_flight(x8):
    plant = JSBSimPlant(x8)
    trim = plant.trim()
    assert trim.residual < 1e-6
    assert 0.0 < trim.throttle < 1.0 and abs(trim.dA_deg) < x8.operating.elevon_limit_deg
    # The authors' own trim at 18 m/s: elevator 0.037 rad, throttle 0.122 (with their rho).
    assert trim.dA_deg == pytest.approx(math.degrees(0.037), abs=0.3)
    assert trim.throttle == pytest.approx(0.122, abs=0.01)
    # Hold alone, surfaces level: 20 s later still at the trim altitude and airspeed.
    plant.start(trim)
    hold = LongitudinalHold(trim, plant.dt_s, **x8.operating.hold)
    for _ in range(2000):
        dA, thr = hold.update(*plant.longitudinal())
        plant.command(dA, dA, thr)
        plant.run()
    s = plant.state()
    assert abs(s.altitude_m - trim.altitude_m) < 0.5
    assert abs(s.airspeed_m_s - trim.airspeed_m_s) < 0.2
    assert abs(s.phi_deg) < 0.1


def test_positive_dD_rolls_right_and_turns_right(x8):
    plant = JSBSimPlant(x8)
    trim = plant.trim()
    plant.start(trim)
    hold = LongitudinalHold(trim, plant.dt_s, **x8.operating.hold)
    for i in range(300):
        dA, thr = hold.update(*plant.longitudinal())
        dD = 2.0 if i < 100 else 0.0
        plant.command(dA + dD / 2, dA - dD / 2, thr)
        plant.run()
    s = plant.state()
    assert s.phi_deg > 1.0          # right wing down
    assert s.psi_deg > 1.0          # heading clockwise from above (NED)
    assert s.east_m > 0.0 or s.v_east_m_s > 0.0


def test_elevons_are_rate_limited_separately(x8):
    plant = JSBSimPlant(x8)
    trim = plant.trim()
    plant.start(trim)
    left0 = plant.state().left_deg
    plant.command(left0 + 20.0, trim.dA_deg, trim.throttle)
    plant.run()
    s = plant.state()
    # 3.49 rad/s over one 0.01 s step: 2.0 deg; the right elevon stays.
    assert s.left_deg - left0 == pytest.approx(math.degrees(3.49 * plant.dt_s), rel=1e-6)
    assert s.right_deg == pytest.approx(trim.dA_deg, abs=1e-9)


def _roll_std(x8, turbulence, seed, steps=1000):
    plant = JSBSimPlant(x8, turbulence=turbulence, seed=seed)
    trim = plant.trim()
    plant.start(trim)
    hold = LongitudinalHold(trim, plant.dt_s, **x8.operating.hold)
    phis = []
    for _ in range(steps):
        dA, thr = hold.update(*plant.longitudinal())
        plant.command(dA, dA, thr)
        plant.run()
        phis.append(plant.state().phi_deg)
    return np.array(phis)


def test_turbulence_is_seeded_and_grows_with_level(x8):
    a = _roll_std(x8, 'light', 1)
    assert np.array_equal(a, _roll_std(x8, 'light', 1))
    assert not np.array_equal(a, _roll_std(x8, 'light', 2))
    calm = _roll_std(x8, 'none', 1)
    moderate = _roll_std(x8, 'moderate', 1)
    assert np.std(calm) < 0.01 < np.std(a) < np.std(moderate)


def test_fdm_rate_checks(x8):
    with pytest.raises(ValueError, match='fdm_rate_hz >= 100'):
        JSBSimPlant(x8, fdm_rate_hz=50)
    with pytest.raises(ValueError, match='whole number'):
        fly(x8, AutopilotConfig.of(law='pid'), parse_reference('none'), duration_s=1,
            fdm_rate_hz=123)


def test_tracking_mask_counts_from_each_edge():
    t = np.arange(0, 20, 0.2)
    cmd = np.where(t < 10, 15.0, -15.0)
    mask = tracking_mask(t, cmd, 2.5)
    assert not mask[t < 2.5 - 1e-9].any() and mask[(t >= 2.5) & (t < 10)].all()
    assert not mask[(t >= 10) & (t < 12.5 - 1e-9)].any() and mask[t >= 12.5].all()
    assert rms_tracking_error(t, cmd + 1.0, cmd) == pytest.approx(1.0)


def test_excitation_signals():
    prbs = Excitation('prbs', 2.0, seed=4).sequence(1000, 0.2)
    assert set(np.unique(prbs)) == {-2.0, 2.0}
    assert abs(prbs.mean()) < 0.1
    assert not np.array_equal(prbs, Excitation('prbs', 2.0, seed=5).sequence(1000, 0.2))
    d = Excitation('3211', 1.5, hold_steps=2, period_s=10).sequence(100, 0.2)
    assert list(d[:14]) == [1.5] * 6 + [-1.5] * 4 + [1.5] * 2 + [-1.5] * 2
    assert not d[14:50].any() and d[50] == 1.5
    with pytest.raises(ValueError, match='unknown excitation'):
        parse_excitation('chirp')


def test_prior_model_is_designable(x8):
    m = prior_model(x8.operating.prior, x8.operating.airspeed_m_s)
    check_designable(m)
    assert m.is_shift_register()
    # Steady roll per deg dD: K * T_spiral (the leak of the spiral mode).
    p = x8.operating.prior
    assert m.dc_gains()[0] == pytest.approx(
        p['roll_rate_gain_deg_s_per_deg'] * p['spiral_time_constant_s'], rel=1e-6)


def test_pid_flies_the_square_wave(x8, prior_yaml):
    config = AutopilotConfig.of(law='pid', model=prior_yaml)
    flight = fly(x8, config, parse_reference('square:15:20'), duration_s=40)
    m = metrics(flight)
    assert not m['diverged']
    assert m['rms_tracking_error_deg'] < 1.5
    assert m['altitude_band_m'] < 2.0
    assert m['max_abs_dD_deg'] <= 2 * x8.operating.elevon_limit_deg
    assert len(flight.data['k']) == 200


def test_a_diverging_flight_stops(x8, prior_yaml):
    # A design model with the elevon effect reversed: the loop rolls the aircraft over.
    import yaml
    data = yaml.safe_load(open(prior_yaml))
    data['C'] = (-np.array(data['C'])).tolist()
    path = prior_yaml.replace('prior.yaml', 'reversed.yaml')
    open(path, 'w').write(yaml.safe_dump(data))
    # (Every law leaves the envelope on this model: mrsmc, dsmc and dsmc-de after 1.2 s,
    # lqr after 2.4 s, pid after 9.2 s; mrsmc is the one checked here.)
    config = AutopilotConfig.of(law='mrsmc', model=path)
    flight = fly(x8, config, parse_reference('step:10'), duration_s=60)
    m = metrics(flight)
    assert m['diverged'] is True and 'roll' in m['diverged_reason']
    assert m['duration_s'] < 60
    assert abs(flight.column('phi')[-1]) > x8.operating.envelope['max_roll_deg']


def test_cli_fly_writes_everything(tmp_path, capsys):
    out = tmp_path / 'fly'
    assert main(['fly', '--law', 'pid', '--reference', 'square:10:20', '--duration-s', '20',
                 '--out', str(out), '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    for key in ('rms_tracking_error_deg', 'max_abs_roll_deg', 'max_abs_dD_deg',
                'altitude_band_m', 'diverged', 'real_time_factor'):
        assert key in report
    assert report['diverged'] is False
    header = (out / 'trajectory.csv').read_text().splitlines()[0].split(',')
    assert header[:4] == ['k', 't', 'phi', 'psi'] and 'dD' in header
    for name in ('roll_yaw.png', 'elevons_altitude.png', 'ground_track.png', 'metrics.json',
                 'prior_model.yaml'):
        assert (out / name).stat().st_size > 0


def test_cli_fly_bad_arguments(tmp_path, capsys):
    for args, message in ((['--aircraft', 'nope'], 'unknown aircraft'),
                          (['--model', str(tmp_path / 'm.yaml')], 'does not exist'),
                          (['--turbulence', 'storm'], 'invalid choice')):
        with pytest.raises(SystemExit) as exc:
            main(['fly', '--out', str(tmp_path), *args])
        assert exc.value.code == 2
        assert message in capsys.readouterr().err


def test_identify_design_fly_in_light_turbulence(tmp_path, capsys):
    """The README's workflow: identification flight, identify, each law on its design."""
    out = tmp_path
    assert main(['fly', '--law', 'pid', '--excite', 'prbs', '--duration-s', '300', '--out',
                 str(out / 'ident-flight'), '--no-figures']) == 0
    capsys.readouterr()
    assert main(['identify', '--log', str(out / 'ident-flight' / 'trajectory.csv'), '--out',
                 str(out / 'model.yaml'), '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert report['held_out']['phi']['vaf_percent'] >= 90.0
    assert report['design']['phi_r'] == pytest.approx(0.25)
    for law in ('mrsmc', 'dsmc', 'dsmc-de', 'pid'):
        assert main(['fly', '--law', law, '--model', str(out / 'model.yaml'), '--reference',
                     'square:15:20', '--turbulence', 'light', '--duration-s', '120',
                     '--out', str(out / law), '--no-figures', '--json']) == 0
        m = json.loads(capsys.readouterr().out)
        assert m['diverged'] is False, law
        assert m['altitude_band_m'] <= 10.0, law
        assert m['rms_tracking_error_deg'] <= 1.5, (law, m['rms_tracking_error_deg'])
