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
from fg_drake.grasping.ground_truth import GraspLabeler, TablePlane
from fg_drake.grasping.sampler import AntipodalSampler, SamplerConfig
from fg_drake.objects import catalog
from fg_drake.objects.model import AnnotatedObject
from fg_drake.objects.stable_poses import stable_poses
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
    """No pinch across a 20 cm box. The antipodal path's inferred far wall is assumed square to the axis, so a
    seed near a vertical corner can still give an inferred pinch across that corner (which seeds do depends
    on the draw); the edge pinch measures its walls' turn and gives none."""
    cloud, segments = view_of(scenes.box_on_table((0.2, 0.2, 0.2), (0.0, 0.0), yaw_deg=20.0))
    segment = segments[1]
    candidates = AntipodalSampler().sample_all(
        segment.points, segment.normals, cloud.points, TABLE_Z, np.random.default_rng(0)
    )
    assert not [c for c in candidates if c.edge]
    for c in candidates:  # corner pinches only: both contacts within a stroke of one vertical edge
        corner_distances = np.linalg.norm(c.contacts[:, None, :2] - box_corners_xy(0.2, 20.0)[None], axis=2)
        assert c.inferred and np.any(np.all(corner_distances < gripper.MAX_OPENING, axis=0))


def box_corners_xy(size: float, yaw_deg: float) -> np.ndarray:
    """(4, 2) vertical edges of a square box of side ``size`` centred on the origin, turned ``yaw_deg``."""
    yaw = np.radians(yaw_deg)
    rotation = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    return (size / 2) * np.array([[1, 1], [1, -1], [-1, 1], [-1, -1]]) @ rotation.T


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
    with pytest.raises(FgDrakeError, match="edge_normal_deg .* got 120"):
        SamplerConfig(edge_normal_deg=120.0)
    with pytest.raises(FgDrakeError, match="edge_radius"):
        SamplerConfig(edge_radius=0.0)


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


def flat_catalog_object(class_name: str, instance: int, yaw_deg: float) -> AnnotatedObject:
    """A catalog instance in its most likely resting pose, turned by ``yaw_deg``, its parts in W."""
    obj = catalog.generate(class_name, instance)
    X_WO = trimesh.transformations.rotation_matrix(np.radians(yaw_deg), [0, 0, 1]) @ stable_poses(obj)[0][0]
    parts = {name: mesh.copy().apply_transform(X_WO) for name, mesh in obj.parts.items()}
    return AnnotatedObject(obj.class_name, obj.instance_id, parts)


@pytest.mark.parametrize(
    ("class_name", "instance", "yaw_deg"), [("knife", 0, 20.0), ("wooden spoon", 0, -35.0)]
)
def test_flat_utensils_get_edge_pinches_that_clear_the_table(class_name, instance, yaw_deg) -> None:
    """A 1.5-2.5 cm tall utensil lying flat: top-down pinches of its side walls, pads low on the object, every
    box above the table, and the ray-cast close of the ground-truth labeller finds both pads on it."""
    obj = flat_catalog_object(class_name, instance, yaw_deg)
    cloud, segments = view_of(obj.combined_mesh())
    config = SamplerConfig()
    candidates = AntipodalSampler(config).sample(
        segments[1].points, segments[1].normals, cloud.points, TABLE_Z, np.random.default_rng(0)
    )
    assert len(candidates) == config.num_grasps
    labeler = GraspLabeler(obj)
    height = obj.bounds()[1, 2]
    stable = 0
    for c in candidates:
        assert c.edge and c.inferred
        assert c.approach @ [0, 0, -1] == pytest.approx(1.0)  # straight down
        assert abs(c.closing_axis[2]) < 1e-9  # across the object, horizontally
        assert lowest_corner_z(c) >= TABLE_Z + config.table_clearance
        assert not brute_force_hits(c, cloud.points)
        pad_bottom = c.position[2] - gripper.PAD_LENGTH / 2
        assert pad_bottom <= height - config.pad_edge_margin  # the pads reach down the object's side walls
        contact = labeler.contact(c.X_WG, c.width, table=TablePlane.level(TABLE_Z))
        assert "closes on nothing" not in contact.reason and "collides" not in contact.reason, contact.reason
        stable += contact.stable
    assert stable >= len(candidates) // 3


