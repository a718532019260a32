"""Every law parameter name is written once: in its declaration.

The package's source (not the tests, not the generated docs and config files) holds no
string literal equal to a law parameter's name: everything that needs the names reads
them from the declarations (:mod:`p15035_autopilot.model.declare`).
"""

import ast
from pathlib import Path

from p15035_autopilot.control.autopilot import law_declarations, LAWS, SHARED
from p15035_autopilot.model.declare import declarations
import pytest

PACKAGE = Path(__file__).resolve().parents[1] / 'p15035_autopilot'


def test_no_law_parameter_name_is_a_string_literal_outside_its_declaration():
    names = set(law_declarations()) - set(SHARED)
    assert {'q_per_s', 'pid_kp_s', 'hold_gain', 'lqr_q_state', 'sliding_poles'} <= names
    found = []
    for path in sorted(PACKAGE.rglob('*.py')):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Constant) and node.value in names:
                found.append(f'{path.relative_to(PACKAGE.parent)}:{node.lineno} {node.value}')
    assert found == []


def test_each_name_is_declared_by_one_dataclass_field():
    """A name two laws share is one field of one dataclass (inherited), never two."""
    owners: dict = {}
    for cls in LAWS.values():
        for d in declarations(cls.Params):
            field_owner = next(k for k in cls.Params.__mro__
                               if d.name in getattr(k, '__annotations__', {}))
            owners.setdefault(d.name, set()).add(field_owner)
    assert {n: o for n, o in owners.items() if len(o) > 1} == {}


def test_a_node_group_declared_in_its_own_module_becomes_table_entries():
    """The hook for the supervisor's limits: a Declared dataclass -> checked node entries."""
    from dataclasses import dataclass

    from p15035_autopilot.model.declare import Declared, param
    from p15035_autopilot.params import tables as P

    @dataclass(frozen=True)
    class Limits(Declared):
        bank_deg: float = param(45.0, unit='deg', low=0.0, high=90.0, low_open=True,
                                why='largest bank accepted')

    (entry,) = P.declared_parameters(Limits, 'Limits', read_only=True)
    assert (entry.name, entry.sets, entry.read_only, entry.default) == (
        'bank_deg', 'Limits.bank_deg', True, 45.0)
    assert entry.constraints() == '0 < bank_deg <= 90'
    P.check(entry, 90.0)
    for bad in (0.0, 90.5):
        with pytest.raises(ValueError, match='0 < bank_deg <= 90 failed'):
            P.check(entry, bad)
