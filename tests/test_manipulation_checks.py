"""Manipulation tasks: config errors, scene physics, and each success check on a scripted good and bad run.

The scripted runs hold the tool in a PD-driven hand (fg_drake.manipulation.scripted) with a grasp from above on
the part the task needs, lift it and run the task's primitive. The bad run plans the same primitive against the
receptacle moved 25 cm aside (pouring over the table, striking beside the nail, ...), or for bottle opening a
turn too short; its check must fail. Pounding, opening and handover take about a second and run by default;
the tasks with beans or scrubbing contact take 5-20 s each and are marked slow.
"""

from __future__ import annotations

import dataclasses as dc
import re
from pathlib import Path

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from fg_drake.errors import FgDrakeError
from fg_drake.manipulation.config import TASKS, ManipulationConfig, check_config, load_manipulation
from fg_drake.manipulation.primitives import (
    PRESS_DEPTH,
    STIR_FLOOR_GAP,
    ToolMotion,
    plan_primitive,
    primitive_variants,
)
from fg_drake.manipulation.rotations import rotation_taking
from fg_drake.manipulation.scenes import (
    PLATE_THICKNESS,
    build_task_scene,
    hold_joint_friction,
    nail_block_sdf,
)
from fg_drake.manipulation.scoop import hull_vertices
from fg_drake.manipulation.scripted import run_scripted
from fg_drake.paths import scenarios_dir

SCENARIOS = sorted((scenarios_dir() / "manipulation").glob("*.yaml"))
TOOLS = {
    "bean_pouring": ("mug", "bowl"),
    "nail_pounding": ("hammer", "nail block"),
    "bottle_opening": ("capped bottle", ""),
    "knife_handover": ("knife", "receiver"),
    "ingredients_mixing": ("wooden spoon", "pot"),
    "bean_scooping": ("tablespoon", "pot"),
    "dish_washing": ("scrub brush", "plate"),
    "mug_cleaning": ("sponge", "mug"),
    "ketchup_squeezing": ("squeeze bottle", "plate"),
}


# --- configuration ----------------------------------------------------------------------------------------------

def test_every_scenario_loads_and_all_tasks_has_nine():
    assert len(SCENARIOS) == 10
    for path in SCENARIOS:
        configs = load_manipulation(path)
        assert configs and all(c.task in TASKS for c in configs)
    assert [c.task for c in load_manipulation(scenarios_dir() / "manipulation" / "all_tasks.yaml")] == list(TASKS)


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"task": "bean_pouring", "tool": "hammer", "receptacle": "bowl"}, "a hammer cannot do bean_pouring"),
        ({"task": "bean_pouring", "tool": "mug", "receptacle": ""}, "needs a bowl, none is given"),
        ({"task": "nail_pounding", "tool": "hammer", "receptacle": "plate"}, "'plate' does not fit nail_pounding"),
        ({"task": "bottle_opening", "tool": "capped bottle", "receptacle": "bowl"}, "needs no receptacle"),
        ({"task": "juggling", "tool": "mug", "receptacle": "bowl"}, "'juggling' is not one of"),
        ({"task": "bean_pouring", "tool": "mug", "receptacle": "bowl", "squeeze_force": 500.0}, "squeeze_force"),
    ],
)
def test_bad_config_is_one_clear_error(changes, message):
    with pytest.raises(FgDrakeError, match=message):
        check_config(dc.replace(ManipulationConfig(), **changes))


def test_bad_scenario_file_names_the_entry(tmp_path: Path):
    path = tmp_path / "bad.yaml"
    path.write_text("manipulation:\n- {task: knife_handover, tool: tablespoon, receptacle: receiver}\n")
    with pytest.raises(FgDrakeError, match=r"bad.yaml: manipulation\[0\].tool: a tablespoon cannot do knife_handover"):
        load_manipulation(path)
    path.write_text("random_seed: 1\n")
    with pytest.raises(FgDrakeError, match="section is missing"):
        load_manipulation(path)


