"""One parameter table per node: the single definition of every node parameter.

Each :class:`Parameter` gives name, type, default, unit, range or choices, description,
whether it is read only (a change needs a restart) and which field of the core it sets
(``AutopilotConfig.q``, ``PlantOptions.gain_scale``, ...). From these tables come the
ROS ParameterDescriptors (:mod:`p15035_autopilot.nodes.params`), the check that
``config/<node>.yaml`` holds the defaults, the defaults of the ``p15035`` command, the
README's parameter tables (``tools/parameter_table.py``) and the core objects a node
builds from its parameters (:func:`autopilot_config`, :func:`plant_options`,
:func:`heading_loop`, :func:`reference_signal`, :func:`output_parameters`).

Pure Python (no rclpy, no ROS messages, no pymavlink), so the command line and the
tests read the tables without a ROS install.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from pathlib import Path
import sys
from typing import Any, Mapping

from .reader import load_parameters as read_parameters, yaml_scalar
from ..control.autopilot import (apply_model_design, AutopilotConfig, LAWS,
                                 parameter_declarations, SHARED)
from ..control.mixer import MixerParams
from ..model.declare import Declaration, declarations
from ..model.heading import HeadingLoop
from ..model.plant import get_model, MODELS
from ..model.references import Reference, SHAPES
from ..sim.simulation import PlantOptions

PACKAGE = 'p15035_autopilot'

TYPES = ('bool', 'int', 'float', 'str', 'float[]', 'str[]')
"""Parameter types (ROS: bool, integer, double, string, double array, string array)."""

NODE_ESTIMATORS = ('kalman', 'reconstruct')
"""Estimators a node may run (``true``, the plant's own state, exists only offline)."""

OUTPUT_MODES = ('rc_override', 'do_set_actuator', 'actuator_control_target', 'servo')
"""How mavlink_bridge sends the elevons (see :mod:`msg_adapters.mavlink`)."""

ROS_OWN = frozenset({'use_sim_time', 'start_type_description_service'})
"""Parameters rclpy declares on every node itself."""


@dataclass(frozen=True)
class Parameter:
    """One node parameter.

    Parameters
    ----------
    name : str
        Parameter name, with its unit as a suffix where it has one (``_deg``, ``_s``...).
    kind : str
        Type, one of :data:`TYPES`.
    default
        Default value (the value in ``config/<node>.yaml``).
    unit : str
        Unit, '' for none.
    description : str
        One line, without the unit.
    bounds : tuple of two numbers, optional
        Inclusive bounds of a number.
    choices : tuple of str, optional
        Allowed values of a string.
    length : int, optional
        Required length of an array.
    read_only : bool
        A change needs a restart.
    sets : str
        The core object it sets, e.g. ``AutopilotConfig.eps`` ('' for node wiring).
    declaration : Declaration, optional
        The core's declaration (:mod:`p15035_autopilot.model.declare`): its range, with
        open or closed ends, replaces ``bounds``.
    """

    name: str
    kind: str
    default: Any
    unit: str = ''
    description: str = ''
    bounds: tuple | None = None
    choices: tuple | None = None
    length: int | None = None
    read_only: bool = False
    sets: str = ''
    declaration: Declaration | None = None

    def __post_init__(self) -> None:
        if self.kind not in TYPES:
            raise ValueError(f'{self.name}: type {self.kind!r} is not one of {TYPES}')
        check(self, self.default)

    @property
    def field(self) -> str:
        """Field name within the object of :attr:`sets` ('' for none)."""
        return self.sets.partition('.')[2]

    def constraints(self) -> str:
        """Describe the allowed values (also the ROS descriptor's additional_constraints)."""
        parts = []
        if self.choices:
            parts.append('one of ' + ', '.join(self.choices))
        d = self.declaration
        if d is not None and (d.low is not None or d.high is not None):
            parts.append(d.condition())
        if self.bounds is not None:
            parts.append(f'{_number(self.bounds[0])} .. {_number(self.bounds[1])}')
        if self.length is not None:
            parts.append(f'{self.length} values')
        return '; '.join(parts)


def _number(value) -> str:
    return f'{value:g}' if isinstance(value, float) else str(value)


def check(param: Parameter, value) -> None:
    """Raise ValueError naming the failed condition if ``value`` is not allowed."""
    name, kind = param.name, param.kind
    number = (int, float)
    if kind.endswith('[]'):
        # Lists from YAML, tuples from the core, array.array from rclpy.
        if isinstance(value, (str, bytes, dict)) or not hasattr(value, '__len__'):
            raise ValueError(f'{name} must be of type {kind}, got {value!r}')
        value = list(value)
    if kind == 'bool':
        ok = isinstance(value, bool)
    elif kind == 'int':
        ok = isinstance(value, int) and not isinstance(value, bool)
    elif kind == 'float':
        ok = isinstance(value, number) and not isinstance(value, bool)
    elif kind == 'str':
        ok = isinstance(value, str)
    elif kind == 'float[]':
        ok = all(isinstance(v, number) and not isinstance(v, bool) for v in value)
    else:
        ok = all(isinstance(v, str) for v in value)
    if not ok:
        raise ValueError(f'{name} must be of type {kind}, got {value!r}')
    if kind in ('float', 'float[]'):
        values = value if kind == 'float[]' else [value]
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f'{name} must be finite, got {value!r}')
    if param.length is not None and len(value) != param.length:
        raise ValueError(f'{name} needs {param.length} values, got {len(value)}')
    if param.bounds is not None:
        lo, hi = param.bounds
        if not lo <= value <= hi:
            raise ValueError(f'{lo} <= {name} <= {hi} failed ({name} = {value})')
    if param.choices is not None and value not in param.choices:
        raise ValueError(f'{name} must be one of {", ".join(param.choices)}; got {value!r}')
    if param.declaration is not None:
        param.declaration.check(value)


