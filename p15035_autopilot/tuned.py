"""Tuned-parameter files: one YAML per law, in ROS 2 parameter-file format.

A file written by ``p15035 tune`` (and shipped as ``config/tuned/robust/LAW.yaml``)::

    # p15035 tune --scenario config/scenarios/robust.yaml ... (objective, training seed)
    controller:
      ros__parameters:
        law: pid
        pid_time_constant_s: 0.61
        pid_kp: 0.12
        ...

The same file is read by ``p15035 simulate --params FILE``, ``p15035 montecarlo --params
FILE|DIR`` and the controller node (``--ros-args --params-file FILE``: the keys are the
node's parameter names). The node section may be ``controller`` or ``/**``. Loading
refuses, naming the key, a key that is not a parameter of :data:`PARAMETERS`, a value of
the wrong type, a value outside the stated range, and a design the core refuses.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path
from typing import Mapping, Sequence

import yaml

NODE = 'controller'


class ParamsError(ValueError):
    """A tuned-parameter file is missing, malformed or out of range."""


@dataclass(frozen=True)
class Param:
    """One file key: the AutopilotConfig field, its kind, its admissible range (inclusive)."""

    field: str
    kind: str                 # 'float', 'poles3', 'poles4', 'str'
    lo: float = -math.inf
    hi: float = math.inf
    description: str = ''


PARAMETERS: dict[str, Param] = {
    'law': Param('law', 'str', description='control law'),
    'q_per_s': Param('q', 'float', 0.0, 50.0, 'Gao reaching rate q [1/s]'),
    'eps': Param('eps', 'float', 0.0, 10.0, 'Gao switching gain eps'),
    'sliding_poles': Param('sliding_poles', 'poles3', -1.0, 1.0, 'sliding-mode poles'),
    'reference_poles': Param('reference_poles', 'poles4', -1.0, 1.0,
                             'MR-SMC reference-model poles'),
    'phi_r': Param('phi_r', 'float', 0.0, 1.0, 'MR-SMC reaching pole'),
    'de_filter_pole': Param('de_filter_pole', 'float', 0.0, 1.0,
                            'dsmc-de disturbance-estimate filter pole'),
    'boundary_layer': Param('boundary_layer', 'float', 0.0, 100.0,
                            'dsmc-kf boundary layer [units of s]'),
    'process_var_deg2': Param('process_var_deg2', 'float', 1e-9, 1e6,
                              'Kalman process variance [deg^2]'),
    'disturbance_var_deg2': Param('disturbance_var_deg2', 'float', 0.0, 1e6,
                                  'Kalman disturbance variance [deg^2]'),
    'pid_time_constant_s': Param('pid_time_constant_s', 'float', 0.01, 10.0,
                                 'PID angle-loop time constant [s]'),
    'pid_kp': Param('pid_kp', 'float', 0.0, 10.0, 'PID rate P [deg/(deg/s)]'),
    'pid_ki': Param('pid_ki', 'float', 0.0, 10.0, 'PID rate I [deg/deg]'),
    'pid_kd': Param('pid_kd', 'float', 0.0, 10.0, 'PID rate D [deg/(deg/s^2)]'),
    'pid_ff': Param('pid_ff', 'float', 0.0, 10.0, 'PID feed-forward [deg/(deg/s)]'),
    'lqr_q_roll': Param('lqr_q_roll', 'float', 0.0, 1e6, 'LQR roll weight'),
    'lqr_q_int': Param('lqr_q_int', 'float', 0.0, 1e6, 'LQR roll-error integral weight'),
    'lqr_q_state': Param('lqr_q_state', 'float', 0.0, 1e6, 'LQR state weight'),
}
"""Keys a tuned-parameter file may hold (controller parameter names)."""


def _value(key: str, v, where: str):
    p = PARAMETERS[key]
    if p.kind == 'str':
        if not isinstance(v, str):
            raise ParamsError(f'{where}: {key} must be a string, got {v!r}')
        return v
    if p.kind.startswith('poles'):
        n = int(p.kind[-1])
        if not isinstance(v, (list, tuple)) or len(v) != n:
            raise ParamsError(f'{where}: {key} must be a list of {n} numbers, got {v!r}')
        out = tuple(_number(key, x, where) for x in v)
        for x in out:
            if not p.lo < x < p.hi:
                raise ParamsError(f'{where}: {key} entries in ({p.lo:g}, {p.hi:g}) failed '
                                  f'({key} = {list(out)})')
        return out
    x = _number(key, v, where)
    if not p.lo <= x <= p.hi:
        raise ParamsError(f'{where}: {key} in [{p.lo:g}, {p.hi:g}] failed ({key} = {x:g})')
    return x


def _number(key: str, v, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ParamsError(f'{where}: {key} must be a number, got {v!r}')
    if not math.isfinite(v):
        raise ParamsError(f'{where}: {key} must be finite, got {v!r}')
    return float(v)


def parse_params(data, where: str = '<params>') -> tuple[str, dict]:
    """Validate a parameter-file mapping; return (law, AutopilotConfig changes)."""
    if not isinstance(data, dict):
        raise ParamsError(f'{where}: a parameter file is a YAML mapping')
    unknown_top = sorted(set(data) - {NODE, '/' + NODE, '/**'})
    if unknown_top:
        raise ParamsError(f'{where}: unknown node sections {unknown_top}; '
                          f"expected '{NODE}' or '/**'")
    section: dict = {}
    for name, node in data.items():
        if not isinstance(node, dict) or set(node) != {'ros__parameters'} or not isinstance(
                node['ros__parameters'], dict):
            raise ParamsError(f'{where}: {name} must hold exactly a ros__parameters mapping')
        section.update(node['ros__parameters'])
    unknown = sorted(set(section) - set(PARAMETERS))
    if unknown:
        raise ParamsError(f'{where}: unknown key {unknown[0]!r}; allowed: {sorted(PARAMETERS)}')
    if 'law' not in section:
        raise ParamsError(f'{where}: law is required')
    values = {k: _value(k, v, where) for k, v in section.items()}
    law = values.pop('law')
    from .autopilot import AutopilotConfig, LAWS, LateralAutopilot
    if law not in LAWS:
        raise ParamsError(f'{where}: law {law!r} is not one of {sorted(LAWS)}')
    changes = {PARAMETERS[k].field: v for k, v in values.items()}
    try:
        LateralAutopilot(AutopilotConfig(law=law, **changes))
    except (TypeError, ValueError) as exc:
        raise ParamsError(f'{where}: {exc}') from None
    return law, changes


def read_params(path: str | Path) -> tuple[str, dict]:
    """Read and validate one tuned-parameter file; return (law, AutopilotConfig changes)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ParamsError(f'cannot read parameter file {path}: {exc.strerror}') from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ParamsError(f'{path}: not valid YAML ({exc})') from None
    return parse_params(data, str(path))


