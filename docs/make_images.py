"""Draw the documentation's images with the project itself.

    python docs/make_images.py

writes, next to this file: layout.png (the paper's example drawn by
`schematic`), launch_envelope.png (the study_envelope sweep's figure) and
report.png (the top of the HTML report of `optimise paper_min_rail`, as
headless Chromium shows it; skipped when no Chromium is installed).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import catapult_opt
from catapult_opt.plots import launch_caption, save
from catapult_opt.schematic import layout_plot
from catapult_opt.sweep_plots import study_plot

HERE = Path(__file__).resolve().parent
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars"]


def main() -> int:
    problem = catapult_opt.load_problem("paper_example")
    _, perf = catapult_opt.simulate(problem)
    save(layout_plot(problem, perf, launch_caption(problem, perf)), HERE / "layout.png",
         formats=("png",))
    save(study_plot(catapult_opt.sweep("study_envelope")), HERE / "launch_envelope.png",
         formats=("png",))
    chromium = shutil.which("chromium") or shutil.which("chromium-headless-shell")
    if chromium is None:
        print("no Chromium: report.png not redrawn", file=sys.stderr)
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp) / "report.html"
        result = catapult_opt.optimise(catapult_opt.load_problem("paper_min_rail"))
        trajectory = catapult_opt.performance.simulator_for(result.problem).run(
            result.solution.figures["parameters"])
        catapult_opt.write_report(result, page, trajectory=trajectory,
                                  command="catapult-opt optimise paper_min_rail "
                                          "--report review.html")
        subprocess.run([chromium, *FLAGS, f"--user-data-dir={tmp}/profile",
                        "--window-size=1000,1150", f"--screenshot={HERE / 'report.png'}",
                        page.as_uri()], check=True, capture_output=True, timeout=120)
    return 0


if __name__ == "__main__":
    sys.exit(main())
