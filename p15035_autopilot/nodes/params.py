"""ROS side of the parameter tables: descriptors, declaration and set validation.

The tables themselves (names, types, defaults, units, ranges, what each sets) are
:mod:`p15035_autopilot.params.tables`; the nodes declare every parameter of their table
with its default and a descriptor built here. ``config/<node>.yaml`` holds the same
defaults (a test keeps them equal) for ``--params-file`` users; values given with
``--params-file`` or ``-p`` override the defaults as usual.

Parameter changes follow the ros2/demos ``set_parameters_callback.py`` pattern: the
on-set callback only validates (:func:`refusal`, then the node builds a candidate from
the would-be values and refuses with the reason); the post-set callback applies.
"""

from __future__ import annotations

import re
import sys
from typing import Any, Callable, Iterable

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)

from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              ParameterException)

from ..params.tables import (autopilot_config, check, check_values, config_dir,  # noqa: F401
                             defaults, load_parameters, Parameter, table)

ROS_TYPES = {
    'bool': ParameterType.PARAMETER_BOOL,
    'int': ParameterType.PARAMETER_INTEGER,
    'float': ParameterType.PARAMETER_DOUBLE,
    'str': ParameterType.PARAMETER_STRING,
    'float[]': ParameterType.PARAMETER_DOUBLE_ARRAY,
    'str[]': ParameterType.PARAMETER_STRING_ARRAY,
}
"""ROS parameter type of each table type."""


def descriptor(param: Parameter) -> ParameterDescriptor:
    """ROS ParameterDescriptor of a table entry (unit in the description, ranges, choices)."""
    text = param.description + (f' [{param.unit}]' if param.unit else '')
    d = ParameterDescriptor(name=param.name, type=ROS_TYPES[param.kind], description=text,
                            read_only=param.read_only,
                            additional_constraints=param.constraints())
    bounds = _bounds(param)
    if bounds is not None:
        lo, hi = bounds
        if param.kind == 'int':
            d.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=1)]
        else:
            d.floating_point_range = [FloatingPointRange(from_value=float(lo),
                                                         to_value=float(hi), step=0.0)]
    return d


def _bounds(param: Parameter) -> tuple | None:
    """Return the ROS range of a number: the table's bounds, or the declaration's range.

    A ROS range is closed; an open end of a declaration (0 < eps) is refused by the
    on-set check (the declaration's), so the node accepts exactly what the core does.
    An unbounded end is the largest finite double.
    """
    if param.bounds is not None:
        return param.bounds
    d = param.declaration
    if d is None or param.kind not in ('float', 'int') or (d.low is None and d.high is None):
        return None
    big = sys.float_info.max
    return (-big if d.low is None else d.low, big if d.high is None else d.high)


def descriptors(node: str) -> dict[str, ParameterDescriptor]:
    """Descriptor of every parameter of ``node``'s table."""
    return {name: descriptor(p) for name, p in table(node).items()}


def declare(node, name: str) -> dict[str, Any]:
    """Declare every parameter of table ``name`` on rclpy ``node``; the values in effect.

    A start-up value the table refuses (e.g. a law that does not exist) raises
    ValueError naming it: a bad configuration ends the node at start-up, with one line.
    """
    values = {}
    for pname, param in table(name).items():
        try:
            values[pname] = node.declare_parameter(pname, defaults(name)[pname],
                                                   descriptor(param)).value
        except ParameterException as exc:
            raise ValueError(_declare_error(param, exc)) from None
    check_values(name, values)
    node.add_pre_set_parameters_callback(numbers_from_text(name))
    return values


def numbers_from_text(name: str) -> Callable[[list], list]:
    """Return a pre-set callback that reads a double sent as text back as the double.

    ``ros2 param load`` sends each value of a file as ``str(value)`` read back as YAML,
    and Python prints 1e-6 as ``1e-06``, which YAML reads as a string: without this a
    value that rcl itself reads from the same file (``--params-file``) is refused. Only a
    string that ``float()`` reads, set on a parameter declared as a double, is converted;
    the declared range then judges it like any other value.
    """
    from rclpy.parameter import Parameter as RosParameter
    floats = {n for n, p in table(name).items() if p.kind == 'float'}

    def convert(parameters: list) -> list:
        out = []
        for p in parameters:
            if p.name in floats and p.type_ == RosParameter.Type.STRING:
                try:
                    p = RosParameter(p.name, RosParameter.Type.DOUBLE, float(p.value))
                except ValueError:
                    pass
            out.append(p)
        return out
    return convert


def _declare_error(param: Parameter, exc: Exception) -> str:
    """One line naming the parameter and the failed condition of a refused start-up value."""
    text = ' '.join(str(exc).split())
    if isinstance(exc, InvalidParameterTypeException):
        return f'{param.name} must be of type {param.kind} ({text})'
    given = re.match(r'Invalid parameter value \((.*?)\) for parameter', text)
    if isinstance(exc, InvalidParameterValueException) and given:
        value = given.group(1)
        if param.declaration is not None and param.declaration.condition() != param.name:
            return f'{param.declaration.condition()} failed ({param.name} = {value})'
        if param.bounds is not None:
            lo, hi = param.bounds
            return f'{lo} <= {param.name} <= {hi} failed ({param.name} = {value})'
        return f'{param.name} = {value} refused (allowed: {param.constraints()})'
    return f'{param.name}: {text}'


def refusal(name: str, parameters: Iterable) -> str:
    """Reason to refuse a set of rclpy Parameters on node ``name`` ('' if the table allows it)."""
    try:
        check_values(name, {p.name: p.value for p in parameters})
    except ValueError as exc:
        return str(exc)
    return ''


def on_set_validator(name: str, values: Callable[[], dict],
                     candidate: Callable[[dict], object] | None = None,
                     log: Callable[[str], None] | None = None):
    """Build an on-set callback that only validates: table checks, then ``candidate``.

    Parameters
    ----------
    name : str
        Node name (its table).
    values : callable
        Current parameter values of the node, by name.
    candidate : callable, optional
        Builds whatever the node would build from the would-be values (raising
        ValueError or TypeError with the reason if the core refuses them); not kept.
    log : callable, optional
        Gets a line for each refused set.
    """
    def callback(parameters) -> SetParametersResult:
        # Every error is a refusal with its reason: the service always answers.
        try:
            reason = refusal(name, parameters)
        except Exception as exc:  # noqa: B902 (a table check that raised: refuse, say why)
            reason = f'refused ({type(exc).__name__}: {exc})'
        if not reason and candidate is not None:
            would_be = dict(values())
            would_be.update({p.name: p.value for p in parameters})
            try:
                candidate(would_be)
            except (ValueError, TypeError) as exc:
                reason = str(exc) or type(exc).__name__
            except Exception as exc:  # noqa: B902 (the core failed on these values: refuse)
                reason = f'refused ({type(exc).__name__}: {exc})'
        if reason and log is not None:
            log(f'refused parameter change: {reason}')
        return SetParametersResult(successful=not reason, reason=reason)
    return callback