def load_params(path: str | Path, laws: Sequence[str] | None = None
                ) -> tuple[dict[str, dict], dict[str, str]]:
    """Tuned parameters of a file or of a directory of ``LAW.yaml`` files.

    Returns
    -------
    params : dict
        law -> AutopilotConfig changes.
    sources : dict
        law -> the file they came from.
    """
    path = Path(path)
    if path.is_dir():
        files = sorted(path.glob('*.yaml'))
        if not files:
            raise ParamsError(f'{path}: no LAW.yaml files')
    elif path.exists():
        files = [path]
    else:
        raise ParamsError(f'cannot read parameter file {path}: no such file or directory')
    params, sources = {}, {}
    for f in files:
        if laws is not None and path.is_dir() and f.stem not in laws:
            continue
        law, changes = read_params(f)
        if path.is_dir() and f.stem != law:
            raise ParamsError(f'{f}: law {law!r} differs from the file name {f.stem!r}')
        params[law], sources[law] = changes, str(f)
    return params, sources


def to_yaml(law: str, changes: Mapping, header: str = '') -> str:
    """Return the ROS 2 parameter file of ``law`` with the AutopilotConfig ``changes``."""
    by_field = {p.field: k for k, p in PARAMETERS.items()}
    body = {'law': law}
    for field, v in changes.items():
        body[by_field[field]] = [float(x) for x in v] if isinstance(v, tuple) else float(v)
    text = yaml.safe_dump({NODE: {'ros__parameters': body}}, sort_keys=False)
    lines = ''.join(f'# {line}\n' if line else '#\n' for line in header.splitlines())
    return lines + text
