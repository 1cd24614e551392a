"""The scoop's geometry (fg_drake.manipulation.scoop): the spoon's poses in the pot, without physics."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from fg_drake.manipulation.config import ManipulationConfig
from fg_drake.manipulation.primitives import SCOOP_LIFT, SCOOP_LOW, plan_primitive
from fg_drake.manipulation.scenes import build_task_scene
from fg_drake.manipulation.scoop import RIM_MARGIN, WALL_GAP, SpoonInPot, hand_corners_O, hull_vertices


@pytest.fixture(scope="module", params=[("wooden spoon", 0), ("tablespoon", 0)])
def scooped(request, tmp_path_factory):
    tool, instance = request.param
    config = ManipulationConfig(task="bean_scooping", tool=tool, tool_instance=instance, receptacle="pot")
    scene = build_task_scene(config, np.random.default_rng(0), tmp_path_factory.mktemp("objects"))
    X_OG = RigidTransform(RotationMatrix.MakeXRotation(np.pi), scene.tool_object.parts["handle"].centroid)
    segments = plan_primitive(scene, RigidTransform([0, 0, 0.1]) @ scene.X_WO, X_OG, scene.X_WR, 100.0)
    return scene, X_OG, {s.name: [X @ X_OG.inverse() for X in s.X_WG] for s in segments}


def _points_W(X_WO: RigidTransform, p_O: np.ndarray) -> np.ndarray:
    return p_O @ X_WO.rotation().matrix().T + X_WO.translation()


def test_bowl_stays_in_the_pot_and_handle_and_hand_clear_the_rim(scooped):
    scene, X_OG, poses = scooped
    c, parts = scene.container, scene.tool_object.parts
    floor = scene.X_WR.translation() + [0, 0, c.floor]
    clear_O = np.concatenate([hull_vertices(parts["handle"]), hand_corners_O(X_OG)])
    for X_WO in poses["dip"][-1:] + poses["scoop"] + poses["lift"]:
        bowl = _points_W(X_WO, parts["bowl"].vertices) - floor
        assert np.hypot(bowl[:, 0], bowl[:, 1]).max() <= c.inner_radius - WALL_GAP + 1e-6
        assert bowl[:, 2].min() >= SCOOP_LOW - 1e-6
        clear = _points_W(X_WO, clear_O) - floor
        over = np.hypot(clear[:, 0], clear[:, 1]) >= c.inner_radius - 0.005
        assert clear[over, 2].min() >= c.depth + RIM_MARGIN - 1e-6


def test_scoop_pushes_along_the_floor_to_the_wall_and_levels_on_the_way_up(scooped):
    scene, _, poses = scooped
    c, parts = scene.container, scene.tool_object.parts
    floor = scene.X_WR.translation() + [0, 0, c.floor]
    u_O = parts["bowl"].centroid - parts["handle"].centroid

    def pitch(X_WO: RigidTransform) -> float:
        u = X_WO.rotation() @ u_O
        return float(np.degrees(np.arcsin(-u[2] / np.linalg.norm(u))))

    push = [_points_W(X, parts["bowl"].vertices) - floor for X in poses["scoop"]]
    reach = [np.hypot(b[:, 0], b[:, 1]).max() for b in push]
    assert reach[-1] == pytest.approx(c.inner_radius - WALL_GAP, abs=1e-6)
    assert all(b[:, 2].min() == pytest.approx(SCOOP_LOW, abs=1e-6) for b in push)
    lift = [pitch(X) for X in poses["lift"]]
    assert pitch(poses["scoop"][-1]) > 25.0  # the rim behind forces a steep spoon at the bottom ...
    assert all(a >= b for a, b in itertools.pairwise(lift)) and lift[-1] <= 0.0  # ... levelled on the way up
    top = _points_W(poses["lift"][-1], parts["bowl"].vertices)[:, 2].min() - floor[2]
    assert top == pytest.approx(c.depth + SCOOP_LIFT, abs=1e-6)


def test_a_level_spoon_on_the_floor_hits_the_rim(scooped):
    scene, X_OG, _ = scooped
    parts = scene.tool_object.parts
    u_O = parts["bowl"].centroid - parts["handle"].centroid
    floor = scene.X_WR.translation() + [0, 0, scene.container.floor]
    spoon = SpoonInPot(scene.X_WO.rotation(), u_O, hull_vertices(parts["bowl"]),
                       np.concatenate([hull_vertices(parts["handle"]), hand_corners_O(X_OG)]), floor, scene.container)
    R = scene.container.inner_radius
    assert spoon.rim_clearance(spoon.pose(0.0, SCOOP_LOW, R)) < 0
    steep = spoon.least_pitch(SCOOP_LOW, R - 0.07)
    assert steep >= spoon.least_pitch(SCOOP_LOW, R)  # farther from the wall ahead, nearer the rim behind
    assert spoon.rim_clearance(spoon.pose(steep, SCOOP_LOW, R - 0.07)) >= RIM_MARGIN
