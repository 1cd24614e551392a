"""Does the ground-truth labeller's verdict on a grasp say whether the grasp holds in physics?

Run: python benchmarks/bench_labeller_physics.py [--objects 30] [--per-verdict 1] [--seed 0] [--scenario S]
[--per-object].
Each object (bench_sampler_stability.py's class list, instance 0 then 1) lies alone on the table in a resting pose
drawn from the seed, as a pick trial places it, with the robot, planning and sampler settings of ``--scenario``
(default: the held-out-instance TOG scenario, whose trials this judge serves). The wrist camera looks, the sampler
proposes its N_g candidates, and the labeller closes each on the true mesh (``GraspLabeler.contact``, without the
table, as the TOG referee does). Of each verdict whose pads both touch (stable; and unstable by the friction cone,
by the contacts' line, by a finger arriving first, or by closing past the object) the ``--per-verdict``
best-scored candidates are then executed in a fresh simulation of the same scene: approach, close with the force the trials choose, lift,
hold. Printed: per verdict, how many of those grasps held (lifted by ``trials.lift_success_height`` and still
between the fingers after ``trials.hold_seconds``). The labeller labels the dataset and, up to 2026-12-22, judged
the trials' perception stage; this says how far its stability verdict is from physics. It takes about a minute an
object on a free core.
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_sampler_stability import CLASSES

from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.grasping.ground_truth import GraspContact, labeler_for
from fg_drake.scenario import ObjectConfig, Scenario, load_scenario
from fg_drake.station.scene_objects import SceneObject
from fg_drake.trials.pick import (
    Perception,
    Sim,
    TrialSetup,
    build_sim,
    draw_scene,
    execute,
    perceive,
    plan_grasp,
    planning_with_obstacles,
)

ROOT = Path(__file__).resolve().parents[1]
# The labeller's unstable reasons whose pads both touch the object, by the words that start them.
VERDICTS = {
    "stable": "stable",
    "pad +x contact normal": "friction cone",
    "pad -x contact normal": "friction cone",
    "contacts not antipodal": "contacts' line",
    "finger": "finger first",
    "pads close past": "closes past",
}


def verdict(contact: GraspContact) -> str | None:
    """The verdict's group, or None where a pad touches nothing or the hand collides (nothing to execute)."""
    return next((group for start, group in VERDICTS.items() if contact.reason.startswith(start)), None)


def object_scenario(base: Scenario, class_name: str, instance: int) -> Scenario:
    """``base`` with one catalog object as its only object, one per trial."""
    obj = ObjectConfig(name=class_name.replace(" ", "_"), source="catalog", class_name=class_name, instance=instance)
    return dc.replace(base, objects=[obj], trials=dc.replace(base.trials, objects_per_trial=1))


def settled_scene(setup: TrialSetup, seed: int) -> tuple[Sim, SceneObject, np.random.Generator]:
    """The simulation of the scene the seed draws, settled on the table; its target; the rng drawn so far."""
    rng = np.random.default_rng(seed)
    objects, poses = draw_scene(setup, rng)
    sim = build_sim(setup, objects, poses)
    sim.advance(setup.scenario.trials.settle_seconds)
    return sim, objects[0], rng


def held(setup: TrialSetup, seed: int, candidate: GraspCandidate, perception: Perception) -> tuple[bool | None, str]:
    """Execute ``candidate`` in a fresh simulation of the scene the seed draws: (held, why); None if unplanned."""
    sim, target, _ = settled_scene(setup, seed)
    planning = planning_with_obstacles(setup, perception.segments, perception.camera_position)
    plan, reason = plan_grasp(setup, candidate, planning)
    if plan is None:
        return None, reason
    ok, why, _ = execute(sim, setup, plan, target.name, perception.target.points)
    return ok, why


def run_object(setup: TrialSetup, seed: int, per_verdict: int) -> tuple[str, list[tuple[str, bool | None, str]]]:
    """One object: the verdicts executed and what physics said; the first item names what happened."""
    sim, target, rng = settled_scene(setup, seed)
    perception = perceive(sim, setup, rng)
    if not perception.candidates:
        return perception.reason, []
    X_OW = sim.body_pose(target.name).inverse()
    labeler = labeler_for(target.annotated)
    chosen: list[tuple[str, GraspCandidate]] = []
    for candidate in perception.candidates:  # best-scored first
        contact = labeler.contact((X_OW @ RigidTransform(candidate.X_WG)).GetAsMatrix4(), candidate.width)
        group = verdict(contact)
        if group is not None and sum(g == group for g, _ in chosen) < per_verdict:
            chosen.append((group, candidate))
    outcomes = [(group, *held(setup, seed, candidate, perception)) for group, candidate in chosen]
    return f"{len(perception.candidates)} candidates", outcomes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=30, help="objects: the class list, instance 0 then 1")
    parser.add_argument("--per-verdict", type=int, default=1, help="candidates executed per verdict and object")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "tog" / "held_out_instance.yaml")
    parser.add_argument("--cache", type=Path, default=ROOT / "runs" / "bench_labeller_physics")
    parser.add_argument("--per-object", action="store_true", help="a line per object")
    args = parser.parse_args()

    base = load_scenario(args.scenario)
    executed, kept, unplanned = Counter(), Counter(), Counter()
    wall = time.perf_counter()
    jobs = [(name, instance) for instance in (0, 1) for name in CLASSES][: args.objects]
    for k, (class_name, instance) in enumerate(jobs):
        setup = TrialSetup.create(object_scenario(base, class_name, instance), args.cache)
        what, outcomes = run_object(setup, args.seed * 1000 + k, args.per_verdict)
        for group, ok, _ in outcomes:
            if ok is None:
                unplanned[group] += 1
            else:
                executed[group] += 1
                kept[group] += ok
        if args.per_object:
            said = "; ".join(f"{g}: {'unplanned' if ok is None else 'held' if ok else why}" for g, ok, why in outcomes)
            print(f"{class_name:>16} {instance} {what} | {said}", flush=True)
    print(f"{len(jobs)} objects, seed {args.seed}, {time.perf_counter() - wall:.0f} s wall; "
          f"the {args.per_verdict} best-scored candidates of each verdict executed in physics:")
    print(f"  {'verdict':>15} {'held':>12}  unplanned")
    for group in dict.fromkeys(VERDICTS.values()):
        n = executed[group]
        share = f"{kept[group]}/{n} ({kept[group] / n:.2f})" if n else "0/0"
        print(f"  {group:>15} {share:>12}  {unplanned[group]}")


if __name__ == "__main__":
    main()
