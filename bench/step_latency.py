"""(a) One controller step (estimator + law + mixer, LateralAutopilot.step) in microseconds.

    .venv/bin/python bench/step_latency.py [--samples N]

Times each call with time.perf_counter_ns over N calls per law (after a warm-up), on a
realistic input stream (a closed loop on the nominal plant with noise), and reports the
median and the 99th percentile. Target: median <= 20 us. StepResult builds its x_hat and
reference_outputs arrays when first read; a second pass times the step plus reading both
(what simulate does), reported beside it.

Environment (this command only): OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE are dropped if
set (they slow numpy on some processors).
"""

from __future__ import annotations

import argparse
import gc
import os
import time

DROPPED = [v for v in ('OPENBLAS_CORETYPE', 'OPENBLAS_L2_SIZE')
           if os.environ.pop(v, None) is not None]

from common import add_results_option, update_results, verdict  # noqa: E402
import numpy as np  # noqa: E402
from p15035_autopilot.control.autopilot import (  # noqa: E402
    AutopilotConfig, LateralAutopilot, LAWS)
from p15035_autopilot.model.references import Reference  # noqa: E402
from p15035_autopilot.sim.simulation import PlantOptions  # noqa: E402

TARGET_US = 20.0


def measure(law: str, samples: int, *, read_arrays: bool = False) -> np.ndarray:
    ap = LateralAutopilot(AutopilotConfig.of(law=law, elevon_limit_deg=20.0))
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
        if read_arrays:
            for k in range(samples):
                y, r = ys[k], refs[k]
                t0 = clock()
                out = step(y, r)
                out.x_hat, out.reference_outputs
                times[k] = clock() - t0
        else:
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
    add_results_option(p)
    p.add_argument('--samples', type=int, default=20000)
    args = p.parse_args()
    rows = []
    load = os.getloadavg()[0]
    for law in sorted(LAWS):
        us = measure(law, args.samples)
        med, p99 = np.median(us), np.percentile(us, 99)
        med_read = np.median(measure(law, args.samples, read_arrays=True))
        rows.append((law, med, p99, med_read))
        print(f'{law:8s} median {med:6.2f} us  p99 {p99:6.2f} us  (target median <= '
              f'{TARGET_US:g} us: {verdict(med <= TARGET_US)}); reading x_hat and '
              f'reference_outputs too: median {med_read:6.2f} us')
    load = max(load, os.getloadavg()[0])
    print(f'load average (1 min) up to {load:.2f} during the run')
    env = ', '.join(f'{v} unset' for v in DROPPED) or 'OPENBLAS_CORETYPE/L2_SIZE not set'
    body = ['One call of `LateralAutopilot.step` (Kalman estimator, law, mixer with limits), '
            f'{args.samples} timed calls per law, `python bench/step_latency.py`. The last '
            'column times the step plus reading `x_hat` and `reference_outputs` (arrays '
            f'built on first read). {env}; load average up to {load:.2f} (the machine is '
            'shared).', '',
            '| law | median [us] | p99 [us] | target (median) | verdict | median, arrays read '
            '[us] |',
            '| --- | --- | --- | --- | --- | --- |']
    body += [f'| {law} | {m:.2f} | {q:.2f} | <= {TARGET_US:g} us | {verdict(m <= TARGET_US)} '
             f'| {mr:.2f} |' for law, m, q, mr in rows]
    update_results('(a) Controller step latency', '\n'.join(body),
                   update=args.update_results)


if __name__ == '__main__':
    main()
