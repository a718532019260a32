"""Test the parameter tables (p15035_autopilot.params.tables) and what is made from them."""

import array
import math
from pathlib import Path
import sys

import numpy as np
from p15035_autopilot.cli import common as cli_common, main as cli
from p15035_autopilot.control.autopilot import (AutopilotConfig, LateralAutopilot, LAWS,
                                                parameter_declarations)
from p15035_autopilot.params import tables as P
from p15035_autopilot.sim.simulation import PlantOptions
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'tools'))
import parameter_table  # noqa: E402, I100 (tools/ is not a package)

UNIT_SUFFIXES = {'deg': '_deg', 's': '_s', '1/s': '_per_s', 'Hz': '_hz', 'rad': '_rad',
                 'deg^2': '_deg2', 'us': '_us', 'deg/s': '_deg_s', 's^2': '_s2'}
RATIOS = {('heading_gain', 'deg/deg'), ('baud', 'bit/s')}
"""Names whose unit is a ratio of like units or is the name itself."""


@pytest.mark.parametrize('node', list(P.TABLES))
def test_config_yaml_holds_exactly_the_table_defaults(node):
    yaml_values = P.load_parameters(ROOT / 'config' / f'{node}.yaml', node)
    table = P.defaults(node)
    assert list(yaml_values) == list(table), 'same names, in the same order'
    for name, value in table.items():
        assert yaml_values[name] == value, name
        assert type(yaml_values[name]) is type(value), (name, yaml_values[name])


def test_closed_loop_yaml_only_sets_known_parameters_to_allowed_values():
    for node in ('controller', 'plant_sim', 'reference'):
        P.check_values(node, P.load_parameters(ROOT / 'config' / 'closed_loop.yaml', node))


def test_docs_parameter_tables_and_controller_yaml_are_current():
    text = (ROOT / 'docs' / 'parameters.md').read_text()
    assert parameter_table.DOC == ROOT / 'docs' / 'parameters.md'
    assert (ROOT / 'config' / 'controller.yaml').read_text() == P.defaults_yaml('controller')
    assert parameter_table.render(text) == text, 'run .venv/bin/python tools/parameter_table.py'
    for node in P.TABLES:
        assert P.markdown(node) in text
    assert parameter_table.main(['--check']) == 0


def test_parameter_table_tool_refuses_a_file_without_markers(tmp_path, capsys):
    doc = tmp_path / 'parameters.md'
    doc.write_text('# no markers\n')
    with pytest.raises(ValueError, match='parameter-table:begin'):
        parameter_table.render(doc.read_text())
    with pytest.raises(SystemExit) as exit_:
        parameter_table.main(['--check', '--file', str(doc)])
    assert exit_.value.code != 0
    assert 'parameter-table:begin' in capsys.readouterr().err
    doc.write_text(f'x\n{parameter_table.BEGIN}\nold\n{parameter_table.END}\ny\n')
    assert parameter_table.main(['--check', '--file', str(doc)]) == 1
    assert parameter_table.main(['--file', str(doc)]) == 0
    assert parameter_table.main(['--check', '--file', str(doc)]) == 0
    assert doc.read_text().startswith('x\n') and doc.read_text().endswith('\ny\n')
    assert [f.name for f in tmp_path.iterdir()] == ['parameters.md'], 'no temporary left'


def test_every_autopilot_config_parameter_is_set_by_exactly_one_controller_parameter():
    sets = [p.field for p in P.CONTROLLER.values() if p.sets.startswith('AutopilotConfig.')]
    assert sorted(sets) == sorted(parameter_declarations())
    ctl = P.defaults('controller')
    config = P.autopilot_config(ctl)
    # The node's defaults are the core's, except a finite deflection limit on an aircraft
    # and the law: the battery study's recommendation (docs/study.md, "Battery").
    assert config == AutopilotConfig.of(law='dsmc-kf', elevon_limit_deg=25.0)
    LateralAutopilot(config)
    scenario = dict(ctl, **P.load_parameters(ROOT / 'config' / 'closed_loop.yaml',
                                             'controller'))
    scenario.pop('use_sim_time')
    assert P.autopilot_config(scenario).law == 'mrsmc'
    with pytest.raises(ValueError, match='1 - q'):
        LateralAutopilot(P.autopilot_config(dict(ctl, q_per_s=10.0)))
    with pytest.raises(ValueError, match='elevon_limit_deg must be finite'):
        P.autopilot_config(dict(ctl, elevon_limit_deg=math.inf))


