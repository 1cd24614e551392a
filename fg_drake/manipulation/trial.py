"""One task-oriented manipulation trial with the robot in physics: perceive the tool, grasp it the task's way,
lift it, then run the task's primitive and its success check.

Stages recorded: "perception" (grasp candidates on the tool's segment), "planning" (a task-compatible candidate
chosen and planned), "action" (the grasp closed, lifted and held: the paper's grasping success) and
"manipulation" (the primitive executed by the arm, then the task's physical check: the paper's manipulation
success). The tool's pose in the hand and the receptacle's pose are read from the simulation's ground truth
(the paper assumes both known); the primitive's hand poses become arm motions through IK on a planning model
that knows the receptacle as a box.
"""

from __future__ import annotations

import dataclasses as dc
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform

from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.grasping.ground_truth import TablePlane, label_grasp, labeler_for
from fg_drake.grasping.sampler import AntipodalSampler
from fg_drake.manipulation.checks import Probe, make_check, monitor_with
from fg_drake.manipulation.config import OWN_TOOLS, TASKS
from fg_drake.manipulation.primitives import Segment, plan_primitive, primitive_variants
from fg_drake.manipulation.scenes import TaskScene, build_task_scene
from fg_drake.objects.model import AnnotatedObject
from fg_drake.perception.segmentation import Segment as CloudSegment
from fg_drake.planning.ik import solve_grasp_frame_ik
from fg_drake.planning.motion import plan_transfer
from fg_drake.planning.planning_model import PlanningModel, build_planning_model
from fg_drake.systems.command_source import GripperStep
from fg_drake.trials.pick import (
    Sim,
    TargetChooser,
    TrialSetup,
    build_sim,
    execute,
    finish_record,
    move_arm,
    perceive,
    plan_grasp,
)
from fg_drake.trials.records import TrialRecord, divergence_recorded

SETTLE_AFTER = 0.5  # s simulated after the primitive before the check decides (beans come to rest)
# IK tolerances of a precise segment (Segment.precise): within the planning ones (3 mm, 2 deg) the local solver
# stops at their edge, and 2 deg over the 15-20 cm from a spoon's grasp to its bowl held the bowl 12 mm above a
# floor it was to skim at 3 mm (measured), over the beans.
PRECISE = {"position_tolerance": 0.001, "orientation_tolerance": np.deg2rad(0.5)}
RESTART_SEEDS, RESTART_SEED = 4, 0  # extra IK seeds for a free-space segment's end pose (restart_seeds)
MAX_SEGMENT_DISTANCE = 0.10  # m: a segment centroid farther than this from the tool's placement is not the tool


def nearest_to(p_W_tool: np.ndarray) -> TargetChooser:
    """Choose the segment nearest the tool's placement, not the largest: a pot or a plate beside it is often bigger."""

    def choose(segments: list[CloudSegment]) -> tuple[CloudSegment | None, str]:
        distances = [float(np.linalg.norm(s.centroid[:2] - p_W_tool[:2])) for s in segments]
        if min(distances) > MAX_SEGMENT_DISTANCE:
            return None, f"no segment within {100 * MAX_SEGMENT_DISTANCE:.0f} cm of the tool's placement"
        return segments[int(np.argmin(distances))], ""

    return choose


def perceive_tool(
    sim: Sim, setup: TrialSetup, rng: np.random.Generator, p_W_tool: np.ndarray
) -> tuple[CloudSegment | None, list[GraspCandidate], str]:
    """Wrist-camera cloud, table-top segments, and grasp candidates on the segment nearest the tool."""
    perception = perceive(sim, setup, rng, nearest_to(p_W_tool))
    return perception.target, perception.candidates, perception.reason


def task_grasp_label(obj: AnnotatedObject, X_OG: np.ndarray, width: float, task: str,
                     table: TablePlane | None = None) -> tuple[bool, frozenset[str], str]:
    """Ground truth: is the grasp stable and on the parts the task holds? (positive, touched parts, reason).

    Catalog tools follow the annotation table's rule for the task's TaskGrasp verb; the two tools fg_drake builds
    itself (no table entry) follow the task table's parts to hold.
    """
    spec = TASKS[task]
    if obj.class_name not in OWN_TOOLS:
        label = label_grasp(obj, X_OG, width, spec.verb, table)
        return label.positive, label.touched_parts, label.reason
    contact = labeler_for(obj).contact(X_OG, width, table)
    hold = set(spec.tools[obj.class_name].hold)
    if not contact.stable:
        return False, contact.touched_parts, contact.reason
    outside = contact.touched_parts - hold
    if outside:
        return False, contact.touched_parts, f"touches {', '.join(sorted(outside))}, not a part to hold for {task}"
    return True, contact.touched_parts, f"stable grasp on {', '.join(sorted(contact.touched_parts))}"


