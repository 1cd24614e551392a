"""Depth image -> world point cloud, workspace cropping and D435-like depth noise.

The camera frame C follows Drake's convention: +z_C forward (the optical axis), +x_C right, +y_C down in the
image. Pixel (row v, column u) with depth Z back-projects to p_CP = ((u - cx) Z / fx, (v - cy) Z / fy, Z).
Every point keeps its pixel so that colour and label images can be looked up for it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fg_drake.errors import FgDrakeError

D435_BASELINE = 0.050  # m, stereo baseline B (specs/robots.md)
D435_SUBPIXEL = 0.08  # subpixel disparity error s (specs/robots.md)


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics in pixels; the image is ``height`` rows by ``width`` columns."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    @classmethod
    def from_camera_info(cls, info: Any) -> Intrinsics:
        """From a pydrake ``CameraInfo`` (the station's depth camera model)."""
        return cls(
            info.focal_x(), info.focal_y(), info.center_x(), info.center_y(), info.width(), info.height()
        )


@dataclass
class Cloud:
    """World points (N x 3) and the (row, column) pixel each came from (N x 2, int)."""

    points: np.ndarray
    pixels: np.ndarray

    def __len__(self) -> int:
        return len(self.points)

    def select(self, mask: np.ndarray) -> Cloud:
        """The sub-cloud of the points where ``mask`` (bool or index array) selects."""
        return Cloud(self.points[mask], self.pixels[mask])

    def lookup(self, image: np.ndarray) -> np.ndarray:
        """Per-point values of an image of the same size (colour -> N x 3, label -> N)."""
        return np.asarray(image)[self.pixels[:, 0], self.pixels[:, 1]]


def as_matrix(X: Any) -> np.ndarray:
    """A 4 x 4 homogeneous matrix from a numpy array or anything with ``GetAsMatrix4()`` (RigidTransform)."""
    matrix = np.asarray(X.GetAsMatrix4() if hasattr(X, "GetAsMatrix4") else X, dtype=float)
    if matrix.shape != (4, 4):
        raise FgDrakeError(f"pose must be a 4x4 matrix or RigidTransform, got shape {matrix.shape}")
    return matrix


def _depth_array(depth: np.ndarray, intrinsics: Intrinsics) -> np.ndarray:
    """The depth as H x W float (Drake's images are H x W x 1), checked against the intrinsics."""
    array = np.asarray(depth, dtype=float)
    if array.ndim == 3 and array.shape[2] == 1:
        array = array[:, :, 0]
    if array.shape != (intrinsics.height, intrinsics.width):
        raise FgDrakeError(
            f"depth image shape {array.shape} does not match intrinsics {intrinsics.height}x{intrinsics.width}"
        )
    return array


def depth_to_cloud(
    depth: np.ndarray,
    intrinsics: Intrinsics,
    X_WC: Any,
    min_depth: float = 0.0,
    max_depth: float = np.inf,
) -> Cloud:
    """Back-project every valid pixel (finite, > max(0, min_depth), < max_depth) into the world frame."""
    Z = _depth_array(depth, intrinsics)
    valid = np.isfinite(Z) & (Z > max(min_depth, 0.0)) & (Z < max_depth)
    rows, cols = np.nonzero(valid)
    z = Z[rows, cols]
    p_C = np.column_stack(
        [(cols - intrinsics.cx) * z / intrinsics.fx, (rows - intrinsics.cy) * z / intrinsics.fy, z]
    )
    matrix = as_matrix(X_WC)
    p_W = p_C @ matrix[:3, :3].T + matrix[:3, 3]
    return Cloud(p_W, np.column_stack([rows, cols]).astype(np.int64))


def crop(cloud: Cloud, lower: np.ndarray, upper: np.ndarray) -> Cloud:
    """The points inside the axis-aligned world box [lower, upper] (the workspace)."""
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    if np.any(lower > upper):
        raise FgDrakeError(f"workspace box lower {lower.tolist()} exceeds upper {upper.tolist()}")
    inside = np.all((cloud.points >= lower) & (cloud.points <= upper), axis=1)
    return cloud.select(inside)


def add_depth_noise(
    depth: np.ndarray,
    fx: float,
    rng: np.random.Generator,
    baseline: float = D435_BASELINE,
    subpixel: float = D435_SUBPIXEL,
) -> np.ndarray:
    """Gaussian depth noise with the stereo RMS error Z^2 s / (f B) of a D435; pixels without a return stay."""
    Z = np.array(depth, dtype=np.float32)
    valid = np.isfinite(Z) & (Z > 0)
    sigma = Z[valid].astype(float) ** 2 * subpixel / (fx * baseline)
    Z[valid] = (Z[valid] + rng.standard_normal(sigma.shape) * sigma).astype(np.float32)
    return Z
