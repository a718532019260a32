"""Parameter changes that used to freeze or silence a live controller (issue 18.1, 18.8).

A wall-clock controller (timer trigger, 5 Hz) fed by a probe's Imu at 20 Hz. Each
probe request must be answered within 1 s, nothing invalid accepted, and the commands
keep flowing: no gap between two commands longer than one sample plus an allowance
(:func:`gap_limit`), printed with the load. Then a seeded fuzz of ``P15035_PARAM_FUZZ``
(default 500) SetParameters requests over the live service. Domains 96-97.

The gap is measured on the commands' stamps: in timer mode the controller stamps each
command with its clock when the step ran, so the gap is the control path's own, not
the probe's delivery (also printed: the gap between receipts in the probe).
"""

from __future__ import annotations

import math
import os
import random
import time

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.slow]
rclpy = pytest.importorskip('rclpy', reason='rclpy (ros-rclpy) not installed')

from msg_adapters import ros as adapters  # noqa: E402, I100
from p15035_autopilot.control.autopilot import LateralAutopilot  # noqa: E402
from p15035_autopilot.params.tables import autopilot_config, CONTROLLER  # noqa: E402
from rcl_interfaces.srv import GetParameters, SetParameters  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Imu, JointState  # noqa: E402
from support.ros import NodeProcess, Probe  # noqa: E402

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
ANSWER_WITHIN_S = 1.0
TAU_S = 0.2
FUZZ_REQUESTS = int(os.environ.get('P15035_PARAM_FUZZ', '500'))
BASELINE_S = 4.0
"""Commands watched before any request: the gaps the machine alone makes."""
ONE_PARAMETER_S = 0.03
"""One parameter's own work [s] (rclpy's, the checks): parameter work lets a due step run
before each parameter and every STEP_CHECK_S while it waits for a build, so a step is
late by at most one of these (measured in-process: 10-30 ms at load 9-11)."""
SCHEDULING_S = 0.05
"""Scheduling allowance on an idle machine [s]: a 5 Hz timer on a 2-core machine wakes
within a few ms (measured at idle: the largest gap over a run 0.2 s + 5-15 ms)."""


def gap_limit(baseline_gap_s: float) -> float:
    """Largest gap between two commands allowed while parameters are being set [s].

    One sample (TAU_S), plus how late parameter work may make a step (ONE_PARAMETER_S,
    or the controller's STEP_CHECK_S while waiting for a build), plus what the OS alone
    delays a step at this load: the larger of SCHEDULING_S and the excess over a sample
    of the largest gap seen with no request at all (BASELINE_S before the requests, on
    the same processes).
    """
    from p15035_autopilot.nodes.controller import STEP_CHECK_S
    return (TAU_S + max(ONE_PARAMETER_S, STEP_CHECK_S)
            + max(SCHEDULING_S, baseline_gap_s - TAU_S))


class Live:
    """Probe: Imu at 20 Hz, the controller's commands with receipt times, parameter calls."""

    def __init__(self, cleanup, domain_id: int):
        self.probe = Probe(domain_id)
        cleanup.append(self.probe)
        node = self.probe.node
        self.imu = node.create_publisher(Imu, 'imu', RELIABLE)
        self.commands: list[tuple[float, int]] = []  # (received [s], stamp [ns])
        node.create_subscription(JointState, 'elevons', lambda m: self.commands.append(
            (time.monotonic(), adapters.stamp_to_ns(m.header.stamp))), RELIABLE)
        node.create_timer(0.05, lambda: self.imu.publish(adapters.attitude_to_imu(
            2.0, 0.0, node.get_clock().now().nanoseconds)))
        self.ctl = NodeProcess('controller', domain_id, {'trigger': 'timer'})
        cleanup.append(self.ctl)
        self.set_client = node.create_client(SetParameters, '/controller/set_parameters')
        self.get_client = node.create_client(GetParameters, '/controller/get_parameters')
        assert self.set_client.wait_for_service(timeout_sec=30.0)
        self.probe.wait_until(lambda: len(self.commands) > 10, 20, 'commands')
        t0 = time.monotonic()
        self.probe.spin_for(BASELINE_S)
        self.baseline = self.largest_gap(t0)
        self.limit = gap_limit(self.baseline[0])

    def request(self, params: list) -> tuple[list, float]:
        """Send one SetParameters request; (results, seconds to the answer)."""
        request = SetParameters.Request(parameters=params)
        t0 = time.monotonic()
        future = self.set_client.call_async(request)
        self.probe.wait_until(future.done, 10, 'set_parameters answer')
        return future.result().results, time.monotonic() - t0

    def values(self) -> dict:
        names = sorted(CONTROLLER)
        future = self.get_client.call_async(GetParameters.Request(names=names))
        self.probe.wait_until(future.done, 10, 'get_parameters answer')
        return {n: Parameter.from_parameter_msg(
            type('P', (), {'name': n, 'value': v})()).value
            for n, v in zip(names, future.result().values)}

    def largest_gap(self, since: float) -> tuple[float, float]:
        """Largest gap [s] between two commands received since ``since``: (stamps, receipts)."""
        got = [c for c in self.commands if c[0] >= since]
        stamps = [c[1] * 1e-9 for c in got]
        received = [c[0] for c in got]
        return tuple(max((b - a for a, b in zip(t, t[1:])), default=math.inf)
                     for t in (stamps, received))

    def steps_per_sample(self, since: float) -> float:
        """Commands per sample period since ``since`` (1 when no period is stepped twice)."""
        stamps = [c[1] * 1e-9 for c in self.commands if c[0] >= since]
        return (len(stamps) - 1) / ((stamps[-1] - stamps[0]) / TAU_S)

    def report(self, gap: tuple[float, float]) -> str:
        return (f'largest command gap {gap[0]:.3f} s (stamps; receipts {gap[1]:.3f} s), '
                f'limit {self.limit:.3f} s = one sample {TAU_S:g} s + one parameter + '
                f'scheduling (baseline with no request {self.baseline[0]:.3f} s), '
                f'load {os.getloadavg()[0]:.1f}')


