"""Refuse an unknown controller law from the command line, before the heavy imports.

The controller's own check (the parameter table, then the law's design) runs after
rclpy, the message packages, numpy and scipy are imported and a DDS participant is
made: 2-10 s on a loaded 2-core machine, so ``ros2 launch ... law:=foo`` took 12 s to
fail. :func:`law_refusal` reads the ``law`` the node would get from its ``--ros-args``
(``-p law:=...`` and ``--params-file`` sections, with rcl's node-name rules of
:mod:`p15035_autopilot.params.reader`) with PyYAML only, and gives the table's own
one-line reason when that law is certainly not one of the registry's.

It refuses only when the law rcl resolves for the node (:func:`law_value`; a test
checks it against rclpy's own overrides) is a string outside :data:`LAW_NAMES`.
Anything it does not read with certainty (an argument it does not know, a non-string
value, an unreadable file, a node-prefixed ``-p`` rule) leaves the decision to the node
(returns ``''``): this check makes a refusal fast, it never makes one the node would not
make.
"""

from __future__ import annotations

from typing import Sequence

import yaml

from .reader import key_matches, ParamsError, read_yaml

LAW_NAMES = ('dsmc', 'mrsmc', 'dsmc-de', 'pid', 'lqr', 'dsmc-kf', 'dsmc-hold', 'dsmc-sta',
             'mrsmc-kf', 'dsmc-akf')
"""The names of :data:`p15035_autopilot.control.autopilot.LAWS`, in its order, written
out so that this check imports no law (scipy); test_preflight keeps them equal."""

_VALUE_FLAGS = ('--log-level', '--log-config-file', '--log-file-name', '-e', '--enclave')
_PLAIN_FLAGS = ('--enable-rosout-logs', '--disable-rosout-logs', '--enable-stdout-logs',
                '--disable-stdout-logs', '--enable-external-lib-logs',
                '--disable-external-lib-logs')


class _Unsure(Exception):
    """The arguments say something this reader does not follow: the node decides."""


def ros_sections(argv: Sequence[str]) -> list[list[str]]:
    """Return the ``--ros-args`` sections of ``argv`` (up to ``--`` or the next one)."""
    sections: list[list[str]] = []
    current = None
    for token in argv:
        if token == '--ros-args':
            current = []
            sections.append(current)
        elif token == '--':
            current = None
        elif current is not None:
            current.append(token)
    return sections


def _remap(rule: str, node: str, namespace: str) -> tuple[str, str]:
    source, _, target = rule.partition(':=')
    prefix, _, name = source.rpartition(':')
    if prefix and prefix != node:
        return node, namespace  # a rule for another node
    if name == '__node':
        return target, namespace
    if name == '__ns':
        return node, target if target.startswith('/') else '/' + target
    if name.startswith('__'):
        raise _Unsure(rule)
    return node, namespace  # a topic or service remap


def law_value(argv: Sequence[str], node: str = 'controller'):
    """Return the ``law`` the arguments give node ``node`` (None: none, the default holds).

    rcl's resolution: every ``--params-file`` key and every ``-p`` (key ``/**``) goes
    into one ordered table of node keys, in argument order (a key seen again keeps its
    place, its values updated); the node then takes, key by key in that order, the
    values of each key that names it, a later key winning. Raises ``_Unsure`` when an
    argument is not one this reader follows.
    """
    namespace = '/'
    table: dict[str, dict] = {}
    for section in ros_sections(argv):
        tokens = iter(section)
        for token in tokens:
            if token in _PLAIN_FLAGS:
                continue
            if token not in ('-p', '--param', '--params-file', '-r', '--remap') + _VALUE_FLAGS:
                raise _Unsure(token)
            value = next(tokens, None)
            if value is None:
                raise _Unsure(token)
            if token in ('-r', '--remap'):
                node, namespace = _remap(value, node, namespace)
            elif token == '--params-file':
                _add_file(table, value)
            elif token in ('-p', '--param'):
                name, sep, text = value.partition(':=')
                if not sep or ':' in name:
                    raise _Unsure(value)
                try:
                    table.setdefault('/**', {})[name] = yaml.safe_load(text)
                except yaml.YAMLError as exc:
                    raise _Unsure(value) from exc
    law = None
    fqn = namespace.rstrip('/') + '/' + node
    for key, values in table.items():
        if 'law' in values and key_matches(key, fqn):
            law = values['law']
    return law


def _add_file(table: dict, path: str) -> None:
    try:
        data = read_yaml(path)
    except ParamsError as exc:
        raise _Unsure(path) from exc
    if not isinstance(data, dict):
        raise _Unsure(path)
    for key, value in data.items():
        key = str(key) if str(key).startswith('/') else '/' + str(key)
        if not isinstance(value, dict) or not isinstance(value.get('ros__parameters'), dict):
            raise _Unsure(path)
        table.setdefault(key, {}).update(value['ros__parameters'])


def law_refusal(argv: Sequence[str], node: str = 'controller') -> str:
    """Return the table's one-line reason when the law is certainly unknown, else ''.

    Parameters
    ----------
    argv : sequence of str
        The process arguments (``--ros-args`` sections are read, the rest ignored).
    node : str
        The node's name before remapping.

    Returns
    -------
    str
        ``law must be one of ...; got 'foo'`` (the parameter table's wording) when the
        law the arguments give the node is a string outside :data:`LAW_NAMES`; ``''``
        when it is valid, not a string (the node names the type), none is given (the
        default is valid) or the arguments are not read with certainty.
    """
    try:
        law = law_value(argv, node)
    except _Unsure:
        return ''
    return unknown_law(law)


def unknown_law(law) -> str:
    """Return the table's reason when ``law`` is a string outside :data:`LAW_NAMES`, or ''."""
    if not isinstance(law, str) or law in LAW_NAMES:
        return ''
    return f'law must be one of {", ".join(LAW_NAMES)}; got {law!r}'
