"""One pick trial in physics: observe, segment, sample task-agnostic grasps, plan, grasp, lift, hold.

Each stage ends in a recorded outcome; nothing a trial meets (no segment, zero grasps, IK infeasible, a dropped
object) raises. The trial drives the station through a CommandSource between simulation segments. The motion
speeds, the grip timing and the checks on what the hand felt are shared with fg_drake.systems.planner, which runs
the same grasp as a state machine inside the simulation.
"""

from __future__ import annotations

import dataclasses as dc
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.trajectories import PiecewisePolynomial

from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.grasping.grip import gravity_torque, grip_force
from fg_drake.grasping.gripper import MAX_OPENING
from fg_drake.grasping.sampler import AntipodalSampler
from fg_drake.perception.cloud import Intrinsics, crop, depth_to_cloud
from fg_drake.perception.segmentation import Segment, segment_objects
from fg_drake.perception.self_filter import outside_hand
from fg_drake.planning.ik import solve_grasp_frame_ik, straight_line_ik
from fg_drake.planning.motion import plan_transfer, timed_path
from fg_drake.planning.observe import solve_observe_pose
from fg_drake.planning.obstacles import obstacle_boxes
from fg_drake.planning.planning_model import PlanningModel, build_planning_model
from fg_drake.scenario import Scenario
from fg_drake.station.build import Station, build_station
from fg_drake.station.cameras import camera_pose, image_array, intrinsics
from fg_drake.station.scene_objects import SceneObject, draw_poses, scene_object
from fg_drake.systems.command_source import CommandSource, GripperStep
from fg_drake.trials.records import TrialRecord, divergence_recorded
from fg_drake.viz.trial_view import show_chosen, show_perception

TRANSFER_SPEED_SCALE = 1.0  # fraction of the velocity scale for free-space moves
APPROACH_SPEED_SCALE = 0.25  # fraction of the velocity scale for the last 10 cm into the grasp
LIFT_SPEED_SCALE = 0.5
SETTLE_SECONDS = 0.2  # s the arm is given after a trajectory ends before the next stage
CLOSE_MARGIN_SECONDS = 0.3  # s beyond the time the fingers need to close fully
# m: a closed gap below this means the fingers met nothing. Closed on nothing, the gap reads 0 (the finger joints'
# limit); a 1.8-2.5 mm knife blade squeezed at 100 N reads 0.8-1.4 mm (the pads are compliant), which 2 mm refused.
MIN_HELD_WIDTH = 0.0005
MAX_APPROACH_SHIFT = 0.02  # m the object may move while the open hand reaches the grasp pose
MAX_APPROACH_TILT_DEG = 15.0


@dc.dataclass
class TrialSetup:
    """Per-process state shared by all trials of a run: the planner's model and the observation pose."""

    scenario: Scenario
    planning: PlanningModel
    q_observe: np.ndarray
    sampler: AntipodalSampler
    cache_dir: Path

    @classmethod
    def create(cls, scenario: Scenario, cache_dir: Path) -> TrialSetup:
        planning = build_planning_model(scenario)
        q_observe = solve_observe_pose(planning, scenario, scenario.cameras["wrist"])
        return cls(scenario, planning, q_observe, AntipodalSampler(scenario.sampler), cache_dir)


@dc.dataclass
class Sim:
    station: Station
    simulator: Simulator
    commands: CommandSource

    @property
    def context(self):
        return self.simulator.get_mutable_context()

    def station_context(self):
        return self.station.diagram.GetMyContextFromRoot(self.context)

    def output(self, name: str):
        return self.station.diagram.GetOutputPort(name).Eval(self.station_context())

    def advance(self, seconds: float) -> None:
        self.simulator.AdvanceTo(self.context.get_time() + seconds)

    def body_pose(self, name: str) -> RigidTransform:
        plant = self.station.plant
        scene_obj = next(o for o in self.station.scene_objects if o.name == name)
        body = plant.GetBodyByName(scene_obj.body_name, self.station.objects[name])
        return plant.EvalBodyPoseInWorld(plant.GetMyContextFromRoot(self.context), body)


def draw_scene(setup: TrialSetup, rng: np.random.Generator) -> tuple[list[SceneObject], list[RigidTransform]]:
    """The trial's objects (``trials.objects_per_trial`` drawn from the scenario's list) and their poses."""
    scenario = setup.scenario
    chosen = rng.choice(len(scenario.objects), size=scenario.trials.objects_per_trial, replace=False)
    configs = [scenario.objects[i] for i in chosen]
    objects = [scene_object(c, scenario, rng, setup.cache_dir) for c in configs]
    return objects, draw_poses(objects, configs, rng, scenario.workspace.table_z)


