"""How often the antipodal sampler's candidates are stable by ground truth, on catalog objects alone on the table.

Run: python benchmarks/bench_sampler_stability.py [--objects 40] [--seed 0] [--per-object] [--set KEY=VALUE ...]
[--pitch 45] [--second-view AZIMUTH PITCH]. Each object (a fixed list of the classes the TOG trials draw, instances 0
and 1) rests in its most likely pose (``stable_poses``) at a seeded yaw, is ray-cast from a wrist-camera-like pose
0.5 m above the table looking down at ``--pitch`` (tests/synthetic_scenes.py; the trials' observe pose is about 67°)
and segmented geometrically (``segment_objects``); the sampler runs on the largest segment with the true table
height, as the system does. ``--second-view`` adds a second camera turned by AZIMUTH (deg) about the object and
looking down at PITCH, and samples on both views' largest segments together (the fused cloud a second look
would give). Every collision-free candidate is closed on the true meshes by the ground-truth
labeller (``GraspLabeler.contact``, no table, as the TOG trials label). Printed: the stable fraction of (a) all
collision-free candidates, (b) the FPS subset of N_g that ``AntipodalSampler.sample`` returns (what the learned
evaluator ranks), (c) the top-1 and top-5 of that subset by sampler score (what TAG ranks), per kind of
candidate (seen / inferred far contact / edge pinch), and the unstable reasons by count. A separate script
from bench_sampler.py: that one times the sampler on primitives (its goal, >= 100 candidates in <= 0.3 s,
stays quick to check); this one needs the catalog and ground truth and takes a few minutes.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import synthetic_scenes as scenes

from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.grasping.ground_truth import GraspLabeler
from fg_drake.grasping.sampler import AntipodalSampler, SamplerConfig, farthest_subset
from fg_drake.objects import catalog
from fg_drake.objects.model import AnnotatedObject
from fg_drake.objects.stable_poses import stable_poses
from fg_drake.perception.cloud import depth_to_cloud
from fg_drake.perception.segmentation import segment_objects

# The TOG trials' targets and distractors: containers, tools with handles, thin flat utensils.
CLASSES = (
    "mug", "coffee mug", "beer mug", "cup", "bottle", "cereal bowl", "mixing bowl", "strainer", "colander",
    "spatula", "flat spatula", "clamp", "squeegee", "ice cream scoop", "rolling pin", "scissors", "knife",
    "ladle", "hammer", "screwdriver", "funnel", "pitcher", "wooden spoon", "whisk", "frying pan",
    "measuring cup", "saltshaker", "flashlight", "masher", "tongs",
)  # fmt: skip


@dataclass
class Tally:
    """Stable and total counts per group, and the unstable reasons."""

    stable: Counter
    total: Counter
    reasons: Counter

    def add(self, group: str, stable: bool) -> None:
        self.total[group] += 1
        self.stable[group] += stable

    def ratio(self, group: str) -> str:
        n = self.total[group]
        return f"{self.stable[group] / n:5.2f} ({self.stable[group]}/{n})" if n else "    - (0/0)"


def placed(class_name: str, instance: int, yaw: float) -> AnnotatedObject:
    """The catalog instance in its most likely resting pose, turned by ``yaw`` (rad), its parts in W."""
    obj = catalog.generate(class_name, instance)
    X_WO = trimesh.transformations.rotation_matrix(yaw, [0, 0, 1]) @ stable_poses(obj)[0][0]
    parts = {name: mesh.copy().apply_transform(X_WO) for name, mesh in obj.parts.items()}
    return AnnotatedObject(obj.class_name, obj.instance_id, parts)


def kind(c: GraspCandidate) -> str:
    return "edge" if c.edge else ("inferred" if c.inferred else "seen")


def general(reason: str) -> str:
    """A reason with its numbers replaced by N, so that reasons count by kind."""
    return re.sub(r"-?\d+", "N", reason)


def overrides(item: str) -> tuple[str, float]:
    """A ``--set key=value`` override of a numeric SamplerConfig field."""
    key, _, value = item.partition("=")
    if key not in SamplerConfig.__dataclass_fields__ or not value:
        raise SystemExit(f"--set {item}: not KEY=VALUE with KEY a SamplerConfig field")
    return key, type(getattr(SamplerConfig(), key))(float(value))


def cameras(target: np.ndarray, pitch: float, second: list[float] | None) -> list[np.ndarray]:
    """X_WC of the first camera (0.5 m up, looking down at ``pitch`` deg toward ``target``) and, with
    ``second`` = [azimuth, pitch], one turned by that azimuth about the vertical through ``target``."""
    first = [scenes.wrist_camera(target=tuple(target), height=0.5, pitch_deg=pitch)]
    if second is None:
        return first
    turn = trimesh.transformations.rotation_matrix(np.radians(second[0]), [0, 0, 1], point=target)
    return first + [turn @ scenes.wrist_camera(target=tuple(target), height=0.5, pitch_deg=second[1])]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=int, default=40, help="objects: the class list, instance 0 then 1")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--per-object", action="store_true", help="a line per object")
    parser.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE", help="SamplerConfig overrides")
    parser.add_argument("--pitch", type=float, default=45.0, help="the camera's downward pitch, deg")
    parser.add_argument(
        "--second-view",
        type=float,
        nargs=2,
        metavar=("AZIMUTH", "PITCH"),
        help="a second camera turned by AZIMUTH about the object, pitched PITCH (deg)",
    )
    args = parser.parse_args()

    rng = np.random.default_rng(args.seed)
    sampler = AntipodalSampler(SamplerConfig(**dict(overrides(item) for item in args.set)))
    tally = Tally(Counter(), Counter(), Counter())
    wall = time.perf_counter()
    sampler_s = 0.0
    jobs = [(name, instance) for instance in (0, 1) for name in CLASSES][: args.objects]
    for class_name, instance in jobs:
        obj = placed(class_name, instance, rng.uniform(0, 2 * np.pi))
        target = obj.bounds().mean(axis=0) * [1, 1, 0]  # below the object's centre, on the table
        points, normals, scene = [], [], []  # per view: the largest segment, its normals, the whole cloud
        for X_WC in cameras(target, args.pitch, args.second_view):
            view = scenes.render([scenes.table(), obj.combined_mesh()], X_WC)
            cloud = depth_to_cloud(view.depth, view.intrinsics, view.X_WC)
            _, segments = segment_objects(cloud, view.camera_position)
            if segments:
                points.append(segments[0].points)
                normals.append(segments[0].normals)
            scene.append(cloud.points)
        if not points:
            print(f"{class_name} {instance}: no segment")
            continue
        start = time.perf_counter()
        everything = sampler.sample_all(
            np.concatenate(points),
            np.concatenate(normals),
            np.concatenate(scene),
            0.0,
            np.random.default_rng(args.seed),
        )
        chosen = farthest_subset(everything, sampler.config.num_grasps, sampler.config.fps_approach_scale)
        sampler_s += time.perf_counter() - start
        labeler = GraspLabeler(obj)
        contacts = {id(c): labeler.contact(c.X_WG, c.width) for c in everything}
        for c in everything:
            tally.add("all", contacts[id(c)].stable)
            tally.add(f"all {kind(c)}", contacts[id(c)].stable)
        for rank, c in enumerate(chosen):
            contact = contacts[id(c)]
            tally.add("fps", contact.stable)
            tally.add(f"fps {kind(c)}", contact.stable)
            if rank < 5:
                tally.add("top-5", contact.stable)
            if rank == 0:
                tally.add("top-1", contact.stable)
                tally.add(f"top-1 {kind(c)}", contact.stable)
                if not contact.stable:
                    tally.reasons[f"top-1: {general(contact.reason)}"] += 1
            if rank < 5 and not contact.stable:
                tally.reasons[f"top-5: {general(contact.reason)}"] += 1
            if not contact.stable:
                tally.reasons[f"fps: {general(contact.reason)}"] += 1
        for c in everything:
            if not contacts[id(c)].stable:
                tally.reasons[f"all: {general(contacts[id(c)].reason)}"] += 1
        if args.per_object:
            top = contacts[id(chosen[0])] if chosen else None
            stable_all = np.mean([contacts[id(c)].stable for c in everything]) if everything else 0.0
            stable_fps = np.mean([contacts[id(c)].stable for c in chosen]) if chosen else 0.0
            top_text = (
                f"{kind(chosen[0])} {chosen[0].score:.2f} {top.reason}" if top else "no candidate"
            )  # fmt: skip
            print(
                f"{class_name:>16} {instance} free {len(everything):4d} stable all {stable_all:4.2f} "
                f"fps {stable_fps:4.2f} | top-1 {top_text}"
            )
    wall = time.perf_counter() - wall
    print(f"{len(jobs)} objects, seed {args.seed}, {wall:.0f} s wall ({sampler_s:.1f} s in the sampler)")
    print("ground-truth stable fraction:")
    for group in ("all", "fps", "top-5", "top-1"):
        parts = [f"{k} {tally.ratio(f'{group} {k}')}" for k in ("seen", "inferred", "edge")]
        extra = "   " + ", ".join(parts) if group != "top-5" else ""
        print(f"  {group:>5}: {tally.ratio(group)}{extra}")
    for scope in ("top-1", "top-5", "fps", "all"):
        print(f"unstable reasons, {scope}:")
        for reason, n in sorted(tally.reasons.items(), key=lambda item: -item[1]):
            if reason.startswith(scope + ":"):
                print(f"  {n:5d}  {reason[len(scope) + 2 :]}")


if __name__ == "__main__":
    main()