def _table(*params: Parameter) -> dict[str, Parameter]:
    return {p.name: p for p in params}


def _declared(d: Declaration, *, sets: str = 'AutopilotConfig', **changes) -> Parameter:
    """Return a controller parameter from a core declaration (name, default, unit, range, why)."""
    default = list(d.default) if isinstance(d.default, tuple) else d.default
    kw = {'kind': d.kind, 'default': default, 'unit': d.unit, 'description': d.why,
          'choices': d.choices, 'length': d.length, 'sets': f'{sets}.{d.name}',
          'declaration': d}
    kw.update(changes)
    if 'default' in changes:
        kw['declaration'] = replace(d, default=changes['default'])
    return Parameter(d.name, **kw)


P = Parameter


def declared_parameters(params: type, sets: str, **changes) -> tuple[Parameter, ...]:
    """Node parameters from a declaration dataclass (the hook for node-side groups).

    A group of node parameters declared in its own module (a
    :class:`~p15035_autopilot.model.declare.Declared` dataclass, e.g. the supervisor's
    limits) becomes table entries with ``sets`` ``'<sets>.<name>'``: list
    ``*declared_parameters(SupervisorLimits, 'SupervisorLimits')`` in a table and build
    the object with ``SupervisorLimits(**_fields(node, values, 'SupervisorLimits'))``.
    ``changes`` apply to every entry (``read_only=True``...).
    """
    return tuple(_declared(d, sets=sets, **changes) for d in declarations(params))


def _controller_core() -> tuple[Parameter, ...]:
    """Return the controller parameters that set AutopilotConfig, from the declarations."""
    shared = SHARED
    # The node's default law: the battery study's recommendation, dsmc-kf; the rule's pick at
    # seed 4242, dsmc-akf, is not flight-worthy on the JSBSim X8 (docs/study.md, Battery).
    out = [_declared(shared['law'], default='dsmc-kf', choices=tuple(LAWS)),
           _declared(shared['model'], description=shared['model'].why + ', checked when '
                     'the law is designed'),
           _declared(shared['estimator'], choices=NODE_ESTIMATORS),
           _declared(shared['tau_s'], read_only=True)]
    for name, d in parameter_declarations().items():
        if name in shared:
            continue
        if name == MIXER_LIMIT:
            # A node always limits the surfaces (the core's default, inf, is for studies).
            out.append(_declared(d, default=NODE_ELEVON_LIMIT_DEG))
        else:
            out.append(_declared(d))
    return tuple(out)


MIXER_LIMIT = declarations(MixerParams)[0].name
NODE_ELEVON_LIMIT_DEG = 25.0
"""The controller node's elevon limit default [deg] (offline studies: none)."""

