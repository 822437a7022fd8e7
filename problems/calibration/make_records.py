"""Make the synthetic launch records of the shipped calibration example.

Run from anywhere: ``python problems/calibration/make_records.py``.  Each record
is the paper's catapult (problem ``paper_calibration``) with the TRUE values
below, simulated by catapult_opt's event-driven simulator to the farthest point
(3), sampled at the stated rate from the pin's release and given Gaussian noise
of the stated standard deviation (numpy's default generator, the stated seed).
"""

from pathlib import Path

import catapult_opt
from catapult_opt.atmosphere import STANDARD_GRAVITY
from catapult_opt.synthetic_records import synthetic_record, write_record

SI = {"position": "m", "speed": "m/s", "acceleration": "m/s^2"}
TRUE = {"catapult.friction": 0.12, "cords.force_scale": 0.95, "uav.drag_coefficient": 0.5}
RUNS = {
    # file: (the run's values, samples per s, noise per channel in SI units, seed, units)
    "run_175kg.csv": ({"uav.mass": 175.0}, 500.0,
                      {"position": 0.002, "acceleration": 0.03 * STANDARD_GRAVITY}, 1,
                      {"position": "mm", "acceleration": "g"}),
    "run_120kg.csv": ({"uav.mass": 120.0}, 250.0, {"position": 0.002, "speed": 0.05}, 2,
                      {}),
}


def main() -> None:
    here = Path(__file__).parent
    base = catapult_opt.load_problem("paper_calibration")
    for name, (values, rate, noise, seed, units) in RUNS.items():
        problem = base.with_values({**TRUE, **values})
        record = synthetic_record(problem, rate, noise, seed, source=name)
        truth = ", ".join(f"{k} = {v:g}" for k, v in {**TRUE, **values}.items())
        sigma = ", ".join(f"{c} {s:.4g} {SI[c]}" for c, s in noise.items())
        header = (f"synthetic launch record (problems/calibration/make_records.py): the paper's "
                  f"catapult\nsimulated with {truth};\n{rate:g} samples/s from the pin's "
                  f"release to the farthest point (3), Gaussian noise (seed {seed}): {sigma}\n"
                  "position: travel from the start along the launch; speed and acceleration "
                  "along the launch")
        write_record(record, here / name, header, units)
        print(f"wrote {here / name}: {len(record)} samples")


if __name__ == "__main__":
    main()
