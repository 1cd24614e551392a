"""The antipodal sampler and the hand collision test on ray-cast single-view clouds."""

from __future__ import annotations

import numpy as np
import pytest
import synthetic_scenes as scenes
import trimesh

from fg_drake.errors import FgDrakeError
from fg_drake.grasping import gripper
from fg_drake.grasping.candidates import GraspCandidate, expressed_in, stack_poses
from fg_drake.grasping.collision import SceneCollision, hand_boxes, table_collisions
from fg_drake.grasping.sampler import AntipodalSampler, SamplerConfig
from fg_drake.perception.cloud import Cloud, depth_to_cloud
from fg_drake.perception.segmentation import Segment, oracle_segments

TABLE_Z = 0.0


def view_of(*objects) -> tuple[Cloud, dict[int, Segment]]:
    """The scene cloud and the oracle segments (label i + 1 is objects[i]) from the wrist camera."""
    view = scenes.render([scenes.table(TABLE_Z), *objects], scenes.wrist_camera())
    cloud = depth_to_cloud(view.depth, view.intrinsics, view.X_WC)
    labels = range(1, len(objects) + 1)
    return cloud, oracle_segments(cloud, view.labels, view.camera_position, labels=labels)


def brute_force_hits(candidate: GraspCandidate, points: np.ndarray) -> bool:
    """Any point inside any of gripper.collision_boxes(width), each point taken into G directly."""
    X = candidate.X_WG
    p_G = (points - X[:3, 3]) @ X[:3, :3]
    return any(
        np.any(np.all(np.abs(p_G - box.center) <= box.size / 2, axis=1))
        for box in gripper.collision_boxes(candidate.width)
    )


def lowest_corner_z(candidate: GraspCandidate) -> float:
    corners = []
    for box in gripper.collision_boxes(candidate.width):
        signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
        corners.append((box.center + signs * box.size / 2) @ candidate.X_WG[:3, :3].T + candidate.X_WG[:3, 3])
    return float(np.min(np.vstack(corners)[:, 2]))


@pytest.fixture(scope="module")
def cylinder_scene() -> tuple[Cloud, Segment]:
    cloud, segments = view_of(
        scenes.upright_cylinder(0.02, 0.12, (0.0, 0.0)), scenes.box_on_table((0.05, 0.05, 0.05), (0.0, 0.09))
    )
    return cloud, segments[1]


