"""sim_vehicle's command line (``ros2 run p15035_autopilot sim_vehicle``).

See :mod:`p15035_autopilot.mavlink.sim_vehicle`.
"""

from __future__ import annotations

import argparse
import logging
import math
import signal
import sys

from msg_adapters import mavlink as mavadapt
import yaml

from ..flight.jsbsim_plant import TURBULENCE
from ..mavlink.link import load_signing_key, SigningKeyError
from ..mavlink.sim_vehicle import AUTOPILOTS, load_output_params, log, SimVehicle
from ..model.plant import TAU_S
from ..model.rates import check_rate
from ..system.stop import install as install_stop_flag, NODE_EXIT_AFTER_S


def positive(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f'must be a positive number, got {text!r}')
    return value


def non_negative(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f'must be >= 0, got {text!r}')
    return value


def rate(text: str) -> float:
    try:
        check_rate(float(text))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc))
    return float(text)


def state_vector(text: str) -> tuple:
    try:
        values = tuple(float(v) for v in text.split(','))
    except ValueError:
        raise argparse.ArgumentTypeError(f'x0 must be 4 comma-separated numbers: {text!r}')
    if len(values) != 4 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f'x0 must be 4 finite numbers: {text!r}')
    return values


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='sim_vehicle', description=__doc__.split('\n')[0])
    p.add_argument('--url', default='udpout:127.0.0.1:14550',
                   help='MAVLink connection (udpout:, udpin:, tcpin:, tcp:)')
    p.add_argument('--system-id', type=int, default=1, choices=range(1, 256),
                   metavar='1..255')
    p.add_argument('--component-id', type=int, default=1, choices=range(1, 256),
                   metavar='1..255')
    p.add_argument('--autopilot', choices=sorted(AUTOPILOTS), default='ardupilotmega')
    p.add_argument('--speedup', type=positive, default=1.0,
                   help='plant steps per 0.2 s of wall time (1 = real time)')
    p.add_argument('--attitude-rate-hz', type=non_negative, default=0.0,
                   help='ATTITUDE rate before any SET_MESSAGE_INTERVAL (0: not streamed)')
    p.add_argument('--config', help="YAML with the bridge's output mapping "
                   '(config/mavlink_bridge.yaml)')
    p.add_argument('--plant', choices=('linear', 'jsbsim'), default='linear',
                   help="linear: the paper's model at 5 Hz (--model); jsbsim: the JSBSim "
                        'aircraft of p15035 fly with its longitudinal hold (--aircraft)')
    p.add_argument('--aircraft', default='x8', help='jsbsim: aircraft name or XML path')
    p.add_argument('--turbulence', choices=list(TURBULENCE), default='none',
                   help='jsbsim: MIL-F-8785C / Tustin turbulence level (seed: --seed)')
    p.add_argument('--rate-hz', type=rate, default=1.0 / TAU_S,
                   help='jsbsim: loop rate [Hz], 5..100 (the linear plant runs at 5)')
    p.add_argument('--fdm-rate-hz', type=positive, default=100.0,
                   help='jsbsim: FDM rate [Hz], a whole multiple of --rate-hz')
    p.add_argument('--wait-for-command', action='store_true',
                   help='hold the plant at its start until the first surface command (the '
                        'flight begins when the controller takes over)')
    p.add_argument('--model', choices=('printed', 'factored'), default='printed')
    p.add_argument('--x0', type=state_vector, default=None, help='initial plant state')
    p.add_argument('--disturbance-deg', type=float, default=0.0)
    p.add_argument('--noise-deg', type=non_negative, default=0.0)
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--rc-override-time-s', type=positive, default=3.0,
                   help='an RC override lapses after this long (ArduPilot RC_OVERRIDE_TIME)')
    p.add_argument('--signing-key-file', help='32-byte key: signing on, unsigned frames '
                   'rejected (file must be mode 600)')
    p.add_argument('--duration-s', type=positive, default=None,
                   help='exit 0 after this much wall time')
    p.add_argument('--log-csv', help='write one row per plant step')
    p.add_argument('--disarmed', action='store_true',
                   help='start disarmed (MAV_CMD_COMPONENT_ARM_DISARM arms)')
    return p


def main(args=None) -> int:
    """Run the vehicle until SIGINT or SIGTERM (exit 0); a bad argument exits 2."""
    stopping = install_stop_flag(NODE_EXIT_AFTER_S)  # first, whatever was inherited
    logging.basicConfig(level=logging.INFO, format='[sim_vehicle] %(message)s')
    logging.getLogger('pymavlink').setLevel(logging.WARNING)
    parser = build_parser()
    opts = parser.parse_args(args)
    try:
        params = load_output_params(opts.config) if opts.config else {}
        cfg = mavadapt.output_config(params)
    except (OSError, yaml.YAMLError, ValueError) as exc:
        parser.error(f'--config: {exc}')
    key = None
    if opts.signing_key_file:
        try:
            key = load_signing_key(opts.signing_key_file)
        except SigningKeyError as exc:
            parser.error(str(exc))
    if opts.plant == 'linear' and opts.rate_hz != 1.0 / TAU_S:
        parser.error('--rate-hz: the linear plant runs at the model rate, 5 Hz')
    try:
        vehicle = SimVehicle(opts, cfg, key)
    except (OSError, ValueError, RuntimeError) as exc:
        parser.error(f'{exc}')
    plant = (f'jsbsim {opts.aircraft} (turbulence {opts.turbulence}, seed {opts.seed})'
             if opts.plant == 'jsbsim' else f'{opts.model}')
    log.info('%s fixed wing, sysid %d, on %s, plant %s at %g Hz (x%g), signing %s',
             opts.autopilot, opts.system_id, opts.url, plant, 1 / vehicle.tau_s,
             opts.speedup, 'ON' if key is not None else 'OFF (no --signing-key-file)')
    try:
        vehicle.run(lambda: bool(stopping))
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        vehicle.close()
    return 0


if __name__ == '__main__':
    sys.exit(main())