def choose_grasp(candidates: list[GraspCandidate], obj: AnnotatedObject, X_WO: RigidTransform, task: str,
                 table_z: float = 0.0) -> int | None:
    """Index of the task-oriented grasp among ``candidates``, or None when none fits the task.

    Today: the best-scored candidate whose ground-truth label is positive for the task (an oracle); the
    FoundationGrasp evaluator replaces this choice.
    """
    X_OW = X_WO.inverse()
    table = TablePlane.under(X_WO.GetAsMatrix4(), table_z)
    for k in sorted(range(len(candidates)), key=lambda i: -candidates[i].score):
        X_OG = X_OW.GetAsMatrix4() @ candidates[k].X_WG
        if task_grasp_label(obj, X_OG, candidates[k].width, task, table)[0]:
            return k
    return None


def trial_planning_model(setup: TrialSetup, scene: TaskScene) -> PlanningModel:
    """The planner's model with the receptacle as a box obstacle (the setup's model when there is none)."""
    box = scene.receptacle_box()
    return setup.planning if box is None else build_planning_model(setup.scenario, [box])


def plan_segments(
    model: PlanningModel, setup: TrialSetup, segments: list[Segment], q_start: np.ndarray, finger_gap: float
) -> tuple[list[list[np.ndarray]] | None, str]:
    """Joint waypoints for each segment, solved in order from ``q_start``; (None, why) when one cannot be planned.

    Hand poses keep their exact orientation (no half-turn flip: the tool hangs in the hand); a free-space segment
    ends clear of the table and receptacle and gets a collision-free transfer; the others follow their poses.
    """
    config = setup.scenario.planning
    tolerances = {
        "position_tolerance": config.position_tolerance,
        "orientation_tolerance": np.deg2rad(config.orientation_tolerance_deg),
    }
    q, plans = q_start, []
    restarts = restart_seeds(model)
    for segment in segments:
        if segment.free:
            seeds = [q, np.asarray(setup.scenario.robot.home_q), *restarts]
            path = None
            for q_goal, why in _clear_goals(model, segment.X_WG[-1], seeds, config.min_distance, tolerances):
                if q_goal is None:
                    return None, f"{why} for '{segment.name}'"
                path = plan_transfer(model, q, q_goal, config.min_distance)
                if path is not None:
                    break
            if path is None:
                return None, f"no collision-free path to '{segment.name}'"
            plans.append(path)
            q = q_goal
            continue
        waypoints = [q]
        for X_WG in segment.X_WG:
            q_next = solve_grasp_frame_ik(model, X_WG, waypoints[-1], min_distance=None, finger_gap=finger_gap,
                                          allow_flip=False, **(PRECISE if segment.precise else tolerances))
            if q_next is None:
                return None, f"no IK solution along '{segment.name}'"
            waypoints.append(q_next)
        plans.append(waypoints)
        q = waypoints[-1]
    return plans, ""


def restart_seeds(model: PlanningModel, count: int = RESTART_SEEDS) -> np.ndarray:
    """Arm configurations drawn once (fixed seed) within the joint limits, wrapped to one turn: the IK solver is
    local, and a pose it misses from the current and the home configuration is often reached from elsewhere
    (measured: a scrub brush turned 1 deg further failed 'above plate' from both)."""
    plant = model.plant
    low = np.maximum(plant.GetPositionLowerLimits()[model.arm_q_indices], -np.pi)
    high = np.minimum(plant.GetPositionUpperLimits()[model.arm_q_indices], np.pi)
    return np.random.default_rng(RESTART_SEED).uniform(low, high, size=(count, len(low)))


