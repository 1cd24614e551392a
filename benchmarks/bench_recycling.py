"""Peak memory of trial runs of two lengths: every trial in one process against a fresh process every N trials.

Run: python benchmarks/bench_recycling.py [--trials 8 16] [--per-process 4] [--scenario scenarios/quickstart.yaml].
pydrake 1.51 keeps every trial's station diagram alive, so one process grows with the run; a recycled run's
peak stays at the parent plus one child of N trials, whatever the run's length. The figure is the growth of
the peak per extra trial between the two lengths, each way. Runs of one length use the same seed, so their
tallies must match. Memory is the resident set of `fg-drake run` and its children, sampled every 0.2 s.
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
    parser.add_argument("--trials", type=int, nargs=2, default=[8, 16], metavar=("SHORT", "LONG"))
    parser.add_argument("--per-process", type=int, default=4)
    parser.add_argument("--scenario", type=Path, default=scenarios_dir() / "quickstart.yaml")
    args = parser.parse_args()
    root = Path(tempfile.mkdtemp())
    short, long = args.trials
    growth, tallies = {}, {}
    for label, per_process in (("one process", 0), (f"fresh every {args.per_process}", args.per_process)):
        peaks = []
        for trials in (short, long):
            seconds, peak, tallies[label, trials] = _run(args.scenario, trials, per_process,
                                                          root / f"{per_process}_{trials}")
            peaks.append(peak)
            print(f"{label}: {trials} trials in {seconds:.1f} s, peak {peak:.0f} MB")
        growth[label] = (peaks[1] - peaks[0]) / (long - short)
    same = all(tallies["one process", n] == tallies[f"fresh every {args.per_process}", n] for n in (short, long))
    print("peak growth per extra trial: " + ", ".join(f"{label} {mb:.1f} MB" for label, mb in growth.items())
          + f"; tallies equal: {same}")


if __name__ == "__main__":
    main()
