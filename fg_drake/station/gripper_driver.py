"""Force-limited Robotiq 2F-85 driver: turns (width, force) commands into finger forces for the plant.

The real 2F-85 takes a target opening, a speed and a force limit: it closes at the set speed until it reaches
the target or is stopped by an object, which it then squeezes with the set force. This system reproduces that
on the two prismatic fingers of models/robotiq_2f85 (joint position = half the gap, positive opens):

- the gap follows a speed-limited proportional law, v_des = clip(POSITION_GAIN (w_cmd - w), +-SPEED_MAX);
- each finger's force is a velocity servo on that rate, saturated at the commanded force, so a finger that
  is blocked by an object pushes with exactly the commanded force;
- a spring-damper on the fingers' midpoint stands in for the linkage that keeps the real jaws symmetric.

The velocity servo is stiff (a blocked finger must reach the full force at the full speed error), and the
plant applies actuation explicitly, so stability rests on the fingers' reflected drive inertia (the SDF's
drake:rotor_inertia and drake:gear_ratio): the constructor checks gain, time step and inertia together.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from fg_drake.errors import FgDrakeError
from fg_drake.grasping.gripper import FORCE_MAX, FORCE_MIN, MAX_OPENING, SPEED_MAX

FINGER_JOINTS = ("left_finger_joint", "right_finger_joint")
POSITION_GAIN = 20.0  # 1/s, gap closing rate per metre of gap error (50 ms time constant near the target)
VELOCITY_GAIN = 1.5 * FORCE_MAX / (SPEED_MAX / 2)  # N s/m per finger: full force well before full speed error
CENTERING_STIFFNESS = 2.0e4  # N/m, midpoint spring (10 N of imbalance moves the midpoint 0.5 mm)
MAX_STEP_GAIN = 1.5  # VELOCITY_GAIN * dt / m_eff must stay below this (2 is the explicit stability limit)


class GripperDriver(LeafSystem):
    """Force-limited parallel-jaw driver for the 2F-85 model instance ``gripper`` of ``plant``.

    Input ports: ``gripper_state`` ([q_left, q_right, v_left, v_right], the plant's state output for the
    instance), ``command_width`` (desired gap, m, clamped to [0, MAX_OPENING]), ``command_force`` (N, clamped
    to [FORCE_MIN, FORCE_MAX]). Output ports: ``generalized_force`` (the instance's actuation vector, for
    ``plant.get_actuation_input_port(gripper)``), ``measured_width`` (gap, m), ``measured_force`` (the
    squeezing force the driver applies, N; equal to the contact force once the jaws have stopped on an object).
    """

    def __init__(self, plant: MultibodyPlant, gripper: ModelInstanceIndex) -> None:
        super().__init__()
        name = plant.GetModelInstanceName(gripper)
        joints = []
        for joint_name in FINGER_JOINTS:
            if not plant.HasJointNamed(joint_name, gripper):
                raise FgDrakeError(f"gripper model instance '{name}' has no joint '{joint_name}'")
            joints.append(plant.GetJointByName(joint_name, gripper))
        # Local indices of the fingers in the instance's state and actuation vectors.
        position_starts = sorted(
            plant.get_joint(j).position_start()
            for j in plant.GetJointIndices(gripper)
            if plant.get_joint(j).num_positions() > 0
        )
        self._q_index = [position_starts.index(joint.position_start()) for joint in joints]
        self._num_q = len(position_starts)
        actuators = [plant.get_joint_actuator(a) for a in plant.GetJointActuatorIndices(gripper)]
        actuated = [actuator.joint().index() for actuator in actuators]
        self._u_index = []
        for joint in joints:
            if joint.index() not in actuated:
                raise FgDrakeError(f"gripper model instance '{name}': joint '{joint.name()}' has no actuator")
            self._u_index.append(actuated.index(joint.index()))
        self._num_u = len(actuators)

        finger_mass = min(
            joint.child_body().default_mass()
            + actuators[actuated.index(joint.index())].default_reflected_inertia()
            for joint in joints
        )
        if plant.time_step() > 0 and VELOCITY_GAIN * plant.time_step() / finger_mass > MAX_STEP_GAIN:
            raise FgDrakeError(
                f"gripper model instance '{name}': time step {plant.time_step()} s is too long for a finger "
                f"inertia of {finger_mass:.3g} kg (needs <= {MAX_STEP_GAIN * finger_mass / VELOCITY_GAIN:.2g} s)"
            )
        self._centering_damping = 2.0 * np.sqrt(CENTERING_STIFFNESS * finger_mass)

        self._state = self.DeclareVectorInputPort("gripper_state", 2 * self._num_q)
        self._width = self.DeclareVectorInputPort("command_width", 1)
        self._force = self.DeclareVectorInputPort("command_force", 1)
        self.DeclareVectorOutputPort("generalized_force", self._num_u, self._calc_generalized_force)
        self.DeclareVectorOutputPort("measured_width", 1, self._calc_measured_width)
        self.DeclareVectorOutputPort("measured_force", 1, self._calc_measured_force)

    def _fingers(self, context: Context) -> tuple[np.ndarray, np.ndarray]:
        x = self._state.Eval(context)
        return x[self._q_index], x[[self._num_q + i for i in self._q_index]]

    def _gap_force(self, context: Context) -> float:
        """Force on each finger along its opening direction (negative squeezes), saturated at the command."""
        q, v = self._fingers(context)
        width = float(np.clip(self._width.Eval(context)[0], 0.0, MAX_OPENING))
        force = float(np.clip(self._force.Eval(context)[0], FORCE_MIN, FORCE_MAX))
        rate = float(np.clip(POSITION_GAIN * (width - q.sum()), -SPEED_MAX, SPEED_MAX))
        return float(np.clip(VELOCITY_GAIN * (rate - v.sum()) / 2, -force, force))

    def _calc_generalized_force(self, context: Context, output: BasicVector) -> None:
        q, v = self._fingers(context)
        gap_force = self._gap_force(context)
        # Midpoint along x_B: the left finger opens towards -x, the right towards +x.
        midpoint, midpoint_rate = (q[1] - q[0]) / 2, (v[1] - v[0]) / 2
        centering = -CENTERING_STIFFNESS * midpoint - self._centering_damping * midpoint_rate
        u = np.zeros(self._num_u)
        u[self._u_index[0]] = gap_force - centering
        u[self._u_index[1]] = gap_force + centering
        output.SetFromVector(np.clip(u, -FORCE_MAX, FORCE_MAX))

    def _calc_measured_width(self, context: Context, output: BasicVector) -> None:
        q, _ = self._fingers(context)
        output.SetAtIndex(0, float(q.sum()))

    def _calc_measured_force(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(0, max(0.0, -self._gap_force(context)))