_NODE_WIRING = (
    P('trigger', 'str', 'timer', '', 'timer: step at 1/tau_s on the node clock; imu: step on '
      'each imu sample (simulated loops, lockstep)', choices=('timer', 'imu'),
      read_only=True),
    P('imu_qos', 'str', 'sensor_data', '', 'imu subscription QoS: sensor_data (best effort, '
      'MAVROS) or reliable', choices=('sensor_data', 'reliable'), read_only=True),
    P('reference_ack_topic', 'str', '', '', 'echo each reference received (std_msgs/Float64) '
      "on this topic: a lockstep plant_sim syncs on it ('' none)", read_only=True),
    P('state_timeout_s', 'float', 0.5, 's', 'a state older than this is stale',
      bounds=(0.01, 60.0)),
    P('reference_timeout_s', 'float', 1.0, 's', 'a roll or heading reference older than this '
      'is dropped: wings level (roll reference 0), diagnostics WARN (0: references never '
      'expire)', bounds=(0.0, 3600.0)),
    P('hold_s', 'float', 1.0, 's', 'hold the last good command at most this long, then '
      'neutral', bounds=(0.0, 60.0), sets='Failsafe.hold_s'),
    P('max_roll_deg', 'float', 60.0, 'deg', 'envelope: |roll| beyond this trips to neutral '
      'surfaces (re-engaged 5 deg inside)', bounds=(1.0, 180.0)),
    P('allow_unqualified_model', 'bool', False, '', 'fly a model file that carries no passing '
      'identification figures (p15035 identify --force, hand-written files)'),
    P('max_roll_reference_deg', 'float', 30.0, 'deg', '|roll reference| beyond this is '
      'refused', bounds=(0.0, 90.0)),
    P('heading_loop', 'bool', False, '', 'steer heading_reference through a bank-limited '
      'roll reference'),
    P('heading_gain', 'float', 1.0, 'deg/deg', 'heading loop: roll reference per heading '
      'error', bounds=(0.0, 20.0), sets='HeadingLoop.gain'),
    P('heading_integral_gain_per_s', 'float', 0.0, '1/s', 'heading loop: integral gain',
      bounds=(0.0, 10.0), sets='HeadingLoop.integral_gain_per_s'),
    P('heading_bank_limit_deg', 'float', 20.0, 'deg', 'heading loop: bank limit',
      bounds=(0.0, 60.0), sets='HeadingLoop.bank_limit_deg'),
    P('yaw_origin_rad', 'float', math.pi / 2, 'rad', 'ENU yaw of psi = 0 (pi/2: north, psi '
      '= heading)', bounds=(-2 * math.pi, 2 * math.pi)),
    P('autostart', 'bool', False, '', 'configure and activate at start-up (the main job and '
      'the launch files); false: the node starts unconfigured, as a managed node does',
      read_only=True),
    P('deactivate_ramp_s', 'float', 1.0, 's', 'on deactivate (or ~/engage false) dD ramps '
      'to neutral within this time, then nothing is published', bounds=(0.0, 10.0)),
)
"""The controller's node wiring parameters (the core's come from the declarations)."""


class _ControllerTable(Mapping):
    """The controller's table, rebuilt when the law registry changes (a law added later)."""

    def __init__(self):
        self._key, self._table = None, {}

    def _current(self) -> dict[str, Parameter]:
        key = tuple(LAWS.items())
        if key != self._key:
            self._table = _table(*_controller_core(), *_NODE_WIRING)
            self._key = key
        return self._table

    def __getitem__(self, name):
        return self._current()[name]

    def __iter__(self):
        return iter(self._current())

    def __len__(self):
        return len(self._current())


CONTROLLER: Mapping[str, Parameter] = _ControllerTable()
"""controller parameters."""

