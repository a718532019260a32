"""Identification (p15035 identify) and model files (--model FILE)."""

import json
import math

from msg_adapters import flight_logs
import numpy as np
from p15035_autopilot.cli.main import main
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot
from p15035_autopilot.model import plant
from p15035_autopilot.model.plant import get_model, model_design, ModelFileError
from p15035_autopilot.study import identify as ident
import pytest
from support.flight_logs import paper_form_log, write_dataflash, write_ulog
import yaml


def _write_csv(path, t, phi, psi, u):
    lines = ['k,t,phi,psi,dD']
    for k, row in enumerate(zip(t, phi, psi, u)):
        lines.append(','.join([str(k)] + [repr(float(v)) for v in row]))
    path.write_text('\n'.join(lines) + '\n')
    return path


def test_shift_register_is_the_papers_realisation(printed):
    num, den = plant.polynomials(printed)
    again = plant.shift_register(num, den, 'again', 0.2)
    assert np.array_equal(again.A, printed.A)
    assert np.array_equal(again.C, printed.C)
    assert again.is_shift_register()


@pytest.mark.parametrize('structure', ['paper', 'free'])
def test_identify_recovers_a_paper_form_model(structure):
    t, phi, psi, u, den, num = paper_form_log()
    log = ident.FlightLog(t, phi, psi, u, 'synthetic')
    result = ident.identify(log, structure=structure)
    poles = np.sort_complex(np.linalg.eigvals(result.model.A))
    assert np.allclose(poles, np.sort_complex(np.roots(den)), atol=2e-3)
    held = result.report['held_out']
    assert held['phi']['vaf_percent'] > 99.9
    assert held['psi']['vaf_percent'] > 99.0
    assert result.report['validation_samples'] == len(t) - result.report['estimation_samples']


def test_paper_structure_has_the_printed_shape():
    t, phi, psi, u, _, _ = paper_form_log()
    model = ident.identify(ident.FlightLog(t, phi, psi, u, 's')).model
    assert np.all(model.C[:, 2:] == 0)          # C = [C2, 0], as in (5)
    num, den = plant.polynomials(model)
    p0 = model.C[0, 1] / -model.C[0, 0]          # phi = g z^2 (z - p0)
    assert np.polyval(den, p0) == pytest.approx(0.0, abs=1e-9)
    assert p0 <= ident.HEADING_POLE_MAX
    design = ident.design_poles(model)
    assert design['sliding_poles'][0] == pytest.approx(p0)
    assert design['reference_poles'][0] == pytest.approx(p0)


def test_noise_lowers_vaf_but_not_below_the_signal_share():
    t, phi, psi, u, _, _ = paper_form_log()
    rng = np.random.default_rng(1)
    noise = 0.05 * np.std(phi)
    log = ident.FlightLog(t, phi + rng.normal(0, noise, t.size), psi, u, 'noisy')
    held = ident.identify(log).report['held_out']['phi']
    # White noise of 5 % of the roll std leaves at most ~0.25 % of unexplained variance.
    assert 98.5 < held['vaf_percent'] < 99.9999


def test_model_file_round_trip_and_laws(tmp_path):
    t, phi, psi, u, _, _ = paper_form_log()
    result = ident.identify(ident.FlightLog(t, phi, psi, u, 's'))
    path = ident.write_model(result, tmp_path / 'm.yaml')
    model = get_model(str(path))
    assert np.allclose(model.A, result.model.A) and np.allclose(model.C, result.model.C)
    design = model_design(str(path))
    for law in ('dsmc', 'dsmc-de', 'mrsmc', 'pid', 'lqr'):
        config = AutopilotConfig.of(law=law, model=str(path),
                                    sliding_poles=tuple(design['sliding_poles']),
                                    reference_poles=tuple(design['reference_poles']))
        ap = LateralAutopilot(config)
        out = ap.step(np.zeros(2), 5.0)
        assert math.isfinite(out.command.dD_deg)


def _model_yaml(tmp_path, A, b, C, **extra):
    data = {'format': 'p15035-lateral-model/1', 'tau_s': 0.2, 'A': A, 'b': b, 'C': C}
    data.update(extra)
    path = tmp_path / 'model.yaml'
    path.write_text(yaml.safe_dump(data))
    return str(path)


COMPANION = [[2.5391, -2.2558, 0.8478, -0.1312], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]
E1 = [1, 0, 0, 0]
C_PRINTED = [[0.177, -0.16, 0, 0], [-0.056, 0.07, 0, 0]]


