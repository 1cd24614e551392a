"""Depth back-projection, depth noise, table removal, clustering and oracle segmentation on ray-cast views."""

from __future__ import annotations

import numpy as np
import pytest
import synthetic_scenes as scenes
from pydrake.math import RigidTransform
from pydrake.systems.sensors import CameraInfo

from fg_drake.errors import FgDrakeError
from fg_drake.perception.cloud import Cloud, Intrinsics, add_depth_noise, crop, depth_to_cloud
from fg_drake.perception.segmentation import (
    Segment,
    above_plane,
    cluster,
    estimate_normals,
    fit_table_plane,
    join_self_occluded,
    oracle_segments,
    segment_objects,
)

TRIAL_EYE, TRIAL_TARGET = (0.30, 0.0, 0.55), (0.53, 0.0, 0.0)  # the TOG trials' observation pose (robot.observe_*)


def plane_depth(intrinsics: Intrinsics, X_WC: np.ndarray, plane_z: float) -> np.ndarray:
    """Exact depth (z_C) of the horizontal plane z = plane_z for every pixel, inf where it is not ahead."""
    rows, cols = np.mgrid[0 : intrinsics.height, 0 : intrinsics.width]
    d_C = np.stack(
        [(cols - intrinsics.cx) / intrinsics.fx, (rows - intrinsics.cy) / intrinsics.fy, np.ones(rows.shape)],
        -1,
    )
    d_Wz = d_C @ X_WC[2, :3]
    with np.errstate(divide="ignore"):
        depth = (plane_z - X_WC[2, 3]) / d_Wz
    return np.where(depth > 0, depth, np.inf).astype(np.float64)


def test_back_projection_is_exact_for_a_known_plane() -> None:
    X_WC = scenes.wrist_camera(height=0.5, pitch_deg=50.0)
    depth = plane_depth(scenes.D435_640x480, X_WC, plane_z=0.02)
    depth[0, :10] = 0.0  # no return
    cloud = depth_to_cloud(depth, scenes.D435_640x480, X_WC)
    assert len(cloud) == np.count_nonzero(np.isfinite(depth) & (depth > 0))
    np.testing.assert_allclose(cloud.points[:, 2], 0.02, atol=1e-9)
    # Each point's pixel holds the depth it came from: its z in the camera frame.
    p_C = (cloud.points - X_WC[:3, 3]) @ X_WC[:3, :3]
    np.testing.assert_allclose(p_C[:, 2], cloud.lookup(depth), rtol=1e-12)
    same = depth_to_cloud(depth[:, :, None], scenes.D435_640x480, RigidTransform(X_WC))
    np.testing.assert_allclose(same.points, cloud.points, atol=1e-12)


def test_intrinsics_from_a_drake_camera_info() -> None:
    info = CameraInfo(640, 480, 385.0, 386.0, 319.5, 239.0)
    assert Intrinsics.from_camera_info(info) == Intrinsics(385.0, 386.0, 319.5, 239.0, 640, 480)


def test_depth_shape_must_match_intrinsics() -> None:
    with pytest.raises(FgDrakeError, match="does not match"):
        depth_to_cloud(np.ones((10, 10)), scenes.D435_640x480, np.eye(4))


def test_crop_keeps_the_workspace_box() -> None:
    X_WC = scenes.wrist_camera()
    cloud = depth_to_cloud(plane_depth(scenes.D435_640x480, X_WC, 0.0), scenes.D435_640x480, X_WC)
    inside = crop(cloud, [-0.1, -0.1, -0.01], [0.1, 0.1, 0.01])
    assert 0 < len(inside) < len(cloud)
    assert np.all(np.abs(inside.points[:, :2]) <= 0.1)
    with pytest.raises(FgDrakeError, match="exceeds"):
        crop(cloud, [0.1, 0, 0], [0.0, 1, 1])


