"""Figures reproducing the paper's Fig. 3-7 (matplotlib, no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..control.autopilot import AutopilotConfig  # noqa: E402
from ..laws.dsmc import GaoReachingLaw  # noqa: E402
from ..model.references import parse_reference  # noqa: E402
from ..sim.simulation import DEFAULT_X0, simulate, SimulationResult  # noqa: E402

FIGURE_NAMES = ('fig3_dsmc_roll_yaw.png', 'fig4_dsmc_input_surface.png',
                'fig5_mrsmc_input.png', 'fig6_mrsmc_roll.png', 'fig7_mrsmc_yaw.png')


def _numbers(values) -> str:
    """``(10, 0, 0, 0)``: plain numbers, whatever numpy scalar type they come as."""
    return '(' + ', '.join(f'{float(v):g}' for v in np.real(np.asarray(values))) + ')'


def caption(result: SimulationResult, *, with_x0: bool = False) -> str:
    """Return the one-line caption of a figure: law, parameters, model, estimator (, x0)."""
    c = result.config
    if c.law == 'mrsmc':
        law = f'MR-SMC, phi_r={c.phi_r:g}, reference poles {_numbers(c.reference_poles)}'
    else:
        law = f'DSMC (Gao), q={c.q_per_s:g}, eps={c.eps:g}, tau={c.tau_s:g} s'
    x0 = f'; x0 = {_numbers(result.x[0])}' if with_x0 else ''
    return (f'{law}; sliding poles {_numbers(c.sliding_poles)}; {c.model} model (5); '
            f'estimator {c.estimator}{x0}')


def _save(fig, out: Path, name: str, caption: str) -> Path:
    fig.text(0.5, 0.005, caption, ha='center', va='bottom', fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    path = out / name
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_regulation(result: SimulationResult, out: Path) -> list[Path]:
    """Fig. 3 (roll and yaw) and Fig. 4 (input, sliding surface with Gao's band)."""
    c = result.config
    gao = GaoReachingLaw(c.q_per_s, c.eps, c.tau_s)
    cap = caption(result, with_x0=True)
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    a.plot(result.t, result.phi)
    a.set(title='Fig. 3 (left): roll stabilisation, DSMC', xlabel='time [s]',
          ylabel='roll phi [deg]')
    b.plot(result.t, result.psi, color='tab:orange')
    b.set(title='Fig. 3 (right): yaw stabilisation, DSMC', xlabel='time [s]',
          ylabel='yaw psi [deg]')
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
    paths = [_save(fig, out, FIGURE_NAMES[0], cap)]

    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    a.step(result.t, result.dD, where='post')
    a.set(title='Fig. 4 (left): control input', xlabel='time [s]',
          ylabel='elevon difference dD [deg]')
    b.plot(result.t, result.s, '.-', ms=3, label='s(k)')
    half = gao.band_theory / 2
    b.axhspan(-half, half, color='tab:green', alpha=0.15,
              label=f"Gao's band 2*eps*tau/(1-q*tau) = {gao.band_theory:.4f}")
    b.axhline(gao.band_invariant, color='k', ls=':', lw=0.8, label='|s| = eps*tau')
    b.axhline(-gao.band_invariant, color='k', ls=':', lw=0.8)
    b.set(title='Fig. 4 (right): sliding surface', xlabel='time [s]', ylabel='s(k)')
    inset = b.inset_axes([0.45, 0.35, 0.5, 0.35])
    tail = slice(result.steps - 40, result.steps)
    inset.plot(result.t[tail], result.s[tail], '.-', ms=3)
    inset.axhspan(-half, half, color='tab:green', alpha=0.15)
    inset.set_title('steady zigzag +-eps*tau/(2-q*tau)', fontsize=7)
    inset.tick_params(labelsize=6)
    b.legend(fontsize=7, loc='upper left')
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
    paths.append(_save(fig, out, FIGURE_NAMES[1], cap))
    return paths


def plot_tracking(result: SimulationResult, out: Path) -> list[Path]:
    """Fig. 5 (MR-SMC input), Fig. 6 (roll tracking), Fig. 7 (yaw tracking)."""
    cap = caption(result)
    paths = []
    fig, ax = plt.subplots(figsize=(7, 3.8))
    ax.step(result.t, result.dD, where='post')
    ax.set(title='Fig. 5: control input, model reference control', xlabel='time [s]',
           ylabel='elevon difference dD [deg]')
    ax.grid(True, alpha=0.3)
    paths.append(_save(fig, out, FIGURE_NAMES[2], cap))
    for name, title, y, yref, label in (
            (FIGURE_NAMES[3], 'Fig. 6: roll tracking, model reference control',
             result.phi, result.phi_ref, 'roll phi [deg]'),
            (FIGURE_NAMES[4], 'Fig. 7: yaw tracking, model reference control',
             result.psi, result.psi_ref, 'yaw psi [deg]')):
        fig, ax = plt.subplots(figsize=(7, 3.8))
        ax.plot(result.t, yref, color='tab:blue', lw=2.5, label='reference model')
        ax.plot(result.t, y, color='tab:green', lw=1.2, label='aircraft')
        ax.plot(result.t, result.roll_command, color='grey', lw=0.8, ls='--',
                label='roll command r')
        ax.set(title=title, xlabel='time [s]', ylabel=label)
        ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
        paths.append(_save(fig, out, name, cap))
    return paths


def paper_figures(out: str | Path, *, estimator: str = 'true') -> list[Path]:
    """Write the five figures into ``out`` and return their paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    dsmc = simulate(AutopilotConfig(law='dsmc', estimator=estimator), steps=200, x0=DEFAULT_X0)
    mrsmc = simulate(AutopilotConfig(law='mrsmc', estimator=estimator), steps=300,
                     reference=parse_reference('square:10:20'))
    return plot_regulation(dsmc, out) + plot_tracking(mrsmc, out)
