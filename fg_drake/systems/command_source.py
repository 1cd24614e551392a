"""A LeafSystem that plays back the current arm trajectory and gripper schedule as station commands.

The trajectory and schedule live in abstract state, so whoever drives the trial (the trial runner today, a
Planner state machine tomorrow) swaps them between simulation segments through the context, and Drake's caches
see the change.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import Context, LeafSystem
from pydrake.trajectories import PiecewisePolynomial

from fg_drake.grasping.gripper import FORCE_DEFAULT, MAX_OPENING


@dc.dataclass(frozen=True)
class GripperStep:
    """From ``time`` on, command this width (m) with this force limit (N)."""

    time: float
    width: float
    force: float = FORCE_DEFAULT


class CommandSource(LeafSystem):
    """Outputs ``arm.desired_state`` (q, v from a PiecewisePolynomial) and the gripper width/force commands."""

    def __init__(self, q_initial: np.ndarray):
        super().__init__()
        q_initial = np.asarray(q_initial, dtype=float)
        hold = PiecewisePolynomial(q_initial.reshape(-1, 1))
        self._nq = q_initial.size
        self._traj_index = self.DeclareAbstractState(AbstractValue.Make(hold))
        self._grip_index = self.DeclareAbstractState(AbstractValue.Make([GripperStep(0.0, MAX_OPENING)]))
        # The commands are a function of time and state only: saying so tells Drake they are not fed through
        # from any input, so a subclass may read the station's outputs without an algebraic loop.
        arm = {self.time_ticket(), self.abstract_state_ticket(self._traj_index)}
        grip = {self.time_ticket(), self.abstract_state_ticket(self._grip_index)}
        self.DeclareVectorOutputPort("arm_desired_state", 2 * self._nq, self._calc_arm, arm)
        self.DeclareVectorOutputPort("gripper_width", 1, self._calc_width, grip)
        self.DeclareVectorOutputPort("gripper_force", 1, self._calc_force, grip)

    def set_arm_trajectory(self, context: Context, trajectory: PiecewisePolynomial) -> None:
        """Replace the arm trajectory (absolute simulation time); it holds its end value afterwards."""
        self.GetMyMutableContextFromRoot(context).get_mutable_abstract_state(self._traj_index).set_value(trajectory)

    def set_gripper_steps(self, context: Context, steps: list[GripperStep]) -> None:
        self.GetMyMutableContextFromRoot(context).get_mutable_abstract_state(self._grip_index).set_value(
            list(steps)
        )

    def _calc_arm(self, context: Context, output) -> None:
        trajectory = context.get_abstract_state(self._traj_index).get_value()
        t = min(max(context.get_time(), trajectory.start_time()), trajectory.end_time())
        q = trajectory.value(t).ravel()
        if trajectory.get_number_of_segments() and trajectory.start_time() <= context.get_time() < trajectory.end_time():
            v = trajectory.EvalDerivative(t, 1).ravel()
        else:
            v = np.zeros(self._nq)
        output.SetFromVector(np.concatenate([q, v]))

    def _current_step(self, context: Context) -> GripperStep:
        steps = context.get_abstract_state(self._grip_index).get_value()
        current = steps[0]
        for step in steps:
            if step.time <= context.get_time():
                current = step
        return current

    def _calc_width(self, context: Context, output) -> None:
        output.SetFromVector([self._current_step(context).width])

    def _calc_force(self, context: Context, output) -> None:
        output.SetFromVector([self._current_step(context).force])
