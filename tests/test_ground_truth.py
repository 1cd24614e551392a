"""Ground-truth grasp labels: the geometric close (contacts, collisions, friction cone) and the task rules."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from fg_drake.errors import FgDrakeError
from fg_drake.grasping import gripper
from fg_drake.grasping.ground_truth import GraspContact, GraspLabeler, TablePlane, label_grasp
from fg_drake.objects.catalog import generate
from fg_drake.objects.custom import load_custom_object
from fg_drake.objects.model import AnnotatedObject
from fg_drake.paths import models_dir
from fg_drake.vocabulary import TASKS


def grasp(x_G, z_G, p_OG) -> np.ndarray:
    """X_OG from the closing axis x_G and the approach axis z_G (both in O) and the grasp centre."""
    x, z = np.asarray(x_G, float), np.asarray(z_G, float)
    X = np.eye(4)
    X[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    X[:3, 3] = p_OG
    return X


SIDE_Y = ([0, 1, 0], [1, 0, 0])  # close along y_O, approach along +x_O


@pytest.fixture(scope="module")
def cup() -> GraspLabeler:
    return GraspLabeler(load_custom_object(models_dir() / "custom_objects" / "example_cup"))


def test_handle_grasp_closes_on_the_handle_only(cup):
    contact = cup.contact(grasp([0, 1, 0], [-1, 0, 0], [0.072, 0, 0.0475]), 0.04, table=TablePlane.level(0.0))
    assert contact.stable, contact.reason
    assert contact.touched_parts == {"handle"}
    assert contact.closed_width == pytest.approx(0.012, abs=0.001)  # the handle's thickness
    assert np.all(np.abs(contact.contacts_O[:, 1]) <= 0.0061)


def test_body_grasp_closes_on_the_body(cup):
    contact = cup.contact(grasp(*SIDE_Y, [0, 0, 0.05]), 0.085, table=TablePlane.level(0.0))
    assert contact.stable, contact.reason
    assert contact.touched_parts == {"body"}
    assert contact.closed_width == pytest.approx(0.080, abs=0.001)


def test_grasp_in_empty_air_is_unstable(cup):
    contact = cup.contact(grasp(*SIDE_Y, [0.5, 0, 0.05]), 0.085, table=TablePlane.level(0.0))
    assert not contact.stable and "closes on nothing" in contact.reason and not contact.touched_parts


def test_grasp_through_the_object_is_unstable(cup):
    contact = cup.contact(grasp(*SIDE_Y, [0.1, 0, 0.05]), 0.085, table=TablePlane.level(0.0))  # palm inside the cup
    assert not contact.stable and "palm" in contact.reason


def test_a_hand_below_the_table_is_unstable(cup):
    side_low = grasp(*SIDE_Y, [0, 0, 0.008])  # the pads reach 3 mm under the cup's bottom
    on_table = cup.contact(side_low, 0.085, table=TablePlane.level(0.0))
    assert not on_table.stable and "table" in on_table.reason
    assert cup.contact(side_low, 0.085, table=None).stable  # a floating cup could be held so


@pytest.mark.parametrize(("half_angle_deg", "stable"), [(15.0, True), (35.0, False)])
def test_contact_normals_must_lie_in_the_friction_cone(half_angle_deg, stable):
    """Pads squeezing a cone touch its slanted side, whose normal tilts by the cone's half-angle (mu 0.5: 26.6 deg)."""
    height = 0.1
    cone = trimesh.creation.cone(
        radius=height * np.tan(np.radians(half_angle_deg)), height=height, sections=64
    )
    labeler = GraspLabeler(AnnotatedObject("cone", "0", {"whole": cone}, annotated=False))
    contact = labeler.contact(grasp([1, 0, 0], [0, 1, 0], [0, 0, height / 2]), 0.085, table=TablePlane.level(0.0))
    assert contact.stable is stable, contact.reason
    if not stable:
        assert "friction cone" in contact.reason


def test_bad_width_is_a_clear_error(cup):
    with pytest.raises(FgDrakeError, match="width"):
        cup.contact(grasp(*SIDE_Y, [0, 0, 0.05]), 0.2)


