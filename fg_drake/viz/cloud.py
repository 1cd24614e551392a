"""Point clouds (a segment, the cropped scene) drawn in meshcat through a pydrake PointCloud."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Meshcat, Rgba
from pydrake.perception import BaseField, Fields, PointCloud

from fg_drake.errors import FgDrakeError

CLOUD_RGBA = Rgba(0.1, 0.6, 0.9, 1.0)  # used when no per-point colours are given


def _rgb_bytes(colors: np.ndarray, count: int) -> np.ndarray:
    """Per-point colours as 3 x N uint8: uint8 input is taken as 0..255, anything else as floats in [0, 1]."""
    colors = np.asarray(colors)
    if colors.ndim != 2 or colors.shape[0] != count or colors.shape[1] not in (3, 4):
        raise FgDrakeError(
            f"cloud colours must be N x 3 or N x 4 for {count} points, got shape {colors.shape}"
        )
    if colors.dtype == np.uint8:
        return colors[:, :3].T
    return np.round(255 * np.clip(colors[:, :3], 0.0, 1.0)).astype(np.uint8).T


def draw_cloud(
    meshcat: Meshcat,
    path: str,
    points: np.ndarray,
    colors: np.ndarray | None = None,
    point_size: float = 0.003,
) -> None:
    """Show ``points`` (N x 3, in W) at ``path``, coloured per point when ``colors`` is given."""
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3:
        raise FgDrakeError(f"cloud points must be N x 3, got shape {points.shape}")
    fields = BaseField.kXYZs | (BaseField.kRGBs if colors is not None else 0)
    cloud = PointCloud(len(points), Fields(fields))
    cloud.mutable_xyzs()[:] = points.T
    if colors is not None:
        cloud.mutable_rgbs()[:] = _rgb_bytes(colors, len(points))
    meshcat.SetObject(path, cloud, point_size, CLOUD_RGBA)
