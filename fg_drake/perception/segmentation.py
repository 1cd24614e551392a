"""Object segments from a world point cloud: table-plane removal, Euclidean clustering, joining the parts an
object hides from itself, normals, and the oracle segmentation that reads the renderer's label image instead.

Normals are oriented toward the camera, so on a single-view cloud they point out of the seen surface; the
grasp sampler relies on that to take the closing axis as the inward normal.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import open3d as o3d
from scipy.spatial import cKDTree

from fg_drake.errors import FgDrakeError
from fg_drake.perception.cloud import Cloud

TABLE_CLEARANCE = 0.005  # m: the plane fit's inlier distance, and what must rise above the plane to be an object


@dataclass
class Segment:
    """One object's points in W with outward (camera-facing) unit normals and source pixels.

    ``label`` is the cluster index (geometric segmentation) or the label id (oracle segmentation).
    """

    label: int
    points: np.ndarray
    normals: np.ndarray
    pixels: np.ndarray

    @property
    def centroid(self) -> np.ndarray:
        return self.points.mean(axis=0)

    @property
    def bounds(self) -> np.ndarray:
        """Axis-aligned bounds in W, shape (2, 3): row 0 the minimum, row 1 the maximum."""
        return np.stack([self.points.min(axis=0), self.points.max(axis=0)])


def _o3d_cloud(points: np.ndarray) -> o3d.geometry.PointCloud:
    return o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, dtype=float)))


def estimate_normals(
    points: np.ndarray, camera_position: np.ndarray, radius: float = 0.01, max_nn: int = 30
) -> np.ndarray:
    """Unit normals from local PCA (open3d), flipped to face ``camera_position`` (p_WC)."""
    pcd = _o3d_cloud(points)
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=radius, max_nn=max_nn))
    pcd.orient_normals_towards_camera_location(np.asarray(camera_position, dtype=float))
    return np.asarray(pcd.normals)


def fit_table_plane(
    points: np.ndarray,
    distance_threshold: float = 0.005,
    num_iterations: int = 1000,
    max_tilt_deg: float = 20.0,
    seed: int = 0,
) -> np.ndarray:
    """The dominant plane (a, b, c, d), a x + b y + c z + d = 0, with (a, b, c) a unit normal toward +z_W.

    RANSAC (open3d ``segment_plane``, seeded for repeatability) then a least-squares refit on the inliers.
    Raises FgDrakeError when the dominant plane is tilted more than ``max_tilt_deg``: it is then not a table.
    """
    if len(points) < 3:
        raise FgDrakeError(f"table plane fit needs at least 3 points, got {len(points)}")
    o3d.utility.random.seed(seed)
    _, inliers = _o3d_cloud(points).segment_plane(distance_threshold, 3, num_iterations)
    inlier_points = np.asarray(points)[inliers]
    center = inlier_points.mean(axis=0)
    normal = np.linalg.svd(inlier_points - center, full_matrices=False)[2][2]
    normal = normal if normal[2] >= 0 else -normal
    tilt = np.degrees(np.arccos(np.clip(normal[2], -1.0, 1.0)))
    if tilt > max_tilt_deg:
        raise FgDrakeError(
            f"dominant plane is tilted {tilt:.1f} deg from horizontal (limit {max_tilt_deg}): no table"
        )
    return np.append(normal, -normal @ center)


def above_plane(points: np.ndarray, plane: np.ndarray, clearance: float) -> np.ndarray:
    """Mask of the points more than ``clearance`` above the plane (the table and what is under it go)."""
    return np.asarray(points) @ plane[:3] + plane[3] > clearance


def cluster(points: np.ndarray, eps: float = 0.01, min_points: int = 10, voxel: float = 0.004) -> np.ndarray:
    """DBSCAN cluster ids per point (-1 for noise).

    DBSCAN runs on a ``voxel`` downsampled copy (its cost grows with density); every input point then takes
    the id of its nearest downsampled point, so segments keep full resolution and their pixels.
    """
    if len(points) == 0:
        return np.zeros(0, dtype=np.int64)
    coarse = _o3d_cloud(points).voxel_down_sample(voxel)
    coarse_labels = np.asarray(coarse.cluster_dbscan(eps=eps, min_points=min_points))
    _, nearest = cKDTree(np.asarray(coarse.points)).query(points)
    return coarse_labels[nearest].astype(np.int64)


def make_segment(
    cloud: Cloud, camera_position: np.ndarray, label: int, normal_radius: float = 0.01
) -> Segment:
    """A Segment from its points, normals estimated on those points alone (no table bleeding into edges)."""
    normals = estimate_normals(cloud.points, camera_position, radius=normal_radius)
    return Segment(label, cloud.points, normals, cloud.pixels)


@dataclass(frozen=True)
class SelfOcclusionJoin:
    """When a smaller cluster counts as a part of a larger one that hides its link (see ``join_self_occluded``).

    A mug lying on its side rests on its handle's tip: seen from above, the body's bulge hides where the handle
    meets it, so clustering returns the handle alone. The two clusters touch in the image (within
    ``pixel_radius``) while in space the smaller one lies behind: at ``min_behind_share`` of the touching pixel
    pairs it is at least ``min_step`` further from the camera. It is joined when it has at most ``max_share`` of
    the larger one's points and comes within ``max_gap`` of it in space (a handle's reach; objects further
    apart are two).
    """

    pixel_radius: float = 2.0
    min_step: float = 0.01  # m
    min_behind_share: float = 0.6
    max_share: float = 0.3
    max_gap: float = 0.06  # m


def _hides(front: Segment, back: Segment, camera_position: np.ndarray, join: SelfOcclusionJoin) -> bool:
    """True when ``front`` touches ``back`` in the image and is nearer the camera where they touch."""
    pairs = cKDTree(front.pixels).query_ball_point(back.pixels, join.pixel_radius)
    back_ids = np.repeat(np.arange(len(back.pixels)), [len(p) for p in pairs])
    if len(back_ids) == 0:
        return False
    front_ids = np.concatenate([np.asarray(p, dtype=np.int64) for p in pairs])
    behind = (np.linalg.norm(back.points[back_ids] - camera_position, axis=1)
              - np.linalg.norm(front.points[front_ids] - camera_position, axis=1)) >= join.min_step
    return bool(np.mean(behind) >= join.min_behind_share)


def join_self_occluded(segments: list[Segment], camera_position: np.ndarray,
                       join: SelfOcclusionJoin = SelfOcclusionJoin()) -> list[Segment]:
    """Segments (largest first) with each part an object hides from itself joined to the rest of it: every
    segment goes to the largest one that hides it (always a larger one, so chains end), and each chain's
    segments become one; the result is again largest first."""
    camera_position = np.asarray(camera_position, dtype=float)
    host: dict[int, int] = {}
    for i, small in enumerate(segments):
        for j, large in enumerate(segments):  # largest first
            if j == i or len(small.points) > join.max_share * len(large.points):
                continue
            if cKDTree(large.points).query(small.points, distance_upper_bound=join.max_gap)[0].min() > join.max_gap:
                continue
            if _hides(large, small, camera_position, join):
                host[i] = j
                break
    groups: dict[int, list[int]] = {}
    for i in range(len(segments)):
        root = i
        while root in host:
            root = host[root]
        groups.setdefault(root, []).append(i)
    joined = [Segment(segments[root].label, *(np.concatenate([getattr(segments[k], name) for k in members])
                                              for name in ("points", "normals", "pixels")))
              for root, members in groups.items()]
    return sorted(joined, key=lambda s: -len(s.points))


def segment_objects(
    cloud: Cloud,
    camera_position: np.ndarray,
    table_clearance: float = TABLE_CLEARANCE,
    eps: float = 0.01,
    min_segment_points: int = 50,
    seed: int = 0,
    join: SelfOcclusionJoin | None = SelfOcclusionJoin(),
    clearance: float | None = None,
) -> tuple[np.ndarray, list[Segment]]:
    """The table plane (fit with inliers within ``table_clearance``) and the object segments more than
    ``clearance`` above it (default ``table_clearance``), largest first (geometric segmentation); with ``join``,
    the parts an object hides from itself are joined to it (``join_self_occluded``)."""
    plane = fit_table_plane(cloud.points, distance_threshold=table_clearance, seed=seed)
    objects = cloud.select(above_plane(cloud.points, plane, table_clearance if clearance is None else clearance))
    labels = cluster(objects.points, eps=eps)
    ids, counts = np.unique(labels[labels >= 0], return_counts=True)
    kept = [i for i, n in sorted(zip(ids, counts), key=lambda item: -item[1]) if n >= min_segment_points]
    segments = [make_segment(objects.select(labels == i), camera_position, k) for k, i in enumerate(kept)]
    return plane, segments if join is None else join_self_occluded(segments, camera_position, join)


def oracle_segments(
    cloud: Cloud,
    label_image: np.ndarray,
    camera_position: np.ndarray,
    labels: Iterable[int] | None = None,
    min_segment_points: int = 20,
) -> dict[int, Segment]:
    """Segments read from the renderer's label image: label id -> Segment.

    ``labels`` restricts the result to those ids (the objects); without it every id seen is returned, so
    pass the object ids to leave out the table, the robot and Drake's reserved labels.
    """
    image = np.asarray(label_image)
    if image.ndim == 3 and image.shape[2] == 1:
        image = image[:, :, 0]
    per_point = cloud.lookup(image).astype(np.int64)
    wanted = np.unique(per_point) if labels is None else np.asarray(list(labels), dtype=np.int64)
    segments = {}
    for label in wanted:
        mask = per_point == label
        if mask.sum() >= min_segment_points:
            segments[int(label)] = make_segment(cloud.select(mask), camera_position, int(label))
    return segments
