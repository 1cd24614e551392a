"""What a trial shows in meshcat while it runs: the target cloud, every candidate coloured by score, the chosen
grasp, and a label with the object and task."""

from __future__ import annotations

from pydrake.geometry import Meshcat

from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.perception.segmentation import Segment
from fg_drake.viz.cloud import draw_cloud
from fg_drake.viz.grasps import draw_grasps, draw_hand
from fg_drake.viz.label import draw_label, label_pose_above

ROOT = "/fg"


def show_perception(meshcat: Meshcat, segment: Segment | None, candidates: list[GraspCandidate], text: str) -> None:
    """Draw the target segment, the scored candidates (viridis: dark = low, yellow = high) and a label."""
    meshcat.Delete(ROOT)
    if segment is None:
        return
    draw_cloud(meshcat, f"{ROOT}/cloud", segment.points)
    if candidates:
        draw_grasps(meshcat, f"{ROOT}/grasps", candidates, [c.score for c in candidates])
    draw_label(meshcat, f"{ROOT}/label", text, label_pose_above(segment.bounds))


def show_chosen(meshcat: Meshcat, candidate: GraspCandidate) -> None:
    """The grasp the planner will execute, as solid hand boxes."""
    draw_hand(meshcat, f"{ROOT}/chosen", candidate)
