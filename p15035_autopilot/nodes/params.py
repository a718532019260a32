"""Parameter plumbing shared by the nodes: YAML defaults, descriptors, core configs.

The default YAML of a node is ``config/<node>.yaml``; it is found in the installed
share directory (colcon, via ament_index), beside the Python prefix (pip) or in
the source tree, in that order. Values given with ``--ros-args --params-file`` or
``-p`` still win: the YAML only supplies the declared defaults.
"""

from __future__ import annotations

import math
from pathlib import Path
import sys
from typing import Any

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType)
import yaml

from ..autopilot import AutopilotConfig

PACKAGE = 'p15035_autopilot'

CONTROLLER_CONFIG_FIELDS = {
    # parameter name: AutopilotConfig field
    'law': 'law', 'model': 'model', 'estimator': 'estimator', 'q_per_s': 'q', 'eps': 'eps',
    'tau_s': 'tau_s', 'sliding_poles': 'sliding_poles', 'surface': 'surface',
    'reference_poles': 'reference_poles', 'phi_r': 'phi_r', 'de_filter_pole': 'de_filter_pole',
    'process_var_deg2': 'process_var_deg2', 'measurement_var_deg2': 'measurement_var_deg2',
    'disturbance_var_deg2': 'disturbance_var_deg2', 'elevon_limit_deg': 'elevon_limit_deg',
    'trim_deg': 'trim_deg',
}
"""Controller parameters that define the control law (a change re-designs it)."""


def config_dir() -> Path:
    """Directory holding the installed (or source-tree) YAML parameter files."""
    candidates = []
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.append(Path(get_package_share_directory(PACKAGE)) / 'config')
    except (KeyError, LookupError, OSError, ValueError):
        pass
    candidates.append(Path(sys.prefix) / 'share' / PACKAGE / 'config')
    candidates.append(Path(__file__).resolve().parents[2] / 'config')
    for path in candidates:
        if path.is_dir():
            return path
    raise FileNotFoundError(f'no config directory among {[str(p) for p in candidates]}')


def config_file(name: str) -> Path:
    """Path of ``config/<name>``."""
    return config_dir() / name


def load_parameters(path: str | Path, node_name: str) -> dict[str, Any]:
    """Return the ``ros__parameters`` of ``node_name`` (or ``/**``) in a ROS 2 params file."""
    data = yaml.safe_load(Path(path).read_text()) or {}
    section = {}
    for key in ('/**', node_name, '/' + node_name):
        section.update((data.get(key) or {}).get('ros__parameters', {}))
    return section


def default_parameters(node_name: str) -> dict[str, Any]:
    """Defaults of a node from its installed ``config/<node_name>.yaml``."""
    return load_parameters(config_file(node_name + '.yaml'), node_name)


def describe(description: str, *, lo: float | None = None, hi: float | None = None,
             integer: bool = False, read_only: bool = False,
             array_type: int | None = None) -> ParameterDescriptor:
    """Build a ParameterDescriptor with an optional inclusive range."""
    d = ParameterDescriptor(description=description, read_only=read_only)
    if array_type is not None:
        d.type = array_type
    if lo is not None:
        if integer:
            d.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=1)]
        else:
            d.floating_point_range = [FloatingPointRange(from_value=float(lo),
                                                         to_value=float(hi), step=0.0)]
    return d


STRING_ARRAY = ParameterType.PARAMETER_STRING_ARRAY
DOUBLE_ARRAY = ParameterType.PARAMETER_DOUBLE_ARRAY


def autopilot_config(values: dict[str, Any]) -> AutopilotConfig:
    """Build the AutopilotConfig of controller parameter values (not yet validated)."""
    kwargs = {}
    for name, field in CONTROLLER_CONFIG_FIELDS.items():
        if name in values:
            value = values[name]
            if field in ('sliding_poles', 'reference_poles'):
                value = tuple(float(v) for v in value)
            elif isinstance(value, (int, float)) and not isinstance(value, bool):
                value = float(value)
            kwargs[field] = value
    config = AutopilotConfig(**kwargs)
    if not math.isfinite(config.elevon_limit_deg):
        raise ValueError('elevon_limit_deg must be finite on a real aircraft')
    return config
