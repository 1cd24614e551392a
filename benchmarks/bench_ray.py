"""Trials per minute on this machine: serial (1 worker) against a local Ray instance with 2 workers.

Run: python benchmarks/bench_ray.py [--trials 6]. Both runs use the same scenario and seed, so their tallies must
match; the figure is the ratio of throughputs measured in this one run (Ray's start-up is included).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from rich.console import Console

from fg_drake.paths import scenarios_dir
from fg_drake.scenario import load_scenario
from fg_drake.trials.runner import run_trials


def _timed(scenario_path: Path, trials: int, workers: int, out: Path) -> tuple[float, dict]:
    scenario = load_scenario(scenario_path, {"trials.count": trials})
    start = time.perf_counter()
    summary = run_trials(scenario, out, console=Console(quiet=True), workers=workers)
    return time.perf_counter() - start, summary["settings"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=6)
    parser.add_argument("--scenario", type=Path, default=scenarios_dir() / "quickstart.yaml")
    args = parser.parse_args()
    root = Path(tempfile.mkdtemp())
    results = {}
    for workers in (1, 2):
        seconds, settings = _timed(args.scenario, args.trials, workers, root / f"w{workers}")
        for entry in settings.values():
            entry.pop("mean_wall_seconds")
        results[workers] = (seconds, settings)
        print(f"{workers} worker(s): {args.trials} trials in {seconds:.1f} s -> {60 * args.trials / seconds:.2f} trials/min")
    same = json.dumps(results[1][1], sort_keys=True) == json.dumps(results[2][1], sort_keys=True)
    print(f"speed-up 2 workers / 1 worker: {results[1][0] / results[2][0]:.2f}x; tallies equal: {same}")


if __name__ == "__main__":
    main()