def test_law_and_estimator_choices_list_every_law_the_core_has():
    assert P.CONTROLLER['law'].choices == tuple(LAWS)
    assert set(P.CONTROLLER['law'].choices) >= {'dsmc', 'mrsmc', 'dsmc-de', 'pid', 'lqr'}
    assert 'one of dsmc, mrsmc, dsmc-de, pid, lqr' in P.CONTROLLER['law'].constraints()
    assert 'true' not in P.CONTROLLER['estimator'].choices  # offline only


@pytest.mark.parametrize('node', list(P.TABLES))
def test_every_parameter_with_a_unit_carries_it_in_its_name(node):
    for p in P.table(node).values():
        assert p.description and p.kind in P.TYPES
        if p.unit and (p.name, p.unit) not in RATIOS:
            assert p.name.endswith(UNIT_SUFFIXES[p.unit]), (p.name, p.unit)


@pytest.mark.parametrize('name, value, message', [
    ('law', 'nope', 'law must be one of dsmc, mrsmc, dsmc-de, pid, lqr'),
    ('q_per_s', math.nan, 'q_per_s must be finite'),
    ('q_per_s', 'fast', 'q_per_s must be of type float'),
    ('q_per_s', 0.0, '0 < q_per_s failed'),
    ('sliding_poles', [0.5, 0.5], 'sliding_poles needs 3 values, got 2'),
    ('sliding_poles', [0.5, math.inf, 0.5], 'sliding_poles must be finite'),
    ('sliding_poles', 'abc', 'sliding_poles must be of type float'),
    ('heading_loop', 1, 'heading_loop must be of type bool'),
    ('', 1.0, 'empty parameter name'),
    ('no_such_param', 1.0, "unknown parameter 'no_such_param' of controller"),
])
def test_bad_values_and_names_are_refused_naming_the_condition(name, value, message):
    with pytest.raises(ValueError, match=message.replace('(', r'\(').replace('.', r'\.')):
        P.check_values('controller', {name: value})
    with pytest.raises(ValueError):
        P.autopilot_config({name: value})


def test_values_as_rclpy_and_the_core_hand_them_are_accepted():
    P.check_values('controller', {'sliding_poles': array.array('d', [0.4, 0.5, 0.6]),
                                  'reference_poles': (0.9, 0.6, 0.6, 0.6), 'q_per_s': 1,
                                  'use_sim_time': True})
    config = P.autopilot_config({'sliding_poles': array.array('d', [0.4, 0.5, 0.6]),
                                 'q_per_s': 1})
    assert config.sliding_poles == (0.4, 0.5, 0.6) and type(config.q_per_s) is float
    with pytest.raises(ValueError, match='unknown node'):
        P.defaults('autopilot')


def test_plant_options_and_initial_state_come_from_plant_parameters():
    values = dict(P.defaults('plant_sim'), gain_scale=1.2, noise_deg=0.1, seed=7,
                  x0=[1.0, 0.0, 0.0, 0.0])
    assert P.plant_options(values) == PlantOptions(gain_scale=1.2, noise_deg=0.1, seed=7)
    assert P.plant_options(P.defaults('plant_sim')) == PlantOptions()
    assert P.initial_state(values) == (1.0, 0.0, 0.0, 0.0)
    assert P.initial_state(P.defaults('plant_sim')) is None
    with pytest.raises(ValueError, match='pole_scale'):
        P.plant_options({'pole_scale': 2.0})


def test_heading_loop_and_reference_come_from_node_parameters():
    loop = P.heading_loop({'heading_gain': 2.0, 'heading_bank_limit_deg': 15.0})
    assert (loop.gain, loop.bank_limit_deg, loop.tau_s) == (2.0, 15.0, 0.2)
    ref = P.reference_signal({'shape': 'sine', 'amplitude_deg': 5.0})
    assert (ref.shape, ref.amplitude_deg, ref.period_s) == ('sine', 5.0, 20.0)
    assert ref(5.0) == pytest.approx(5.0)


