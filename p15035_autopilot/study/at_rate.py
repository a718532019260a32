"""A scenario or battery carried to another loop rate: the same conditions, another model.

``p15035 tune`` tunes on the draws of a scenario (or of a battery's training families),
whose ``steps`` count samples of its model's period. To tune at N Hz the conditions stay
the same in seconds and the design and plant model become the one identified at N Hz:
:func:`at_rate` replaces every ``model`` of the ``controller`` and ``plant`` sections (the
base's and each family's) and scales every ``steps`` by the ratio of the periods, so a
60 s run of 300 samples at 5 Hz is 3000 samples at 50 Hz. Every other key is in seconds,
degrees or per-sample noise already and stays (the plant's turbulence and disturbance
profiles are drawn in seconds; measurement noise is per sample of the attitude).
"""

from __future__ import annotations

import copy
from pathlib import Path

DEFAULT_STEPS = 300
"""A scenario's ``steps`` when it gives none (:mod:`p15035_autopilot.sim.scenarios`)."""


def at_rate(data: dict, model: str | Path) -> dict:
    """Return scenario or battery ``data`` flown on ``model`` at its rate (module notes).

    Parameters
    ----------
    data : dict
        A scenario (``steps``, ``controller``, ``plant``) or a battery (``base`` and
        ``families``) as read from its YAML.
    model : str or Path
        Model file (``p15035 identify``) at the target rate.

    Returns
    -------
    dict
        A new mapping; ``data`` is not changed. ValueError when a section names no
        model to replace (the source's period is that model's) or a run would be
        shorter than 2 samples.
    """
    from ..model.plant import get_model
    model = str(model)
    tau_s = get_model(model).tau_s
    out = copy.deepcopy(data)
    sections = [out['base']] + list(out.get('families', ())) if 'base' in out else [out]
    source = [s.get('controller', {}).get('model') for s in sections]
    source = [m for m in source if m is not None]
    if not source:
        raise ValueError('no controller model to carry to another rate')
    from_tau_s = get_model(source[0]).tau_s
    ratio = from_tau_s / tau_s
    for i, section in enumerate(sections):
        for key in ('controller', 'plant'):
            if isinstance(section.get(key), dict) and 'model' in section[key]:
                section[key]['model'] = model
        if i == 0:
            section.setdefault('steps', DEFAULT_STEPS)
        if 'steps' in section:
            steps = int(round(section['steps'] * ratio))
            if steps < 2:
                raise ValueError(f'steps {section["steps"]} at {1 / from_tau_s:g} Hz is '
                                 f'{steps} at {1 / tau_s:g} Hz (at least 2)')
            section['steps'] = steps
    if 'name' in out:
        out['name'] = f'{out["name"]}_{1 / tau_s:g}hz'
    return out
