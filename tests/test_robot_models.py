"""The Gen3, 2F-85 and table models against the published numbers (../shared/specs/robots.md) and
fg_drake/grasping/gripper.py, and the assembled station holding and tracking with the built-in PD actuators."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.geometry import Box, SceneGraphInspector
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import LoadModelDirectivesFromString, ProcessModelDirectives
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    AddMultibodyPlantSceneGraph,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from fg_drake.grasping import gripper as geometry
from fg_drake.station.gripper_driver import GripperDriver
from fg_drake.station.parsing import make_parser

GEN3_URL = "package://fg_drake/kinova_gen3/gen3_7dof.urdf"
GRIPPER_URL = "package://fg_drake/robotiq_2f85/robotiq_2f85.sdf"
DIRECTIVES = """  # as fg_drake/scenario.py's default directives
directives:
- add_model: {name: gen3, file: package://fg_drake/kinova_gen3/gen3_7dof.urdf}
- add_weld: {parent: world, child: gen3::base_link}
- add_model: {name: gripper, file: package://fg_drake/robotiq_2f85/robotiq_2f85.sdf}
- add_weld: {parent: gen3::end_effector_link, child: gripper::robotiq_2f85_base_link, X_PC: {rotation: !Rpy {deg: [0, 0, 0]}}}
- add_model: {name: table, file: package://fg_drake/table/table.sdf}
"""
HOME = np.array([0, 0.26179939, np.pi, -2.26892803, 0, 0.95993109, np.pi / 2])
RETRACT = np.array([0, -0.34906585, np.pi, -2.54818071, 0, -0.87266463, np.pi / 2])
PUBLISHED_EE = {  # end_effector_link in base_link (robots.md)
    "zero": (np.zeros(7), [0.0, -0.02486, 1.18738]),
    "home": (HOME, [0.4567, 0.0014, 0.4337]),
    "retract": (RETRACT, [0.1221, 0.0014, 0.3284]),
}
JOINT_LIMITS = {  # name: (position limit or None for continuous, velocity, hard effort limit)
    "joint_1": (None, 1.3963, 105.0),
    "joint_2": (2.2497, 1.3963, 105.0),
    "joint_3": (None, 1.3963, 105.0),
    "joint_4": (2.5796, 1.3963, 105.0),
    "joint_5": (None, 1.2218, 52.0),
    "joint_6": (2.0996, 1.2218, 52.0),
    "joint_7": (None, 1.2218, 52.0),
}


def load_alone(
    url: str, weld: str | None = None
) -> tuple[MultibodyPlant, SceneGraphInspector, ModelInstanceIndex]:
    """One model in its own plant, with frame ``weld`` (if given) welded to the world."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=1e-3)
    (instance,) = make_parser(plant).AddModels(url=url)
    if weld is not None:
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(weld, instance))
    plant.Finalize()
    return plant, scene_graph.model_inspector(), instance


def test_gen3_forward_kinematics_matches_published_positions() -> None:
    plant, _, gen3 = load_alone(GEN3_URL, weld="base_link")
    context = plant.CreateDefaultContext()
    base, ee = plant.GetFrameByName("base_link", gen3), plant.GetFrameByName("end_effector_link", gen3)
    for name, (q, p_expected) in PUBLISHED_EE.items():
        plant.SetPositions(context, gen3, q)
        p = plant.CalcRelativeTransform(context, base, ee).translation()
        assert np.linalg.norm(p - p_expected) < 1e-3, name


def test_gen3_joints_limits_and_mass() -> None:
    plant, _, gen3 = load_alone(GEN3_URL, weld="base_link")
    for name, (limit, velocity, effort) in JOINT_LIMITS.items():
        joint = plant.GetJointByName(name, gen3)
        lower, upper = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
        if limit is None:
            assert upper >= 2 * np.pi - 1e-5 and lower <= -2 * np.pi + 1e-5, name
        else:
            assert (lower, upper) == pytest.approx((-limit, limit)), name
        assert joint.velocity_upper_limits()[0] == pytest.approx(velocity)
        actuator = plant.GetJointActuatorByName(f"{name}_actuator", gen3)
        assert actuator.effort_limit() == pytest.approx(effort)
        assert actuator.has_controller() and actuator.get_controller_gains().p > 0
    for frame in ("base_link", "bracelet_link", "end_effector_link"):
        assert plant.HasFrameNamed(frame, gen3)
    mass = sum(plant.get_body(b).default_mass() for b in plant.GetBodyIndices(gen3))
    assert mass == pytest.approx(8.19, rel=0.01)


def test_gripper_model_matches_shared_geometry() -> None:
    plant, inspector, gripper = load_alone(GRIPPER_URL, weld="robotiq_2f85_base_link")
    context = plant.CreateDefaultContext()
    base = plant.GetFrameByName("robotiq_2f85_base_link", gripper)
    grasp = plant.GetFrameByName("grasp_frame", gripper)
    X_BT = plant.CalcRelativeTransform(context, base, plant.GetFrameByName("tool_frame", gripper))
    X_BG = plant.CalcRelativeTransform(context, base, grasp)
    assert X_BT.IsNearlyEqualTo(RigidTransform([0, 0, geometry.TOOL_FRAME_Z]), 1e-12)
    assert X_BG.IsNearlyEqualTo(RigidTransform([0, 0, geometry.PAD_CENTER_Z]), 1e-12)
    mass = sum(plant.get_body(b).default_mass() for b in plant.GetBodyIndices(gripper))
    assert mass == pytest.approx(geometry.MASS_BASE + 2 * geometry.MASS_FINGER)
    for side in ("left", "right"):
        joint = plant.GetJointByName(f"{side}_finger_joint", gripper)
        assert (joint.position_lower_limits()[0], joint.position_upper_limits()[0]) == (
            0.0,
            geometry.MAX_OPENING / 2,
        )
        assert (
            plant.GetJointActuatorByName(f"{side}_finger_joint", gripper).effort_limit() == geometry.FORCE_MAX
        )

    # Every collision box, posed in G at a few openings, is one of gripper.collision_boxes(width).
    for width in (0.0, 0.04, geometry.MAX_OPENING):
        plant.SetPositions(context, gripper, [width / 2, width / 2])
        expected = geometry.collision_boxes(width)
        found = 0
        for body_index in plant.GetBodyIndices(gripper):
            body = plant.get_body(body_index)
            X_GBody = plant.CalcRelativeTransform(context, grasp, body.body_frame())
            for geometry_id in plant.GetCollisionGeometriesForBody(body):
                shape = inspector.GetShape(geometry_id)
                assert isinstance(shape, Box)
                X_GGeo = X_GBody @ inspector.GetPoseInFrame(geometry_id)
                match = [
                    box
                    for box in expected
                    if np.allclose(box.center, X_GGeo.translation(), atol=1e-6)
                    and np.allclose(box.size, np.abs(X_GGeo.rotation().matrix()) @ shape.size(), atol=1e-6)
                ]
                assert len(match) == 1, (width, inspector.GetName(geometry_id))
                found += 1
        assert found == len(expected)


def build_station() -> tuple[DiagramBuilder, MultibodyPlant]:
    """Plant with the lead's directives (gen3 + gripper + table), the gripper driven open by GripperDriver."""
    builder = DiagramBuilder()
    config = MultibodyPlantConfig(
        time_step=1e-3, discrete_contact_approximation="sap", contact_model="hydroelastic_with_fallback"
    )
    plant, _ = AddMultibodyPlant(config, builder)
    ProcessModelDirectives(LoadModelDirectivesFromString(DIRECTIVES), make_parser(plant))
    plant.Finalize()
    gripper = plant.GetModelInstanceByName("gripper")
    driver = builder.AddSystem(GripperDriver(plant, gripper))
    builder.Connect(plant.get_state_output_port(gripper), driver.GetInputPort("gripper_state"))
    builder.Connect(driver.GetOutputPort("generalized_force"), plant.get_actuation_input_port(gripper))
    for port, value in (("command_width", geometry.MAX_OPENING), ("command_force", geometry.FORCE_DEFAULT)):
        builder.Connect(
            builder.AddSystem(ConstantVectorSource([value])).get_output_port(), driver.GetInputPort(port)
        )
    gen3 = plant.GetModelInstanceByName("gen3")
    builder.Connect(
        builder.AddSystem(ConstantVectorSource(np.zeros(7))).get_output_port(),
        plant.get_actuation_input_port(gen3),
    )
    return builder, plant


def start(diagram: Diagram, plant: MultibodyPlant, q: np.ndarray) -> Simulator:
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    plant.SetPositions(context, plant.GetModelInstanceByName("gen3"), q)
    plant.SetPositions(context, plant.GetModelInstanceByName("gripper"), [geometry.MAX_OPENING / 2] * 2)
    return simulator


@pytest.mark.parametrize("q", [np.zeros(7), HOME, RETRACT], ids=["zero", "home", "retract"])
def test_station_has_no_contact_at_named_poses(q: np.ndarray) -> None:
    builder, plant = build_station()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, plant.GetModelInstanceByName("gen3"), q)
    plant.SetPositions(plant_context, plant.GetModelInstanceByName("gripper"), [geometry.MAX_OPENING / 2] * 2)
    query = plant.get_geometry_query_input_port().Eval(plant_context)
    close = query.ComputeSignedDistancePairwiseClosestPoints(max_distance=0.005)
    names = [(query.inspector().GetName(p.id_A), query.inspector().GetName(p.id_B)) for p in close]
    assert names == []


def test_station_holds_home_pose() -> None:
    builder, plant = build_station()
    gen3 = plant.GetModelInstanceByName("gen3")
    desired = builder.AddSystem(ConstantVectorSource(np.concatenate([HOME, np.zeros(7)])))
    builder.Connect(desired.get_output_port(), plant.get_desired_state_input_port(gen3))
    diagram = builder.Build()
    simulator = start(diagram, plant, HOME)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    ee = plant.GetFrameByName("end_effector_link", gen3)
    p_start = ee.CalcPoseInWorld(context).translation()
    simulator.AdvanceTo(2.0)
    drift = np.linalg.norm(ee.CalcPoseInWorld(context).translation() - p_start)
    assert drift < 2e-3
    tool = plant.GetFrameByName("tool_frame", plant.GetModelInstanceByName("gripper"))
    bracelet = plant.GetFrameByName("bracelet_link", gen3)
    assert np.linalg.norm(
        plant.CalcRelativeTransform(context, bracelet, tool).translation()
    ) == pytest.approx(0.181525, abs=1e-9)


def test_arm_tracks_smooth_trajectory() -> None:
    """Each joint moves 0.4 rad with a raised-cosine profile in 1 s (peak 0.63 rad/s) and stays within
    1.5 mrad of the desired state (gravity sag included: the built-in PD has no feedforward)."""
    builder, plant = build_station()
    gen3 = plant.GetModelInstanceByName("gen3")
    times = np.linspace(0.0, 1.5, 151)
    s = np.clip(times - 0.3, 0.0, 1.0)  # hold 0.3 s, move for 1 s, hold
    profile, rate = 0.2 * (1 - np.cos(np.pi * s)), 0.2 * np.pi * np.sin(np.pi * s) * (s > 0) * (s < 1)
    trajectory = PiecewisePolynomial.CubicHermite(
        times, HOME[:, None] + np.outer(np.ones(7), profile), np.outer(np.ones(7), rate)
    )
    source = builder.AddSystem(TrajectorySource(trajectory, output_derivative_order=1))
    builder.Connect(source.get_output_port(), plant.get_desired_state_input_port(gen3))
    diagram = builder.Build()
    simulator = start(diagram, plant, HOME)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    worst = 0.0
    for t in np.arange(0.01, 1.5, 0.01):
        simulator.AdvanceTo(t)
        worst = max(worst, np.abs(plant.GetPositions(context, gen3) - trajectory.value(t).ravel()).max())
    assert worst < 1.5e-3


def test_table_is_anchored_with_its_top_at_z_zero() -> None:
    plant, inspector, table = load_alone("package://fg_drake/table/table.sdf")
    body = plant.GetBodyByName("table_link", table)
    assert plant.IsAnchored(body)
    (geometry_id,) = plant.GetCollisionGeometriesForBody(body)
    shape = inspector.GetShape(geometry_id)
    X_WGeo = plant.EvalBodyPoseInWorld(plant.CreateDefaultContext(), body) @ inspector.GetPoseInFrame(
        geometry_id
    )
    assert isinstance(shape, Box)
    assert X_WGeo.translation()[2] + shape.height() / 2 == pytest.approx(0.0)
    assert X_WGeo.translation()[0] - shape.width() / 2 < -0.05  # under the Gen3 base at the origin