def test_candidates_are_collision_free_with_table_and_scene(cylinder_scene) -> None:
    cloud, segment = cylinder_scene
    config = SamplerConfig()
    candidates = AntipodalSampler(config).sample_all(
        segment.points, segment.normals, cloud.points, TABLE_Z, np.random.default_rng(0)
    )
    assert len(candidates) >= 25
    for candidate in candidates[:: max(1, len(candidates) // 15)]:
        assert lowest_corner_z(candidate) >= TABLE_Z + config.table_clearance - 1e-9
        near = cloud.points[np.linalg.norm(cloud.points - candidate.position, axis=1) < 0.2]
        assert not brute_force_hits(candidate, near)  # every scene point, the table's included


def test_cylinder_grasps_close_across_the_axis_within_the_friction_cone(cylinder_scene) -> None:
    cloud, segment = cylinder_scene
    sampler = AntipodalSampler()
    candidates = sampler.sample(
        segment.points, segment.normals, cloud.points, TABLE_Z, np.random.default_rng(3)
    )
    assert len(candidates) == sampler.config.num_grasps
    scores = [c.score for c in candidates]
    assert scores == sorted(scores, reverse=True) and all(0 <= s <= 1 for s in scores)
    for c in candidates:
        assert 0.040 <= c.width <= gripper.MAX_OPENING
        off_perpendicular = np.degrees(np.arcsin(abs(c.closing_axis[2])))
        assert off_perpendicular <= np.degrees(np.arctan(sampler.config.friction))
        R = c.X_WG[:3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-9)
        assert np.linalg.det(R) == pytest.approx(1.0)
        # The pads straddle the cylinder: its axis passes between them.
        axis_offset = np.hypot(*c.position[:2])
        assert axis_offset <= c.width / 2


def test_a_fused_cloud_gives_seen_contacts_across_the_diameter() -> None:
    """With both sides in the cloud (fused views) the opposite contact is found, not inferred."""
    cylinder = scenes.upright_cylinder(0.02, 0.12, (0.0, 0.0))
    points, faces = trimesh.sample.sample_surface_even(cylinder, 4000, seed=0)
    config = SamplerConfig()
    candidates = AntipodalSampler(config).sample(
        points, cylinder.face_normals[faces], points, TABLE_Z, np.random.default_rng(0)
    )
    assert len(candidates) == config.num_grasps
    for c in candidates:
        assert not c.inferred
        assert c.width == pytest.approx(np.linalg.norm(c.contacts[1] - c.contacts[0]) + config.width_margin)
        assert (
            0.040 * np.cos(np.radians(config.axis_jitter_deg)) - 0.002
            <= c.width - config.width_margin
            <= 0.041
        )


def test_object_bigger_than_the_stroke_gives_no_candidates() -> None:
    cloud, segments = view_of(scenes.box_on_table((0.2, 0.2, 0.2), (0.0, 0.0), yaw_deg=20.0))
    segment = segments[1]
    candidates = AntipodalSampler().sample(
        segment.points, segment.normals, cloud.points, TABLE_Z, np.random.default_rng(0)
    )
    assert candidates == []


def test_same_seed_gives_the_same_candidates(cylinder_scene) -> None:
    cloud, segment = cylinder_scene
    sampler = AntipodalSampler()
    runs = [
        sampler.sample(segment.points, segment.normals, cloud.points, TABLE_Z, np.random.default_rng(11))
        for _ in range(2)
    ]
    np.testing.assert_array_equal(stack_poses(runs[0]), stack_poses(runs[1]))
    assert [c.width for c in runs[0]] == [c.width for c in runs[1]]
    other = sampler.sample(segment.points, segment.normals, cloud.points, TABLE_Z, np.random.default_rng(12))
    assert not np.array_equal(stack_poses(other), stack_poses(runs[0]))


def test_empty_segment_and_bad_input() -> None:
    sampler = AntipodalSampler()
    rng = np.random.default_rng(0)
    assert sampler.sample(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), 0.0, rng) == []
    with pytest.raises(FgDrakeError, match="normals"):
        sampler.sample(np.zeros((5, 3)), np.zeros((4, 3)), np.zeros((0, 3)), 0.0, rng)
    with pytest.raises(FgDrakeError, match="sum to 1"):
        SamplerConfig(weight_top=0.5)


def test_hand_boxes_match_the_gripper_geometry() -> None:
    widths = np.array([0.0, 0.031, 0.085])
    boxes = hand_boxes(widths)
    for k, width in enumerate(widths):
        expected = gripper.collision_boxes(width)
        np.testing.assert_allclose(boxes.centers[k], [b.center for b in expected], atol=1e-12)
        np.testing.assert_allclose(2 * boxes.half_sizes[k], [b.size for b in expected], atol=1e-12)


def test_scene_collision_finds_a_point_in_each_box() -> None:
    X = np.eye(4)
    X[2, 3] = 0.5  # well above the table
    width = 0.05
    for box in gripper.collision_boxes(width):
        inside = SceneCollision(box.center[None, :] + X[:3, 3], table_z=0.0, voxel=0.0)
        assert inside.collisions(X[None], np.array([width]))[0]
    gap = SceneCollision(np.array([[0.0, 0.0, 0.5]]), table_z=0.0, voxel=0.0)  # between the pads
    assert not gap.collisions(X[None], np.array([width]))[0]
    low = X.copy()
    low[2, 3] = 0.01
    assert table_collisions(low[None], np.array([width]), 0.0, 0.005)[0]


def test_candidates_move_to_an_object_frame(cylinder_scene) -> None:
    cloud, segment = cylinder_scene
    candidates = AntipodalSampler().sample(
        segment.points, segment.normals, cloud.points, TABLE_Z, np.random.default_rng(0)
    )
    X_WO = np.eye(4)
    X_WO[:3, 3] = [0.1, -0.2, 0.0]
    moved = expressed_in(candidates, np.linalg.inv(X_WO))
    np.testing.assert_allclose(stack_poses(moved)[:, :3, 3], stack_poses(candidates)[:, :3, 3] - X_WO[:3, 3])
    np.testing.assert_allclose(moved[0].contacts, candidates[0].contacts - X_WO[:3, 3])