PLANT_SIM = _table(
    P('lockstep', 'bool', False, '', 'drive /clock and step only when the command arrived',
      read_only=True),
    P('rate_hz', 'float', 5.0, 'Hz', 'real-time sample rate (the model is 5 Hz)',
      bounds=(0.1, 1000.0), read_only=True),
    P('max_steps', 'int', 0, '', 'stop after this many samples (0: never)',
      bounds=(0, 10**9), read_only=True),
    P('exit_when_done', 'bool', False, '', 'lockstep: exit (status 0) after max_steps, once '
      'the readers acknowledged the last samples (a launch file ends with it)',
      read_only=True),
    P('model', 'str', 'printed', '', 'plant model: printed, factored or a model YAML file',
      read_only=True,
      sets='PlantOptions.model'),
    P('gain_scale', 'float', 1.0, '', 'model mismatch: input gain scale', bounds=(0.0, 10.0),
      read_only=True, sets='PlantOptions.gain_scale'),
    P('pole_scale', 'float', 1.0, '', 'model mismatch: pole scale', bounds=(0.0, 1.5),
      read_only=True, sets='PlantOptions.pole_scale'),
    P('x0', 'float[]', [0.0, 0.0, 0.0, 0.0], '', 'initial state (all zero: at rest)',
      length=4, read_only=True),
    P('disturbance_deg', 'float', 0.0, 'deg', 'constant matched disturbance on dD',
      bounds=(-90.0, 90.0), read_only=True, sets='PlantOptions.disturbance_deg'),
    P('disturbance_sine_deg', 'float', 0.0, 'deg', 'sinusoidal matched disturbance amplitude',
      bounds=(-90.0, 90.0), read_only=True, sets='PlantOptions.disturbance_sine_deg'),
    P('disturbance_period_s', 'float', 10.0, 's', 'sinusoidal disturbance period',
      bounds=(0.2, 1e4), read_only=True, sets='PlantOptions.disturbance_period_s'),
    P('noise_deg', 'float', 0.0, 'deg', 'output noise standard deviation', bounds=(0.0, 90.0),
      read_only=True, sets='PlantOptions.noise_deg'),
    P('disturbance_scenario', 'str', '', '', 'scenario YAML whose matched plant.disturbances '
      "and plant.fault this plant applies, as drawn for run disturbance_run ('' none)",
      read_only=True),
    P('disturbance_run', 'int', 0, '', 'run of the disturbance_scenario draws',
      bounds=(0, 10**9), read_only=True),
    P('seed', 'int', 0, '', 'noise seed', bounds=(0, 2**31 - 1), read_only=True,
      sets='PlantOptions.seed'),
    P('elevon_limit_deg', 'float', 30.0, 'deg', 'actuator limit per surface',
      bounds=(0.5, 90.0)),
    P('command_timeout_s', 'float', 0.5, 's', 'an older command is not applied (dD = 0)',
      bounds=(0.01, 60.0)),
    P('lockstep_timeout_s', 'float', 2.0, 's', 'wall time to wait per lockstep phase',
      bounds=(0.01, 600.0)),
    P('lockstep_sync_topics', 'str[]', [''], '', 'reference topics answering each /clock '
      "tick ('' none)", read_only=True),
    P('min_imu_subscribers', 'int', 1, '', 'sampling (real time or lockstep) starts when '
      'this many imu readers have matched', bounds=(0, 100), read_only=True),
    P('start_topic', 'str', '', '', 'lockstep: step 0 also waits for a std_msgs/Empty on '
      "this topic (transient local), sent by a runner once its readers matched ('' none)",
      read_only=True),
    P('frame_id', 'str', 'base_link', '', 'Imu header frame_id', read_only=True),
    P('yaw_origin_rad', 'float', math.pi / 2, 'rad', 'ENU yaw of psi = 0',
      bounds=(-2 * math.pi, 2 * math.pi), read_only=True),
)
"""plant_sim parameters."""

REFERENCE = _table(
    P('target', 'str', 'roll', '', 'roll (roll_reference) or heading (heading_reference)',
      choices=('roll', 'heading'), read_only=True),
    P('shape', 'str', 'square', '', 'signal shape', choices=SHAPES, sets='Reference.shape'),
    P('amplitude_deg', 'float', 10.0, 'deg', 'amplitude', bounds=(-180.0, 180.0),
      sets='Reference.amplitude_deg'),
    P('period_s', 'float', 20.0, 's', 'square/sine period, doublet half width',
      bounds=(0.2, 3600.0), sets='Reference.period_s'),
    P('start_s', 'float', 0.0, 's', 'time the signal starts', bounds=(0.0, 1e6),
      sets='Reference.start_s'),
    P('rate_hz', 'float', 5.0, 'Hz', 'wall-clock publishing rate (without use_sim_time)',
      bounds=(0.1, 1000.0), read_only=True),
    P('min_subscribers', 'int', 0, '', 'with use_sim_time: answer /clock ticks only once this '
      'many readers have matched the reference writer (lockstep start: the controller '
      'has the reference of step 0)', bounds=(0, 100), read_only=True),
    P('yaw_origin_rad', 'float', math.pi / 2, 'rad', 'ENU yaw of psi = 0 (heading target)',
      bounds=(-2 * math.pi, 2 * math.pi)),
)
"""reference parameters."""


def _bridge(name: str, kind: str, default, unit: str, description: str, **kw) -> Parameter:
    return P(name, kind, default, unit, description, read_only=True, **kw)


OUTPUT = 'output_config'
"""``sets`` of the output mapping (the flat input of ``msg_adapters.mavlink.output_config``)."""


