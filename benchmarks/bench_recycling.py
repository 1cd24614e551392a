"""Peak memory of a long trial run: every trial in one process against a fresh process every N trials.

Run: python benchmarks/bench_recycling.py [--trials 20] [--per-process 5] [--scenario scenarios/quickstart.yaml].
pydrake 1.51 keeps every trial's station diagram alive, so one process grows with the run; the recycled run's
peak should stay near one process's start-up plus N trials. Both runs use the same seed, so their tallies must
match. Memory is the resident set of `fg-drake run` and its children, sampled every 0.2 s.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil

from fg_drake.paths import scenarios_dir

SAMPLE_SECONDS = 0.2


def _tree_rss(process: psutil.Process) -> int:
    total = 0
    for member in [process, *process.children(recursive=True)]:
        try:
            total += member.memory_info().rss
        except psutil.NoSuchProcess:
            continue
    return total


def _run(scenario: Path, trials: int, per_process: int, out: Path) -> tuple[float, float, dict]:
    """(wall seconds, peak MB, tallies) of one `fg-drake run`."""
    command = [sys.executable, "-m", "fg_drake.cli", "run", str(scenario), "--trials", str(trials),
               "--trials-per-process", str(per_process), "--out", str(out)]
    start = time.perf_counter()
    child = subprocess.Popen(command, stdout=subprocess.DEVNULL)
    watched, peak = psutil.Process(child.pid), 0
    while child.poll() is None:
        try:
            peak = max(peak, _tree_rss(watched))
        except psutil.NoSuchProcess:
            break
        time.sleep(SAMPLE_SECONDS)
    if child.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed with exit code {child.returncode}")
    settings = json.loads((out / "summary.json").read_text())["settings"]
    for entry in settings.values():
        entry.pop("mean_wall_seconds")
    return time.perf_counter() - start, peak / 2**20, settings


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--per-process", type=int, default=5)
    parser.add_argument("--scenario", type=Path, default=scenarios_dir() / "quickstart.yaml")
    args = parser.parse_args()
    root = Path(tempfile.mkdtemp())
    results = {}
    for label, per_process in (("one process", 0), (f"fresh every {args.per_process}", args.per_process)):
        results[label] = _run(args.scenario, args.trials, per_process, root / str(per_process))
        seconds, peak, _ = results[label]
        print(f"{label}: {args.trials} trials in {seconds:.1f} s, peak {peak:.0f} MB")
    (one_s, one_mb, one_t), (fresh_s, fresh_mb, fresh_t) = results.values()
    print(f"peak memory fresh / one: {fresh_mb / one_mb:.2f}; wall fresh / one: {fresh_s / one_s:.2f}; "
          f"tallies equal: {one_t == fresh_t}")


if __name__ == "__main__":
    main()