def _clear_goals(model: PlanningModel, X_WG: RigidTransform, seeds: list[np.ndarray], min_distance: float,
                 tolerances: dict) -> Iterator[tuple[np.ndarray | None, str]]:
    """Collision-free arm configurations for X_WG, at most one per seed, in the seeds' order, as (q, ""); when
    there is none, (None, why). The caller takes the first one it finds a path to: a goal in one IK branch may
    have no collision-free path from the current configuration where one in another has.

    Cleared with the fingers open, as plan_transfer checks the path to it (the fingers closed on the tool lie
    inside that envelope; a goal cleared with them closed failed the path check).
    The solver is local: each seed is tried in turn (the current configuration, the home one, restarts), and a pose
    far from the seed (the tool turned over) often needs the unconstrained solution as the seed of the
    clearance-constrained one, as the solver starts inside an obstacle otherwise.
    """
    kwargs = {"finger_gap": None, "allow_flip": False, **tolerances}
    reachable = found = False
    for seed in seeds:
        q = solve_grasp_frame_ik(model, X_WG, seed, min_distance=min_distance, **kwargs)
        if q is None:
            q_free = solve_grasp_frame_ik(model, X_WG, seed, min_distance=None, **kwargs)
            if q_free is None:
                continue
            reachable = True
            q = solve_grasp_frame_ik(model, X_WG, q_free, min_distance=min_distance, **kwargs)
        if q is not None:
            found = True
            yield q, ""
    if not found:
        yield None, "no collision-free IK solution" if reachable else "no IK solution"


def run_segments(sim: Sim, setup: TrialSetup, segments: list[Segment], plans: list[list[np.ndarray]]) -> None:
    """Play the planned segments on the arm, switching the grip force where a segment asks."""
    for segment, waypoints in zip(segments, plans):
        if segment.grip_force is not None:
            sim.commands.set_gripper_steps(sim.context, [GripperStep(sim.context.get_time(), 0.0, segment.grip_force)])
        move_arm(sim, setup, waypoints, segment.speed, settle=0.05)
        if segment.hold_seconds:
            sim.advance(segment.hold_seconds)


def _grasp_frame_pose(sim: Sim) -> RigidTransform:
    plant = sim.station.plant
    frame = plant.GetFrameByName("grasp_frame", sim.station.gripper)
    return frame.CalcPoseInWorld(plant.GetMyContextFromRoot(sim.context))


def _probe(sim: Sim, scene: TaskScene) -> Probe:
    diagram = sim.station.diagram
    force_port = diagram.GetOutputPort("gripper.measured_force")
    return Probe(sim.station.plant, scene, sim.station.objects,
                 lambda context: float(force_port.Eval(diagram.GetMyContextFromRoot(context))[0]))


