"""Meshcat drawing helpers: outline geometry against gripper.py, score colours, and what lands in meshcat."""

import io

import numpy as np
import pytest
from PIL import Image
from pydrake.geometry import Meshcat, MeshcatParams
from pydrake.math import RigidTransform, RollPitchYaw

from fg_drake.errors import FgDrakeError
from fg_drake.grasping import gripper
from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.viz.cloud import draw_cloud
from fg_drake.viz.grasps import clear, draw_grasps, grasp_segments, gripper_outline, score_colors
from fg_drake.viz.label import GLTF_FROM_DRAKE, _card, draw_label, label_png, label_pose_above


@pytest.fixture(scope="module")
def meshcat():
    params = MeshcatParams()
    params.host = "localhost"
    return Meshcat(params)


def _candidate(X_WG: np.ndarray, width: float = 0.05, score: float = 0.5) -> GraspCandidate:
    return GraspCandidate(X_WG=X_WG, width=width, score=score, contacts=np.zeros((2, 3)))


def test_outline_matches_gripper_geometry():
    width = 0.06
    start, end = gripper_outline(width)
    assert start.shape == end.shape == (4, 3)
    assert np.all(start[:, 1] == 0) and np.all(end[:, 1] == 0)  # drawn in the closing/approach plane
    pad_right, pad_left = gripper.pad_boxes(width)
    inner_faces = sorted(
        [pad_right.center[0] - pad_right.size[0] / 2, pad_left.center[0] + pad_left.size[0] / 2]
    )
    pad_tip = pad_right.center[2] + pad_right.size[2] / 2
    fingers = [(s, e) for s, e in zip(start, end) if s[0] == e[0] != 0]
    assert len(fingers) == 2
    assert np.allclose(sorted(s[0] for s, _ in fingers), inner_faces)
    assert np.allclose(inner_faces, [-width / 2, width / 2])
    assert all(np.isclose(e[2], pad_tip) for _, e in fingers)
    assert all(np.isclose(s[2], gripper.FINGER_BOTTOM_Z - gripper.PAD_CENTER_Z) for s, _ in fingers)
    assert np.isclose(start[:, 2].min(), -gripper.PAD_CENTER_Z)  # the stem starts at the base frame B
    bar = next((s, e) for s, e in zip(start, end) if s[2] == e[2])
    assert np.isclose(abs(bar[1][0] - bar[0][0]), width)


def test_segments_follow_the_grasp_pose():
    X_WG = RigidTransform(RollPitchYaw(0.3, -0.7, 1.2), [0.4, -0.1, 0.2]).GetAsMatrix4()
    candidate = _candidate(X_WG, width=0.04)
    start, end = grasp_segments(candidate)
    tips = end[
        np.isclose(end @ candidate.approach - candidate.position @ candidate.approach, gripper.PAD_LENGTH / 2)
    ]
    expected = {
        tuple(
            np.round(
                candidate.position
                + sign * 0.02 * candidate.closing_axis
                + gripper.PAD_LENGTH / 2 * candidate.approach,
                9,
            )
        )
        for sign in (1, -1)
    }
    assert {tuple(np.round(t, 9)) for t in tips} == expected
    wrist = candidate.position - gripper.PAD_CENTER_Z * candidate.approach
    assert np.allclose(start[0], wrist)


def test_colours_rise_monotonically_with_score():
    rgba = score_colors(np.linspace(0.0, 1.0, 64))
    assert rgba.shape == (64, 4) and np.all(rgba[:, 3] == 1.0)
    luma = rgba[:, :3] @ np.array([0.2126, 0.7152, 0.0722])
    assert np.all(np.diff(luma) > 0)
    assert not np.allclose(rgba[0], rgba[-1])
    for bad in (1.2, -0.1, np.nan):
        with pytest.raises(FgDrakeError, match="scores must lie in"):
            score_colors([0.5, bad])


def test_draw_grasps_replaces_and_clears(meshcat):
    poses = [RigidTransform([0.1 * i, 0.0, 0.1]).GetAsMatrix4() for i in range(12)]
    candidates = [_candidate(X, score=i / 11) for i, X in enumerate(poses)]
    draw_grasps(meshcat, "/test/grasps", candidates, chosen=3)
    assert meshcat.HasPath("/test/grasps/00") and meshcat.HasPath("/test/grasps/11")
    assert all(meshcat.HasPath(f"/test/grasps/chosen/box{i}") for i in range(5))
    draw_grasps(meshcat, "/test/grasps", candidates[:2], scores=[0.1, 0.9])
    assert meshcat.HasPath("/test/grasps/1") and not meshcat.HasPath("/test/grasps/11")
    assert not meshcat.HasPath("/test/grasps/chosen")
    with pytest.raises(FgDrakeError, match="chosen grasp index 5"):
        draw_grasps(meshcat, "/test/grasps", candidates[:2], chosen=5)
    with pytest.raises(FgDrakeError, match="1 scores for 2 candidates"):
        draw_grasps(meshcat, "/test/grasps", candidates[:2], scores=[0.3])
    clear(meshcat, "/test/grasps")
    assert not meshcat.HasPath("/test/grasps")


def test_draw_cloud_checks_shapes(meshcat):
    points = np.random.default_rng(0).uniform(size=(50, 3))
    draw_cloud(meshcat, "/test/cloud/plain", points)
    draw_cloud(meshcat, "/test/cloud/rgb", points, np.full((50, 3), 0.5))
    draw_cloud(meshcat, "/test/cloud/rgba8", points, np.full((50, 4), 200, dtype=np.uint8))
    assert all(meshcat.HasPath(f"/test/cloud/{name}") for name in ("plain", "rgb", "rgba8"))
    with pytest.raises(FgDrakeError, match="N x 3 or N x 4 for 50 points"):
        draw_cloud(meshcat, "/test/cloud/bad", points, np.zeros((49, 3)))
    with pytest.raises(FgDrakeError, match="must be N x 3"):
        draw_cloud(meshcat, "/test/cloud/bad", points[:, :2])


def test_label_card_keeps_the_text_aspect_and_stands_up(meshcat):
    short, long = (Image.open(io.BytesIO(label_png(t))) for t in ("mug", "mug: handover 0.87"))
    assert long.width / long.height > 2 * short.width / short.height
    pixels = np.asarray(long.convert("L"), dtype=float)
    assert pixels.min() < 80 and pixels.max() > 200  # dark type on a light card
    card = _card(long.convert("RGB"), 0.02)
    corners = card.vertices @ GLTF_FROM_DRAKE  # back in Drake's z-up T frame
    assert (
        np.allclose(corners[:, 1], 0)
        and np.isclose(corners[:, 2].min(), 0)
        and np.isclose(corners[:, 2].max(), 0.02)
    )
    assert np.isclose(np.ptp(corners[:, 0]), 0.02 * long.width / long.height)
    X_WT = label_pose_above(np.array([[0.0, 0.0, 0.0], [0.2, 0.4, 0.1]]), clearance=0.03)
    assert np.allclose(X_WT.translation(), [0.1, 0.2, 0.13])
    draw_label(meshcat, "/test/label", "mug\nhandover 0.87", X_WT)
    assert meshcat.HasPath("/test/label")