def _out(name: str, kind: str, default, unit: str, description: str, **kw) -> Parameter:
    return _bridge(name, kind, default, unit, description, sets=OUTPUT, **kw)


MAVLINK_BRIDGE = _table(
    _bridge('connection_url', 'str', 'udpin:127.0.0.1:14550', '',
            'udpin:/udpout:/tcp:HOST:PORT or serial:DEVICE:BAUD'),
    _bridge('baud', 'int', 57600, 'bit/s', 'serial baud rate when the URL gives none',
            bounds=(1200, 3000000)),
    _bridge('system_id', 'int', 1, '', 'our MAVLink system id (ArduPilot rc_override: '
            '= SYSID_MYGCS)', bounds=(1, 255)),
    _bridge('component_id', 'int', 191, '', 'our component id (MAV_COMP_ID_ONBOARD_COMPUTER)',
            bounds=(1, 255)),
    _bridge('vehicle_system_id', 'int', 0, '', 'vehicle system id; 0 locks on the first '
            'autopilot heard', bounds=(0, 255)),
    _bridge('attitude_rate_hz', 'float', 5.0, 'Hz', 'ATTITUDE rate asked with '
            'MAV_CMD_SET_MESSAGE_INTERVAL', bounds=(0.1, 200.0)),
    _bridge('link_timeout_s', 'float', 3.0, 's', 'no vehicle heartbeat for this long = link '
            'lost', bounds=(0.2, 60.0)),
    _bridge('command_timeout_s', 'float', 0.5, 's', 'an elevons command older than this is '
            'not sent', bounds=(0.05, 10.0)),
    _bridge('command_rate_hz', 'float', 10.0, 'Hz', 're-send rate of the latest command '
            '(RC_OVERRIDE_TIME)', bounds=(0.5, 100.0)),
    _bridge('poll_rate_hz', 'float', 100.0, 'Hz', 'rate at which the connection is polled',
            bounds=(10.0, 1000.0)),
    _bridge('signing', 'str', 'required', '', 'required (key file needed) or disabled',
            choices=('required', 'disabled')),
    _bridge('signing_key_file', 'str', '', '', '32-byte key file (raw or 64 hex digits), '
            'mode 600'),
    _bridge('signing_link_id', 'int', 0, '', 'MAVLink 2 signing link id of our frames',
            bounds=(0, 255)),
    _bridge('controller_node', 'str', 'controller', '', 'managed controller whose lifecycle '
            'state gates the commands (sent only while it is active; relative names resolve '
            "in the bridge's namespace; '' sends whatever arrives on elevons)"),
    _bridge('require_armed', 'bool', True, '', 'send commands only while the vehicle is '
            'armed (its heartbeat) in the mode that takes them (PX4 OFFBOARD, ArduPilot '
            'Plane MANUAL)'),
    _out('output_mode', 'str', 'rc_override', '', 'how the elevons are sent',
         choices=OUTPUT_MODES),
    _out('elevon_limit_deg', 'float', 25.0, 'deg', 'surface limit applied before encoding',
         bounds=(0.1, 90.0)),
    _out('surface_full_scale_deg', 'float', 25.0, 'deg', 'surface deflection at '
         'normalised 1 / PWM max', bounds=(0.1, 90.0)),
    _out('left_reversed', 'bool', False, '', 'left output reversed (normalised value '
         'negated)'),
    _out('right_reversed', 'bool', False, '', 'right output reversed (normalised value '
         'negated)'),
    _out('left_trim_deg', 'float', 0.0, 'deg', 'left deflection at normalised 0 / PWM trim',
         bounds=(-45.0, 45.0)),
    _out('right_trim_deg', 'float', 0.0, 'deg', 'right deflection at normalised 0 / PWM '
         'trim', bounds=(-45.0, 45.0)),
    _out('pwm_min_us', 'int', 1000, 'us', 'PWM at normalised -1', bounds=(500, 2500)),
    _out('pwm_trim_us', 'int', 1500, 'us', 'PWM at normalised 0', bounds=(500, 2500)),
    _out('pwm_max_us', 'int', 2000, 'us', 'PWM at normalised +1', bounds=(500, 2500)),
    _out('rc_roll_channel', 'int', 1, '', 'RC channel carrying dD', bounds=(1, 18)),
    _out('rc_pitch_channel', 'int', 2, '', 'RC channel carrying dA', bounds=(1, 18)),
    _out('rc_roll_full_stick_deg', 'float', 50.0, 'deg', 'dD at full roll stick',
         bounds=(0.1, 180.0)),
    _out('rc_pitch_full_stick_deg', 'float', 25.0, 'deg', 'dA at full pitch stick',
         bounds=(0.1, 90.0)),
    _out('rc_roll_reversed', 'bool', False, '', 'roll channel reversed (default: high PWM = '
         'dD > 0 = roll right)'),
    _out('rc_pitch_reversed', 'bool', True, '', 'pitch channel reversed (default true: high '
         'PWM = stick back = dA < 0, the ArduPilot convention)'),
    _out('rc_roll_trim_deg', 'float', 0.0, 'deg', 'dD at roll trim PWM', bounds=(-45.0, 45.0)),
    _out('rc_pitch_trim_deg', 'float', 0.0, 'deg', 'dA at pitch trim PWM',
         bounds=(-45.0, 45.0)),
    _out('actuator_set_index', 'int', 0, '', 'DO_SET_ACTUATOR param7 (0: Actuator Set 1..6)',
         bounds=(0, 255)),
    _out('actuator_left', 'int', 1, '', 'actuator of the set driving the left elevon',
         bounds=(1, 6)),
    _out('actuator_right', 'int', 2, '', 'actuator of the set driving the right elevon',
         bounds=(1, 6)),
    _out('control_group', 'int', 0, '', 'SET_ACTUATOR_CONTROL_TARGET group_mlx',
         bounds=(0, 255)),
    _out('control_left', 'int', 0, '', 'control index of the left elevon', bounds=(0, 7)),
    _out('control_right', 'int', 1, '', 'control index of the right elevon', bounds=(0, 7)),
    _out('servo_left', 'int', 1, '', 'DO_SET_SERVO output of the left elevon',
         bounds=(1, 32)),
    _out('servo_right', 'int', 2, '', 'DO_SET_SERVO output of the right elevon',
         bounds=(1, 32)),
)
"""mavlink_bridge parameters (all read only; the OutputConfig ones also for sim_vehicle)."""

