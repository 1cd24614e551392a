"""A scripted hand: runs a primitive's segments in physics without the arm, to test primitives and checks.

The hand is a body on six PD-driven joints (x, y, z, then yaw, pitch, roll) that tracks the segments' hand
poses; the held body (the tool, or the bottle's cap) is welded to it by a SAP weld constraint at the grasp's
X_GO. Everything else (receptacle, beans, joints with friction, contact) is the same physics the robot meets.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import (
    PdControllerGains,
    PrismaticJoint,
    RevoluteJoint,
    SpatialInertia,
    UnitInertia,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from fg_drake.manipulation.checks import CheckResult, Probe, make_check, monitor_with
from fg_drake.manipulation.primitives import Segment
from fg_drake.manipulation.scenes import TaskScene, hold_joint_friction

SECONDS_PER_POSE = 0.35  # at speed 1
GAINS_LINEAR = PdControllerGains(p=3.0e4, d=1.5e3)
GAINS_ANGULAR = PdControllerGains(p=800.0, d=40.0)


@dc.dataclass
class ScriptedRun:
    result: CheckResult
    sim_seconds: float


def _hand_coordinates(X_WG: RigidTransform) -> np.ndarray:
    rpy = RollPitchYaw(X_WG.rotation())
    return np.array([*X_WG.translation(), rpy.yaw_angle(), rpy.pitch_angle(), rpy.roll_angle()])


def _schedule(X_WG0: RigidTransform, segments: list[Segment]) -> tuple[PiecewisePolynomial, list[tuple[float, float]]]:
    """Hand joint targets over time, and the grip-force steps (time, N) the segments ask for."""
    times, knots, grips = [0.0], [_hand_coordinates(X_WG0)], []
    for segment in segments:
        if segment.grip_force is not None:
            grips.append((times[-1], segment.grip_force))
        for X in segment.X_WG:
            q = _hand_coordinates(X)
            q[3:] = knots[-1][3:] + np.angle(np.exp(1j * (q[3:] - knots[-1][3:])))  # unwrap the angles
            times.append(times[-1] + SECONDS_PER_POSE / segment.speed)
            knots.append(q)
        if segment.hold_seconds:
            times.append(times[-1] + segment.hold_seconds)
            knots.append(knots[-1])
    times.append(times[-1] + 0.5)
    knots.append(knots[-1])
    return PiecewisePolynomial.FirstOrderHold(times, np.column_stack(knots)), grips


def run_scripted(scene: TaskScene, X_OG: RigidTransform, X_WO_start: RigidTransform, segments: list[Segment],
                 held_body: str = "", hold_force: float = 60.0, held_parts: frozenset[str] = frozenset(),
                 ) -> ScriptedRun:
    """Simulate the segments with the tool held at X_OG (tool placed at ``X_WO_start``); return the check."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.002, discrete_contact_approximation="sap"), builder)
    parser = Parser(plant)
    instances = {}
    for obj in scene.scene_objects():
        if obj.sdf_text is not None:
            (instances[obj.name],) = parser.AddModelsFromString(obj.sdf_text, "sdf")
        else:
            (instances[obj.name],) = parser.AddModels(str(obj.sdf_path))
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0.5, 0, -0.025]), Box(1.5, 1.5, 0.05),
                                    "table", CoulombFriction(0.8, 0.8))
    hand = _add_hand(plant)
    held = plant.GetBodyByName(held_body or scene.tool.body_name, instances["tool"])
    X_OB = RigidTransform() if not held_body else RigidTransform([0, 0, _cap_height(scene)])
    plant.AddWeldConstraint(hand, RigidTransform(), held, X_OB.inverse() @ X_OG)
    plant.Finalize()
    for obj, X in zip(scene.scene_objects(), [X_WO_start, *scene.poses()[1:]]):
        plant.SetDefaultFloatingBaseBodyPose(plant.GetBodyByName(obj.body_name, instances[obj.name]), X)
    X_WG0 = X_WO_start @ X_OG
    trajectory, grips = _schedule(X_WG0, segments)
    desired = builder.AddSystem(TrajectorySource(trajectory, output_derivative_order=1))
    builder.Connect(desired.get_output_port(), plant.get_desired_state_input_port(plant.GetModelInstanceByName("hand")))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    _set_hand(plant, plant_context, _hand_coordinates(X_WG0))
    hold_joint_friction(plant, context, [instances[n] for n in instances if n in ("tool", "receptacle")])

    def grip_force(ctx) -> float:
        force = hold_force
        for t, f in grips:
            if ctx.get_time() >= t:
                force = f
        return force

    probe = Probe(plant, scene, instances, grip_force)
    check = make_check(probe, held_parts)
    simulator.Initialize()
    monitor_with(simulator, check)
    simulator.AdvanceTo(trajectory.end_time())
    return ScriptedRun(check.result(context), context.get_time())


def _cap_height(scene: TaskScene) -> float:
    return float(scene.tool_object.parts["cap"].bounds[0, 2])


_AXES = ((1, 0, 0), (0, 1, 0), (0, 0, 1))


def _add_hand(plant):
    """Six joints from the world to the hand: three prismatic (x, y, z), then revolute z, y, x."""
    instance = plant.AddModelInstance("hand")
    small = SpatialInertia(0.1, np.zeros(3), UnitInertia.SolidSphere(0.02))
    parent = plant.world_body()
    names = ("x", "y", "z", "yaw", "pitch", "roll")
    axes = (*_AXES, _AXES[2], _AXES[1], _AXES[0])
    for k, (name, axis) in enumerate(zip(names, axes)):
        body = plant.AddRigidBody("hand" if k == 5 else f"hand_{name}", instance, small)
        kind = PrismaticJoint if k < 3 else RevoluteJoint
        joint = plant.AddJoint(kind(f"hand_{name}", parent.body_frame(), body.body_frame(), np.array(axis, float)))
        actuator = plant.AddJointActuator(f"hand_{name}", joint)
        actuator.set_controller_gains(GAINS_LINEAR if k < 3 else GAINS_ANGULAR)
        parent = body
    return parent


def _set_hand(plant, plant_context, q: np.ndarray) -> None:
    for name, value in zip(("x", "y", "z", "yaw", "pitch", "roll"), q):
        joint = plant.GetJointByName(f"hand_{name}")
        if isinstance(joint, PrismaticJoint):
            joint.set_translation(plant_context, value)
        else:
            joint.set_angle(plant_context, value)