def test_output_parameters_are_the_bridge_table_output_entries():
    out = P.output_parameters({'output_mode': 'servo', 'connection_url': 'ignored'})
    assert out['output_mode'] == 'servo' and 'connection_url' not in out
    assert all(P.MAVLINK_BRIDGE[n].sets == P.OUTPUT for n in out)
    with pytest.raises(ValueError, match='output_mode must be one of'):
        P.output_parameters({'output_mode': 'pwm'})


def test_cli_defaults_are_the_table_defaults():
    args = cli.build_parser().parse_args(['simulate'])
    c = P.CONTROLLER
    assert (args.law, args.estimator, args.model) == (
        c['law'].default, c['estimator'].default, c['model'].default)
    # Parameter flags are None unless given (a model file's design fills them, else the
    # declarations): one flag per declared parameter, named after it.
    for name in parameter_declarations():
        if name not in ('law', 'model', 'estimator', 'tau_s'):
            assert getattr(args, name) is None, name
    assert cli_common.flag('q_per_s') == '--q-per-s'
    config = cli_common.config_from_args(args)
    for name, value in config.gains.values().items():        # the default law's own
        default = c[name].default
        assert value == (tuple(default) if isinstance(default, list) else default), name
    assert config.sliding_poles == tuple(c['sliding_poles'].default)
    assert (args.disturbance, args.noise, args.seed, args.gain_scale, args.pole_scale) == (
        0.0, 0.0, 0, 1.0, 1.0)
    # Offline runs have no deflection limit unless asked; otherwise the node's design.
    assert cli_common.config_from_args(args).elevon_limit_deg == math.inf
    assert cli_common.config_from_args(args) == P.autopilot_config(
        P.defaults('controller')).with_changes(elevon_limit_deg=math.inf)


def test_ros_descriptors_carry_type_unit_range_choices_and_read_only():
    pytest.importorskip('rcl_interfaces', reason='ROS 2 interfaces (rcl_interfaces) missing')
    from p15035_autopilot.nodes.params import descriptors, ROS_TYPES
    from rcl_interfaces.msg import ParameterType
    for node, table in P.TABLES.items():
        ds = descriptors(node)
        assert list(ds) == list(table)
        for name, p in table.items():
            d = ds[name]
            assert d.name == name and d.type == ROS_TYPES[p.kind] and d.read_only == p.read_only
            assert d.additional_constraints == p.constraints()
            if p.unit:
                assert d.description.endswith(f'[{p.unit}]')
            if p.bounds is not None and p.kind == 'int':
                r = d.integer_range[0]
                assert (r.from_value, r.to_value) == p.bounds
            elif p.bounds is not None:
                r = d.floating_point_range[0]
                assert (r.from_value, r.to_value) == pytest.approx(p.bounds)
    law = descriptors('controller')['law']
    assert law.type == ParameterType.PARAMETER_STRING
    assert law.additional_constraints == ('one of dsmc, mrsmc, dsmc-de, pid, lqr, dsmc-kf, '
                                          'dsmc-hold, dsmc-sta, mrsmc-kf, dsmc-akf')
    assert descriptors('controller')['tau_s'].read_only
    assert np.isclose(descriptors('plant_sim')['yaw_origin_rad'].floating_point_range[0]
                      .to_value, 2 * math.pi)


def test_the_on_set_validator_refuses_with_the_reason_and_applies_nothing():
    pytest.importorskip('rcl_interfaces', reason='ROS 2 interfaces (rcl_interfaces) missing')
    rclpy_parameter = pytest.importorskip('rclpy.parameter', reason='rclpy missing')
    from p15035_autopilot.nodes.params import on_set_validator
    Parameter = rclpy_parameter.Parameter
    current = P.defaults('controller')
    built, logged = [], []

    def candidate(values):
        built.append(values)
        LateralAutopilot(P.autopilot_config(values))

    check = on_set_validator('controller', lambda: current, candidate, logged.append)
    ok = check([Parameter('q_per_s', value=1.0)])
    assert ok.successful and built[-1]['q_per_s'] == 1.0
    assert current['q_per_s'] == 0.4  # validation built a candidate, applied nothing
    for params, reason in (([Parameter('q_per_s', value=10.0)], '1 - q'),
                           ([Parameter('law', value='fuzzy')], 'law must be one of'),
                           ([Parameter('no_such', value=1.0)], "unknown parameter 'no_such'")):
        result = check(params)
        assert not result.successful and reason in result.reason
        assert reason in logged[-1]
