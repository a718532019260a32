"""inline_float_ops: the inlined control/advance give the floats FLOAT_OPS gives, bit for bit."""

import math
import struct
import traceback

import numpy as np
from p15035_autopilot.control.autopilot import AutopilotConfig, LateralAutopilot, LAWS
from p15035_autopilot.laws.inline import inline_float_ops
from p15035_autopilot.laws.law import FLOAT_OPS
import pytest

SPECIAL = (0.0, -0.0, 1.0, -1.0, 2.5, -2.5, 1e-13, -1e-13, 3.0, -3.0, math.inf, -math.inf,
           math.nan)


def bits(v) -> bytes:
    """Float identity: NaN equals NaN, -0.0 differs from 0.0."""
    return struct.pack('<d', float(v))


def same(a, b) -> bool:
    if isinstance(a, tuple) or isinstance(b, tuple):
        return (isinstance(a, tuple) and isinstance(b, tuple) and len(a) == len(b)
                and all(same(x, y) for x, y in zip(a, b)))
    if a is None or b is None:
        return a is b
    return bits(a) == bits(b)


def every_helper(a, b, c, ops):
    s = ops.sign(a - b)
    k = ops.clip(a * 2.0, -abs(c), c + 1.0)
    w = ops.where(a > b, ops.abs(b), ops.clip(c, b, a))
    return s, k, w, ops.sign(ops.clip(b, -1.0, 1.0))


def test_every_helper_equals_float_ops_on_special_values():
    inlined = inline_float_ops(every_helper)
    assert inlined is not every_helper
    for a in SPECIAL:
        for b in SPECIAL:
            for c in SPECIAL:
                assert same(inlined(a, b, c, FLOAT_OPS), every_helper(a, b, c, FLOAT_OPS)), \
                    (a, b, c)


def _draw(rng, count: int) -> tuple:
    # Mostly moderate values, some around saturation thresholds, some exact zeros.
    v = rng.normal(0.0, 5.0, count) * rng.choice([1e-14, 1.0, 1.0, 30.0], count)
    v[rng.random(count) < 0.1] = 0.0
    return tuple(v.tolist())


@pytest.mark.parametrize('law_name', sorted(LAWS))
def test_every_law_inlined_equals_reference(law_name):
    law = LateralAutopilot(AutopilotConfig(law=law_name)).law
    control = inline_float_ops(type(law).control).__get__(law)
    advance = inline_float_ops(type(law).advance).__get__(law)
    rng = np.random.default_rng(15035)
    width = len(law.rows.matrix)
    size = len(law.memory_names)
    for _ in range(2000):
        lin, memory = _draw(rng, width), _draw(rng, size)
        if 'started' in law.memory_names:      # a flag: 0 or 1
            i = law.memory_names.index('started')
            memory = memory[:i] + (float(rng.integers(2)),) + memory[i + 1:]
        r = float(rng.normal(0.0, 20.0))
        want = law.control(lin, memory, r, FLOAT_OPS)
        got = control(lin, memory, r, FLOAT_OPS)
        assert same(got, want)
        demanded = want[0]
        applied = demanded if rng.random() < 0.5 else float(np.clip(demanded, -5.0, 5.0))
        assert same(advance(lin, memory, want[1], demanded, applied, FLOAT_OPS),
                    law.advance(lin, memory, want[1], demanded, applied, FLOAT_OPS))


def test_what_cannot_be_rewritten_is_returned_unchanged():
    offset = 1.0

    def closure(v, ops):
        return ops.sign(v) + offset

    def no_ops(v, ops):
        return v

    def keywords(v, ops):
        return ops.clip(v, lo=-1.0, hi=1.0)

    assert inline_float_ops(closure) is closure
    assert inline_float_ops(no_ops) is no_ops
    assert inline_float_ops(len) is len
    inlined = inline_float_ops(keywords)   # keyword calls stay calls through ops
    assert inlined(5.0, FLOAT_OPS.__class__(clip=lambda v, lo, hi: min(max(v, lo), hi))) == 1.0


def divide(v, ops):
    return ops.sign(v) / v


def test_tracebacks_point_at_the_original_lines():
    inlined = inline_float_ops(divide)
    assert inlined is not divide
    with pytest.raises(ZeroDivisionError) as info:
        inlined(0.0, FLOAT_OPS)
    frame = traceback.extract_tb(info.tb)[-1]
    assert frame.filename == __file__
    assert frame.lineno == divide.__code__.co_firstlineno + 1
