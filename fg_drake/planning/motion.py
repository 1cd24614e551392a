"""Joint-space motions: time-scaled within the Gen3's velocity limits, checked for collisions, and planned with
KinematicTrajectoryOptimization when the direct path is blocked.
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np
from pydrake.multibody.inverse_kinematics import MinimumDistanceLowerBoundConstraint
from pydrake.planning import KinematicTrajectoryOptimization
from pydrake.solvers import Solve
from pydrake.trajectories import BsplineTrajectory, PiecewisePolynomial

from fg_drake.planning.planning_model import PlanningModel

MIN_SEGMENT_SECONDS = 0.6
CHECK_STEP = 0.03  # rad between collision checks along a path


def timed_path(
    model: PlanningModel, waypoints: list[np.ndarray], velocity_scale: float, start_time: float
) -> PiecewisePolynomial:
    """A C2 cubic through the waypoints, at rest at both ends.

    Knot times follow each leg's largest joint motion over the scaled velocity limits; the whole is stretched
    by 1.5, the peak-to-mean speed ratio of a rest-to-rest cubic, so no joint exceeds its scaled limit.
    """
    limits = velocity_scale * model.velocity_limits
    legs = [float(np.max(np.abs(q_b - q_a) / limits)) for q_a, q_b in pairwise(waypoints)]
    total = max(MIN_SEGMENT_SECONDS, 1.5 * sum(legs))
    fractions = np.cumsum([0.0, *legs]) / max(sum(legs), 1e-9)
    if sum(legs) < 1e-9:
        fractions = np.linspace(0.0, 1.0, len(waypoints))
    times = start_time + total * fractions
    knots = np.column_stack(waypoints)
    zero = np.zeros(knots.shape[0])
    return PiecewisePolynomial.CubicWithContinuousSecondDerivatives(times, knots, zero, zero)


def path_is_free(model: PlanningModel, waypoints: list[np.ndarray], min_distance: float) -> bool:
    """Straight joint-space legs between waypoints keep at least ``min_distance`` of clearance."""
    for q_a, q_b in pairwise(waypoints):
        steps = max(2, int(np.ceil(np.max(np.abs(q_b - q_a)) / CHECK_STEP)) + 1)
        for s in np.linspace(0.0, 1.0, steps):
            if model.min_distance((1 - s) * q_a + s * q_b) < min_distance:
                return False
    return True


def optimize_transfer(
    model: PlanningModel, q_start: np.ndarray, q_goal: np.ndarray, min_distance: float, num_samples: int = 15
) -> list[np.ndarray] | None:
    """Collision-free joint waypoints from KinematicTrajectoryOptimization, or None when it fails."""
    plant = model.plant
    nq = plant.num_positions()
    full_start, full_goal = model.full_q(q_start), model.full_q(q_goal)
    trajopt = KinematicTrajectoryOptimization(nq, 10)
    prog = trajopt.get_mutable_prog()
    trajopt.AddDurationCost(1.0)
    trajopt.AddPathLengthCost(1.0)
    trajopt.AddPositionBounds(plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits())
    trajopt.AddDurationConstraint(0.5, 20.0)
    trajopt.AddPathPositionConstraint(full_start, full_start, 0.0)
    trajopt.AddPathPositionConstraint(full_goal, full_goal, 1.0)
    trajopt.AddPathVelocityConstraint(np.zeros(nq), np.zeros(nq), 0.0)
    trajopt.AddPathVelocityConstraint(np.zeros(nq), np.zeros(nq), 1.0)
    fingers = model.finger_q_indices
    for i in fingers:
        for k in range(trajopt.num_control_points()):
            prog.AddBoundingBoxConstraint(full_start[i], full_start[i], trajopt.control_points()[i, k])
    collision = MinimumDistanceLowerBoundConstraint(plant, min_distance, model.plant_context, None, 0.02)
    for s in np.linspace(0.0, 1.0, num_samples):
        trajopt.AddPathPositionConstraint(collision, s)
    trajopt.SetInitialGuess(_bspline_guess(trajopt, full_start, full_goal))
    result = Solve(prog)
    if not result.is_success():
        return None
    path = trajopt.ReconstructTrajectory(result)
    samples = np.linspace(path.start_time(), path.end_time(), 8)
    return [path.value(t).ravel()[model.arm_q_indices] for t in samples]


def _bspline_guess(trajopt: KinematicTrajectoryOptimization, q_a: np.ndarray, q_b: np.ndarray) -> BsplineTrajectory:
    """A straight line in joint space as the optimiser's starting B-spline."""
    basis = trajopt.basis()
    n = basis.num_basis_functions()
    control_points = [q_a + (q_b - q_a) * k / (n - 1) for k in range(n)]
    return BsplineTrajectory(basis, [c.reshape(-1, 1) for c in control_points])


def plan_transfer(
    model: PlanningModel, q_start: np.ndarray, q_goal: np.ndarray, min_distance: float
) -> list[np.ndarray] | None:
    """Waypoints from start to goal: the direct joint-space line when it is clear, else an optimised path."""
    direct = [q_start, q_goal]
    if path_is_free(model, direct, min_distance):
        return direct
    return optimize_transfer(model, q_start, q_goal, min_distance)
