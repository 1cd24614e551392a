"""The observation pose: where the arm holds the wrist camera so that it sees the workspace."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import Solve
from pydrake.systems.sensors import CameraConfig

from fg_drake.errors import ScenarioError
from fg_drake.planning.planning_model import PlanningModel
from fg_drake.scenario import Scenario


def solve_observe_pose(model: PlanningModel, scenario: Scenario, camera: CameraConfig) -> np.ndarray:
    """Arm joints that put the camera at ``robot.observe_eye`` looking at ``robot.observe_target``."""
    frame_name = camera.X_PB.base_frame or ""
    model_name, _, local = frame_name.partition("::")
    plant = model.plant
    if not local or not plant.HasModelInstanceNamed(model_name):
        raise ScenarioError(f"cameras.{camera.name}.X_PB.base_frame: '{frame_name}' is not a robot frame")
    frame = plant.GetFrameByName(local, plant.GetModelInstanceByName(model_name))
    X_FC = camera.X_PB.GetDeterministicValue()
    ik = InverseKinematics(plant, model.plant_context, with_joint_limits=True)
    q = ik.q()
    eye = np.asarray(scenario.robot.observe_eye, dtype=float)
    ik.AddPositionConstraint(frame, X_FC.translation(), plant.world_frame(), eye - 0.01, eye + 0.01)
    ik.AddGazeTargetConstraint(
        frame, X_FC.translation(), X_FC.rotation().matrix()[:, 2], plant.world_frame(),
        np.asarray(scenario.robot.observe_target, dtype=float), np.deg2rad(2.0),
    )
    home = np.asarray(scenario.robot.home_q, dtype=float)
    full_home = model.full_q(home)
    fingers = model.finger_q_indices
    ik.prog().AddBoundingBoxConstraint(full_home[fingers], full_home[fingers], q[fingers])
    ik.prog().AddQuadraticErrorCost(np.eye(7), home, q[model.arm_q_indices])
    ik.AddMinimumDistanceLowerBoundConstraint(0.01, 0.02)
    ik.prog().SetInitialGuess(q, full_home)
    result = Solve(ik.prog())
    if not result.is_success():
        raise ScenarioError(
            f"{scenario.source_path}: robot.observe_eye {list(eye)} / observe_target "
            f"{scenario.robot.observe_target}: no arm configuration puts the wrist camera there"
        )
    return result.GetSolution(q)[model.arm_q_indices]
