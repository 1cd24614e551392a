"""The 2F-85 model and GripperDriver in small SAP diagrams: opening, squeezing a 40 mm cylinder with the
commanded force (read from the plant's contact results), and holding a free cylinder against gravity."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import AddMultibodyPlant, ContactResults, MultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from fg_drake.errors import FgDrakeError
from fg_drake.grasping.gripper import MAX_OPENING, PAD_CENTER_Z
from fg_drake.station.gripper_driver import GripperDriver
from fg_drake.station.parsing import make_parser

GRIPPER_URL = "package://fg_drake/robotiq_2f85/robotiq_2f85.sdf"
CYLINDER_RADIUS = 0.020
CYLINDER_MASS = 0.5  # kg, heavier than a water-filled cylinder of this size


def cylinder_sdf() -> str:
    """A 40 mm cylinder along its z axis, rigid hydroelastic, mu 1."""
    inertia = CYLINDER_MASS * (3 * CYLINDER_RADIUS**2 + 0.1**2) / 12
    return f"""<?xml version="1.0"?>
<sdf version="1.9"><model name="cylinder"><link name="body">
  <inertial><mass>{CYLINDER_MASS}</mass><inertia><ixx>{inertia}</ixx><iyy>{inertia}</iyy>
    <izz>{CYLINDER_MASS * CYLINDER_RADIUS**2 / 2}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>
  <collision name="collision"><geometry><cylinder><radius>{CYLINDER_RADIUS}</radius><length>0.1</length></cylinder>
    </geometry><drake:proximity_properties><drake:rigid_hydroelastic/>
    <drake:mesh_resolution_hint>0.005</drake:mesh_resolution_hint>
    <drake:mu_dynamic>1.0</drake:mu_dynamic><drake:mu_static>1.0</drake:mu_static></drake:proximity_properties>
  </collision></link></model></sdf>"""


@dataclass
class Rig:
    diagram: Diagram
    plant: MultibodyPlant
    gripper: ModelInstanceIndex
    cylinder: ModelInstanceIndex | None
    driver: GripperDriver


def make_rig(width: float, force: float, cylinder: str | None, X_WB: RigidTransform | None = None) -> Rig:
    """Gripper base welded at X_WB; optional cylinder ('fixed' or 'free') between the pads, axis along y_B."""
    X_WB = X_WB or RigidTransform()
    builder = DiagramBuilder()
    config = MultibodyPlantConfig(
        time_step=1e-3, discrete_contact_approximation="sap", contact_model="hydroelastic_with_fallback"
    )
    plant, _ = AddMultibodyPlant(config, builder)
    parser = make_parser(plant)
    (gripper,) = parser.AddModels(url=GRIPPER_URL)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("robotiq_2f85_base_link", gripper), X_WB)
    X_BC = RigidTransform(RollPitchYaw(np.pi / 2, 0, 0), [0, 0, PAD_CENTER_Z])
    instance = None
    if cylinder is not None:
        X_WC = X_WB @ X_BC
        (instance,) = parser.AddModelsFromString(cylinder_sdf(), "sdf")
        if cylinder == "fixed":
            plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("body", instance), X_WC)
        else:
            plant.SetDefaultFloatingBaseBodyPose(plant.GetBodyByName("body", instance), X_WC)
    plant.Finalize()
    driver = builder.AddSystem(GripperDriver(plant, gripper))
    builder.Connect(plant.get_state_output_port(gripper), driver.GetInputPort("gripper_state"))
    builder.Connect(driver.GetOutputPort("generalized_force"), plant.get_actuation_input_port(gripper))
    for port, value in (("command_width", width), ("command_force", force)):
        source = builder.AddSystem(ConstantVectorSource([value]))
        builder.Connect(source.get_output_port(), driver.GetInputPort(port))
    return Rig(builder.Build(), plant, gripper, instance, driver)


def simulate(rig: Rig, duration: float, initial_half_gap: float) -> Simulator:
    simulator = Simulator(rig.diagram)
    context = simulator.get_mutable_context()
    plant_context = rig.plant.GetMyMutableContextFromRoot(context)
    rig.plant.SetPositions(plant_context, rig.gripper, [initial_half_gap, initial_half_gap])
    simulator.AdvanceTo(duration)
    return simulator


def pad_forces(rig: Rig, simulator: Simulator) -> tuple[float, float]:
    """Contact force magnitudes on the left and right finger bodies, summed over hydroelastic and point contacts."""
    context = rig.plant.GetMyContextFromRoot(simulator.get_context())
    results: ContactResults = rig.plant.get_contact_results_output_port().Eval(context)
    inspector = rig.plant.get_geometry_query_input_port().Eval(context).inspector()
    fingers = [
        rig.plant.GetBodyByName(f"{side}_finger_link", rig.gripper).index() for side in ("left", "right")
    ]
    totals = [np.zeros(3), np.zeros(3)]
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        body_m = rig.plant.GetBodyFromFrameId(inspector.GetFrameId(surface.id_M())).index()
        body_n = rig.plant.GetBodyFromFrameId(inspector.GetFrameId(surface.id_N())).index()
        force = info.F_Ac_W().translational()  # on the body of geometry M
        for k, finger in enumerate(fingers):
            totals[k] += force if body_m == finger else -force if body_n == finger else 0.0
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        force = info.contact_force()  # on body B
        for k, finger in enumerate(fingers):
            totals[k] += (
                force if info.bodyB_index() == finger else -force if info.bodyA_index() == finger else 0.0
            )
    return float(np.linalg.norm(totals[0])), float(np.linalg.norm(totals[1]))


def test_opens_to_full_stroke() -> None:
    rig = make_rig(width=MAX_OPENING, force=60.0, cylinder=None)
    simulator = simulate(rig, 0.8, initial_half_gap=0.01)
    width = rig.driver.GetOutputPort("measured_width").Eval(
        rig.driver.GetMyContextFromRoot(simulator.get_context())
    )
    q = rig.plant.GetPositions(rig.plant.GetMyContextFromRoot(simulator.get_context()), rig.gripper)
    assert abs(width[0] - 0.085) < 1e-3
    assert abs(q[0] - q[1]) < 1e-4  # centred


def test_closing_speed_is_limited() -> None:
    rig = make_rig(width=0.0, force=235.0, cylinder=None)
    simulator = simulate(rig, 0.2, initial_half_gap=MAX_OPENING / 2)
    v = rig.plant.GetVelocities(rig.plant.GetMyContextFromRoot(simulator.get_context()), rig.gripper)
    assert -v.sum() == pytest.approx(0.150, rel=0.05)


@pytest.mark.parametrize("force", [60.0, 150.0])
def test_squeezes_fixed_cylinder_with_commanded_force(force: float) -> None:
    rig = make_rig(width=0.0, force=force, cylinder="fixed")
    simulator = simulate(rig, 0.6, initial_half_gap=MAX_OPENING / 2)
    left, right = pad_forces(rig, simulator)
    measured = rig.driver.GetOutputPort("measured_force").Eval(
        rig.driver.GetMyContextFromRoot(simulator.get_context())
    )
    width = rig.driver.GetOutputPort("measured_width").Eval(
        rig.driver.GetMyContextFromRoot(simulator.get_context())
    )
    assert left == pytest.approx(force, rel=0.1)
    assert right == pytest.approx(force, rel=0.1)
    assert measured[0] == pytest.approx(force, rel=0.01)
    assert width[0] == pytest.approx(2 * CYLINDER_RADIUS, abs=1.5e-3)


def test_holds_free_cylinder_against_sideways_gravity() -> None:
    # Approach axis horizontal and gravity along -y_B, i.e. along the cylinder axis: only friction holds it.
    X_WB = RigidTransform(RollPitchYaw(np.pi / 2, 0, 0), [0, 0, 0.5])
    rig = make_rig(width=0.0, force=60.0, cylinder="free", X_WB=X_WB)
    simulator = simulate(rig, 1.0, initial_half_gap=CYLINDER_RADIUS - 5e-5)
    context = rig.plant.GetMyContextFromRoot(simulator.get_context())
    X_WC = rig.plant.EvalBodyPoseInWorld(context, rig.plant.GetBodyByName("body", rig.cylinder))
    X_WC0 = X_WB @ RigidTransform(RollPitchYaw(np.pi / 2, 0, 0), [0, 0, PAD_CENTER_Z])
    assert np.linalg.norm(X_WC.translation() - X_WC0.translation()) < 2e-3


def test_rejects_a_model_without_finger_joints() -> None:
    plant = MultibodyPlant(1e-3)
    plant.Finalize()
    with pytest.raises(FgDrakeError, match="left_finger_joint"):
        GripperDriver(plant, plant.world_body().model_instance())