def test_edge_pinches_close_across_a_flat_bar() -> None:
    """A 12 x 2 x 1.5 cm bar turned 30 deg: every edge pinch closes across its 2 cm width, not along it."""
    cloud, segments = view_of(scenes.box_on_table((0.12, 0.02, 0.015), (0.0, 0.0), yaw_deg=30.0))
    config = SamplerConfig()
    candidates = AntipodalSampler(config).sample_all(
        segments[1].points, segments[1].normals, cloud.points, TABLE_Z, np.random.default_rng(1)
    )
    edges = [c for c in candidates if c.edge]
    assert len(edges) >= 50
    across = np.array([-np.sin(np.radians(30.0)), np.cos(np.radians(30.0)), 0.0])
    off_axes = np.degrees(np.arccos(np.abs([c.closing_axis @ across for c in edges])))
    assert np.median(off_axes) <= config.axis_jitter_deg  # the neighbourhood's narrow direction
    assert np.all(off_axes <= np.degrees(config.cone))  # the walls' turn stays inside the friction cone
    for c, off_axis in zip(edges, off_axes):
        # A slab turned by off_axis from across the bar reaches its walls up to extent_radius * tan further out.
        turn = np.radians(off_axis)
        widest = 0.02 / np.cos(turn) + 2 * config.extent_radius * np.tan(turn) + config.segment_voxel
        assert 0.02 - config.segment_voxel <= np.linalg.norm(c.contacts[1] - c.contacts[0]) <= widest
        assert c.position[2] - gripper.PAD_LENGTH / 2 >= TABLE_Z + config.table_clearance


def inferred_pinches_on(mesh: trimesh.Trimesh, seed: int = 0) -> tuple[list[GraspCandidate], GraspLabeler]:
    """The single-view candidates on ``mesh`` alone whose far contact is inferred (no edge pinches), and a
    ground-truth labeller of the mesh."""
    cloud, segments = view_of(mesh)
    candidates = AntipodalSampler().sample_all(
        segments[1].points, segments[1].normals, cloud.points, TABLE_Z, np.random.default_rng(seed)
    )
    labeler = GraspLabeler(AnnotatedObject("cylinder", "0", {"whole": mesh}))
    return [c for c in candidates if c.inferred and not c.edge], labeler


def test_inferred_far_pad_clears_the_hidden_back_of_a_lying_cylinder() -> None:
    """A 7 cm cylinder lying down (a mug or bottle on its side): the single view ends ~0.3 r short of the far
    wall. The near pad keeps width_margin / 2 from the seen seed and the far pad gets the rest of far_margin,
    so the pads close on the object instead of landing on its hidden back."""
    config = SamplerConfig()
    pinches, labeler = inferred_pinches_on(scenes.lying_handle(0.035, 0.12, (0.0, 0.0), yaw_deg=60.0))
    assert len(pinches) >= 50
    for c in pinches:
        near_face = c.position - c.width / 2 * c.closing_axis
        assert (c.contacts[0] - near_face) @ c.closing_axis == pytest.approx(config.width_margin / 2)
        d = np.linalg.norm(c.contacts[1] - c.contacts[0])
        assert c.width == pytest.approx(min(gripper.MAX_OPENING, d + config.far_margin))
    reasons = [labeler.contact(c.X_WG, c.width).reason for c in pinches]
    assert np.mean(["+x collides" in r or "+x is inside" in r for r in reasons]) <= 0.1
    assert np.mean([r == "stable" for r in reasons]) >= 0.6


def test_inferred_pinches_of_an_upright_cylinder_stay_stable() -> None:
    """A 6 cm upright cylinder seen from one side: the far pad, moved out by the far slack, still closes on
    its hidden back (no far-side collision), and the pinches are stable."""
    pinches, labeler = inferred_pinches_on(scenes.upright_cylinder(0.03, 0.10, (0.0, 0.0)))
    assert len(pinches) >= 50
    assert np.mean([labeler.contact(c.X_WG, c.width).stable for c in pinches]) >= 0.8


