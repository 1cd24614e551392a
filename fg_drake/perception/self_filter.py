"""Remove the robot's own fingers from a wrist-camera cloud: the robot knows where its hand is."""

from __future__ import annotations

import numpy as np

from fg_drake.grasping.gripper import collision_boxes
from fg_drake.perception.cloud import Cloud, as_matrix

MARGIN = 0.01  # m around the hand boxes


def outside_hand(cloud: Cloud, X_WG, width: float) -> Cloud:
    """The points not inside the (inflated) hand geometry at X_WG with the fingers ``width`` apart."""
    X = as_matrix(X_WG)
    p_G = (cloud.points - X[:3, 3]) @ X[:3, :3]
    inside = np.zeros(len(cloud), dtype=bool)
    for box in collision_boxes(width):
        inside |= np.all(np.abs(p_G - box.center) <= box.size / 2 + MARGIN, axis=1)
    return cloud.select(~inside)
