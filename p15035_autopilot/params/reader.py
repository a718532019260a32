"""The one reader of ROS 2 parameter files (rcl's node-name rules) and their float format.

:func:`node_sections` reads any ROS 2 parameter file for one node with rcl's own
node-name rules: a key without a leading ``/`` is absolute (``controller`` is
``/controller``), ``*`` matches one name token and ``**`` any number, so ``controller``,
``/controller``, ``/**``, ``/**/controller`` and ``/wing1/controller`` all name a
controller (the last only in namespace ``/wing1``; without a namespace any namespace
matches). The command line, tune, scenarios, the nodes' checks and the tests read
parameter files through it (:mod:`p15035_autopilot.params.files`,
:func:`p15035_autopilot.params.tables.load_parameters`).

Floats are written in positional notation (0.000001, not 1e-06): rclpy reads str(1e-06)
back as a string.
"""

from __future__ import annotations

from pathlib import Path
import re

import yaml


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


class _Dumper(yaml.SafeDumper):
    """A YAML dumper that writes floats in positional notation (0.000001, not 1e-06)."""


def _float(dumper, value: float):
    if value != value or value in (float('inf'), float('-inf')):
        return dumper.represent_float(value)
    import numpy as np  # here: reading a file (the controller's preflight) needs no numpy
    text = np.format_float_positional(value, trim='0')    # shortest round-trip digits
    return dumper.represent_scalar('tag:yaml.org,2002:float', text)


_Dumper.add_representer(float, _float)


def yaml_scalar(value) -> str:
    """One YAML scalar as :func:`to_yaml` writes it (floats positional, strings quoted)."""
    return yaml.dump(value, Dumper=_Dumper, default_flow_style=True).strip().removesuffix(
        '\n...').removesuffix('...').strip()
