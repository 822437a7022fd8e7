"""The shipped calibration example by catapult_opt and by a scipy peer, in one run.

    python benchmarks/bench_calibrate.py [--runs 5]

catapult_opt: `calibrate("paper_calibration")`, the whole job: reading the two
records, the runs' model maps, the NLP builds (cold only), every solve (the
samples' phases settled, the noise estimated), the covariance and the
re-simulation of both runs.  Cold: a new `Calibrator`; warm: the same one again
(the NLPs built), as in repeated fits of records of one shape.

The peer (benchmarks/calibration_peer.py): scipy least_squares over solve_ivp
DOP853 (rtol = atol = 1e-11), from the same first guess, the same bounds, with
the noise catapult_opt estimated as its fixed weights (so that both minimise
the same sum; the peer does not estimate the noise).  Medians over --runs
repetitions (the peer: over max(1, runs // 2)).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from calibration_peer import fit  # noqa: E402

import catapult_opt  # noqa: E402
from catapult_opt.calibration import Calibrator  # noqa: E402
from catapult_opt.records import read_record  # noqa: E402


def median_time(fn, runs: int):
    times, out = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times), max(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    runs = ap.parse_args().runs
    problem = catapult_opt.load_problem("paper_calibration")
    section = problem.calibration
    base = Path(problem.source).parent
    records = [(problem.with_values(r.values), read_record(base / r.data)) for r in section.runs]

    cold = median_time(lambda: Calibrator().calibrate(problem), runs)
    calibrator = Calibrator()
    calibrator.calibrate(problem)
    warm = median_time(lambda: calibrator.calibrate(problem), runs)
    ours = warm[3]
    noise = {run.record.name: run.noise for run in ours.runs}
    peer = median_time(lambda: fit(problem, ours.keys, section.parameters, records, noise),
                       max(1, runs // 2))
    values, se, corr, evaluations = peer[3]

    print(f"paper_calibration: {len(ours.keys)} keys, {sum(len(r) for _, r in records)} "
          f"samples in 2 records; medians of {runs} runs (peer {max(1, runs // 2)})")
    print(f"{'':<34} {'median s':>9} {'min':>8} {'max':>8}")
    for label, t in (("catapult_opt, cold (with builds)", cold),
                     ("catapult_opt, warm", warm), ("scipy peer", peer)):
        print(f"{label:<34} {t[0]:>9.3f} {t[1]:>8.3f} {t[2]:>8.3f}")
    print(f"\npeer / cold: {peer[0] / cold[0]:.1f}x   peer / warm: {peer[0] / warm[0]:.1f}x")
    print(f"catapult_opt: {ours.solver['solves']} IPOPT solves, {ours.solver['iterations']} "
          f"iterations; peer: {evaluations} residual evaluations (each 2 integrations)")
    ours_se = np.array([ours.standard_errors[k] for k in ours.keys])
    for i, key in enumerate(ours.keys):
        print(f"  {key:<22} catapult_opt {ours.values[key]:.6f} +- {ours_se[i]:.2e}   peer "
              f"{values[i]:.6f} +- {se[i]:.2e}   difference "
              f"{(values[i] - ours.values[key]) / ours_se[i]:+.3f} sigma")
    worst = np.max(np.abs(corr - ours.correlation))
    print(f"  largest difference of the correlations: {worst:.3f}")


if __name__ == "__main__":
    main()