def run_manipulation_trial(setup: TrialSetup, index: int, meshcat: Meshcat | None = None) -> TrialRecord:
    """Trial ``index``: task manipulation[index % len], everything drawn from the seed (random_seed, index)."""
    scenario = setup.scenario
    wall_start = time.perf_counter()
    config = scenario.manipulation[index % len(scenario.manipulation)]
    spec = TASKS[config.task]
    rng = np.random.default_rng([scenario.random_seed, index])
    record = TrialRecord(scenario=Path(scenario.source_path).name, seed=scenario.random_seed, trial=index,
                         setting=config.task, task=spec.verb)
    scene = build_task_scene(config, rng, setup.cache_dir / "objects", scenario.workspace.table_z)
    record.object_class = scene.tool.class_name
    record.object_instance = scene.tool_object.instance_id
    sim = build_sim(setup, scene.scene_objects(), scene.poses(), meshcat)
    with divergence_recorded(record, ("perception", "planning", "action", "manipulation")):
        sim.advance(scenario.trials.settle_seconds)

        t0 = time.perf_counter()
        task_setup = setup if config.sampler is None else dc.replace(setup, sampler=AntipodalSampler(config.sampler))
        tool_segment, candidates, reason = perceive_tool(sim, task_setup, rng, scene.X_WO.translation())
        record.details["candidates"] = len(candidates)
        if not record.record("perception", bool(candidates), reason, time.perf_counter() - t0):
            return finish_record(record, sim, wall_start)

        t0 = time.perf_counter()
        X_WO = sim.body_pose("tool")
        X_WR = sim.body_pose("receptacle") if scene.receptacle else None
        model = trial_planning_model(setup, scene)
        remaining, plan, reasons = list(candidates), None, []
        while remaining and len(reasons) < scenario.planning.max_grasp_attempts:
            k = choose_grasp(remaining, scene.tool_object, X_WO, config.task, scenario.workspace.table_z)
            if k is None:
                reasons.append(f"no task-compatible grasp for {spec.verb} among the candidates")
                break
            plan, reason = plan_grasp(setup, remaining.pop(k))
            if plan is not None:
                # The primitive must be plannable from this grasp too (the tool as the lift will leave it).
                X_WO_lifted = RigidTransform([0.0, 0.0, scenario.planning.lift_height]) @ X_WO
                X_OG = X_WO_lifted.inverse() @ setup.planning.X_WG(plan.lift[-1])
                _, reason = plan_manipulation(setup, model, scene, X_WO_lifted, X_OG, X_WR, plan.lift[-1],
                                              plan.candidate.width)
                if not reason:
                    break
                plan = None
            reasons.append(reason)
        record.details["planning_attempts"] = len(reasons) + int(plan is not None)
        if not record.record("planning", plan is not None, "; ".join(dict.fromkeys(reasons)), time.perf_counter() - t0):
            return finish_record(record, sim, wall_start)
        record.choose_grasp(plan.candidate.X_WG, plan.candidate.width, plan.candidate.score)

        t0 = time.perf_counter()
        ok, reason, details = execute(sim, setup, plan, "tool", tool_segment.points)
        record.details.update({k: round(float(v), 5) for k, v in details.items()})
        if not record.record("action", ok, reason, time.perf_counter() - t0):
            return finish_record(record, sim, wall_start)

        t0 = time.perf_counter()
        ok, reason, details = manipulate(sim, setup, scene, model, plan.candidate.width)
        record.details.update(details)
        record.record("manipulation", ok, reason, time.perf_counter() - t0)
    return finish_record(record, sim, wall_start)
    return finish_record(record, sim, wall_start)


def plan_manipulation(
    setup: TrialSetup, model: PlanningModel, scene: TaskScene, X_WO: RigidTransform, X_OG: RigidTransform,
    X_WR: RigidTransform | None, q_start: np.ndarray, finger_gap: float,
) -> tuple[tuple[list[Segment], list[list[np.ndarray]]] | None, str]:
    """The task's primitive for the tool at X_WO held at X_OG, and its joint waypoints: the first of its variants
    the arm can follow; (None, why the first could not) when none."""
    first_reason = ""
    for variant in range(primitive_variants(scene.config.task)):
        segments = plan_primitive(scene, X_WO, X_OG, X_WR, setup.scenario.robot.grip_force, variant)
        plans, reason = plan_segments(model, setup, segments, q_start, finger_gap)
        if plans is not None:
            return (segments, plans), ""
        first_reason = first_reason or reason
    return None, f"primitive not plannable: {first_reason}"


def manipulate(sim: Sim, setup: TrialSetup, scene: TaskScene, model: PlanningModel, grasp_width: float
               ) -> tuple[bool, str, dict]:
    """Re-plan the primitive from the tool's actual pose in the hand, run it on the arm, apply the task's check."""
    X_WO = sim.body_pose("tool")
    X_OG = X_WO.inverse() @ _grasp_frame_pose(sim)
    _, held_parts, _ = task_grasp_label(scene.tool_object, X_OG.GetAsMatrix4(), grasp_width, scene.config.task)
    X_WR = sim.body_pose("receptacle") if scene.receptacle else None
    q_start = np.asarray(sim.output("arm.state"))[:7]
    finger_gap = float(sim.output("gripper.measured_width")[0])
    planned, reason = plan_manipulation(setup, model, scene, X_WO, X_OG, X_WR, q_start, finger_gap)
    details: dict = {"held_parts": sorted(held_parts)}
    if planned is None:
        return False, reason, details
    segments, plans = planned
    check = make_check(_probe(sim, scene), frozenset(held_parts))
    monitor_with(sim.simulator, check)
    run_segments(sim, setup, segments, plans)
    sim.advance(SETTLE_AFTER)
    sim.simulator.clear_monitor()
    result = check.result(sim.context)
    details.update({k: round(float(v), 5) if isinstance(v, float) else v for k, v in result.details.items()})
    return result.passed, result.reason, details
