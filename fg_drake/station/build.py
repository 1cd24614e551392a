"""Build the simulated station — Gen3 + 2F-85, table, objects, cameras, drivers — as one Drake Diagram.

The station is the "hardware": its input ports take commands (arm desired state, gripper width and force) and
its output ports give what a real robot would report (arm and gripper state, camera images and poses) plus
simulation-only ground truth (body poses, contact results) for scoring. Controllers are wired outside it.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.geometry import Meshcat, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import ModelDirectives, ProcessModelDirectives
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource
from pydrake.systems.sensors import CameraConfig
from pydrake.visualization import ApplyVisualizationConfig

from fg_drake.errors import PhysicsDiverged, ScenarioError
from fg_drake.objects.sdf_export import PART_LABEL_BASE, assign_part_labels
from fg_drake.scenario import ARM_JOINTS, Scenario
from fg_drake.station.cameras import add_camera
from fg_drake.station.frame_pose import FramePose
from fg_drake.station.gripper_driver import GripperDriver
from fg_drake.station.parsing import make_parser
from fg_drake.station.scene_objects import SceneObject

ARM_MODEL, GRIPPER_MODEL = "gen3", "gripper"
GRASP_FRAME = "grasp_frame"  # G of fg_drake.grasping.gripper, defined in the gripper model
OBJECT_LABEL_STRIDE = 64  # render labels reserved per annotated object (parts)


@dc.dataclass
class Station:
    """The built diagram and the handles the trial code needs."""

    diagram: Diagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    arm: ModelInstanceIndex
    gripper: ModelInstanceIndex
    objects: dict[str, ModelInstanceIndex]
    scene_objects: list[SceneObject]
    object_labels: dict[str, dict[int, str]]  # object -> render label -> part ("whole" for unannotated)
    cameras: dict[str, CameraConfig]
    meshcat: Meshcat | None


class GravityCompensation(LeafSystem):
    """Feed-forward arm torques that cancel gravity on the arm and the gripper (not on a held object).

    The plant's PD-controlled actuators add this input to their PD law, so position tracking has no sag.
    """

    def __init__(self, plant: MultibodyPlant, arm: ModelInstanceIndex):
        super().__init__()
        self._plant = plant
        self._arm = arm
        self._plant_context = plant.CreateDefaultContext()
        self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self.DeclareVectorOutputPort("arm_torque", plant.num_actuated_dofs(arm), self._calc)

    def _calc(self, context, output) -> None:
        state = self.get_input_port().Eval(context)
        if not np.all(np.isfinite(state)):  # Drake would abort the process on it; a trial can record this
            raise PhysicsDiverged(f"the physics simulation diverged at t = {context.get_time():.3f} s")
        self._plant.SetPositionsAndVelocities(self._plant_context, state)
        tau_g = self._plant.CalcGravityGeneralizedForces(self._plant_context)
        output.SetFromVector(-self._plant.GetVelocitiesFromArray(self._arm, tau_g))


def _check_arm_actuators(plant: MultibodyPlant, arm: ModelInstanceIndex) -> None:
    """Every arm joint needs a PD-controlled actuator (drake:controller_gains in the robot model)."""
    actuated = {plant.get_joint_actuator(a).joint().name(): plant.get_joint_actuator(a)
                for a in plant.GetJointActuatorIndices(arm)}
    for name in ARM_JOINTS:
        if name not in actuated:
            raise ScenarioError(f"robot model '{ARM_MODEL}': joint '{name}' has no actuator")
        if not actuated[name].has_controller():
            raise ScenarioError(
                f"robot model '{ARM_MODEL}': the actuator of '{name}' has no PD gains (drake:controller_gains)"
            )


def build_station(
    scenario: Scenario,
    scene_objects: list[SceneObject],
    initial_poses: list[RigidTransform],
    meshcat: Meshcat | None = None,
) -> Station:
    """Build the station diagram with the objects at their initial poses and the arm at home."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    parser = make_parser(plant)
    try:
        ProcessModelDirectives(ModelDirectives(directives=scenario.directives), plant, parser)
    except RuntimeError as error:
        raise ScenarioError(f"{scenario.source_path}: directives: {error}") from None
    for name in (ARM_MODEL, GRIPPER_MODEL):
        if not plant.HasModelInstanceNamed(name):
            raise ScenarioError(f"{scenario.source_path}: directives: no model named '{name}'")
    arm = plant.GetModelInstanceByName(ARM_MODEL)
    gripper = plant.GetModelInstanceByName(GRIPPER_MODEL)
    objects: dict[str, ModelInstanceIndex] = {}
    object_labels: dict[str, dict[int, str]] = {}
    parser.SetAutoRenaming(True)
    for k, scene_obj in enumerate(scene_objects):
        if scene_obj.sdf_text is not None:
            (instance,) = parser.AddModelsFromString(scene_obj.sdf_text, "sdf")
            body = plant.GetBodyByName(scene_obj.body_name, instance)
            object_labels[scene_obj.name] = {int(body.index()): "whole"}  # the plant labels bodies by index
        else:
            (instance,) = parser.AddModels(str(scene_obj.sdf_path))
            plant.RenameModelInstance(instance, scene_obj.name)
            first = PART_LABEL_BASE + OBJECT_LABEL_STRIDE * k
            object_labels[scene_obj.name] = assign_part_labels(plant, scene_graph, instance, scene_obj.sdf_path, first)
        objects[scene_obj.name] = instance
    plant.Finalize()
    _check_arm_actuators(plant, arm)
    for scene_obj, X_WO in zip(scene_objects, initial_poses):
        body = plant.GetBodyByName(scene_obj.body_name, objects[scene_obj.name])
        plant.SetDefaultFloatingBaseBodyPose(body, X_WO)
    plant.SetDefaultPositions(arm, np.asarray(scenario.robot.home_q))

    # Arm: PD-controlled actuators track the desired state; gravity is fed forward.
    gravity = builder.AddNamedSystem("gravity_compensation", GravityCompensation(plant, arm))
    builder.Connect(plant.get_state_output_port(), gravity.get_input_port())
    builder.Connect(gravity.get_output_port(), plant.get_actuation_input_port(arm))
    builder.ExportInput(plant.get_desired_state_input_port(arm), "arm.desired_state")
    builder.ExportOutput(plant.get_state_output_port(arm), "arm.state")

    # Gripper: force-limited parallel jaw.
    driver = builder.AddNamedSystem("gripper_driver", GripperDriver(plant, gripper))
    builder.Connect(plant.get_state_output_port(gripper), driver.GetInputPort("gripper_state"))
    builder.Connect(driver.GetOutputPort("generalized_force"), plant.get_actuation_input_port(gripper))
    builder.ExportInput(driver.GetInputPort("command_width"), "gripper.command_width")
    builder.ExportInput(driver.GetInputPort("command_force"), "gripper.command_force")
    builder.ExportOutput(plant.get_state_output_port(gripper), "gripper.state")
    builder.ExportOutput(driver.GetOutputPort("measured_width"), "gripper.measured_width")
    builder.ExportOutput(driver.GetOutputPort("measured_force"), "gripper.measured_force")
    tool = builder.AddNamedSystem("grasp_frame_pose", FramePose(plant, plant.GetFrameByName(GRASP_FRAME, gripper)))
    builder.Connect(plant.get_body_poses_output_port(), tool.get_input_port())
    builder.ExportOutput(tool.get_output_port(), "gripper.pose")

    # Objects with PD-controlled joints (a nail in its block, a bottle cap) hold desired state zero: with zero
    # stiffness their damping and effort limit act as joint friction.
    for name, instance in objects.items():
        if plant.num_actuated_dofs(instance):
            zero = builder.AddNamedSystem(f"{name}_joint_rest", ConstantVectorSource(np.zeros(2 * plant.num_actuated_dofs(instance))))
            builder.Connect(zero.get_output_port(), plant.get_desired_state_input_port(instance))

    for name, config in scenario.cameras.items():
        sensor = add_camera(builder, plant, scene_graph, config)
        builder.ExportOutput(sensor.color_image_output_port(), f"{name}.color")
        builder.ExportOutput(sensor.depth_image_32F_output_port(), f"{name}.depth")
        builder.ExportOutput(sensor.label_image_output_port(), f"{name}.label")
        builder.ExportOutput(sensor.body_pose_in_world_output_port(), f"{name}.pose")

    builder.ExportOutput(plant.get_body_poses_output_port(), "body_poses")
    builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")
    if meshcat is not None:
        ApplyVisualizationConfig(scenario.visualization, builder, meshcat=meshcat)
    diagram = builder.Build()
    diagram.set_name("station")
    return Station(
        diagram, plant, scene_graph, arm, gripper, objects, scene_objects, object_labels, dict(scenario.cameras), meshcat
    )
