"""Batched collision tests of the 2F-85 hand (gripper.collision_boxes) against a scene cloud and the table.

The table is a horizontal plane z = table_z: a hand collides when any corner of its boxes is less than
``clearance`` above it. Scene points in that same band are dropped before the point test (they are the
table, and the plane test already keeps every box above the band), so the point test sees the objects only.
The point test finds the cloud points in the bounding spheres of near-cubic pieces of each box (one
cKDTree query per piece for all candidates still free) and checks them against the whole box in G.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d
from scipy.spatial import cKDTree

from fg_drake.grasping import gripper


@dataclass(frozen=True)
class HandBoxes:
    """The hand's boxes in G for K widths: centres and half sizes, each (K, B, 3)."""

    centers: np.ndarray
    half_sizes: np.ndarray


def hand_boxes(widths: np.ndarray) -> HandBoxes:
    """``gripper.collision_boxes`` for many widths at once.

    The box geometry is affine in the width (the fingers and pads slide along x_G), so evaluating it at
    widths 0 and 1 and interpolating is exact and keeps gripper.py the single source of the numbers.
    """
    widths = np.asarray(widths, dtype=float).reshape(-1, 1, 1)
    at0, at1 = gripper.collision_boxes(0.0), gripper.collision_boxes(1.0)
    c0, c1 = np.array([b.center for b in at0]), np.array([b.center for b in at1])
    s0, s1 = np.array([b.size for b in at0]), np.array([b.size for b in at1])
    return HandBoxes(c0 + widths * (c1 - c0), (s0 + widths * (s1 - s0)) / 2)


@dataclass(frozen=True)
class _Piece:
    """A near-cubic piece of box ``box``: its centre in G (K, 3) and bounding-sphere radius (K,)."""

    box: int
    center: np.ndarray
    radius: np.ndarray


def _pieces(boxes: HandBoxes) -> list[_Piece]:
    """The boxes cut along their longest side into pieces no longer than 1.5 times their middle side, in
    the reverse of collision_boxes' order (pads, fingers, palm: near an object the pads hit first)."""
    pieces = []
    for b in reversed(range(boxes.centers.shape[1])):
        half = boxes.half_sizes[:, b]
        long_axis = int(np.argmax(half[0]))
        count = int(np.ceil(half[0, long_axis] / (1.5 * np.sort(half[0])[1])))
        piece_half = half.copy()
        piece_half[:, long_axis] /= count
        for i in range(count):
            center = boxes.centers[:, b].copy()
            center[:, long_axis] += (2 * i + 1 - count) * piece_half[:, long_axis]
            pieces.append(_Piece(b, center, np.linalg.norm(piece_half, axis=1)))
    return pieces


def hand_reach() -> float:
    """The farthest any point of the fully open hand's boxes lies from G's origin (m)."""
    boxes = hand_boxes(np.array([gripper.MAX_OPENING]))
    return float(np.max(np.linalg.norm(np.abs(boxes.centers[0]) + boxes.half_sizes[0], axis=1)))


