"""(a) One controller step (estimator + law + mixer, LateralAutopilot.step) in microseconds.

    .venv/bin/python bench/step_latency.py [--samples N]

Times each call with time.perf_counter_ns over N calls per law (after a warm-up), on a
realistic input stream (a closed loop on the nominal plant with noise), and reports the
median and the 99th percentile. Target: median <= 5 us.
"""

from __future__ import annotations

import argparse
import gc
import time

import numpy as np

from common import update_results, verdict
from p15035_autopilot.autopilot import LAWS, AutopilotConfig, LateralAutopilot
from p15035_autopilot.references import Reference
from p15035_autopilot.simulation import PlantOptions

TARGET_US = 5.0


def measure(law: str, samples: int) -> np.ndarray:
    ap = LateralAutopilot(AutopilotConfig(law=law, elevon_limit_deg=20.0))
    sim = PlantOptions(noise_deg=0.1, seed=1).build(None, 0.2)
    ref = Reference('square', 10.0, 20.0)
    ys = []
    for k in range(samples):                         # a realistic input stream
        y = sim.measure()
        ys.append(y)
        sim.advance(ap.step(y, ref(0.2 * k)).command.dD_deg)
    ap.reset()
    refs = [ref(0.2 * k) for k in range(samples)]
    times = np.empty(samples)
    step, clock = ap.step, time.perf_counter_ns
    gc.disable()
    try:
        for k in range(samples):
            y, r = ys[k], refs[k]
            t0 = clock()
            step(y, r)
            times[k] = clock() - t0
    finally:
        gc.enable()
    return times / 1000.0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--samples', type=int, default=20000)
    args = p.parse_args()
    rows = []
    for law in sorted(LAWS):
        us = measure(law, args.samples)
        med, p99 = np.median(us), np.percentile(us, 99)
        rows.append((law, med, p99))
        print(f'{law:8s} median {med:6.2f} us  p99 {p99:6.2f} us  (target median <= '
              f'{TARGET_US:g} us: {verdict(med <= TARGET_US)})')
    body = ['One call of `LateralAutopilot.step` (Kalman estimator, law, mixer with limits), '
            f'{args.samples} timed calls per law, `python bench/step_latency.py`.', '',
            '| law | median [us] | p99 [us] | target (median) | verdict |',
            '| --- | --- | --- | --- | --- |']
    body += [f'| {law} | {m:.2f} | {q:.2f} | <= {TARGET_US:g} us | {verdict(m <= TARGET_US)} |'
             for law, m, q in rows]
    update_results('(a) Controller step latency', '\n'.join(body))


if __name__ == '__main__':
    main()