def test_unannotated_objects_have_no_positive_labels():
    box = AnnotatedObject("brick", "0", {"whole": trimesh.creation.box([0.05, 0.05, 0.05])}, annotated=False)
    labeler = GraspLabeler(box)
    contact = labeler.contact(grasp(*SIDE_Y, [0, 0, 0]), 0.085)
    assert contact.stable and contact.touched_parts == {"whole"}
    assert not labeler.label(contact, "handover").positive


# Task rules on real catalog objects (annotation table from fg_drake.objects.annotations).


@pytest.fixture(scope="module")
def catalog():
    pytest.importorskip("fg_drake.objects.annotations")
    return pytest.importorskip("fg_drake.objects.catalog")


def _mug_grasps(mug: AnnotatedObject) -> tuple[np.ndarray, np.ndarray]:
    """A side grasp on the mug's handle (approach -x_O onto its outer bar) and one across its body."""
    handle, body = mug.parts["handle"].bounds, mug.parts["body"].bounds
    on_handle = grasp([0, 1, 0], [-1, 0, 0], [handle[1, 0] - 0.008, 0, handle.mean(axis=0)[2]])
    on_body = grasp(*SIDE_Y, [body.mean(axis=0)[0], 0, body.mean(axis=0)[2]])
    return on_handle, on_body


def test_mug_handle_is_for_drinking_and_the_body_for_handing_over(catalog):
    mug = catalog.generate("mug", 0)
    on_handle, on_body = _mug_grasps(mug)
    drink = label_grasp(mug, on_handle, 0.04, "drink", table=TablePlane.level(0.0))
    assert drink.stable and drink.touched_parts == {"handle"}, drink.reason
    assert drink.positive, drink.reason
    assert not label_grasp(mug, on_handle, 0.04, "handover", table=TablePlane.level(0.0)).positive
    handover = label_grasp(mug, on_body, 0.085, "handover", table=TablePlane.level(0.0))
    assert handover.stable and handover.touched_parts == {"body"}, handover.reason
    assert handover.positive, handover.reason


def test_an_unstable_close_on_the_right_part_is_compatible_not_positive(catalog):
    """The trials judge perception by the parts and leave the hold to physics; the dataset needs both."""
    labeler = GraspLabeler(catalog.generate("mug", 0))
    slanted = "pad +x contact normal 40 deg off the closing axis (outside the friction cone)"
    on_body = GraspContact(False, slanted, frozenset({"body"}), 0.08, np.zeros((0, 3)))
    handover, drink = labeler.label(on_body, "handover"), labeler.label(on_body, "drink")
    assert handover.compatible and not handover.positive and handover.reason == slanted
    assert not drink.compatible and "not a part to hold for drink" in drink.part_reason
    nothing = GraspContact(False, "pad +x closes on nothing", frozenset(), 0.0, np.zeros((0, 3)))
    assert labeler.label(nothing, "handover").part_reason == "pad +x closes on nothing"


def test_no_grasp_on_a_hammer_is_positive_for_pour(catalog):
    hammer = catalog.generate("hammer", 0)
    labeler = GraspLabeler(hammer)
    (x0, y0, _), (x1, y1, z1) = hammer.bounds()
    top_down = [grasp([0, 1, 0], [0, 0, -1], [x, (y0 + y1) / 2, z1 - 0.01]) for x in np.linspace(x0, x1, 9)]
    labels = [labeler.label_tasks(X_OG, 0.085, ["pour"], table=TablePlane.level(0.0))["pour"] for X_OG in top_down]
    assert (
        sum(label.stable for label in labels) >= 5
    )  # real grasps along the handle and neck, not only misses
    assert not any(label.positive for label in labels)