@pytest.mark.parametrize("yaw_deg", [0.0, 100.0])
def test_pad_contact_check_keeps_the_pinches_that_hold_a_slanted_rim(yaw_deg) -> None:
    """A colander's flared, perforated wall: where the pads will first touch decides whether a rim pinch
    holds. Without the check most non-edge pinches slip by ground truth; with it, the ones kept mostly hold.
    Pooled over four sampler seeds: one seed keeps only 5 to 24 pinches, too few for a fraction."""
    obj = flat_catalog_object("colander", 1, yaw_deg)
    cloud, segments = view_of(obj.combined_mesh())
    labeler = GraspLabeler(obj)
    stable = {}
    for check in (False, True):
        sampler = AntipodalSampler(SamplerConfig(pad_contact_check=check))
        pinches = [
            c
            for seed in range(4)
            for c in sampler.sample_all(
                segments[1].points, segments[1].normals, cloud.points, TABLE_Z, np.random.default_rng(seed)
            )
            if not c.edge
        ]
        assert len(pinches) >= 30
        table = TablePlane.level(TABLE_Z)
        stable[check] = np.mean([labeler.contact(c.X_WG, c.width, table=table).stable for c in pinches])
    assert stable[False] <= 0.2 and stable[True] >= 0.5


def test_rim_pinches_straddle_the_wall_of_a_cup_wider_than_the_stroke() -> None:
    """A 10 cm straight-walled cup (5 mm wall): no pinch spans its body, but the wall's top edge can be held.
    The rim pinches close across the wall from straight above, clear the scene, and hold by ground truth."""
    outer, wall = 0.05, 0.005
    cup = scenes.open_cup(outer, wall, 0.09, (0.0, 0.0))
    cloud, segments = view_of(cup)
    labeler = GraspLabeler(AnnotatedObject("cup", "0", {"whole": cup}))
    found = {}
    for rim in (False, True):
        found[rim] = AntipodalSampler(SamplerConfig(rim_pinch=rim)).sample_all(
            segments[1].points, segments[1].normals, cloud.points, TABLE_Z, np.random.default_rng(0)
        )
    assert found[False] == []
    config = SamplerConfig()
    rims = found[True]
    assert len(rims) >= 10
    for c in rims:
        assert c.edge and c.approach @ [0, 0, -1] == pytest.approx(1.0)
        assert c.width <= config.rim_max_width + config.inferred_margin
        assert abs(np.hypot(*c.position[:2]) - (outer - wall / 2)) <= 0.004  # centred on the wall
        assert abs(c.closing_axis @ np.append(c.position[:2], 0.0) / np.hypot(*c.position[:2])) >= np.cos(
            config.cone
        )  # across the wall, radially
        assert not brute_force_hits(c, cloud.points)
    assert np.mean([labeler.contact(c.X_WG, c.width, table=TablePlane.level(TABLE_Z)).stable for c in rims]) >= 0.5


def test_rim_pinches_hold_a_thin_plate_standing_on_its_edge():
    """A 2 mm plate standing on its edge, 2 cm above the table (a knife in its rack): its top is one voxel of the
    segment wide and its normals point sideways, so only a rim pinch holds it. With ``rim_min_width`` below the
    voxel, rim pinches close across the plate from straight above, raised by ``rim_lifts`` so that the pads
    cover only its top band, and hold by ground truth."""
    length, thick, height, lift = 0.16, 0.002, 0.03, 0.02
    plate = trimesh.creation.box((length, thick, height))
    plate.apply_translation([0.0, 0.0, lift + height / 2])
    cloud, segments = view_of(plate)
    config = SamplerConfig(rim_pinch=True, rim_min_width=0.001, rim_lifts=[0.02, 0.024, 0.028])
    found = AntipodalSampler(config).sample_all(
        segments[1].points, segments[1].normals, cloud.points, TABLE_Z, np.random.default_rng(0)
    )
    stiff = AntipodalSampler(SamplerConfig(rim_pinch=True)).sample_all(
        segments[1].points, segments[1].normals, cloud.points, TABLE_Z, np.random.default_rng(0)
    )
    rims = [c for c in found if c.edge and abs(c.closing_axis[1]) >= np.cos(config.cone)]
    assert len(rims) >= 10 and len(rims) > 2 * len([c for c in stiff if c.edge])
    top = lift + height
    pad_bottoms = [c.position[2] - gripper.PAD_LENGTH / 2 for c in rims]
    assert max(pad_bottoms) >= top - 0.01  # some hold only the top centimetre
    labeler = GraspLabeler(AnnotatedObject("plate", "0", {"whole": plate}))
    stable = [labeler.contact(c.X_WG, c.width, table=TablePlane.level(TABLE_Z)).stable for c in rims]
    assert np.mean(stable) >= 0.5
    for c in rims:
        assert abs(c.position[1]) <= 0.004  # centred on the plate
        assert not brute_force_hits(c, cloud.points)