def test_model_file_refusals(tmp_path):
    with pytest.raises(ModelFileError, match='does not exist'):
        get_model(str(tmp_path / 'none.yaml'))
    bad = tmp_path / 'bad.yaml'
    bad.write_text('A: [1, 2\n')
    with pytest.raises(ModelFileError, match='not valid YAML'):
        get_model(str(bad))
    with pytest.raises(ModelFileError, match='missing C'):
        get_model(_write_missing(tmp_path))
    # A fast unstable real pole (1.2) is beyond a slow spiral.
    unstable = [[2.2, -0.2, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]
    with pytest.raises(ModelFileError, match='unstable beyond a slow spiral'):
        get_model(_model_yaml(tmp_path, unstable, E1, C_PRINTED))
    # An unstable oscillation (|z| = 1.05) is refused too.
    a = np.poly([1.05 * np.exp(0.3j), 1.05 * np.exp(-0.3j), 0.5, 0.2]).real
    osc = [[float(v) for v in -a[1:]], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]
    with pytest.raises(ModelFileError, match='unstable beyond a slow spiral'):
        get_model(_model_yaml(tmp_path, osc, E1, C_PRINTED))
    diag = np.diag([0.9, 0.8, 0.7, 0.6]).tolist()
    with pytest.raises(ModelFileError, match='uncontrollable'):
        get_model(_model_yaml(tmp_path, diag, [1, 1, 1, 0], [[1, 1, 1, 1], [0, 0, 0, 1]]))
    with pytest.raises(ModelFileError, match='unobservable'):
        get_model(_model_yaml(tmp_path, diag, [1, 1, 1, 1], [[1, 1, 1, 0], [1, 0, 0, 0]]))
    with pytest.raises(ModelFileError, match='format'):
        get_model(_model_yaml(tmp_path, COMPANION, E1, C_PRINTED, format='other/1'))


def _write_missing(tmp_path):
    path = tmp_path / 'missing.yaml'
    path.write_text(yaml.safe_dump({'format': 'p15035-lateral-model/1', 'tau_s': 0.2,
                                    'A': COMPANION, 'b': E1}))
    return str(path)


def test_printed_model_from_file_matches_the_name(tmp_path):
    path = _model_yaml(tmp_path, COMPANION, E1, C_PRINTED)
    assert np.allclose(get_model(path).dc_gains(), get_model('printed').dc_gains())


def test_csv_errors(tmp_path):
    path = tmp_path / 'x.csv'
    path.write_text('t,phi,dD\n0,0,0\n')
    with pytest.raises(ident.LogError, match='lacks the columns psi'):
        flight_logs.load_log(path)
    t, phi, psi, u, _, _ = paper_form_log(steps=60)
    with pytest.raises(ident.LogError, match='too few'):
        ident.identify(flight_logs.load_log(_write_csv(path, t, phi, psi, u)))
    t, phi, psi, u, _, _ = paper_form_log()
    with pytest.raises(ident.LogError, match='no excitation'):
        ident.identify(ident.FlightLog(t, phi * 0, psi * 0, u * 0, 'flat'))
    with pytest.raises(ident.LogError, match='does not exist'):
        flight_logs.load_log(tmp_path / 'nothing.csv')


def test_cli_identify_on_csv(tmp_path, capsys):
    t, phi, psi, u, _, _ = paper_form_log()
    log = _write_csv(tmp_path / 'trajectory.csv', t, phi, psi, u)
    out = tmp_path / 'model.yaml'
    assert main(['identify', '--log', str(log), '--out', str(out), '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert report['held_out']['phi']['vaf_percent'] > 99.9
    assert report['designable'] is True
    assert (tmp_path / 'model.png').stat().st_size > 10_000
    # The written model is usable wherever a model is chosen.
    assert main(['simulate', '--law', 'mrsmc', '--model', str(out), '--steps', '100',
                 '--json']) == 0
    sim = json.loads(capsys.readouterr().out)
    assert sim['max_abs_tracking_error_deg'] < 1e-6


def test_cli_identify_bad_log_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(['identify', '--log', str(tmp_path / 'no.csv'), '--out', str(tmp_path / 'm.yaml')])
    assert exc.value.code == 2
    assert 'does not exist' in capsys.readouterr().err


def _attitude_signals(steps=900, tau=0.2):
    t, phi, psi, u, _, _ = paper_form_log(steps=steps)
    return t, phi, psi, u


def test_ulog_servos_and_outputs(tmp_path):
    pytest.importorskip('pyulog', reason='ULog reading needs pyulog')
    t, phi, psi, u = _attitude_signals()
    # 10 Hz attitude, surfaces as normalised controls: dD = (l - r) * 25 deg.
    for servos in (True, False):
        path = write_ulog(tmp_path / f'log{servos}.ulg', t, phi, psi + 30.0,
                          u / 50.0, -u / 50.0, servos=servos)
        log = flight_logs.load_log(path, channels=(1, 2), range_deg=25.0)
        n = min(len(log.u), len(u))
        assert np.allclose(log.u[:n - 1], u[:n - 1], atol=1e-3)
        assert np.allclose(log.phi[:n], phi[:n], atol=1e-3)
        assert np.allclose(log.psi[:n], psi[:n] - psi[0], atol=1e-3)
        result = ident.identify(log)
        assert result.report['held_out']['phi']['vaf_percent'] > 99.5


def test_ulog_without_surfaces_is_refused(tmp_path):
    pytest.importorskip('pyulog', reason='ULog reading needs pyulog')
    path = tmp_path / 'broken.ulg'
    path.write_bytes(b'ULog\x01\x12\x35\x01' + bytes(8))
    with pytest.raises(ident.LogError, match='lacks vehicle_attitude'):
        flight_logs.load_log(path)


def test_dataflash_att_rcou(tmp_path):
    t, phi, psi, u = _attitude_signals()
    # RCOU PWM: dD = (C1 - C2) / 500 * 25 deg -> C1 - C2 = 20 us per deg.
    path = write_dataflash(tmp_path / 'log.bin', t, phi, psi + 350.0,
                           1500 + 10 * u, 1500 - 10 * u)
    log = flight_logs.load_log(path, channels=(1, 2), range_deg=25.0)
    n = min(len(log.u), len(u))
    assert np.allclose(log.u[:n - 1], u[:n - 1], atol=1e-6)
    assert np.allclose(log.psi[:n], psi[:n] - psi[0], atol=1e-3)   # unwrapped through 360
    assert ident.identify(log).report['held_out']['phi']['vaf_percent'] > 99.5
    with pytest.raises(ident.LogError, match='RCOU lacks C9'):
        flight_logs.load_log(path, channels=(9, 2))


def test_mcap_recording(tmp_path):
    pytest.importorskip('rclpy', reason='writing the test MCAP uses the ROS message classes')
    from mcap_ros2.writer import Writer
    from msg_adapters import ros as adapters
    from msg_adapters.rosbag2 import message_definition
    t, phi, psi, u = _attitude_signals()
    path = tmp_path / 'rec.mcap'
    with open(path, 'wb') as f:
        writer = Writer(f)
        imu = writer.register_msgdef('sensor_msgs/msg/Imu',
                                     message_definition('sensor_msgs/msg/Imu'))
        js = writer.register_msgdef('sensor_msgs/msg/JointState',
                                    message_definition('sensor_msgs/msg/JointState'))
        for k in range(len(t)):
            ns = int(round((10.0 + t[k]) * 1e9))
            m = adapters.attitude_to_imu(phi[k], psi[k], ns)
            o = m.orientation
            writer.write_message('/imu', imu, {
                'header': {'stamp': {'sec': ns // 10**9, 'nanosec': ns % 10**9},
                           'frame_id': 'base_link'},
                'orientation': {'x': o.x, 'y': o.y, 'z': o.z, 'w': o.w}}, log_time=ns,
                publish_time=ns)
            ns2 = ns + 5_000_000
            writer.write_message('/elevons', js, {
                'header': {'stamp': {'sec': ns2 // 10**9, 'nanosec': ns2 % 10**9}},
                'name': ['left_elevon', 'right_elevon'],
                'position': [math.radians(u[k] / 2), math.radians(-u[k] / 2)]},
                log_time=ns2, publish_time=ns2)
        writer.finish()
    log = flight_logs.load_log(path)
    n = min(len(log.u), len(u))
    assert np.allclose(log.u[:n - 1], u[:n - 1], atol=1e-9)
    assert np.allclose(log.phi[:n], phi[:n], atol=1e-6)
    assert ident.identify(log).report['held_out']['phi']['vaf_percent'] > 99.5
