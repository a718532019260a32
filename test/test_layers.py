"""The folders are layers: every import, function-level ones included, points downwards.

The layer list below is the one place the order is written (docs/architecture.md explains
it). Each module's imports are read with ast (not by importing it), so an import inside a
function counts as much as one at the top. A module may import its own layer and those
below; a module-level cycle is refused even inside one layer.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

LAYERS = (
    ('p15035_autopilot.system',),     # signals, atomic files: the standard library only
    ('p15035_autopilot.model',),      # plant, surface, turbulence, references, angles
    ('p15035_autopilot.laws',),       # one module per law, the law protocol, affine rows
    ('p15035_autopilot.control',),    # estimators, mixer, failsafe, supervisor, autopilot
    ('p15035_autopilot.sim',),        # simulation, batch, scenarios, metrics
    ('p15035_autopilot.params',),     # parameter tables and parameter files
    ('p15035_autopilot.study',),      # Monte Carlo, tuning, figures, identify, design
    ('p15035_autopilot.flight',),     # JSBSim aircraft
    ('msg_adapters',),                # ROS and MAVLink types, units, frames
    ('p15035_autopilot.mavlink',),    # MAVLink links and the simulated vehicle
    ('p15035_autopilot.nodes',),      # rclpy nodes
    ('p15035_autopilot.runners',),    # processes that start nodes
    ('p15035_autopilot.cli',),        # argparse: the p15035 command and the executables
)
"""Layers from the bottom up; a module belongs to the first entry its name starts with."""


def layer_of(module: str) -> int | None:
    for index, prefixes in enumerate(LAYERS):
        if any(module == p or module.startswith(p + '.') for p in prefixes):
            return index
    return None


def modules() -> dict[str, Path]:
    found = {}
    for top in ('p15035_autopilot', 'msg_adapters'):
        for path in sorted((ROOT / top).rglob('*.py')):
            parts = list(path.relative_to(ROOT).with_suffix('').parts)
            if parts[-1] == '__init__':
                parts.pop()
            found['.'.join(parts)] = path
    return found


def imports_of(module: str, path: Path, known: dict[str, Path]) -> set[str]:
    """Project modules imported anywhere in ``path`` (absolute and relative forms)."""
    is_package = path.name == '__init__.py'
    package = module if is_package else module.rpartition('.')[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split('.')
                base = base[:len(base) - node.level + 1]
                stem = '.'.join(base + ([node.module] if node.module else []))
            else:
                stem = node.module
            # 'from pkg import mod' imports the module pkg.mod when there is one
            names = [f'{stem}.{a.name}' if f'{stem}.{a.name}' in known else stem
                     for a in node.names]
        else:
            continue
        for name in names:
            while name and name not in known:
                name = name.rpartition('.')[0]
            if name and name != module:
                found.add(name)
    return found


GRAPH = {m: imports_of(m, p, modules()) for m, p in modules().items()}


def test_every_module_has_a_layer():
    assert [m for m in GRAPH if layer_of(m) is None
            and m not in ('p15035_autopilot', 'msg_adapters')] == []


def test_the_walk_sees_function_level_and_relative_imports():
    # cli.main imports its subcommands by name at run time; cli.fly imports flight.fly.
    assert 'p15035_autopilot.flight.fly' in GRAPH['p15035_autopilot.cli.fly']
    assert 'p15035_autopilot.model.plant' in GRAPH['p15035_autopilot.laws.dsmc'] or \
        'p15035_autopilot.model.surface' in GRAPH['p15035_autopilot.laws.dsmc']


@pytest.mark.parametrize('module', sorted(GRAPH))
def test_nothing_imports_upward(module):
    mine = layer_of(module)
    if mine is None:
        return
    upward = sorted(m for m in GRAPH[module]
                    if layer_of(m) is not None and layer_of(m) > mine)
    assert upward == [], f'{module} (layer {LAYERS[mine][0]}) imports upward: {upward}'


def test_no_import_cycle():
    state: dict[str, int] = {}
    cycles = []

    def visit(node, stack):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(GRAPH.get(node, ())):
            if state.get(nxt) == 1:
                cycles.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, stack)
        stack.pop()
        state[node] = 2

    for module in sorted(GRAPH):
        if module not in state:
            visit(module, [])
    assert cycles == []


def test_argparse_lives_only_in_cli():
    users = sorted(m for m, p in modules().items()
                   if layer_of(m) != layer_of('p15035_autopilot.cli')
                   and any(isinstance(n, (ast.Import, ast.ImportFrom))
                           and 'argparse' in ([a.name for a in n.names]
                                              if isinstance(n, ast.Import) else [n.module])
                           for n in ast.walk(ast.parse(p.read_text()))))
    assert users == []
