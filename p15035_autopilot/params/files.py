"""Controller parameter files: validation and tuned-parameter files.

Every file is read by the one reader, :mod:`p15035_autopilot.params.reader` (rcl's
node-name rules: ``controller``, ``/controller``, ``/**``, ``/**/controller``,
``/wing1/controller``).

A file written by ``p15035 tune`` (and shipped as ``config/tuned/robust/LAW.yaml``)::

    # p15035 tune --scenario config/scenarios/robust.yaml ... (objective, training seed)
    controller:
      ros__parameters:
        law: pid
        pid_time_constant_s: 0.61
        pid_kp_s: 0.12
        ...

The same file is read by ``p15035 simulate --params FILE``, ``p15035 montecarlo --params
FILE|DIR`` and the controller node (``--ros-args --params-file FILE``): the keys are the
controller node's parameter names, checked against its table
(:data:`p15035_autopilot.params.tables.CONTROLLER`). Loading refuses, naming the key, a
key that is not a controller parameter (an old name: what it was renamed to), a value of
the wrong type, a value outside its range, and a design the core refuses.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import yaml

from .reader import _Dumper, node_sections, ParamsError, read_yaml
from .reader import load_parameters  # noqa: F401 (part of this module's interface)

NODE = 'controller'


def parse_params(data, where: str = '<params>') -> tuple[str | None, dict]:
    """Validate a controller parameter file's mapping; return (law, AutopilotConfig changes).

    Any namespace's controller section counts. Every key must be a controller parameter
    (:data:`p15035_autopilot.params.tables.CONTROLLER`) with a value its declaration
    accepts; the changes are those that set the AutopilotConfig (node wiring such as
    ``trigger`` is checked and left out). ``law`` is None when the file does not set it.
    """
    from .tables import CONTROLLER, check
    from ..control.autopilot import AutopilotConfig, LateralAutopilot, renamed
    section = node_sections(data, NODE, None, where)
    if not section:
        raise ParamsError(f'{where}: no section for the {NODE} node (a key such as '
                          f'{NODE}, /{NODE}, /** or /**/{NODE})')
    for key in section:
        if key not in CONTROLLER:
            old = renamed()
            if key in old:
                raise ParamsError(f'{where}: {key} renamed to {old[key]}')
            raise ParamsError(f'{where}: unknown key {key!r}; allowed: {sorted(CONTROLLER)}')
    changes = {}
    for key, value in section.items():
        param = CONTROLLER[key]
        try:
            check(param, value)
        except ValueError as exc:
            raise ParamsError(f'{where}: {exc}') from None
        if param.sets.startswith('AutopilotConfig.'):
            changes[key] = param.declaration.check(value)
    law = changes.pop('law', None)
    try:
        config = AutopilotConfig.of(**changes, **({} if law is None else {'law': law}))
        if law is not None:
            LateralAutopilot(config)
    except (TypeError, ValueError) as exc:
        raise ParamsError(f'{where}: {exc}') from None
    return law, changes


def read_params(path: str | Path) -> tuple[str, dict]:
    """Read and validate one controller parameter file; return (law, AutopilotConfig changes)."""
    return parse_params(read_yaml(path), str(Path(path)))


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
        if law is None:
            raise ParamsError(f'{f}: law is required in a tuned-parameter file')
        if path.is_dir() and f.stem != law:
            raise ParamsError(f'{f}: law {law!r} differs from the file name {f.stem!r}')
        params[law], sources[law] = changes, str(f)
    return params, sources


def to_yaml(law: str, changes: Mapping, header: str = '') -> str:
    """Return the ROS 2 parameter file of ``law`` with the AutopilotConfig ``changes``.

    Floats are written so that rclpy reads them back as doubles (no ``1e-06``: rclpy
    reads str(1e-06) back as a string).
    """
    body = {'law': law}
    for name, v in changes.items():
        body[name] = [float(x) for x in v] if isinstance(v, tuple) else (
            float(v) if isinstance(v, (int, float)) else v)
    text = yaml.dump({NODE: {'ros__parameters': body}}, Dumper=_Dumper, sort_keys=False)
    lines = ''.join(f'# {line}\n' if line else '#\n' for line in header.splitlines())
    return lines + text