CommandMaker = Callable[[DiagramBuilder, Station], CommandSource]


def build_sim(
    setup: TrialSetup,
    objects: list[SceneObject],
    poses: list[RigidTransform],
    meshcat: Meshcat | None = None,
    make_commands: CommandMaker | None = None,
) -> Sim:
    """Station + a command system in a simulator, the arm at the observation pose, the gripper open.

    ``make_commands`` adds the system that commands the station (and whatever feeds it) to the builder; the
    default is a plain CommandSource the trial drives. Its three command outputs are wired here.
    """
    scenario = setup.scenario
    station = build_station(scenario, objects, poses, meshcat)
    builder = DiagramBuilder()
    builder.AddSystem(station.diagram)
    if make_commands is None:
        commands = builder.AddNamedSystem("commands", CommandSource(setup.q_observe))
    else:
        commands = make_commands(builder, station)
    builder.Connect(commands.GetOutputPort("arm_desired_state"), station.diagram.GetInputPort("arm.desired_state"))
    builder.Connect(commands.GetOutputPort("gripper_width"), station.diagram.GetInputPort("gripper.command_width"))
    builder.Connect(commands.GetOutputPort("gripper_force"), station.diagram.GetInputPort("gripper.command_force"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    if meshcat is not None:
        simulator.set_target_realtime_rate(1.0)  # a person is watching
    context = simulator.get_mutable_context()
    plant_context = station.plant.GetMyMutableContextFromRoot(context)
    station.plant.SetPositions(plant_context, station.arm, setup.q_observe)
    station.plant.SetPositions(plant_context, station.gripper, np.full(2, MAX_OPENING / 2))
    commands.set_gripper_steps(context, [GripperStep(0.0, MAX_OPENING, scenario.robot.grip_force)])
    simulator.Initialize()
    return Sim(station, simulator, commands)


@dc.dataclass
class Perception:
    """What one look with the wrist camera gave: every object segment, the target, its grasp candidates."""

    segments: list[Segment]
    target: Segment | None
    candidates: list[GraspCandidate]
    camera_position: np.ndarray
    reason: str = ""


TargetChooser = Callable[[list[Segment]], tuple[Segment | None, str]]


def largest_segment(segments: list[Segment]) -> tuple[Segment | None, str]:
    """The task-agnostic target: the biggest thing on the table (segments come largest first)."""
    return segments[0], ""


def perceive(
    sim: Sim, setup: TrialSetup, rng: np.random.Generator, choose_target: TargetChooser = largest_segment
) -> Perception:
    """Render the wrist camera, segment the table top, sample grasps on the target ``choose_target`` picks."""
    scenario = setup.scenario
    camera = scenario.cameras["wrist"]
    sensor = sim.station.diagram.GetSubsystemByName(f"rgbd_sensor_{camera.name}")
    X_WC = camera_pose(sensor, sensor.GetMyContextFromRoot(sim.context), camera)
    depth = image_array(sim.output("wrist.depth"))
    cloud = depth_to_cloud(depth, Intrinsics.from_camera_info(intrinsics(camera)), X_WC)
    cloud = crop(cloud, scenario.workspace.min, scenario.workspace.max)
    q_arm = sim.output("arm.state")[:7]
    cloud = outside_hand(cloud, setup.planning.X_WG(q_arm), float(sim.output("gripper.measured_width")[0]))
    eye = X_WC.translation()
    if len(cloud) < 100:
        return Perception([], None, [], eye, "the camera sees almost nothing inside the workspace")
    _, segments = segment_objects(cloud, eye, seed=int(rng.integers(1 << 31)))
    if not segments:
        return Perception([], None, [], eye, "no object segment above the table")
    target, reason = choose_target(segments)
    if target is None:
        return Perception(segments, None, [], eye, reason)
    candidates = setup.sampler.sample(target.points, target.normals, cloud.points, scenario.workspace.table_z, rng)
    reason = "" if candidates else "the sampler found no collision-free antipodal grasp"
    return Perception(segments, target, candidates, eye, reason)


@dc.dataclass
class GraspPlan:
    candidate: GraspCandidate
    to_pregrasp: list[np.ndarray]  # joint waypoints from the observation pose
    approach: list[np.ndarray]  # straight line from pre-grasp into the grasp
    lift: list[np.ndarray]  # straight line up


def plan_grasp(
    setup: TrialSetup,
    candidate: GraspCandidate,
    planning: PlanningModel | None = None,
    q_start: np.ndarray | None = None,
) -> tuple[GraspPlan | None, str]:
    """IK for pre-grasp, straight-line approach and lift, and a collision-free transfer from ``q_start`` (the
    observation pose unless given).

    ``planning`` is the planner's model with the perceived obstacles (see :func:`planning_with_obstacles`); the
    straight approach and lift ignore obstacles, since they end at or start from the object itself.
    """
    planning = planning or setup.planning
    q_start = setup.q_observe if q_start is None else np.asarray(q_start, dtype=float)
    config = setup.scenario.planning
    X_WG = RigidTransform(candidate.X_WG)
    X_WPre = X_WG @ RigidTransform([0.0, 0.0, -config.pregrasp_distance])
    tolerances = {
        "position_tolerance": config.position_tolerance,
        "orientation_tolerance": np.deg2rad(config.orientation_tolerance_deg),
    }
    q_pre = solve_grasp_frame_ik(planning, X_WPre, q_start, min_distance=config.min_distance, **tolerances)
    if q_pre is None:
        return None, "no collision-free IK solution for the pre-grasp pose"
    X_WPre = planning.X_WG(q_pre)  # the flip IK chose fixes the orientation of everything after it
    X_WG = RigidTransform(X_WPre.rotation(), X_WG.translation())
    approach = straight_line_ik(planning, X_WPre, X_WG, q_pre, **tolerances)
    if approach is None:
        return None, "no IK solution along the straight approach into the grasp"
    X_WLift = RigidTransform([0.0, 0.0, config.lift_height]) @ X_WG
    lift = straight_line_ik(planning, X_WG, X_WLift, approach[-1], **tolerances)
    if lift is None:
        return None, "no IK solution along the lift"
    transfer = plan_transfer(planning, q_start, q_pre, config.min_distance)
    if transfer is None:
        return None, "no collision-free path from the observation pose to the pre-grasp"
    return GraspPlan(candidate, transfer, approach, lift), ""


def planning_with_obstacles(
    setup: TrialSetup, segments: list[Segment], camera_position: np.ndarray
) -> PlanningModel:
    """The planner's model plus one box per perceived object segment, so transfers go around them."""
    boxes = obstacle_boxes(segments, camera_position, setup.scenario.workspace.table_z)
    return build_planning_model(setup.scenario, boxes)


def arm_trajectory(setup: TrialSetup, waypoints: list[np.ndarray], speed: float, start: float) -> PiecewisePolynomial:
    """The timed joint trajectory through ``waypoints`` from ``start`` at ``speed`` times the velocity scale."""
    return timed_path(setup.planning, waypoints, setup.scenario.robot.velocity_scale * speed, start)


def closing_force(setup: TrialSetup, X_WG: np.ndarray, target_points: np.ndarray) -> tuple[float, float]:
    """The force (N) to close with on the grasp ``X_WG`` and the estimated gravity torque (N m) that chose it,
    from the target's seen points (fg_drake.grasping.grip)."""
    robot = setup.scenario.robot
    torque = gravity_torque(target_points, X_WG, setup.scenario.workspace.table_z, robot.nominal_density)
    return grip_force(robot.light_grip_force, robot.grip_force, torque, robot.full_grip_torque), torque


def close_seconds(setup: TrialSetup) -> float:
    """How long the fingers are given to close from fully open at the scenario's closing speed."""
    return MAX_OPENING / setup.scenario.robot.close_speed + CLOSE_MARGIN_SECONDS


def approach_disturbance(X_WO_start: RigidTransform, X_WO_now: RigidTransform) -> tuple[str, dict]:
    """Why the approach counts as having pushed the object ('' if it did not), and by how much."""
    shift = float(np.linalg.norm(X_WO_now.translation() - X_WO_start.translation()))
    tilt = float(np.rad2deg(np.arccos(np.clip(X_WO_start.rotation().col(2) @ X_WO_now.rotation().col(2), -1, 1))))
    if shift > MAX_APPROACH_SHIFT or tilt > MAX_APPROACH_TILT_DEG:
        details = {"approach_shift": shift, "approach_tilt_deg": tilt}
        return f"the approach pushed the object ({100 * shift:.1f} cm, {tilt:.0f} deg)", details
    return "", {}


def grip_failure(closed_width: float) -> str:
    """Why a closed grip holds nothing ('' if the fingers stopped on something)."""
    return "the fingers closed on nothing" if closed_width < MIN_HELD_WIDTH else ""


def hold_outcome(setup: TrialSetup, closed_width: float, held_width: float, rise: float) -> tuple[bool, str, dict]:
    """The end of a grasp: the object rose by ``trials.lift_success_height`` and is still between the fingers."""
    details = {"closed_width": closed_width, "held_width": held_width, "rise": rise}
    if rise < setup.scenario.trials.lift_success_height:
        return False, f"object not lifted (rose {100 * rise:.1f} cm)", details
    if held_width < MIN_HELD_WIDTH:
        return False, "object dropped during the hold", details
    return True, "", details


def move_arm(
    sim: Sim, setup: TrialSetup, waypoints: list[np.ndarray], speed: float, settle: float = SETTLE_SECONDS
) -> None:
    trajectory = arm_trajectory(setup, waypoints, speed, sim.context.get_time())
    sim.commands.set_arm_trajectory(sim.context, trajectory)
    sim.simulator.AdvanceTo(trajectory.end_time() + settle)


def execute(sim: Sim, setup: TrialSetup, plan: GraspPlan, target_name: str,
            target_points: np.ndarray) -> tuple[bool, str, dict]:
    """Approach, close (with the force ``closing_force`` chooses from the target's seen points), lift and hold;
    success when the object rose and is still between the fingers."""
    X_WO_start = sim.body_pose(target_name)
    move_arm(sim, setup, plan.to_pregrasp, TRANSFER_SPEED_SCALE)
    move_arm(sim, setup, plan.approach, APPROACH_SPEED_SCALE)
    pushed, details = approach_disturbance(X_WO_start, sim.body_pose(target_name))
    if pushed:
        return False, pushed, details
    now = sim.context.get_time()
    force, torque = closing_force(setup, plan.candidate.X_WG, target_points)
    grip = {"grip_force": force, "grip_torque": torque}
    sim.commands.set_gripper_steps(sim.context, [GripperStep(now, 0.0, force)])
    sim.advance(close_seconds(setup))
    closed_width = float(sim.output("gripper.measured_width")[0])
    if grip_failure(closed_width):
        return False, grip_failure(closed_width), {"closed_width": closed_width, **grip}
    move_arm(sim, setup, plan.lift, LIFT_SPEED_SCALE)
    sim.advance(setup.scenario.trials.hold_seconds)
    rise = sim.body_pose(target_name).translation()[2] - X_WO_start.translation()[2]
    ok, why, details = hold_outcome(setup, closed_width, float(sim.output("gripper.measured_width")[0]), rise)
    return ok, why, {**details, **grip}


def run_pick_trial(setup: TrialSetup, index: int, meshcat: Meshcat | None = None) -> TrialRecord:
    """Run trial ``index`` of the scenario; the seed (random_seed, index) fixes everything it draws."""
    scenario = setup.scenario
    wall_start = time.perf_counter()
    rng = np.random.default_rng([scenario.random_seed, index])
    record = TrialRecord(scenario=Path(scenario.source_path).name, seed=scenario.random_seed, trial=index)
    objects, poses = draw_scene(setup, rng)
    sim = build_sim(setup, objects, poses, meshcat)
    target_obj = objects[0]
    target_name = target_obj.name
    record.object_class = target_obj.class_name
    record.object_instance = target_name
    with divergence_recorded(record, ("perception", "planning", "action")):
        sim.advance(scenario.trials.settle_seconds)

        t0 = time.perf_counter()
        perception = perceive(sim, setup, rng)
        candidates = perception.candidates
        record.details["candidates"] = len(candidates)
        if meshcat is not None:
            best = f"  best {candidates[0].score:.2f}" if candidates else ""
            show_perception(meshcat, perception.target, candidates, f"{target_obj.class_name}{best}")
        if not record.record("perception", bool(candidates), perception.reason, time.perf_counter() - t0):
            return finish_record(record, sim, wall_start)

        t0 = time.perf_counter()
        planning = planning_with_obstacles(setup, perception.segments, perception.camera_position)
        plan, reasons = None, []
        for candidate in candidates[: scenario.planning.max_grasp_attempts]:
            plan, reason = plan_grasp(setup, candidate, planning)
            if plan is not None:
                break
            reasons.append(reason)
        record.details["planning_attempts"] = len(reasons) + int(plan is not None)
        if not record.record("planning", plan is not None, "; ".join(dict.fromkeys(reasons)), time.perf_counter() - t0):
            return finish_record(record, sim, wall_start)
        if meshcat is not None:
            show_chosen(meshcat, plan.candidate)
        record.choose_grasp(plan.candidate.X_WG, plan.candidate.width, plan.candidate.score)

        t0 = time.perf_counter()
        ok, reason, details = execute(sim, setup, plan, target_name, perception.target.points)
        record.details.update({k: round(float(v), 5) for k, v in details.items()})
        record.record("action", ok, reason, time.perf_counter() - t0)
    return finish_record(record, sim, wall_start)


def finish_record(record: TrialRecord, sim: Sim, wall_start: float) -> TrialRecord:
    record.wall_seconds = round(time.perf_counter() - wall_start, 3)
    record.sim_seconds = round(sim.context.get_time(), 3)
    return record
