"""The largest inputs catapult_opt accepts, each chosen from what it costs.

Every size a user can set is bounded here, once: the schema's ranges, the
problem-file reader, the sweep grid and the command line read these
numbers, and docs/limits.md states them with the times measured on a
2-core virtual machine by ``benchmarks/bench_limits.py``.  An input beyond a
limit is refused before any work, with the limit named.
"""

from __future__ import annotations

# -- problem files -------------------------------------------------------------------
#: bytes of a problem file; the shipped ones are under 2 kB, a cord table of a thousand
#: points about 30 kB; reading and checking 1 MB of YAML takes about 1.3 s
MAX_FILE_BYTES = 1_000_000
#: nesting depth of mappings and lists; a problem file needs 6 (cords.curve.loading.points)
MAX_DEPTH = 32
#: values in a file with every alias expanded; a YAML alias bomb expands exponentially
MAX_NODES = 200_000
#: digits of an integer in a file (Python converts at most 4300); the schema refuses any
#: number beyond its key's range, naming the key
MAX_INTEGER_DIGITS = 1000
#: characters of a bad value quoted back in a message
EXCERPT = 60

# -- hardware --------------------------------------------------------------------------
#: cords.count, also as a design variable's bound: 1000 cords simulate to rest in about
#: 3.5 s, and a search that solves every count between 1 and 1000 takes about 4 s
MAX_CORDS = 1000
#: samples of a simulation on its output grid, simulation.max_time / simulation.step: a
#: million take about 7 s and 250 MB (the default settings: 30000)
MAX_SAMPLES = 1_000_000
#: turning points of the oscillation after the farthest point before the simulation
#: stops without rest (1000 cords of the paper's example come to rest after 736; 2000
#: turning points of 1000 stiff cords take about 5 s)
MAX_SWINGS = 2000

# -- Monte Carlo, robust design, calibration ------------------------------------------
#: launches a reliability run may simulate (--samples): 100,000 take about 16 s
MAX_LAUNCHES = 1_000_000
#: scenarios of a robust design besides the nominal one: each adds a launch to the NLP;
#: 16 take 2-5 s to optimise, and an infeasible design's advice (a dozen re-optimisations,
#: each building its NLP) about 55 s (paper fidelity)
MAX_SCENARIOS = 16
#: samples of a calibration's launch records together (t >= 0): the fit's residuals grow
#: with each, and 10,000 take about 15 s (21,000 about 40 s and 1.2 GB)
MAX_RECORD_SAMPLES = 10_000

# -- the NLP ---------------------------------------------------------------------------
#: RK4 steps of the finest shooting grid the refinements can reach, sum(intervals) x
#: substeps x 2^refinements: build and solve cost about 8 ms a step, and a search that the
#: simulation never confirms builds every level of the ladder on the way (the default
#: grid, 40 steps, may be refined 4 times: 40 + 80 + ... + 640 steps in about 13 s)
MAX_RK4_STEPS = 640

# -- sweeps ----------------------------------------------------------------------------
#: points of a sweep grid (the full factorial): each is checked before the first solve
#: (20000 in about 7 s) and solved in 10-50 ms; 20000 points run for 5-20 minutes
MAX_SWEEP_POINTS = 20_000
#: processes of a sweep (--workers, sweep.workers)
MAX_WORKERS = 256
