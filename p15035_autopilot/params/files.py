"""Parameter files: the one reader of every ROS 2 parameter file, and tuned-parameter files.

:func:`node_sections` reads any ROS 2 parameter file for one node with rcl's own
node-name rules: a key without a leading ``/`` is absolute (``controller`` is
``/controller``), ``*`` matches one name token and ``**`` any number, so ``controller``,
``/controller``, ``/**``, ``/**/controller`` and ``/wing1/controller`` all name a
controller (the last only in namespace ``/wing1``; without a namespace any namespace
matches). The command line, tune, scenarios, the nodes' checks and the tests read
parameter files through it.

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
import re
from typing import Mapping, Sequence

import numpy as np
import yaml

NODE = 'controller'


class ParamsError(ValueError):
    """A parameter file is missing, malformed or out of range."""


def key_matches(key: str, fully_qualified_name: str) -> bool:
    """Tell whether a params-file key (``/**/controller``, ``/*/plant_sim``...) names a node.

    rcl's rules: a key without a leading ``/`` is absolute (``controller`` is
    ``/controller``), ``*`` matches one name token, ``**`` any number of tokens.
    """
    key = key if key.startswith('/') else '/' + key
    pattern = ''
    for part in re.split(r'(/\*\*(?=/|$)|\*)', key):
        if part == '/**':
            pattern += '(/[^/]+)*'
        elif part == '*':
            pattern += '[^/]+'
        else:
            pattern += re.escape(part)
    return re.fullmatch(pattern, fully_qualified_name) is not None


def _names_node(key: str, node: str, namespace: str | None) -> bool:
    if namespace is not None:
        return key_matches(key, namespace.rstrip('/') + '/' + node)
    # Any namespace: a key naming the node in the root namespace, or one whose last token
    # is the node's name (or a wildcard) after some namespace.
    key = key if key.startswith('/') else '/' + key
    return key_matches(key, '/' + node) or key.rsplit('/', 1)[-1] in (node, '*', '**')


def node_sections(data, node: str, namespace: str | None = '/',
                  where: str = '<params>') -> dict:
    """Return the ``ros__parameters`` a parameter-file mapping gives node ``node``.

    Every key that names the node contributes, in file order (a later section overrides
    an earlier one, as rcl applies them). ``namespace`` None: any namespace. A section
    that is not a ``ros__parameters`` mapping raises ParamsError.
    """
    if not isinstance(data, dict):
        raise ParamsError(f'{where}: a parameter file is a YAML mapping')
    section: dict = {}
    for key, value in data.items():
        if not _names_node(str(key), node, namespace):
            continue
        if not isinstance(value, dict) or set(value) != {'ros__parameters'} or not isinstance(
                value['ros__parameters'], dict):
            raise ParamsError(f'{where}: {key} must hold exactly a ros__parameters mapping')
        section.update(value['ros__parameters'])
    return section


def read_yaml(path: str | Path):
    """Return the YAML content of ``path`` (ParamsError with one line if unreadable)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ParamsError(f'cannot read parameter file {path}: {exc.strerror}') from None
    try:
        return yaml.safe_load(text) or {}
    except yaml.YAMLError as exc:
        raise ParamsError(f'{path}: not valid YAML ({exc})') from None


def load_parameters(path: str | Path, node: str, namespace: str | None = '/') -> dict:
    """Return the parameters ROS 2 parameter file ``path`` gives ``node`` (see above)."""
    return node_sections(read_yaml(path), node, namespace, str(path))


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
        raise ParamsError(f"{where}: no section for the {NODE} node (a key such as "
                          f"'{NODE}', '/{NODE}', '/**' or '/**/{NODE}')")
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


class _Dumper(yaml.SafeDumper):
    """A YAML dumper that writes floats in positional notation (0.000001, not 1e-06)."""


def _float(dumper, value: float):
    if value != value or value in (float('inf'), float('-inf')):
        return dumper.represent_float(value)
    text = np.format_float_positional(value, trim='0')    # shortest round-trip digits
    return dumper.represent_scalar('tag:yaml.org,2002:float', text)


_Dumper.add_representer(float, _float)


def yaml_scalar(value) -> str:
    """One YAML scalar as :func:`to_yaml` writes it (floats positional, strings quoted)."""
    return yaml.dump(value, Dumper=_Dumper, default_flow_style=True).strip().removesuffix(
        '\n...').removesuffix('...').strip()