def test_depth_noise_has_the_d435_rms() -> None:
    fx = 385.0
    depth = np.full((200, 200), 1.0, dtype=np.float32)
    depth[0, 0], depth[0, 1] = np.inf, 0.0
    noisy = add_depth_noise(depth, fx, np.random.default_rng(1))
    expected = 1.0**2 * 0.08 / (fx * 0.050)
    residual = noisy[1:] - depth[1:]
    assert np.std(residual) == pytest.approx(expected, rel=0.05)
    assert noisy[0, 0] == np.inf and noisy[0, 1] == 0.0
    np.testing.assert_array_equal(noisy, add_depth_noise(depth, fx, np.random.default_rng(1)))


@pytest.fixture(scope="module")
def two_objects() -> tuple[scenes.View, Cloud]:
    """A cylinder and a box, centres 10 cm apart, seen from the wrist camera, and the view's cloud."""
    objects = [
        scenes.upright_cylinder(0.02, 0.08, (0.0, -0.05)),
        scenes.box_on_table((0.04, 0.04, 0.06), (0.0, 0.05)),
    ]
    view = scenes.render([scenes.table(), *objects], scenes.wrist_camera())
    return view, depth_to_cloud(view.depth, view.intrinsics, view.X_WC)


def test_plane_removal_leaves_the_objects(two_objects) -> None:
    view, cloud = two_objects
    plane = fit_table_plane(cloud.points)
    np.testing.assert_allclose(plane, [0, 0, 1, 0], atol=1e-4)
    kept = above_plane(cloud.points, plane, clearance=0.005)
    labels = cloud.lookup(view.labels)
    assert np.all(labels[kept] != 0)  # nothing of the table (mesh 0) is left
    for object_label in (1, 2):
        on_object = labels == object_label
        assert kept[on_object].mean() > 0.9


def test_tilted_dominant_plane_is_not_a_table() -> None:
    rng = np.random.default_rng(0)
    wall = np.column_stack([rng.uniform(-1, 1, 500), np.zeros(500), rng.uniform(0, 1, 500)])
    with pytest.raises(FgDrakeError, match="tilted"):
        fit_table_plane(wall)


def test_clustering_separates_two_objects_10cm_apart(two_objects) -> None:
    view, cloud = two_objects
    _, segments = segment_objects(cloud, view.camera_position)
    assert len(segments) == 2
    for segment in segments:
        truth = view.labels[segment.pixels[:, 0], segment.pixels[:, 1]]
        assert len(np.unique(truth)) == 1 and truth[0] in (1, 2)
        assert np.all(segment.bounds[0] <= segment.centroid) and np.all(segment.centroid <= segment.bounds[1])
    assert {int(view.labels[tuple(s.pixels[0])]) for s in segments} == {1, 2}


def test_cluster_labels_noise_and_empty_input() -> None:
    points = np.vstack([np.random.default_rng(0).normal(0, 0.003, (200, 3)), [[1.0, 1.0, 1.0]]])
    labels = cluster(points, eps=0.01, min_points=5)
    assert labels[-1] == -1 and len(set(labels[:-1])) == 1
    assert cluster(np.zeros((0, 3))).shape == (0,)


def test_normals_face_the_camera(two_objects) -> None:
    view, cloud = two_objects
    normals = estimate_normals(cloud.points[::7], view.camera_position)
    to_camera = view.camera_position - cloud.points[::7]
    assert np.all(np.einsum("ij,ij->i", normals, to_camera) >= 0)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-9)


def test_oracle_segments_follow_the_label_image(two_objects) -> None:
    view, cloud = two_objects
    segments = oracle_segments(cloud, view.labels[:, :, None], view.camera_position, labels=[1, 2, 7])
    assert set(segments) == {1, 2}
    for label, segment in segments.items():
        assert len(segment.points) == np.count_nonzero(view.labels == label)
        assert segment.label == label and segment.normals.shape == segment.points.shape
    near = crop(cloud, [-0.1, -0.1, -0.01], [0.1, 0.1, 0.1])  # a little of the table
    assert set(oracle_segments(near, view.labels, view.camera_position)) == {0, 1, 2}


def _segments_by_label(view: scenes.View, segments: list) -> list[dict[int, int]]:
    """Per segment, how many of its pixels each rendered mesh holds."""
    return [dict(zip(*np.unique(view.labels[s.pixels[:, 0], s.pixels[:, 1]], return_counts=True))) for s in segments]


