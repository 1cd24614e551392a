"""Antipodal sampler speed and yield on a 640x480 single-view cloud of a mug-like cylinder, a box and a handle.

Run: python benchmarks/bench_sampler.py [--runs 5] [--noise]. The cloud is ray-cast from a wrist-camera-like
pose 0.5 m above the table looking down at 45 deg; segments come from the geometric segmentation. Per object
it prints the median wall and CPU time of one sampler call (all candidates, then FPS to N_g), the number of
collision-free candidates before FPS, the share that are edge pinches (top-down pinches of a low object's
side walls), and the share of candidates whose hand boxes cut the true meshes
(dense surface samples, hidden sides included: what the single view could not rule out). Goal: >= 100
collision-free candidates in <= 0.3 s. Nothing here is a test.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import synthetic_scenes as scenes

from fg_drake.grasping import gripper
from fg_drake.grasping.sampler import AntipodalSampler, farthest_subset
from fg_drake.perception.cloud import add_depth_noise, depth_to_cloud
from fg_drake.perception.segmentation import segment_objects

GOAL_COUNT, GOAL_SECONDS = 100, 0.3


def cuts_true_geometry(X_WG: np.ndarray, width: float, surface: np.ndarray) -> bool:
    """Whether any true-surface sample lies inside the hand's boxes at X_WG."""
    p_G = (surface - X_WG[:3, 3]) @ X_WG[:3, :3]
    return any(
        np.any(np.all(np.abs(p_G - b.center) <= b.size / 2, axis=1)) for b in gripper.collision_boxes(width)
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--noise", action="store_true", help="add D435-like depth noise")
    args = parser.parse_args()

    objects = scenes.tabletop_objects()
    view = scenes.render([scenes.table()] + objects, scenes.wrist_camera())
    depth = (
        add_depth_noise(view.depth, view.intrinsics.fx, np.random.default_rng(0))
        if args.noise
        else view.depth
    )
    cloud = depth_to_cloud(depth, view.intrinsics, view.X_WC)
    start = time.perf_counter()
    plane, segments = segment_objects(cloud, view.camera_position)
    segmentation_s = time.perf_counter() - start
    table_z = float(-plane[3] / plane[2])
    surface = np.vstack([trimesh.sample.sample_surface_even(m, 20000, seed=0)[0] for m in objects])
    print(
        f"cloud {len(cloud)} points, {len(segments)} segments, segmentation {segmentation_s:.3f} s, table z {table_z:+.4f}"
    )

    sampler = AntipodalSampler()
    print(
        f"{'segment':>7} {'points':>6} {'wall s':>7} {'cpu s':>6} {'free':>5} {'N_g':>4} {'inferred':>8} {'edge':>5} "
        f"{'cut true':>8}  goal"
    )
    for k, segment in enumerate(segments):
        walls, cpus, counts = [], [], []
        for run in range(args.runs):
            wall, cpu = time.perf_counter(), time.process_time()
            candidates = sampler.sample_all(
                segment.points, segment.normals, cloud.points, table_z, np.random.default_rng(run)
            )
            chosen = farthest_subset(candidates, sampler.config.num_grasps, sampler.config.fps_approach_scale)
            walls.append(time.perf_counter() - wall)
            cpus.append(time.process_time() - cpu)
            counts.append(len(candidates))
        inferred = np.mean([c.inferred for c in candidates]) if candidates else 0.0
        edge = np.mean([c.edge for c in candidates]) if candidates else 0.0
        cut = (
            np.mean([cuts_true_geometry(c.X_WG, c.width, surface) for c in candidates]) if candidates else 0.0
        )
        wall_s, count = statistics.median(walls), int(statistics.median(counts))
        goal = "met" if count >= GOAL_COUNT and wall_s <= GOAL_SECONDS else "missed"
        print(
            f"{k:>7} {len(segment.points):>6} {wall_s:>7.3f} {statistics.median(cpus):>6.3f} {count:>5} "
            f"{len(chosen):>4} {inferred:>8.2f} {edge:>5.2f} {cut:>8.2f}  {goal}"
        )


if __name__ == "__main__":
    main()