def _msg(name, value):
    return Parameter(name, value=value).to_parameter_msg()


def test_the_requests_that_froze_the_controller(cleanup, tmp_path):
    live = Live(cleanup, 96)
    t_start = time.monotonic()
    results, took = live.request([_msg('use_sim_time', True)])
    assert not results[0].successful and 'read only after start-up' in results[0].reason
    assert took < ANSWER_WITHIN_S

    big = tmp_path / 'big.yaml'
    n = 300
    big.write_text('format: p15035-lateral-model/1\ntau_s: 0.2\nA: ' + str(
        [[0.5 if i == j else 0.0 for j in range(n)] for i in range(n)]) + '\nb: '
        + str([[1.0]] * n) + '\nC: ' + str([[1.0] * n] * 2) + '\n')
    results, took = live.request([_msg('model', str(big))])
    assert not results[0].successful, results[0].reason
    assert took < ANSWER_WITHIN_S, took

    results, took = live.request([_msg('model', '')])
    assert not results[0].successful and results[0].reason
    assert took < ANSWER_WITHIN_S, took

    # 200 valid parameters in one request: every one answered, the whole within 1 s.
    many = [_msg('q_per_s', 1.0 + 0.001 * i) for i in range(100)] + [
        _msg('hold_s', 1.0 + 0.001 * i) for i in range(100)]
    results, took = live.request(many)
    assert len(results) == 200 and took < ANSWER_WITHIN_S, took
    refused = [r.reason for r in results if not r.successful]
    assert all(r.startswith(('busy:', 'designing:')) for r in refused), refused[:3]
    live.probe.spin_for(1.0)
    gap = live.largest_gap(t_start)
    print(f'\nfour requests: {live.report(gap)}; 200-parameter request answered in '
          f'{took:.3f} s, {len(refused)} refused as busy')
    assert gap[0] <= live.limit, live.report(gap)
    # A step run inside parameter work replaces its period's timer step, never adds one.
    assert live.steps_per_sample(t_start) <= 1.05, live.steps_per_sample(t_start)
    assert live.ctl.alive() and live.ctl.sigint() == 0


def _draw(rng: random.Random, name: str):
    p = CONTROLLER[name]
    bad = rng.random() < 0.3
    if p.kind == 'bool':
        return rng.random() < 0.5 if not bad else rng.choice([0, 1.5, 'yes'])
    if p.kind == 'str':
        if getattr(p, 'choices', None) and not bad:
            return rng.choice(list(p.choices))
        return rng.choice(['', 'nonsense', '/nope.yaml', 'printed', 'factored', 'x' * 300])
    if p.kind == 'int':
        return rng.choice([0, 1, -1, 2 ** 40, 7]) if bad else rng.randint(0, 5)
    if p.kind == 'float[]':
        length = len(p.default) if p.default else 3
        if bad:
            return rng.choice([[math.nan] * length, [3.0] * length, [0.5] * (length + 1), []])
        return [round(rng.uniform(-0.9, 0.9), 3) for _ in range(length)]
    if p.kind == 'float':
        lo, hi = p.bounds if p.bounds else (-10.0, 10.0)
        if bad:
            return rng.choice([math.nan, math.inf, -math.inf, lo - 1.0, hi + 1.0, -1e308])
        return rng.uniform(lo, hi)
    return p.default


def test_parameter_fuzz_over_the_live_service(cleanup):
    """FUZZ_REQUESTS requests of 1-3 parameters: answered < 1 s, state always valid."""
    live = Live(cleanup, 97)
    rng = random.Random(15035)
    names = [n for n, p in CONTROLLER.items() if not p.read_only]
    slowest, accepted, busy, t_start = 0.0, 0, 0, time.monotonic()
    for i in range(FUZZ_REQUESTS):
        params = [(n, _draw(rng, n)) for n in rng.sample(names, rng.randint(1, 3))]
        try:
            msgs = [_msg(n, v) for n, v in params]
        except (TypeError, ValueError):
            continue  # a value rclpy itself cannot carry
        results, took = live.request(msgs)
        slowest = max(slowest, took)
        assert took < ANSWER_WITHIN_S, (i, params, took)
        assert len(results) == len(msgs)
        accepted += sum(r.successful for r in results)
        assert all(r.successful or r.reason for r in results), (i, params)
        if any(r.reason.startswith(('busy:', 'designing:')) for r in results):
            busy += 1
            live.probe.spin_for(0.3)  # as a client would: send again later
        if i % 50 == 49:
            LateralAutopilot(autopilot_config(live.values()))  # what it flies is valid
    LateralAutopilot(autopilot_config(live.values()))
    gap = live.largest_gap(t_start)
    print(f'\nfuzz: {FUZZ_REQUESTS} requests, {accepted} parameters accepted, {busy} '
          f'requests answered busy or designing, slowest answer {slowest:.3f} s; '
          + live.report(gap))
    assert FUZZ_REQUESTS < 500 or accepted > 50
    assert gap[0] <= live.limit, live.report(gap)
    assert live.steps_per_sample(t_start) <= 1.05, live.steps_per_sample(t_start)
    assert live.ctl.alive() and live.ctl.sigint() == 0