def test_a_handle_hidden_under_its_lying_mug_joins_the_body() -> None:
    """A mug on its side rests on its handle's tip; from above, the body's bulge hides where the handle meets
    it, so clustering alone returns the handle as an object of its own and the sampler never sees it."""
    import trimesh

    from fg_drake.objects import catalog
    from fg_drake.objects.stable_poses import stable_poses

    mug = catalog.generate("coffee mug", 9)
    lying, _ = stable_poses(mug)[0]
    X_WO = trimesh.transformations.rotation_matrix(np.pi / 2, [0, 0, 1]) @ lying
    X_WO[:2, 3] += [0.54, 0.0]
    parts = [mug.parts[name].copy().apply_transform(X_WO) for name in ("body", "handle")]
    assert parts[1].bounds[0, 2] < 0.005 < parts[0].bounds[1, 2] - 0.05  # the handle lies low beside the body
    view = scenes.render([scenes.table(), *parts], scenes.look_at(TRIAL_EYE, TRIAL_TARGET))
    cloud = depth_to_cloud(view.depth, view.intrinsics, view.X_WC)
    _, apart = segment_objects(cloud, view.camera_position, join=None)
    assert [set(counts) for counts in _segments_by_label(view, apart)] == [{1}, {2}]
    _, joined = segment_objects(cloud, view.camera_position)
    assert len(joined) == 1
    counts = _segments_by_label(view, joined)[0]
    assert counts[1] == len(apart[0].points) and counts[2] == len(apart[1].points)
    assert len(joined[0].normals) == len(joined[0].points) == len(joined[0].pixels)


@pytest.mark.parametrize("front_height, behind, back_height, joined", [
    (0.06, 0.0, 0.03, True),  # a low piece against its back, partly hidden, 3 cm from its seen top edge: one
    (0.12, 0.04, 0.03, False),  # hidden behind a tall one but 10 cm from its seen top edge: two objects
    (0.12, 0.01, 0.11, False),  # about as much of it seen as of the one in front: an object of its own
])
def test_only_small_pieces_hidden_close_behind_are_joined(front_height: float, behind: float, back_height: float,
                                                          joined: bool) -> None:
    front = scenes.box_on_table((0.04, 0.12, front_height), (0.50, 0.0))
    back = scenes.box_on_table((0.04, 0.08, back_height), (0.54 + behind, 0.01))
    view = scenes.render([scenes.table(), front, back], scenes.look_at(TRIAL_EYE, TRIAL_TARGET))
    cloud = depth_to_cloud(view.depth, view.intrinsics, view.X_WC)
    _, apart = segment_objects(cloud, view.camera_position, join=None)
    assert [set(c) for c in _segments_by_label(view, apart)] == [{1}, {2}]
    _, segments = segment_objects(cloud, view.camera_position)
    assert [set(c) for c in _segments_by_label(view, segments)] == ([{1, 2}] if joined else [{1}, {2}])


def test_a_chain_of_hidden_parts_becomes_one_segment_with_every_point_once() -> None:
    """C hides behind B and B behind A (each touching the next in the image, 2 cm further back): one object."""

    def strip(rows: range, cols: int, depth: float, label: int) -> Segment:
        pixels = np.array([(r, c) for r in rows for c in range(cols)])
        points = np.column_stack([pixels[:, 1] * 0.001, pixels[:, 0] * 0.001, np.full(len(pixels), depth)])
        return Segment(label, points, np.tile([0.0, 0.0, -1.0], (len(points), 1)), pixels)

    a, b, c = strip(range(10), 100, 0.50, 0), strip(range(10, 12), 100, 0.52, 1), strip(range(12, 13), 50, 0.54, 2)
    (joined,) = join_self_occluded([a, b, c], np.zeros(3))
    assert joined.label == 0 and len(joined.points) == len(np.unique(joined.pixels, axis=0)) == 1250
    assert len(join_self_occluded([a, c], np.zeros(3))) == 2  # c does not touch a in the image
