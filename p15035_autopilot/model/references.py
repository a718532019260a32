"""Reference signals for roll (and heading) [deg], as functions of time [s].

Spec strings, as used on the command line: ``none``, ``step:AMP``, ``square:AMP:PERIOD``
(the paper's Fig. 6 shape: +AMP for the first half period, then -AMP), ``doublet:AMP:WIDTH``
(+AMP for WIDTH seconds, then -AMP for WIDTH, then 0), ``sine:AMP:PERIOD``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

SHAPES = ('none', 'step', 'square', 'doublet', 'sine')


@dataclass(frozen=True)
class Reference:
    """A reference signal.

    Parameters
    ----------
    shape : str
        One of :data:`SHAPES`.
    amplitude_deg : float
        Amplitude [deg].
    period_s : float
        Period of square and sine, width of each doublet half [s].
    start_s : float
        Time at which the signal starts [s]; zero before.
    """

    shape: str = 'none'
    amplitude_deg: float = 0.0
    period_s: float = 20.0
    start_s: float = 0.0

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ValueError(f'unknown reference shape {self.shape!r}; choose one of {SHAPES}')
        if not math.isfinite(self.amplitude_deg):
            raise ValueError('amplitude_deg must be finite')
        if not (math.isfinite(self.period_s) and self.period_s > 0):
            raise ValueError(f'period_s > 0 failed (period_s = {self.period_s})')

    def __call__(self, t_s: float) -> float:
        """Return the reference value [deg] at time t_s [s]."""
        t = t_s - self.start_s
        a, T = self.amplitude_deg, self.period_s
        if self.shape == 'none' or t < 0:
            return 0.0
        if self.shape == 'step':
            return a
        if self.shape == 'square':
            # floor of a tiny bit more than t/T guards 0.2*k/T rounding at the edges.
            return a if math.floor(2 * t / T + 1e-9) % 2 == 0 else -a
        if self.shape == 'doublet':
            return a if t < T else (-a if t < 2 * T else 0.0)
        return a * math.sin(2 * math.pi * t / T)


def parse_reference(spec: str) -> Reference:
    """Parse a reference from ``shape[:amplitude_deg[:period_s]]``; ValueError on a bad spec."""
    parts = spec.strip().split(':')
    shape = parts[0]
    if shape not in SHAPES:
        raise ValueError(f'unknown reference shape {shape!r}; choose one of {SHAPES}')
    try:
        numbers = [float(p) for p in parts[1:]]
    except ValueError:
        raise ValueError(f'reference {spec!r}: amplitude and period must be numbers') from None
    if len(numbers) > 2:
        raise ValueError(f'reference {spec!r}: at most shape:amplitude:period')
    amplitude = numbers[0] if numbers else (0.0 if shape == 'none' else 10.0)
    period = numbers[1] if len(numbers) > 1 else 20.0
    return Reference(shape, amplitude, period)