def test_rotation_taking_turns_a_onto_b():
    for a, b in [([1, 0, 0], [0, 0, -1]), ([0, 0, 1], [0, 0, -1]), ([0.3, 0.2, 0.9], [0.3, 0.2, 0.9])]:
        a, b = np.asarray(a, float), np.asarray(b, float)
        np.testing.assert_allclose(rotation_taking(a, b) @ (a / np.linalg.norm(a)), b / np.linalg.norm(b), atol=1e-9)


# --- scene physics ----------------------------------------------------------------------------------------------

def test_nail_stays_under_its_weight_and_slides_when_struck():
    """The nail's joint friction: a 5 N push does not drive it measurably, a 40 N push drives it to the stop."""
    from pydrake.multibody.math import SpatialForce
    from pydrake.multibody.plant import ExternallyAppliedSpatialForce

    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.002, discrete_contact_approximation="sap"), builder)
    (block,) = Parser(plant).AddModelsFromString(nail_block_sdf("block"), "sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("block", block))
    plant.Finalize()
    simulator = Simulator(builder.Build())
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    hold_joint_friction(plant, context, [block])
    joint = plant.GetJointByName("nail_slide", block)
    travel = []
    for push in (0.0, 5.0, 40.0):
        force = ExternallyAppliedSpatialForce()
        force.body_index = plant.GetBodyByName("nail", block).index()
        force.F_Bq_W = SpatialForce(np.zeros(3), [0.0, 0.0, -push])
        plant.get_applied_spatial_force_input_port().FixValue(plant_context, [force])
        start = joint.get_translation(plant_context)
        simulator.AdvanceTo(context.get_time() + 0.3)
        travel.append(start - joint.get_translation(plant_context))
    assert travel[0] < 1e-4 and travel[1] < 1e-3 and travel[2] > 0.02


def test_scene_places_beans_inside_the_pot(tmp_path: Path):
    config = ManipulationConfig(task="bean_scooping", tool="tablespoon", tool_instance=0, receptacle="pot")
    scene = build_task_scene(config, np.random.default_rng(0), tmp_path)
    assert len(scene.beans) == config.num_beans
    p_R = np.array([scene.X_WR.inverse().multiply(X.translation()) for X in scene.bean_poses])
    assert np.all(np.hypot(p_R[:, 0], p_R[:, 1]) < scene.container.inner_radius)
    assert np.all(p_R[:, 2] > scene.container.floor)
    assert [o.name for o in scene.scene_objects()][:2] == ["tool", "receptacle"]


def test_rest_leaves_the_middle_of_a_flat_tool_free(tmp_path: Path):
    """The two blocks stand under the spoon's ends, their tops at the spoon's underside, the centre of mass
    between them and nowhere near either (where the best-scored handle grasps are)."""
    config = ManipulationConfig(task="bean_scooping", tool="wooden spoon", tool_instance=0, receptacle="pot",
                                stand_height=0.05)
    scene = build_task_scene(config, np.random.default_rng(0), tmp_path)
    com_S = scene.X_WS.inverse().multiply(scene.X_WO.multiply(scene.tool_object.combined_mesh().center_mass))
    sdf = scene.stand.sdf_text
    blocks = [(float(x), float(z)) for x, z in re.findall(r'<collision name="block_\d"><pose>(\S+) 0 (\S+)', sdf)]
    assert len(blocks) == 2 and blocks[0][0] * blocks[1][0] < 0
    assert min(abs(x - com_S[0]) for x, _ in blocks) > 0.08
    points_W = scene.X_WO.multiply(scene.tool_object.combined_mesh().vertices.T).T
    underside = points_W[:, 2].min() - scene.X_WS.translation()[2]
    for _, half_height in blocks:
        assert underside - 0.001 <= 2 * half_height <= underside + 0.02


def test_rack_holds_a_knife_on_its_edge(tmp_path: Path):
    """The knife-handover rack: at each end a block with two walls that stand either side of the knife's section
    there, a slot as deep as ``stand_slot``, the blade between the blocks free."""
    config = ManipulationConfig(task="knife_handover", tool="knife", tool_instance=1, receptacle="receiver",
                                tool_roll_deg=90.0, stand_height=0.02, stand_slot=0.012)
    scene = build_task_scene(config, np.random.default_rng(0), tmp_path)
    walls = [tuple(map(float, m)) for m in
             re.findall(r'<collision name="slot_\d_\d"><pose>(\S+) (\S+) (\S+)', scene.stand.sdf_text)]
    assert len(walls) == 4
    points_S = scene.X_WS.inverse().multiply(scene.X_WO.multiply(scene.tool_object.combined_mesh().vertices.T)).T
    for x, y_a, y_b in ((walls[0][0], walls[0][1], walls[1][1]), (walls[2][0], walls[2][1], walls[3][1])):
        section = points_S[np.abs(points_S[:, 0] - x) <= 0.015]
        low, high = sorted((y_a, y_b))
        assert low + 0.005 <= section[:, 1].min() and section[:, 1].max() <= high - 0.005  # walls either side
        assert high - low <= np.ptp(section[:, 1]) + 0.01 + 0.0025  # with 1 mm of play per side
    blocks = [float(z) for z in re.findall(r'<collision name="block_\d"><pose>\S+ \S+ (\S+)', scene.stand.sdf_text)]
    for k, (_, _, z) in enumerate(walls):
        assert z == pytest.approx(2 * blocks[k // 2] + config.stand_slot / 2, abs=1e-5)  # rising from the block top
    blade_x = scene.X_WS.inverse().multiply(scene.X_WO.multiply(scene.tool_object.parts["blade_spine"].centroid))[0]
    assert min(abs(blade_x - w[0]) for w in walls) > 0.03  # the blade's middle is between the blocks


def _top_grasp(scene, parts: tuple[str, ...]) -> RigidTransform:
    return RigidTransform(RotationMatrix.MakeXRotation(np.pi),
                          np.mean([scene.tool_object.parts[p].centroid for p in parts], axis=0))


@pytest.mark.parametrize("variant", range(primitive_variants("mug_cleaning")))
def test_mug_cleaning_scrubs_level_arcs_on_the_wall(variant, tmp_path: Path):
    """The working face stays pressed on the outer wall at one height while the strokes sweep 3 rad about the
    mug's axis within 0.6 rad of wall (centred, or to either side: what the arm reaches), the hand level."""
    config = ManipulationConfig(task="mug_cleaning", tool="scrub brush", tool_instance=0, receptacle="mug")
    scene = build_task_scene(config, np.random.default_rng(0), tmp_path)
    X_OG = _top_grasp(scene, ("block",))
    X_WO = RigidTransform([0, 0, 0.1]) @ scene.X_WO
    segments = plan_primitive(scene, X_WO, X_OG, scene.X_WR, 100.0, variant)
    strokes = [X for s in segments if s.name.startswith("stroke") for X in s.X_WG]
    n_O = np.array([0.0, 0.0, -1.0])  # the catalog brushes' bristle face normal
    vertices = scene.tool_object.parts["bristles"].vertices
    face_O = scene.tool_object.parts["bristles"].centroid + n_O * np.max((vertices - vertices.mean(0)) @ n_O)
    c = scene.container
    p_R = np.array([scene.X_WR.inverse().multiply((X @ X_OG.inverse()).multiply(face_O)) for X in strokes])
    np.testing.assert_allclose(np.hypot(p_R[:, 0], p_R[:, 1]), c.inner_radius + 0.006 - 0.008, atol=2e-3)
    np.testing.assert_allclose(p_R[:, 2], c.floor + c.depth - 0.03, atol=1e-6)
    angles = np.unwrap(np.arctan2(p_R[:, 1], p_R[:, 0]))
    assert np.sum(np.abs(np.diff(angles))) > 2.5
    assert np.ptp(angles) < 0.6 + 1e-6
    assert all(abs(X.rotation().matrix()[2, 2]) < 0.05 for X in strokes)


@pytest.mark.parametrize("task", ["bean_scooping", "ingredients_mixing"])
def test_spoon_tasks_turn_the_spoon_for_reach(task, tmp_path: Path):
    """Both lean the bowl toward the robot's base (the scoop pushes toward the near wall), so the hand above the
    pot points away from it."""
    config = ManipulationConfig(task=task, tool="wooden spoon", tool_instance=0, receptacle="pot")
    scene = build_task_scene(config, np.random.default_rng(0), tmp_path)
    X_OG = _top_grasp(scene, ("handle",))
    segments = plan_primitive(scene, RigidTransform([0, 0, 0.1]) @ scene.X_WO, X_OG, scene.X_WR, 100.0)
    X_WG = next(s for s in segments if s.name == "dip").X_WG[-1]
    X_WO = X_WG @ X_OG.inverse()
    u = X_WO.rotation() @ (scene.tool_object.parts["bowl"].centroid - scene.tool_object.parts["handle"].centroid)
    outward = scene.X_WR.translation()[:2] / np.linalg.norm(scene.X_WR.translation()[:2])
    lean = u[:2] @ outward / np.linalg.norm(u[:2])
    assert lean < -0.99
    assert X_WG.rotation().matrix()[:2, 2] @ outward > 0.5



@pytest.mark.parametrize("instance", [0, 6])
def test_the_stir_keeps_the_head_off_the_pot_floor(instance, tmp_path: Path):
    """A head dragged along the floor turns the spoon in the grip, and the stir about the pot's axis is lost; the
    head's lowest point stays STIR_FLOOR_GAP above the floor, inside the wall and with its centre well below the rim,
    for a spoon of any head size."""
    config = ManipulationConfig(task="ingredients_mixing", tool="wooden spoon", tool_instance=instance,
                                receptacle="pot")
    scene = build_task_scene(config, np.random.default_rng(0), tmp_path)
    X_OG = _top_grasp(scene, ("handle",))
    segments = plan_primitive(scene, RigidTransform([0, 0, 0.1]) @ scene.X_WO, X_OG, scene.X_WR, 100.0)
    stir = next(s for s in segments if s.name == "stir").X_WG
    head_O = np.concatenate([hull_vertices(scene.tool_object.parts[p])
                             for p in TASKS["ingredients_mixing"].tools["wooden spoon"].work])
    c = scene.container
    for X_WG in stir:
        X_RO = scene.X_WR.inverse() @ X_WG @ X_OG.inverse()
        p_R = (X_RO.rotation().matrix() @ head_O.T).T + X_RO.translation()
        assert p_R[:, 2].min() == pytest.approx(c.floor + STIR_FLOOR_GAP, abs=1e-6)
        assert np.hypot(p_R[:, 0], p_R[:, 1]).max() < c.inner_radius
        center_R = X_RO.multiply(np.mean(head_O, axis=0))
        assert center_R[2] < c.floor + c.depth - 0.02  # the stir check follows the head's centre


@pytest.mark.parametrize("instance", [0, 6])
def test_the_scrub_strokes_lay_the_bristle_face_flat_on_the_plate(instance, tmp_path: Path):
    """These brushes' block -> bristles directions tilt 7 and 9 deg from the bristles' face. Turned down along it,
    the face met the plate with one end, and the lever turned the brush in the grip, off the plate (sweeps of
    4-10 cm where 10 were asked). The strokes must hold the whole face PRESS_DEPTH into the plate's top."""
    config = ManipulationConfig(task="dish_washing", tool="scrub brush", tool_instance=instance, receptacle="plate")
    scene = build_task_scene(config, np.random.default_rng(0), tmp_path)
    X_OG = _top_grasp(scene, ("block",))
    segments = plan_primitive(scene, RigidTransform([0, 0, 0.1]) @ scene.X_WO, X_OG, scene.X_WR, 100.0)
    bristles_O = hull_vertices(scene.tool_object.parts["bristles"])
    face_O = bristles_O[bristles_O[:, 2] < bristles_O[:, 2].min() + 1e-4]  # the face: the bristles' bottom in O
    assert len(face_O) >= 4
    strokes = [X for s in segments if s.name.startswith("stroke") for X in s.X_WG]
    for X_WG in strokes:
        X_RO = scene.X_WR.inverse() @ X_WG @ X_OG.inverse()
        heights = (X_RO.rotation().matrix() @ face_O.T).T[:, 2] + X_RO.translation()[2]
        np.testing.assert_allclose(heights, PLATE_THICKNESS - PRESS_DEPTH, atol=2e-4)
# --- scripted good and bad executions -------------------------------------------------------------------------

def _scripted(task: str, bad: bool, tmp_path: Path):
    tool, receptacle = TOOLS[task]
    extra = {"min_sweep_length": 0.06} if task == "mug_cleaning" else {}
    config = ManipulationConfig(task=task, tool=tool, tool_instance=0, receptacle=receptacle, placement_jitter=0.0,
                                **extra)
    scene = build_task_scene(config, np.random.default_rng(0), tmp_path)
    use = TASKS[task].tools[tool]
    hold_O = np.mean([scene.tool_object.parts[p].centroid for p in use.hold], axis=0)
    X_OG = RigidTransform(RotationMatrix.MakeXRotation(np.pi), hold_O)  # from above, on the part to hold
    opening = task == "bottle_opening"
    motion = ToolMotion(X_OG, scene.X_WO)
    if not opening:
        motion.line("lift", scene.X_WO.translation() + [0, 0, 0.12], steps=2)
    X_WR = scene.X_WR
    plan_scene = scene
    if bad and opening:
        plan_scene = dc.replace(scene, config=dc.replace(config, min_cap_turn_deg=60.0))
    elif bad:
        X_WR = RigidTransform([0.0, 0.25, 0.0]) @ X_WR
    segments = motion.segments + plan_primitive(plan_scene, motion.X_WO, X_OG, X_WR, hold_force=60.0)
    if bad and task == "ketchup_squeezing":
        segments = motion.segments + plan_primitive(scene, motion.X_WO, X_OG, scene.X_WR, hold_force=60.0)
        segments = [dc.replace(s, grip_force=None) for s in segments]  # over the plate but never squeezing
    return run_scripted(scene, X_OG, scene.X_WO, segments, held_body="cap" if opening else "",
                        held_parts=frozenset(use.hold))


FAST = ("nail_pounding", "bottle_opening", "knife_handover")  # about a second each
CASES = [t if t in FAST else pytest.param(t, marks=pytest.mark.slow) for t in TOOLS]
# Good runs of the stand-in hand that do not pass (see docs/manipulation.md, "Open problems"); strict, so a fix
# shows up. The robot trials (tests/test_manipulation_trial.py, the measured runs) do not use this hand.
OPEN = {
    "ingredients_mixing": "the scripted hand's roll-pitch-yaw joints are singular with the spoon pointing down",
    "bean_scooping": "the dip-and-slide scoop leaves no bean in the tablespoon's shallow bowl",
}
GOOD_CASES = [
    pytest.param(t, marks=[pytest.mark.slow, pytest.mark.xfail(strict=True, reason=OPEN[t])]) if t in OPEN else c
    for t, c in zip(TOOLS, CASES)
]


@pytest.mark.parametrize("task", GOOD_CASES)
def test_check_passes_a_good_execution(task, tmp_path):
    run = _scripted(task, bad=False, tmp_path=tmp_path)
    assert run.result.passed, run.result


@pytest.mark.parametrize("task", CASES)
def test_check_fails_a_bad_execution(task, tmp_path):
    run = _scripted(task, bad=True, tmp_path=tmp_path)
    assert not run.result.passed, run.result
