"""A cold command line: ``catapult-opt optimise paper_min_rail`` end to end, in fresh processes.

    python benchmarks/bench_cli.py [--runs 5] [--baseline OTHER/bin/catapult-opt]

Times the whole process (interpreter start, imports, problem file, NLP,
solves, verification, the printed report) with the NLP built in CasADi, and
with it loaded from the library `catapult-opt compile` leaves in a cache
directory of its own (compiled first if missing, not timed).  ``--baseline``
times another installation's command the same way (an earlier release, say).
Medians of --runs; one warm-up run of each is not counted (the OS's file cache).
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path


def median_run(command: list[str], env: dict, runs: int) -> tuple[float, list[float]]:
    subprocess.run(command, env=env, check=True, capture_output=True)  # warm-up
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(command, env=env, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), sorted(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--baseline", help="another catapult-opt executable to time the same way")
    ap.add_argument("--problem", default="paper_min_rail")
    args = ap.parse_args()
    tool = shutil.which("catapult-opt")
    if tool is None:
        raise SystemExit("catapult-opt is not on the PATH: install the project first")
    with tempfile.TemporaryDirectory() as tmp:
        built_env = dict(os.environ, CATAPULT_OPT_CACHE=str(Path(tmp) / "plain"))
        compiled_env = dict(os.environ, CATAPULT_OPT_CACHE=str(Path(tmp) / "compiled"))
        t0 = time.perf_counter()
        subprocess.run([tool, "compile", args.problem], env=compiled_env, check=True,
                       capture_output=True)
        print(f"catapult-opt compile {args.problem}: {time.perf_counter() - t0:.1f} s (once)")
        command = ["optimise", args.problem]
        rows = []
        if args.baseline:
            rows.append(("baseline", median_run([args.baseline, *command], built_env,
                                                args.runs)))
        rows.append(("NLP built", median_run([tool, *command], built_env, args.runs)))
        rows.append(("NLP compiled", median_run([tool, *command], compiled_env, args.runs)))
    print(f"`catapult-opt optimise {args.problem}`, whole process, median of {args.runs}:")
    first = rows[0][1][0]
    for name, (median, times) in rows:
        print(f"  {name:<14} {median:7.3f} s  ({median / first - 1:+6.1%} vs {rows[0][0]})  "
              f"runs: {' '.join(f'{t:.3f}' for t in times)}")


if __name__ == "__main__":
    main()