def test_labelling_25_grasps_for_all_tasks(catalog):
    mug = catalog.generate("mug", 1)
    rng = np.random.default_rng(0)
    center = mug.bounds().mean(axis=0)
    poses = []
    for _ in range(25):
        R = trimesh.transformations.random_rotation_matrix(rng.random(3))
        R[:3, 3] = center + rng.normal(scale=0.02, size=3)
        poses.append(R)
    labeler = GraspLabeler(mug)
    labels = [labeler.label_tasks(X, 0.085, TASKS, table=TablePlane.level(0.0)) for X in poses]
    assert len(labels) == 25 and all(len(row) == 56 for row in labels)


@pytest.mark.parametrize("blade_z_G", [-0.0011, 0.0, 0.0011, 0.0022])
def test_pinch_across_a_2mm_blade_touches_the_blade(catalog, blade_z_G):
    """A top-down pinch across a flat knife's blade (as the sampler's edge pinches are) meets the 2 mm blade
    wherever it lies along the pads: the old 4.5 mm ray rows missed it when it sat between two (2.2 mm)."""
    knife = catalog.generate("knife", 0)
    spine, edge = knife.parts["blade_spine"].bounds, knife.parts["blade_edge"].bounds
    thickness = spine[1, 2] - spine[0, 2]
    assert thickness < 0.0026  # a real thin blade
    x = spine[0, 0] + 0.25 * (spine[1, 0] - spine[0, 0])  # where both outline edges run straight
    z_mid = (spine[0, 2] + spine[1, 2]) / 2
    across = grasp([0, -1, 0], [0, 0, -1], [x, (edge[0, 1] + spine[1, 1]) / 2, z_mid + blade_z_G])
    labeler = GraspLabeler(knife)
    contact = labeler.contact(across, 0.05, table=None)  # the knife lies on stands, clear of the table
    assert contact.stable, contact.reason
    assert contact.touched_parts == {"blade_spine", "blade_edge"}
    assert contact.closed_width == pytest.approx(spine[1, 1] - edge[0, 1], abs=0.001)
    handover = labeler.label(contact, "handover")
    assert not handover.positive and "blade_edge" in handover.reason  # the giver never holds the edge


def test_table_plane_under_an_object_in_any_pose():
    """up_O @ p_O - height is the height of p_O above the table, whatever the object's pose."""
    rng = np.random.default_rng(0)
    X_WO = np.eye(4)
    X_WO[:3, :3] = trimesh.transformations.random_rotation_matrix(rng.random(3))[:3, :3]
    X_WO[:3, 3] = [0.4, -0.1, 0.07]
    plane = TablePlane.under(X_WO, table_z=0.02)
    p_O = rng.normal(size=(5, 3)) * 0.05
    z_W = p_O @ X_WO[2, :3] + X_WO[2, 3]
    assert np.allclose(p_O @ plane.up_O - plane.height, z_W - 0.02)


def test_a_knife_on_its_edge_is_held_by_its_spine():
    """A knife standing on its edge (O's z horizontal) 2 cm above the table, pinched from above on the spine
    band: stable and positive for handover. The table is not the plane z_O = const under it."""
    knife = generate("knife", 1)
    R = trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])  # spine (+y_O) up
    low = float((knife.combined_mesh().vertices @ R[:3, :3].T)[:, 2].min())
    X_WO = R.copy()
    X_WO[2, 3] = 0.02 - low
    spine = knife.parts["blade_spine"]
    top_O = spine.bounds[1, 1]
    x_O = spine.centroid[0]
    pad_bottom_y = top_O - 0.007  # the pads cover the top 7 mm of the blade, all of it spine
    center_O = [x_O, pad_bottom_y + gripper.PAD_LENGTH / 2, spine.centroid[2]]
    X_OG = grasp([0, 0, 1], [0, -1, 0], center_O)  # close across the blade's thickness, approach down (-y_O)
    table = TablePlane.under(X_WO, 0.0)
    label = label_grasp(knife, X_OG, 0.022, "handover", table)
    assert label.positive, label.reason
    assert label.touched_parts == {"blade_spine"}
    level = label_grasp(knife, X_OG, 0.022, "handover", TablePlane.level(0.0))  # z_O = 0: the blade's mid-plane
    assert not level.stable and "table" in level.reason