RECORDER = _table(
    P('path', 'str', 'bag', '', 'bag directory to create (rosbag2 layout: <path>/<name>_0.mcap '
      'and metadata.yaml); must not exist yet', read_only=True),
    P('topics', 'str[]', [''], '', "topics to record ('' every topic discovered); relative "
      'names resolve in the node namespace', read_only=True),
    P('discovery_period_s', 'float', 0.2, 's', 'how often the graph is polled for new topics '
      '(wall time)', bounds=(0.01, 10.0), read_only=True),
    P('depth', 'int', 1000, '', 'subscription queue depth (keep last)', bounds=(1, 100000),
      read_only=True),
    P('diagnostics_period_s', 'float', 1.0, 's', 'how often the recording state (publishers '
      'matched, messages written, last log time) is published on /diagnostics (wall time)',
      bounds=(0.01, 60.0), read_only=True),
)
"""recorder parameters."""

LIVE_VIEW = _table(
    P('host', 'str', '127.0.0.1', '', 'address the Foxglove WebSocket server binds to',
      read_only=True),
    P('port', 'int', 8765, '', 'WebSocket port (0: any free port)', bounds=(0, 65535),
      read_only=True),
    P('topics', 'str[]', ['imu', 'roll_reference', 'reference_model_roll', 'elevons',
                          'elevon_difference', 'sliding_surface', '/diagnostics'], '',
      'topics streamed (relative names resolve in the node namespace)', read_only=True),
)
"""live_view parameters."""

_PLANT_ONLY = ('model', 'gain_scale', 'pole_scale', 'x0', 'disturbance_deg',
               'disturbance_sine_deg', 'disturbance_period_s', 'noise_deg', 'seed',
               'elevon_limit_deg', 'disturbance_scenario', 'disturbance_run')

JSBSIM_SIM = _table(
    P('aircraft', 'str', 'x8', '', 'aircraft name or ROOT/aircraft/NAME/NAME.xml',
      read_only=True),
    P('fdm_rate_hz', 'float', 100.0, 'Hz', 'JSBSim rate, a whole multiple of the sample rate',
      bounds=(100.0, 10000.0), read_only=True),
    P('turbulence', 'str', 'none', '', 'MIL-F-8785C / Tustin turbulence level',
      choices=('none', 'light', 'moderate', 'severe'), read_only=True),
    P('seed', 'int', 0, '', 'turbulence seed', bounds=(0, 2**31 - 1), read_only=True),
    *(p for name, p in PLANT_SIM.items() if name not in _PLANT_ONLY),
    P('odom_frame_id', 'str', 'map', '', 'Odometry header frame_id', read_only=True),
)
"""jsbsim_sim parameters (the plant_sim loop around the JSBSim aircraft; the aircraft
file gives the surface limits and the hold)."""