def lowest_z(X_WG: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """(K,) the lowest world z any box of the hand at X_WG (K, 4, 4) reaches."""
    boxes = hand_boxes(widths)
    R = X_WG[:, :3, :3]
    center_z = np.einsum("kj,kbj->kb", R[:, 2, :], boxes.centers) + X_WG[:, 2, 3, None]
    reach_z = np.einsum("kj,kbj->kb", np.abs(R[:, 2, :]), boxes.half_sizes)
    return np.min(center_z - reach_z, axis=1)


def table_collisions(X_WG: np.ndarray, widths: np.ndarray, table_z: float, clearance: float) -> np.ndarray:
    """(K,) bool: the hand at X_WG (K, 4, 4) reaches below table_z + clearance."""
    return lowest_z(X_WG, widths) < table_z + clearance


class SceneCollision:
    """The scene cloud prepared once (table band removed, optionally cropped to ``region`` and
    voxel-downsampled, KD-tree) for many hand tests.

    ``voxel`` 0 keeps every point, so the test is exact for the given cloud. A voxel grid (for dense
    clouds) replaces points by voxel means, which can sit up to a voxel outside a box that a point of
    the voxel is inside: the test then is approximate by that much.
    """

    def __init__(
        self,
        scene_points: np.ndarray,
        table_z: float,
        clearance: float = 0.005,
        voxel: float = 0.0,
        region: np.ndarray | None = None,
    ):
        self.table_z = float(table_z)
        self.clearance = float(clearance)
        points = np.asarray(scene_points, dtype=float).reshape(-1, 3)
        keep = points[:, 2] >= self.table_z + self.clearance
        if region is not None:  # (2, 3) world box outside which no tested hand reaches
            keep &= np.all((points >= region[0]) & (points <= region[1]), axis=1)
        points = points[keep]
        if voxel > 0 and len(points):
            pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
            points = np.asarray(pcd.voxel_down_sample(voxel).points)
        self.points = points
        self.tree = cKDTree(points) if len(points) else None

    def point_collisions(self, X_WG: np.ndarray, widths: np.ndarray) -> np.ndarray:
        """(K,) bool: some scene point lies inside one of the hand's boxes at X_WG (K, 4, 4).

        The boxes are cut into near-cubic pieces (a long box's bounding sphere holds many points outside
        it) and tested one piece at a time, each on the candidates not yet found in collision.
        """
        K = len(X_WG)
        hits = np.zeros(K, dtype=bool)
        if self.tree is None or K == 0:
            return hits
        boxes = hand_boxes(widths)
        R, p = X_WG[:, :3, :3], X_WG[:, :3, 3]
        R_GW = np.ascontiguousarray(R.transpose(0, 2, 1))  # contiguous rows: the fastest batched product
        box_centers_W = np.einsum("kij,kbj->kbi", R, boxes.centers) + p[:, None, :]
        for piece in _pieces(boxes):
            alive = np.flatnonzero(~hits)
            if len(alive) == 0:
                break
            centers_W = np.einsum("kij,kj->ki", R[alive], piece.center[alive]) + p[alive]
            neighbours = self.tree.query_ball_point(centers_W, piece.radius[alive], return_sorted=False)
            counts = np.fromiter((len(n) for n in neighbours), dtype=np.int64, count=len(neighbours))
            if counts.sum() == 0:
                continue
            point_ids = np.concatenate([np.asarray(n, dtype=np.int64) for n in neighbours if n])
            owners = alive[np.repeat(np.arange(len(alive)), counts)]
            # The whole box decides (pieces only narrow the search), so piece seams lose no point.
            offsets = self.points[point_ids] - box_centers_W[owners, piece.box]
            local = np.einsum("nij,nj->ni", R_GW[owners], offsets)
            inside = np.all(np.abs(local) <= boxes.half_sizes[owners, piece.box], axis=1)
            hits[owners[inside]] = True
        return hits

    def collisions(self, X_WG: np.ndarray, widths: np.ndarray) -> np.ndarray:
        """(K,) bool: the hand hits the table or the scene; the point test runs only where the table is clear."""
        widths = np.asarray(widths, dtype=float)
        hits = table_collisions(X_WG, widths, self.table_z, self.clearance)
        clear = np.flatnonzero(~hits)
        hits[clear] = self.point_collisions(X_WG[clear], widths[clear])
        return hits


def approach_is_clear(
    collision: SceneCollision, X_WG: np.ndarray, widths: np.ndarray, distances: list[float]
) -> np.ndarray:
    """(K,) bool: the open hand, backed off along -z_G by each of ``distances``, touches neither the scene nor
    the table, so the straight approach into the grasp does not push the object or anything beside it."""
    clear = np.ones(len(X_WG), dtype=bool)
    for distance in distances:
        alive = np.flatnonzero(clear)
        if len(alive) == 0:
            break
        backed = X_WG[alive].copy()
        backed[:, :3, 3] -= distance * backed[:, :3, 2]
        clear[alive] = ~collision.collisions(backed, np.asarray(widths)[alive])
    return clear
