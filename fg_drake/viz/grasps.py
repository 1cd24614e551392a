"""Grasp candidates drawn in meshcat: a 2F-85 outline per candidate coloured by score, the chosen grasp as the
solid hand boxes of fg_drake/grasping/gripper.py.

WebGL draws lines one pixel wide whatever width is asked for, so the chosen grasp is told apart by solid boxes,
not by a thicker outline.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib import colormaps
from pydrake.geometry import Box, Meshcat, Rgba
from pydrake.math import RigidTransform

from fg_drake.errors import FgDrakeError
from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.grasping.gripper import FINGER_BOTTOM_Z, PAD_CENTER_Z, PAD_LENGTH, collision_boxes

SCORE_COLORMAP = "viridis"  # lightness rises monotonically with the score
CHOSEN_RGBA = Rgba(1.0, 0.25, 0.55, 0.7)


def gripper_outline(width: float) -> tuple[np.ndarray, np.ndarray]:
    """Line segments (start, end; each K x 3, in G) of the hand at finger gap ``width``.

    A stem from the wrist (the base frame B) to the finger bases, a bar across the finger bases and the two
    fingers along the pads' inner faces (x = +-width/2) up to the pad tips.
    """
    half = width / 2
    z_wrist, z_base, z_tip = -PAD_CENTER_Z, FINGER_BOTTOM_Z - PAD_CENTER_Z, PAD_LENGTH / 2
    start = np.array([[0.0, 0.0, z_wrist], [-half, 0.0, z_base], [+half, 0.0, z_base], [-half, 0.0, z_base]])
    end = np.array([[0.0, 0.0, z_base], [+half, 0.0, z_base], [+half, 0.0, z_tip], [-half, 0.0, z_tip]])
    return start, end


def grasp_segments(candidate: GraspCandidate) -> tuple[np.ndarray, np.ndarray]:
    """The candidate's outline in the frame its pose is expressed in (W from the sampler)."""
    rotation, translation = candidate.X_WG[:3, :3], candidate.X_WG[:3, 3]
    start, end = gripper_outline(candidate.width)
    return start @ rotation.T + translation, end @ rotation.T + translation


def score_colors(scores: Sequence[float] | np.ndarray, colormap: str = SCORE_COLORMAP) -> np.ndarray:
    """RGBA (K x 4, in [0, 1]) for scores in [0, 1] through a matplotlib colormap."""
    values = np.asarray(scores, dtype=float).reshape(-1)
    bad = values[~((values >= 0.0) & (values <= 1.0))]
    if bad.size:
        raise FgDrakeError(f"grasp scores must lie in [0, 1] to be coloured, got {bad[0]}")
    return colormaps[colormap](values)


def draw_hand(meshcat: Meshcat, path: str, candidate: GraspCandidate, rgba: Rgba = CHOSEN_RGBA) -> None:
    """The hand's collision boxes (palm, fingers, pads) at the candidate's pose and width, as solids."""
    X_WG = RigidTransform(candidate.X_WG)
    for i, box in enumerate(collision_boxes(candidate.width)):
        box_path = f"{path}/box{i}"
        meshcat.SetObject(box_path, Box(*box.size), rgba)
        meshcat.SetTransform(box_path, X_WG @ RigidTransform(box.center))


def draw_grasps(
    meshcat: Meshcat,
    path: str,
    candidates: Sequence[GraspCandidate],
    scores: Sequence[float] | np.ndarray | None = None,
    chosen: int | None = None,
    colormap: str = SCORE_COLORMAP,
) -> None:
    """Replace whatever is under ``path`` with one outline per candidate (``path``/000, ...) coloured by
    ``scores`` (default: each candidate's own score) and, when ``chosen`` indexes a candidate, its solid hand
    at ``path``/chosen.
    """
    scores = [c.score for c in candidates] if scores is None else scores
    if len(scores) != len(candidates):
        raise FgDrakeError(f"draw_grasps got {len(scores)} scores for {len(candidates)} candidates")
    if chosen is not None and not 0 <= chosen < len(candidates):
        raise FgDrakeError(f"chosen grasp index {chosen} is outside the {len(candidates)} candidates")
    meshcat.Delete(path)
    digits = len(str(max(len(candidates) - 1, 0)))
    for i, (candidate, color) in enumerate(zip(candidates, score_colors(scores, colormap))):
        start, end = grasp_segments(candidate)
        meshcat.SetLineSegments(f"{path}/{i:0{digits}d}", start.T, end.T, 2.0, Rgba(*color))
    if chosen is not None:
        draw_hand(meshcat, f"{path}/chosen", candidates[chosen])


def clear(meshcat: Meshcat, path: str) -> None:
    """Remove everything drawn under ``path`` (grasps, clouds, labels)."""
    meshcat.Delete(path)
