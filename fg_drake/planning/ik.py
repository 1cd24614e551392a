"""Inverse kinematics for grasp-frame poses with clearance from the table and known obstacles.

A parallel-jaw grasp is symmetric under a half turn about its approach axis, so both orientations are tried and
the solution nearer the seed configuration wins.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import Solve

from fg_drake.planning.planning_model import PlanningModel

HALF_TURN_Z = RigidTransform(RotationMatrix.MakeZRotation(np.pi))


def solve_grasp_frame_ik(
    model: PlanningModel,
    X_WG: RigidTransform,
    q_seed: np.ndarray,
    *,
    position_tolerance: float = 0.003,
    orientation_tolerance: float = np.deg2rad(2.0),
    min_distance: float | None = 0.005,
    finger_gap: float | None = None,
    allow_flip: bool = True,
) -> np.ndarray | None:
    """Arm joint positions that put the grasp frame at ``X_WG``, or None when no feasible solution was found."""
    targets = [X_WG, X_WG @ HALF_TURN_Z] if allow_flip else [X_WG]
    best: tuple[float, np.ndarray] | None = None
    for target in targets:
        q = _solve_one(model, target, q_seed, position_tolerance, orientation_tolerance, min_distance, finger_gap)
        if q is not None:
            cost = float(np.sum((q - q_seed) ** 2))
            if best is None or cost < best[0]:
                best = (cost, q)
    return None if best is None else best[1]


def _solve_one(
    model: PlanningModel,
    X_WG: RigidTransform,
    q_seed: np.ndarray,
    position_tolerance: float,
    orientation_tolerance: float,
    min_distance: float | None,
    finger_gap: float | None,
) -> np.ndarray | None:
    plant = model.plant
    ik = InverseKinematics(plant, model.plant_context, with_joint_limits=True)
    q = ik.q()
    tol = np.full(3, position_tolerance)
    ik.AddPositionConstraint(
        model.grasp_frame, np.zeros(3), plant.world_frame(), X_WG.translation() - tol, X_WG.translation() + tol
    )
    ik.AddOrientationConstraint(
        plant.world_frame(), X_WG.rotation(), model.grasp_frame, RotationMatrix(), orientation_tolerance
    )
    full_seed = model.full_q(q_seed) if finger_gap is None else model.full_q(q_seed, finger_gap)
    fingers = model.finger_q_indices
    ik.prog().AddBoundingBoxConstraint(full_seed[fingers], full_seed[fingers], q[fingers])
    arm = model.arm_q_indices
    ik.prog().AddQuadraticErrorCost(np.eye(len(arm)), q_seed, q[arm])
    if min_distance is not None:
        ik.AddMinimumDistanceLowerBoundConstraint(min_distance, 0.02)
    ik.prog().SetInitialGuess(q, full_seed)
    result = Solve(ik.prog())
    if not result.is_success():
        return None
    return result.GetSolution(q)[arm]


def straight_line_ik(
    model: PlanningModel,
    X_WStart: RigidTransform,
    X_WEnd: RigidTransform,
    q_start: np.ndarray,
    step: float = 0.02,
    **tolerances: float,
) -> list[np.ndarray] | None:
    """Joint waypoints that keep the grasp frame on the straight segment from X_WStart to X_WEnd (fixed
    orientation), each solved from the previous one; None when a point has no IK solution.

    A joint-space line between the two end configurations can swing the hand centimetres off the segment,
    enough for an open finger to hit the object it approaches.
    """
    p_start, p_end = X_WStart.translation(), X_WEnd.translation()
    count = max(1, int(np.ceil(np.linalg.norm(p_end - p_start) / step)))
    waypoints = [q_start]
    for k in range(1, count + 1):
        p = p_start + (p_end - p_start) * k / count
        q = solve_grasp_frame_ik(
            model, RigidTransform(X_WEnd.rotation(), p), waypoints[-1], min_distance=None, allow_flip=False,
            **tolerances,
        )
        if q is None:
            return None
        waypoints.append(q)
    return waypoints
