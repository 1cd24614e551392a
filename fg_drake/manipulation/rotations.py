"""Rotations the primitives and the scoop's pose search share."""

from __future__ import annotations

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RotationMatrix


def rotation_taking(a: np.ndarray, b: np.ndarray) -> RotationMatrix:
    """The smallest rotation that turns direction ``a`` into ``b`` (about a horizontal axis when opposite)."""
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    axis = np.cross(a, b)
    if np.linalg.norm(axis) < 1e-9:
        if a @ b > 0:
            return RotationMatrix()
        axis = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
    return RotationMatrix(AngleAxis(float(np.arccos(np.clip(a @ b, -1, 1))), axis / np.linalg.norm(axis)))