def test_fallback_gives_the_cup_rim_pinches_and_leaves_found_candidates_alone(cylinder_scene) -> None:
    """Step 7: the cup wider than the stroke, which has no candidate otherwise, gets rim pinches from straight
    above; the cylinder, which has candidates, gets exactly the ones it had without the fallback."""
    cloud, segments = view_of(scenes.open_cup(0.05, 0.005, 0.09, (0.0, 0.0)))
    rims = AntipodalSampler(SamplerConfig(fallback=True)).sample_all(
        segments[1].points, segments[1].normals, cloud.points, TABLE_Z, np.random.default_rng(0)
    )
    assert len(rims) >= 10
    assert all(c.edge and c.approach @ [0, 0, -1] == pytest.approx(1.0) for c in rims)
    cloud, segment = cylinder_scene
    found = {
        fallback: AntipodalSampler(SamplerConfig(fallback=fallback)).sample_all(
            segment.points, segment.normals, cloud.points, TABLE_Z, np.random.default_rng(3)
        )
        for fallback in (False, True)
    }
    assert found[False]
    np.testing.assert_array_equal(stack_poses(found[False]), stack_poses(found[True]))


def test_fallback_relaxes_rim_pinches_then_the_pad_contact_check_then_goes_low() -> None:
    low = SamplerConfig().low_clearance
    steps = [(c.rim_pinch, c.pad_contact_check, c.fallback, c.table_clearance, c.pad_edge_margin)
             for c in SamplerConfig(fallback=True).relaxed()]
    assert steps == [(True, True, False, 0.005, 0.004), (True, False, False, 0.005, 0.004),
                     (True, False, False, low, low)]
    assert [c.pad_contact_check for c in SamplerConfig(fallback=True, rim_pinch=True).relaxed()] == [False, False]
    assert len(list(SamplerConfig(fallback=True, low_clearance=0.0).relaxed())) == 2
    assert list(SamplerConfig().relaxed()) == []
    with pytest.raises(FgDrakeError, match="low_clearance"):
        SamplerConfig(low_clearance=-0.001)


def test_a_wire_lying_flat_gets_only_the_low_fallback_pinches() -> None:
    """A 4 mm wire on the table reaches 1 mm above the 5 mm table clearance, so no pinch fits until the last
    fallback lets the hand down to ``low_clearance``; its pinches then stay clear of the table and the view."""
    cloud, segments = view_of(scenes.lying_handle(0.002, 0.2, (0.0, 0.0), yaw_deg=30.0))
    wire = segments[1]

    def sample(config: SamplerConfig):
        return AntipodalSampler(config).sample_all(wire.points, wire.normals, cloud.points, TABLE_Z,
                                                   np.random.default_rng(0))

    assert sample(SamplerConfig(fallback=True, low_clearance=0.0)) == []
    config = SamplerConfig(fallback=True)
    low = sample(config)
    assert len(low) >= 5
    lowest = np.array([lowest_corner_z(c) for c in low])
    assert np.all(lowest >= TABLE_Z + config.low_clearance - 1e-9)
    assert np.all(lowest < TABLE_Z + config.table_clearance)  # every one needed the low try
    for c in low:
        assert c.edge and c.approach @ [0, 0, -1] == pytest.approx(1.0)  # straight down across the wire
        assert not brute_force_hits(c, cloud.points)
