"""Obstacles the planner learns from perception: one box per segmented object.

A single view sees only the near side of an object, so each box is the segment's bounds, padded, and stretched
away from the camera (horizontally) by half its visible width to cover the unseen back.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform

from fg_drake.perception.segmentation import Segment

PADDING = 0.01  # m around the seen points


def obstacle_boxes(
    segments: list[Segment], camera_position: np.ndarray, table_z: float
) -> list[tuple[RigidTransform, np.ndarray]]:
    """(X_WB, size) boxes, axis-aligned in the world, from the table top to each segment's top."""
    boxes = []
    for segment in segments:
        lower, upper = segment.bounds[0].copy(), segment.bounds[1].copy()
        away = segment.centroid[:2] - np.asarray(camera_position)[:2]
        away /= max(np.linalg.norm(away), 1e-9)
        depth = 0.5 * float(np.max(upper[:2] - lower[:2]))
        for axis in (0, 1):
            if away[axis] > 0:
                upper[axis] += depth * away[axis]
            else:
                lower[axis] += depth * away[axis]
        lower[:2] -= PADDING
        upper[:2] += PADDING
        lower[2] = table_z + 0.002  # resting on the table, not in it
        upper[2] += PADDING
        boxes.append((RigidTransform((lower + upper) / 2), upper - lower))
    return boxes
