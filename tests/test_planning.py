"""Planning: IK reaches grasp poses, straight-line motions stay on the line, timing respects the velocity limits,
perceived obstacles block paths through them."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix

from fg_drake.paths import scenarios_dir
from fg_drake.perception.cloud import Cloud
from fg_drake.perception.segmentation import Segment
from fg_drake.perception.self_filter import outside_hand
from fg_drake.planning.ik import solve_grasp_frame_ik, straight_line_ik
from fg_drake.planning.motion import path_is_free, timed_path
from fg_drake.planning.obstacles import obstacle_boxes
from fg_drake.planning.planning_model import build_planning_model
from fg_drake.scenario import load_scenario

DOWN = RotationMatrix.MakeXRotation(np.pi)  # z_G pointing down: a top grasp


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(scenarios_dir() / "quickstart.yaml")


@pytest.fixture(scope="module")
def model(scenario):
    return build_planning_model(scenario)


def test_ik_reaches_a_top_grasp(model, scenario):
    target = RigidTransform(DOWN, [0.5, 0.05, 0.08])
    q = solve_grasp_frame_ik(model, target, np.asarray(scenario.robot.home_q))
    assert q is not None
    reached = model.X_WG(q)
    assert np.linalg.norm(reached.translation() - target.translation()) < 0.0053  # 3 mm box per axis
    # Either orientation of the symmetric parallel-jaw grasp is fine: the approach axes agree.
    assert reached.rotation().col(2) @ target.rotation().col(2) > np.cos(np.deg2rad(2.5))


def test_unreachable_pose_is_none(model, scenario):
    assert solve_grasp_frame_ik(model, RigidTransform(DOWN, [1.5, 0.0, 0.1]), np.asarray(scenario.robot.home_q)) is None


def test_straight_line_stays_on_the_segment(model, scenario):
    start = RigidTransform(DOWN, [0.5, 0.0, 0.20])
    end = RigidTransform(DOWN, [0.5, 0.0, 0.10])
    q0 = solve_grasp_frame_ik(model, start, np.asarray(scenario.robot.home_q), allow_flip=False)
    path = straight_line_ik(model, start, end, q0)
    assert path is not None and len(path) >= 5
    trajectory = timed_path(model, path, 0.5, 0.0)
    for t in np.linspace(trajectory.start_time(), trajectory.end_time(), 25):
        p = model.X_WG(trajectory.value(t).ravel()).translation()
        assert np.hypot(p[0] - 0.5, p[1]) < 0.0045 and 0.095 < p[2] < 0.205


def test_timing_respects_scaled_velocity_limits(model, scenario):
    q_a = np.asarray(scenario.robot.home_q)
    q_b = q_a + np.array([0.8, -0.3, 0.2, 0.5, -0.4, 0.3, 1.0])
    trajectory = timed_path(model, [q_a, q_b], 0.5, 2.0)
    assert trajectory.start_time() == 2.0
    speeds = [np.abs(trajectory.EvalDerivative(t, 1).ravel()) for t in np.linspace(2.0, trajectory.end_time(), 200)]
    assert np.all(np.max(speeds, axis=0) <= 0.5 * model.velocity_limits + 1e-6)


def test_perceived_object_blocks_a_path_through_it(scenario, model):
    points = np.random.default_rng(0).uniform([0.45, -0.03, 0.0], [0.55, 0.03, 0.25], (500, 3))
    segment = Segment(0, points, np.tile([0.0, 0.0, 1.0], (500, 1)), np.zeros((500, 2), int))
    boxes = obstacle_boxes([segment], np.array([0.3, 0.0, 0.55]), 0.0)
    ((_, size),) = boxes
    assert size[0] > 0.10 + 0.02  # stretched away from the camera to cover the unseen back
    blocked = build_planning_model(scenario, boxes)
    home = np.asarray(scenario.robot.home_q)
    left = solve_grasp_frame_ik(model, RigidTransform(DOWN, [0.5, 0.25, 0.12]), home)
    right = solve_grasp_frame_ik(model, RigidTransform(DOWN, [0.5, -0.25, 0.12]), home)
    assert path_is_free(model, [left, right], 0.005)
    assert not path_is_free(blocked, [left, right], 0.005)


def test_hand_points_are_filtered(model, scenario):
    X_WG = model.X_WG(np.asarray(scenario.robot.home_q))
    inside = X_WG.multiply(np.array([[0.0, 0.0, -0.1], [0.045, 0.0, 0.0]]).T).T  # palm, a finger
    far = np.array([[0.5, 0.3, 0.02]])
    cloud = Cloud(np.vstack([inside, far]), np.zeros((3, 2), int))
    kept = outside_hand(cloud, X_WG, 0.085)
    assert np.allclose(kept.points, far)
