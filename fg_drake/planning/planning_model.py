"""The planner's own model of the world: the robot, the gripper and the table, plus obstacles it was told of.

Planning never reads the simulation's plant: it builds this separate RobotDiagram from the scenario's
directives, with the gripper fingers held at a fixed opening, so IK and trajectory optimisation see only what a
real robot would know (its own geometry and the table; perceived obstacles are added as boxes).
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.geometry import Box, CollisionFilterDeclaration, GeometrySet
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import ModelDirectives, ProcessModelDirectives
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import Frame, ModelInstanceIndex
from pydrake.planning import RobotDiagram, RobotDiagramBuilder
from pydrake.systems.framework import Context

from fg_drake.grasping.gripper import MAX_OPENING
from fg_drake.scenario import ARM_JOINTS, Scenario
from fg_drake.station.build import ARM_MODEL, GRASP_FRAME, GRIPPER_MODEL
from fg_drake.station.parsing import make_parser


@dc.dataclass
class PlanningModel:
    """A built planning diagram with handy indices."""

    diagram: RobotDiagram
    context: Context
    plant: MultibodyPlant
    plant_context: Context
    arm: ModelInstanceIndex
    gripper: ModelInstanceIndex
    arm_q_indices: np.ndarray  # where the 7 arm joints sit in the plant's q
    finger_q_indices: np.ndarray
    grasp_frame: Frame
    velocity_limits: np.ndarray  # arm joints, rad/s

    def full_q(self, arm_q: np.ndarray, finger_gap: float = MAX_OPENING) -> np.ndarray:
        """Plant positions for an arm configuration with the fingers at ``finger_gap``."""
        q = np.zeros(self.plant.num_positions())
        q[self.arm_q_indices] = arm_q
        q[self.finger_q_indices] = finger_gap / 2
        return q

    def set_arm(self, arm_q: np.ndarray) -> None:
        self.plant.SetPositions(self.plant_context, self.full_q(arm_q))

    def X_WG(self, arm_q: np.ndarray) -> RigidTransform:
        """Forward kinematics of the grasp frame."""
        self.set_arm(arm_q)
        return self.grasp_frame.CalcPoseInWorld(self.plant_context)

    def min_distance(self, arm_q: np.ndarray) -> float:
        """Smallest signed distance between robot geometry and anything else (m); large when far."""
        self.set_arm(arm_q)
        query = self.plant.get_geometry_query_input_port().Eval(self.plant_context)
        pairs = query.ComputeSignedDistancePairwiseClosestPoints(max_distance=0.05)
        return min((p.distance for p in pairs), default=0.05)


def build_planning_model(scenario: Scenario, obstacles: list[tuple[RigidTransform, np.ndarray]] = ()) -> PlanningModel:
    """Robot + gripper + table from the scenario's directives, and optional box obstacles (pose, size)."""
    builder = RobotDiagramBuilder(time_step=0.0)
    plant = builder.plant()
    ProcessModelDirectives(ModelDirectives(directives=scenario.directives), plant, make_parser(plant))
    for i, (X_WB, size) in enumerate(obstacles):
        plant.RegisterCollisionGeometry(plant.world_body(), X_WB, Box(*size), f"obstacle_{i}", CoulombFriction())
    plant.Finalize()
    arm = plant.GetModelInstanceByName(ARM_MODEL)
    gripper = plant.GetModelInstanceByName(GRIPPER_MODEL)
    _filter_gripper_internal(builder, plant, gripper)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    arm_joints = [plant.GetJointByName(name, arm) for name in ARM_JOINTS]
    arm_q = np.array([j.position_start() for j in arm_joints])
    finger_q = np.array(
        [plant.get_joint(j).position_start() for j in plant.GetJointIndices(gripper) if plant.get_joint(j).num_positions()]
    )
    velocity_limits = np.array([j.velocity_upper_limits()[0] for j in arm_joints])
    return PlanningModel(
        diagram=diagram,
        context=context,
        plant=plant,
        plant_context=plant_context,
        arm=arm,
        gripper=gripper,
        arm_q_indices=arm_q,
        finger_q_indices=finger_q,
        grasp_frame=plant.GetFrameByName(GRASP_FRAME, gripper),
        velocity_limits=velocity_limits,
    )


def _filter_gripper_internal(builder: RobotDiagramBuilder, plant: MultibodyPlant, gripper: ModelInstanceIndex) -> None:
    """The gripper's own links and the wrist touch by design; do not count them as collisions."""
    arm = plant.GetModelInstanceByName(ARM_MODEL)
    wrist_bodies = {plant.GetFrameByName(name, arm).body().index() for name in ("bracelet_link", "end_effector_link")}
    ids = [plant.GetBodyFrameIdOrThrow(b) for b in (*plant.GetBodyIndices(gripper), *wrist_bodies)]
    builder.scene_graph().collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeWithin(GeometrySet(ids))
    )
