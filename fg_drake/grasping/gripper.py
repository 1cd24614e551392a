"""Robotiq 2F-85 geometry as fg_drake models it: the single source of the numbers that the Drake model
(models/robotiq_2f85/), the grasp sampler, the collision checks and the evaluator's control points share.

Frames (see docs/frames.md):
- B, the gripper base (`robotiq_2f85_base_link`): welded to the Gen3's `end_effector_link` with no offset
  and NO rotation. +z_B points out of the flange (the approach direction) and the pads close along x_B. B is
  Robotiq's own base frame turned -pi/2 about z (Robotiq's fingers move along its y), so welding B unrotated
  is physically Kinova's mounting (+pi/2 about z of Robotiq's frame): the fingers close across the wrist
  camera's view, with the camera offset along +y_E.
- T, the tool frame (`tool_frame`): B translated 0.120 m along +z_B (Kinova's documented tool frame).
- G, the grasp frame (`grasp_frame`): B translated PAD_CENTER_Z along +z_B, axes parallel to B. Its origin is
  midway between the pad centres. +z_G is the approach axis, +x_G the closing axis (the two pads move along
  +-x_G), +y_G runs across the pad width. A grasp is X_WG plus an opening width.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MAX_OPENING = 0.085  # m, finger gap fully open (85 mm stroke)
PAD_WIDTH = 0.022  # m, across the pad (along y_G)
PAD_LENGTH = 0.0375  # m, along the approach axis z_G
PAD_THICKNESS = 0.00635  # m, along the closing axis x_G
PAD_CENTER_Z = 0.130  # m, pad centre above the gripper base (open 2F-85)
TOOL_FRAME_Z = 0.120  # m, Kinova's tool frame above the gripper base
FINGER_THICKNESS = 0.012  # m, finger link behind each pad (along x_G)
FINGER_BOTTOM_Z = 0.055  # m, where the finger links start above the base
PALM_HALF_X = 0.043  # m, housing half-extent along the closing axis
PALM_HALF_Y = 0.034  # m, housing half-extent across
PALM_TOP_Z = 0.060  # m, housing top above the base
MASS_BASE = 0.76  # kg (0.9 kg total)
MASS_FINGER = 0.07  # kg each
FORCE_MIN, FORCE_MAX = 20.0, 235.0  # N, grip force range
FORCE_DEFAULT = 60.0  # N, default commanded grip force
SPEED_MAX = 0.150  # m/s, closing speed upper limit


@dataclass(frozen=True)
class Box:
    """An axis-aligned box in the grasp frame G: centre and full size (m)."""

    center: np.ndarray
    size: np.ndarray


def pad_boxes(width: float) -> tuple[Box, Box]:
    """The two pads in G for a finger gap ``width``: inner faces at x = +-width/2."""
    half = width / 2 + PAD_THICKNESS / 2
    size = np.array([PAD_THICKNESS, PAD_WIDTH, PAD_LENGTH])
    return Box(np.array([+half, 0.0, 0.0]), size), Box(np.array([-half, 0.0, 0.0]), size)


def collision_boxes(width: float) -> list[Box]:
    """Conservative hand geometry in G (palm housing, two finger links, two pads) for a finger gap ``width``.

    Used by the sampler's collision checks against the cloud and the table; it is slightly larger than the
    Drake collision model so that a candidate that passes here also passes in physics.
    """
    z_bottom = FINGER_BOTTOM_Z - PAD_CENTER_Z
    z_top = PAD_LENGTH / 2
    finger_len = z_top - z_bottom
    finger_x = width / 2 + PAD_THICKNESS + FINGER_THICKNESS / 2
    finger_size = np.array([FINGER_THICKNESS, PAD_WIDTH, finger_len])
    finger_z = (z_top + z_bottom) / 2
    palm_size = np.array([2 * PALM_HALF_X, 2 * PALM_HALF_Y, PALM_TOP_Z])
    palm_center = np.array([0.0, 0.0, PALM_TOP_Z / 2 - PAD_CENTER_Z])
    return [
        Box(palm_center, palm_size),
        Box(np.array([+finger_x, 0.0, finger_z]), finger_size),
        Box(np.array([-finger_x, 0.0, finger_z]), finger_size),
        *pad_boxes(width),
    ]


def control_points() -> np.ndarray:
    """The six gripper control points in G (6 x 3), the TaskGrasp/GraspGPT representation mapped onto the 2F-85.

    Order as in the public code: wrist, palm centre, left finger base, left tip, right finger base, right tip.
    TaskGrasp's approach axis +x becomes +z_G and its closing axis y becomes x_G; finger positions use the
    fully open stroke, tips at the pad tips.
    """
    half = MAX_OPENING / 2
    wrist_z = -PAD_CENTER_Z
    palm_z = PALM_TOP_Z - PAD_CENTER_Z
    tip_z = PAD_LENGTH / 2
    return np.array(
        [
            [0.0, 0.0, wrist_z],
            [0.0, 0.0, palm_z],
            [+half, 0.0, palm_z],
            [+half, 0.0, tip_z],
            [-half, 0.0, palm_z],
            [-half, 0.0, tip_z],
        ]
    )
