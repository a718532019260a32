"""Excitation on dD for identification flights: PRBS and 3-2-1-1.

Both are sequences of +-amplitude (or 0) at the controller's samples, added to the
law's dD before the mixer; the logged dD is the sum the surfaces receive.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

KINDS = ('none', 'prbs', '3211')


@dataclass(frozen=True)
class Excitation:
    """Excitation signal on dD.

    Parameters
    ----------
    kind : str
        ``none``, ``prbs`` (maximum-length binary sequence, 2^nbits - 1 bits, each held
        ``hold_steps`` samples, starting at a seeded point of the sequence) or ``3211``
        (+a for 3 units, -a for 2, +a, -a for 1 unit each, then rest to the end of the
        ``period_s``, repeated; unit = ``hold_steps`` samples).
    amplitude_deg : float
        Amplitude on dD [deg].
    seed : int
        PRBS phase seed.
    hold_steps : int
        Samples per bit (prbs) or per unit (3211).
    nbits : int
        PRBS register length.
    period_s : float
        3-2-1-1 repetition period [s].
    """

    kind: str = 'none'
    amplitude_deg: float = 3.0
    seed: int = 0
    hold_steps: int = 1
    nbits: int = 9
    period_s: float = 10.0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f'unknown excitation {self.kind!r}; choose one of {KINDS}')
        if not np.isfinite(self.amplitude_deg) or self.amplitude_deg < 0:
            raise ValueError(f'amplitude_deg >= 0 failed (amplitude_deg = {self.amplitude_deg})')
        if self.hold_steps < 1 or not 2 <= self.nbits <= 16:
            raise ValueError('hold_steps >= 1 and 2 <= nbits <= 16 required')

    def sequence(self, steps: int, tau_s: float) -> np.ndarray:
        """Return the excitation [deg] at samples 0..steps-1."""
        a = self.amplitude_deg
        if self.kind == 'none' or a == 0:
            return np.zeros(steps)
        if self.kind == 'prbs':
            import scipy.signal     # here: the p15035 parser imports this module
            bits, _ = scipy.signal.max_len_seq(self.nbits)
            start = int(np.random.default_rng(self.seed).integers(bits.size))
            n_bits = -(-steps // self.hold_steps)
            idx = (start + np.arange(n_bits)) % bits.size
            seq = np.repeat(a * (2.0 * bits[idx] - 1.0), self.hold_steps)
            return seq[:steps]
        unit = self.hold_steps
        pattern = np.repeat([1.0, -1.0, 1.0, -1.0], [3 * unit, 2 * unit, unit, unit]) * a
        period = max(int(round(self.period_s / tau_s)), pattern.size)
        one = np.zeros(period)
        one[:pattern.size] = pattern
        return np.resize(one, steps)


def parse_excitation(spec: str, seed: int = 0, tau_s: float = 0.2) -> Excitation:
    """Parse ``kind[:amplitude_deg[:hold_steps]]`` (ValueError on a bad spec).

    Without ``hold_steps`` a bit (or 3-2-1-1 unit) lasts 0.2 s, the paper's sample
    period, at any ``tau_s``: round(0.2 s / tau_s) samples (1 at 5 Hz), so the
    excitation has the same spectrum at every loop rate.
    """
    parts = spec.split(':')
    try:
        nums = [float(p) for p in parts[1:]]
    except ValueError:
        raise ValueError(f'excitation {spec!r}: amplitude and hold must be numbers') from None
    if len(nums) > 2:
        raise ValueError(f'excitation {spec!r}: at most kind:amplitude_deg:hold_steps')
    amp = nums[0] if nums else 3.0
    hold = nums[1] if len(nums) > 1 else max(1, int(round(0.2 / tau_s)))
    if hold != int(hold):
        raise ValueError(f'excitation {spec!r}: hold_steps must be an integer')
    return Excitation(parts[0], amp, seed, int(hold))
