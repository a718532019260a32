"""Reference signal shapes and their spec strings."""

from p15035_autopilot.model.references import parse_reference, Reference
import pytest


def test_square_wave_as_in_the_papers_figures():
    r = parse_reference('square:10:20')
    assert [r(t) for t in (0.0, 9.8, 10.0, 19.8, 20.0)] == [10, 10, -10, -10, 10]


def test_other_shapes():
    assert parse_reference('step:3')(0.0) == 3.0
    d = parse_reference('doublet:2:1')
    assert [d(0.5), d(1.5), d(2.5)] == [2.0, -2.0, 0.0]
    assert parse_reference('sine:1:4')(1.0) == pytest.approx(1.0)
    assert parse_reference('none')(5.0) == 0.0
    assert Reference('step', 1.0, start_s=2.0)(1.0) == 0.0


@pytest.mark.parametrize('spec, message', [
    ('triangle:1:2', 'unknown reference shape'),
    ('square:a:2', 'must be numbers'),
    ('square:1:0', 'period_s > 0'),
    ('square:1:2:3', 'at most'),
])
def test_bad_specs_refused(spec, message):
    with pytest.raises(ValueError, match=message):
        parse_reference(spec)
