"""Station speed: camera render time, physics real-time factor with no camera rendering, wall time per trial.

Run: python benchmarks/bench_station.py [--trials 3]. Prints its figures; nothing here is a test.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from fg_drake.paths import scenarios_dir
from fg_drake.scenario import load_scenario
from fg_drake.trials.pick import TrialSetup, build_sim, draw_scene, run_pick_trial


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=3)
    parser.add_argument("--scenario", type=Path, default=scenarios_dir() / "quickstart.yaml")
    args = parser.parse_args()
    scenario = load_scenario(args.scenario)
    setup = TrialSetup.create(scenario, Path(tempfile.mkdtemp()) / "cache")

    objects, poses = draw_scene(setup, np.random.default_rng(0))
    sim = build_sim(setup, objects, poses, None)
    sim.advance(0.2)
    renders = []
    for i in range(5):
        sim.advance(0.01)
        start = time.perf_counter()
        sim.output("wrist.depth")
        sim.output("wrist.color")
        sim.output("wrist.label")
        renders.append(time.perf_counter() - start)
    start = time.perf_counter()
    sim.advance(2.0)
    physics = time.perf_counter() - start
    print(f"camera render (640x480 colour + depth + label): median {1e3 * statistics.median(renders):.0f} ms")
    print(f"physics, no rendering: 2.0 s simulated in {physics:.2f} s wall -> real-time factor {2.0 / physics:.2f}")

    walls, sims = [], []
    for index in range(args.trials):
        record = run_pick_trial(setup, index)
        walls.append(record.wall_seconds)
        sims.append(record.sim_seconds)
        print(f"trial {index}: {record.wall_seconds:.1f} s wall, {record.sim_seconds:.1f} s simulated, success={record.success}")
    print(f"wall time per trial: median {statistics.median(walls):.1f} s over {args.trials} trials "
          f"(simulated {statistics.median(sims):.1f} s; ratio sim/wall {sum(sims) / sum(walls):.2f})")


if __name__ == "__main__":
    main()
