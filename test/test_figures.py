"""Figure captions (p15035_autopilot.study.figures): plain numbers, the run's own values."""

from p15035_autopilot.control.autopilot import AutopilotConfig
from p15035_autopilot.model.references import parse_reference
from p15035_autopilot.sim.simulation import DEFAULT_X0, simulate
from p15035_autopilot.study.figures import caption


def test_regulation_caption_prints_plain_floats():
    result = simulate(AutopilotConfig(law='dsmc', estimator='true'), steps=5, x0=DEFAULT_X0)
    text = caption(result, with_x0=True)
    assert 'np.' not in text and 'float64' not in text
    assert text.endswith('; x0 = (10, 0, 0, 0)')
    assert 'q=0.4, eps=0.3, tau=0.2 s' in text
    assert 'sliding poles (0.5, 0.5, 0.5)' in text
    assert 'x0' not in caption(result)


def test_tracking_caption_names_the_reference_poles():
    result = simulate(AutopilotConfig(law='mrsmc', estimator='true'), steps=5,
                      reference=parse_reference('square:10:20'))
    text = caption(result)
    assert 'MR-SMC, phi_r=0.5, reference poles (0.9044, 0.6, 0.6, 0.6)' in text
    assert 'np.' not in text