TABLES: dict[str, dict[str, Parameter]] = {
    'controller': CONTROLLER, 'plant_sim': PLANT_SIM, 'reference': REFERENCE,
    'mavlink_bridge': MAVLINK_BRIDGE, 'jsbsim_sim': JSBSIM_SIM, 'recorder': RECORDER,
    'live_view': LIVE_VIEW,
}
"""Parameter table of every node, by node name."""


# --- values ---------------------------------------------------------------------------

def table(node: str) -> dict[str, Parameter]:
    """Return the parameter table of ``node`` (ValueError naming the nodes if unknown)."""
    try:
        return TABLES[node]
    except KeyError:
        raise ValueError(f'unknown node {node!r}; one of {", ".join(TABLES)}') from None


def defaults(node: str) -> dict[str, Any]:
    """Return the default value of every parameter of ``node`` (lists copied)."""
    return {n: list(p.default) if isinstance(p.default, list) else p.default
            for n, p in table(node).items()}


def check_values(node: str, values: Mapping[str, Any]) -> None:
    """Raise ValueError for an empty or unknown name or a value its table refuses."""
    params = table(node)
    for name, value in values.items():
        if not name:
            raise ValueError('empty parameter name')
        if name in ROS_OWN:
            continue
        if name not in params:
            raise ValueError(f'unknown parameter {name!r} of {node}')
        check(params[name], value)


def _fields(node: str, values: Mapping[str, Any], target: str) -> dict[str, Any]:
    """Return the checked ``values`` of the parameters that set ``target``, by field."""
    check_values(node, values)
    out = {}
    for name, param in table(node).items():
        if param.sets.partition('.')[0] == target and name in values:
            value = values[name]
            if param.kind == 'float[]':
                value = tuple(float(v) for v in value)
            elif param.kind == 'float':
                value = float(value)
            out[param.field] = value
    return out


def autopilot_config(values: Mapping[str, Any]) -> AutopilotConfig:
    """Build the AutopilotConfig of controller parameter values (others: the config defaults).

    Every given value is checked against the table first (ValueError naming it); the
    core's own checks run when a :class:`~p15035_autopilot.control.autopilot.LateralAutopilot`
    is built from it. With a model file as ``model``, its design
    (:func:`~p15035_autopilot.control.autopilot.apply_model_design`) sets every design field
    whose parameter is at its table default (a node cannot tell a value set to the
    default from one not set; set it slightly apart to override the design with it).
    """
    fields_ = _fields('controller', values, 'AutopilotConfig')
    config = AutopilotConfig.of(**fields_)
    if config.model in MODELS:
        return config
    params = table('controller')
    explicit = {p.field for name, p in params.items()
                if name in values and p.sets == f'AutopilotConfig.{p.field}'
                and not _same(values[name], p.default)}
    return apply_model_design(config, explicit=explicit)


def _same(value, default) -> bool:
    if isinstance(default, list):
        return [float(v) for v in value] == [float(v) for v in default]
    return value == default


def heading_loop(values: Mapping[str, Any]) -> HeadingLoop:
    """Build the HeadingLoop of controller parameter values (at the controller's period).

    The period is ``tau_s``, or a model file's own when ``tau_s`` is at its default (as
    :func:`~p15035_autopilot.control.autopilot.apply_model_design` sets the law's).
    """
    merged = {**defaults('controller'), **values}
    tau_s = float(merged['tau_s'])
    if merged['model'] not in MODELS and _same(merged['tau_s'], CONTROLLER['tau_s'].default):
        tau_s = get_model(merged['model']).tau_s
    return HeadingLoop(tau_s=tau_s,
                       **_fields('controller', merged, 'HeadingLoop'))


def plant_options(values: Mapping[str, Any]) -> PlantOptions:
    """Build the PlantOptions of plant_sim parameter values (the one place they are built).

    ``disturbance_scenario`` (a scenario file) adds the profiles and the fault of its run
    ``disturbance_run``, drawn as every study draws them; ValueError names a file that
    cannot be read or a profile on the unmatched channel (the node's plant has none).
    """
    options = PlantOptions(**_fields('plant_sim', values, 'PlantOptions'))
    path = values.get('disturbance_scenario', '')
    if not path:
        return options
    from dataclasses import replace
    from ..sim.scenarios import load_scenario
    drawn = load_scenario(path).sample_plants(1, start=int(values.get('disturbance_run', 0)))[0]
    if any(p.channel != 'matched' for p in drawn.disturbances):
        raise ValueError(f'{path}: plant_sim applies matched disturbance profiles only')
    return replace(options, disturbances=drawn.disturbances, fault=drawn.fault)


