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
FILE|DIR`` and the controller node (``--ros-args --params-file FILE``): the keys are the
controller node's parameter names, checked against its table
(:data:`p15035_autopilot.params.tables.CONTROLLER`). The node section may be ``controller``
or ``/**``. Loading refuses, naming the key, a key that is not a law parameter of the
controller, a value of the wrong type, a value outside its range, and a design the core
refuses.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import yaml

NODE = 'controller'


class ParamsError(ValueError):
    """A tuned-parameter file is missing, malformed or out of range."""


def _law_parameters() -> dict:
    """Return the controller parameters that set an AutopilotConfig field, by name."""
    from .tables import CONTROLLER
    return {n: p for n, p in CONTROLLER.items() if p.sets.startswith('AutopilotConfig.')}


def parse_params(data, where: str = '<params>') -> tuple[str, dict]:
    """Validate a parameter-file mapping; return (law, AutopilotConfig changes).

    The keys, types and ranges are the controller node's
    (:data:`p15035_autopilot.params.tables.CONTROLLER`, the parameters that set an
    AutopilotConfig field), so what loads here loads in the node.
    """
    from .tables import check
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
    params = _law_parameters()
    unknown = sorted(set(section) - set(params))
    if unknown:
        raise ParamsError(f'{where}: unknown key {unknown[0]!r}; allowed: {sorted(params)}')
    if 'law' not in section:
        raise ParamsError(f'{where}: law is required')
    changes = {}
    for key, value in section.items():
        try:
            check(params[key], value)
        except ValueError as exc:
            raise ParamsError(f'{where}: {exc}') from None
        if params[key].kind == 'float[]':
            value = tuple(float(v) for v in value)
        elif params[key].kind == 'float':
            value = float(value)
        changes[params[key].field] = value
    law = changes.pop('law')
    from ..control.autopilot import AutopilotConfig, LateralAutopilot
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
    by_field = {p.field: k for k, p in _law_parameters().items()}
    body = {'law': law}
    for field, v in changes.items():
        body[by_field[field]] = [float(x) for x in v] if isinstance(v, tuple) else float(v)
    text = yaml.safe_dump({NODE: {'ros__parameters': body}}, sort_keys=False)
    lines = ''.join(f'# {line}\n' if line else '#\n' for line in header.splitlines())
    return lines + text