def initial_state(values: Mapping[str, Any]) -> tuple | None:
    """Return ``x0`` of plant_sim parameter values; None (at rest) when every entry is zero."""
    x0 = tuple(float(v) for v in values.get('x0', PLANT_SIM['x0'].default))
    check(PLANT_SIM['x0'], x0)
    return x0 if any(x0) else None


def reference_signal(values: Mapping[str, Any]) -> Reference:
    """Build the Reference of reference parameter values (missing ones: the table defaults)."""
    merged = {**defaults('reference'), **values}
    return Reference(**_fields('reference', merged, 'Reference'))


def output_parameters(values: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Return the flat OutputConfig parameters (defaults, updated by the known ``values``)."""
    out = {n: p.default for n, p in MAVLINK_BRIDGE.items() if p.sets == OUTPUT}
    given = {k: v for k, v in (values or {}).items() if k in out}
    check_values('mavlink_bridge', given)
    out.update(given)
    return out


# --- YAML files -------------------------------------------------------------------------

def config_dir() -> Path:
    """Directory of the installed (or source-tree) YAML parameter files.

    Looked for in the share directory (colcon, via ament_index), beside the Python prefix
    (pip) and in the source tree, in that order.
    """
    candidates = []
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.append(Path(get_package_share_directory(PACKAGE)) / 'config')
    except (ImportError, KeyError, LookupError, OSError, ValueError):
        pass
    candidates.append(Path(sys.prefix) / 'share' / PACKAGE / 'config')
    candidates.append(Path(__file__).resolve().parents[2] / 'config')
    for path in candidates:
        if path.is_dir():
            return path
    raise FileNotFoundError(f'no config directory among {[str(p) for p in candidates]}')


def load_parameters(path: str | Path, node: str, namespace: str = '/') -> dict[str, Any]:
    """Return the ``ros__parameters`` for node ``node`` in ``namespace`` of a ROS 2 params file.

    The one reader (:func:`p15035_autopilot.params.files.load_parameters`): rcl's
    node-name rules, later sections override earlier ones.
    """
    return read_parameters(path, node, namespace)


# --- documentation ----------------------------------------------------------------------

def _cell(value) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, list):
        return '[' + ', '.join(_cell(v) for v in value) + ']'
    if isinstance(value, str):
        return repr(value) if value == '' else value
    return str(value)


def markdown(node: str) -> str:
    """Return the README table of ``node``'s parameters (one row per parameter)."""
    rows = [f'**{node}**', '',
            '| parameter | type | default | unit | allowed | sets | description |',
            '| --- | --- | --- | --- | --- | --- | --- |']
    for p in table(node).values():
        name = f'`{p.name}`' + (' (read only)' if p.read_only else '')
        sets = f'`{p.sets}`' if p.sets else ''
        rows.append(f'| {name} | {p.kind} | `{_cell(p.default)}` | {p.unit} | '
                    f'{p.constraints()} | {sets} | {p.description} |')
    return '\n'.join(rows)


def defaults_yaml(node: str) -> str:
    """Return ``config/<node>.yaml``: every parameter at its default, one comment each.

    Floats are written so that rclpy reads them back as doubles (0.000001, not 1e-06).
    """
    lines = [f'# Defaults of the {node} node (p15035_autopilot {node}), generated from the',
             '# declarations by tools/parameter_table.py: do not edit. Units in the names.',
             # '/**': what --params-file, ros2 param load (wildcard) and p15035 all match.
             '/**:', '  ros__parameters:']
    for p in table(node).values():
        value = p.default
        text = ('[' + ', '.join(yaml_scalar(v) for v in value) + ']'
                if isinstance(value, list) else yaml_scalar(value))
        note = p.description.split(';')[0] + (f' [{p.unit}]' if p.unit else '')
        lines.append(f'    {p.name}: {text}  # {note}')
    return '\n'.join(lines) + '\n'


def markdown_all() -> str:
    """Return the README tables of every node, separated by blank lines."""
    return '\n\n'.join(markdown(node) for node in TABLES)
