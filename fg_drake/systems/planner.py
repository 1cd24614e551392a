"""Planner: the grasp as a state machine inside the simulation (perceive, plan, approach, close, lift, hold).

The mode and everything the machine has learned live in abstract state, advanced by a periodic unrestricted
update, so a whole trial is one ``Simulator.AdvanceTo``: the Planner pulls the FoundationGraspSystem's ranked
grasps through its input port when it perceives (the wrist camera renders only then), plans with the trial's
own functions (:func:`fg_drake.trials.pick.plan_grasp` on the planner's model plus the perceived obstacles),
tries the next-best task-compatible candidate when a plan fails, up to ``planning.max_grasp_attempts``, and
plays the motions out through the CommandSource outputs it inherits.

It sees only what a robot sees (arm state, finger width, the camera's pose, the ranked grasps); judging a
trial against ground truth is the trial's business (fg_drake.trials.tog), which reads :meth:`Planner.state`.
"""

from __future__ import annotations

import dataclasses as dc
import enum
import time
from collections.abc import Sequence

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import Context, EventStatus, State
from scipy.spatial import cKDTree

from fg_drake.errors import FgDrakeError
from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.perception.segmentation import Segment
from fg_drake.planning.motion import plan_transfer
from fg_drake.planning.observe import solve_observe_pose
from fg_drake.planning.planning_model import PlanningModel
from fg_drake.systems.command_source import CommandSource, GripperStep
from fg_drake.systems.foundationgrasp_system import RankedGrasps
from fg_drake.trials.pick import (
    APPROACH_SPEED_SCALE,
    LIFT_SPEED_SCALE,
    MIN_HELD_WIDTH,
    SETTLE_SECONDS,
    TRANSFER_SPEED_SCALE,
    GraspPlan,
    TrialSetup,
    arm_trajectory,
    close_seconds,
    closing_force,
    grip_failure,
    plan_grasp,
    planning_with_obstacles,
)

PERIOD = 0.05  # s between updates of the state machine
OBSTACLE_GAP = 0.02  # m: segments closer than this to the target are taken as pieces of it, not obstacles


class Mode(enum.Enum):
    OBSERVE = "observe"  # hold the observation pose while the scene settles, then perceive
    SECOND_VIEW = "second_view"  # moving to the second viewpoint; perceive on arrival
    RETURN = "return"  # moving back to the observation pose
    PLAN = "plan"  # one candidate per update, best first
    TRANSFER = "transfer"  # to the pre-grasp pose, around the perceived obstacles
    APPROACH = "approach"  # straight in along the approach axis
    CLOSE = "close"
    LIFT = "lift"
    HOLD = "hold"
    DONE = "done"
    FAILED = "failed"
    REJECTED = "rejected"  # the ranked grasps carried the commonsense rejection: the arm never moves


TERMINAL = frozenset({Mode.DONE, Mode.FAILED, Mode.REJECTED})
PERCEIVING = frozenset({Mode.OBSERVE, Mode.SECOND_VIEW, Mode.RETURN})


def stage_of(mode: Mode) -> str:
    """The trial stage a non-terminal mode belongs to (perception, planning or action)."""
    if mode in PERCEIVING:
        return "perception"
    return "planning" if mode is Mode.PLAN else "action"


@dc.dataclass(frozen=True)
class View:
    """One look: what the FoundationGraspSystem ranked, from where the camera was, when."""

    ranked: RankedGrasps
    camera_position: np.ndarray
    time: float


@dc.dataclass(frozen=True)
class Outcome:
    """The Planner's own verdict on a stage (what the robot itself can tell); ``seconds`` is wall time."""

    stage: str
    passed: bool
    reason: str = ""
    seconds: float = 0.0


@dc.dataclass(frozen=True)
class PlannerState:
    """Everything the machine carries from one update to the next. Immutable: an update makes a new one with
    ``dc.replace``, so Drake's copies of the state may share it (see ``__deepcopy__``)."""

    mode: Mode = Mode.OBSERVE
    until: float = 0.0  # sim time the current mode's wait (motion + settle, close, hold) ends
    views: tuple[View, ...] = ()
    back: tuple[np.ndarray, ...] = ()  # waypoints of the way to the second viewpoint, reversed on return
    options: tuple[tuple[int, GraspCandidate], ...] = ()  # (rank, candidate): task-compatible, best first
    candidate_index: int = 0  # the next option PLAN tries
    reasons: tuple[str, ...] = ()  # why each failed option failed
    planning: PlanningModel | None = None  # the planner's model with the perceived obstacles (a tool, built once)
    planning_seconds: float = 0.0
    plan: GraspPlan | None = None
    chosen_rank: int | None = None
    action_wall_start: float = 0.0
    grip_force: float | None = None  # N the gripper closed with, and the estimated torque (N m) that chose it
    grip_torque: float | None = None
    closed_width: float | None = None
    held_width: float | None = None
    outcomes: tuple[Outcome, ...] = ()

    def __deepcopy__(self, memo: dict) -> PlannerState:
        return self

    @property
    def attempts(self) -> int:
        """Candidates planned for so far."""
        return len(self.reasons) + int(self.plan is not None)

    def outcome(self, stage: str) -> Outcome | None:
        return next((o for o in self.outcomes if o.stage == stage), None)


class Planner(CommandSource):
    """Inputs: ``arm_state`` (station ``arm.state``), ``gripper_width`` (the measured finger gap),
    ``camera_pose`` (X_WB of the wrist camera body) and ``ranked_grasps`` (FoundationGraspSystem). Outputs
    (from CommandSource): ``arm_desired_state``, ``gripper_width``, ``gripper_force``.

    ``min_score`` is the lowest task score (``RankedGrasps.task_scores``) a candidate may have to be tried (the
    reject threshold; -inf when the ranking is task-agnostic); ``second_eye`` (wrist camera position, W)
    enables one more look when the first view gives no candidate.
    """

    def __init__(self, setup: TrialSetup, min_score: float = -np.inf, second_eye: Sequence[float] | None = None,
                 period: float = PERIOD) -> None:
        super().__init__(setup.q_observe)
        self._setup, self._min_score = setup, min_score
        self._second_eye = None if second_eye is None else list(second_eye)
        camera = setup.scenario.cameras["wrist"]
        self._X_BC = camera.MakeCameras()[1].core().sensor_pose_in_camera_body()
        self.DeclareVectorInputPort("arm_state", 2 * self._nq)
        self.DeclareVectorInputPort("gripper_width", 1)
        self.DeclareAbstractInputPort("camera_pose", AbstractValue.Make(RigidTransform()))
        self.DeclareAbstractInputPort("ranked_grasps", AbstractValue.Make(RankedGrasps()))
        start = PlannerState(until=setup.scenario.trials.settle_seconds)
        self._state_index = self.DeclareAbstractState(AbstractValue.Make(start))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period, 0.0, self._update)
        self._handlers = {  # what each mode does when its wait is over; each returns the next PlannerState
            Mode.OBSERVE: self._observe,
            Mode.SECOND_VIEW: self._second_look,
            Mode.RETURN: self._back,
            Mode.PLAN: self._plan,
            Mode.TRANSFER: self._approach,
            Mode.APPROACH: self._close,
            Mode.CLOSE: self._lift,
            Mode.LIFT: self._hold,
            Mode.HOLD: self._finish,
        }

    def state(self, root_context: Context) -> PlannerState:
        """The machine's state in the simulation's (root) context: what the trial reads."""
        return self._own_state(self.GetMyContextFromRoot(root_context))

    def _own_state(self, context: Context) -> PlannerState:
        return context.get_abstract_state(self._state_index).get_value()

    # --- the update ---------------------------------------------------------------------------------------

    def _update(self, context: Context, state: State) -> EventStatus:
        s = self._own_state(context)
        if s.mode in TERMINAL or context.get_time() < s.until:
            return EventStatus.DidNothing()
        new = self._handlers[s.mode](context, s, state)
        state.get_mutable_abstract_state(self._state_index).set_value(new)
        return EventStatus.Succeeded()

    def _move(self, state: State, waypoints: Sequence[np.ndarray], speed: float, now: float) -> float:
        """Start a trajectory now; the time its settle ends."""
        trajectory = arm_trajectory(self._setup, list(waypoints), speed, now)
        state.get_mutable_abstract_state(self._traj_index).set_value(trajectory)
        return trajectory.end_time() + SETTLE_SECONDS

    def _q(self, context: Context) -> np.ndarray:
        return self.GetInputPort("arm_state").Eval(context)[: self._nq]

    def _look(self, context: Context) -> View:
        ranked = self.GetInputPort("ranked_grasps").Eval(context)
        X_WC = self.GetInputPort("camera_pose").Eval(context) @ self._X_BC
        return View(ranked, X_WC.translation(), context.get_time())

    # --- perception ---------------------------------------------------------------------------------------

    def _observe(self, context: Context, s: PlannerState, state: State) -> PlannerState:
        now = context.get_time()
        view = self._look(context)
        s = dc.replace(s, views=(view,))
        if self._second_eye is None or view.ranked.reject or view.ranked.candidates:
            return self._perceived(s, now)
        there = self._way_to_second_view(self._q(context))
        if there is None:
            return self._perceived(s, now)
        until = self._move(state, there, TRANSFER_SPEED_SCALE, now)
        return dc.replace(s, mode=Mode.SECOND_VIEW, until=until, back=tuple(there[::-1]))

    def _way_to_second_view(self, q_now: np.ndarray) -> list[np.ndarray] | None:
        """Joint waypoints to the pose that puts the wrist camera at ``second_eye``; None when out of reach."""
        setup = self._setup
        robot = dc.replace(setup.scenario.robot, observe_eye=self._second_eye)
        scenario = dc.replace(setup.scenario, robot=robot)
        try:
            q_second = solve_observe_pose(setup.planning, scenario, scenario.cameras["wrist"])
        except FgDrakeError:
            return None
        return plan_transfer(setup.planning, q_now, q_second, setup.scenario.planning.min_distance)

    def _second_look(self, context: Context, s: PlannerState, state: State) -> PlannerState:
        now = context.get_time()
        until = self._move(state, s.back, TRANSFER_SPEED_SCALE, now)
        return dc.replace(s, mode=Mode.RETURN, until=until, views=(*s.views, self._look(context)))

    def _back(self, context: Context, s: PlannerState, state: State) -> PlannerState:
        return self._perceived(s, context.get_time())

    def _perceived(self, s: PlannerState, now: float) -> PlannerState:
        """Decide on the last view: reject, give up, or plan for its task-compatible candidates."""
        ranked = s.views[-1].ranked
        seconds = sum(sum(v.ranked.timings.values()) for v in s.views)
        if ranked.reject or not ranked.candidates:
            mode = Mode.REJECTED if ranked.reject else Mode.FAILED
            return dc.replace(s, mode=mode, until=now, outcomes=(Outcome("perception", False, ranked.reason, seconds),))
        ranked_scores = zip(ranked.candidates, ranked.task_scores)
        options = [(rank, c) for rank, (c, score) in enumerate(ranked_scores) if score >= self._min_score]
        options = options[: self._setup.scenario.planning.max_grasp_attempts]
        return dc.replace(s, mode=Mode.PLAN, until=now, options=tuple(options),
                          outcomes=(Outcome("perception", True, "", seconds),))

    # --- planning -----------------------------------------------------------------------------------------

    def _plan(self, context: Context, s: PlannerState, state: State) -> PlannerState:
        """Plan for the next option; on success start the transfer, after the last failure give up."""
        wall = time.perf_counter()
        view = s.views[-1]
        planning = s.planning or planning_with_obstacles(self._setup, obstacles(view.ranked), view.camera_position)
        rank, candidate = s.options[s.candidate_index]
        plan, why = plan_grasp(self._setup, candidate, planning, self._q(context))
        s = dc.replace(s, planning=planning, candidate_index=s.candidate_index + 1,
                       planning_seconds=s.planning_seconds + time.perf_counter() - wall)
        now = context.get_time()
        if plan is None:
            s = dc.replace(s, reasons=(*s.reasons, why))
            if s.candidate_index < len(s.options):
                return dc.replace(s, until=now)
            failed = Outcome("planning", False, "; ".join(dict.fromkeys(s.reasons)), s.planning_seconds)
            return dc.replace(s, mode=Mode.FAILED, until=now, outcomes=(*s.outcomes, failed))
        until = self._move(state, plan.to_pregrasp, TRANSFER_SPEED_SCALE, now)
        planned = Outcome("planning", True, "", s.planning_seconds)
        return dc.replace(s, mode=Mode.TRANSFER, until=until, plan=plan, chosen_rank=rank,
                          action_wall_start=time.perf_counter(), outcomes=(*s.outcomes, planned))

    # --- action -------------------------------------------------------------------------------------------

    def _approach(self, context: Context, s: PlannerState, state: State) -> PlannerState:
        until = self._move(state, s.plan.approach, APPROACH_SPEED_SCALE, context.get_time())
        return dc.replace(s, mode=Mode.APPROACH, until=until)

    def _close(self, context: Context, s: PlannerState, state: State) -> PlannerState:
        now = context.get_time()
        force, torque = closing_force(self._setup, s.plan.candidate.X_WG, s.views[-1].ranked.target.points)
        state.get_mutable_abstract_state(self._grip_index).set_value([GripperStep(now, 0.0, force)])
        return dc.replace(s, mode=Mode.CLOSE, until=now + close_seconds(self._setup), grip_force=force,
                          grip_torque=torque)

    def _lift(self, context: Context, s: PlannerState, state: State) -> PlannerState:
        closed = float(self.GetInputPort("gripper_width").Eval(context)[0])
        s = dc.replace(s, closed_width=closed)
        if grip_failure(closed):
            return self._act_done(s, Mode.FAILED, grip_failure(closed), context.get_time())
        until = self._move(state, s.plan.lift, LIFT_SPEED_SCALE, context.get_time())
        return dc.replace(s, mode=Mode.LIFT, until=until)

    def _hold(self, context: Context, s: PlannerState, state: State) -> PlannerState:
        now = context.get_time()
        return dc.replace(s, mode=Mode.HOLD, until=now + self._setup.scenario.trials.hold_seconds)

    def _finish(self, context: Context, s: PlannerState, state: State) -> PlannerState:
        held = float(self.GetInputPort("gripper_width").Eval(context)[0])
        s = dc.replace(s, held_width=held)
        dropped = "object dropped during the hold" if held < MIN_HELD_WIDTH else ""
        return self._act_done(s, Mode.FAILED if dropped else Mode.DONE, dropped, context.get_time())

    def _act_done(self, s: PlannerState, mode: Mode, reason: str, now: float) -> PlannerState:
        acted = Outcome("action", not reason, reason, time.perf_counter() - s.action_wall_start)
        return dc.replace(s, mode=mode, until=now, outcomes=(*s.outcomes, acted))


def obstacles(ranked: RankedGrasps, gap: float = OBSTACLE_GAP) -> list[Segment]:
    """The perceived segments the transfer must avoid: every one but the target, which the straight approach
    reaches on purpose, and pieces within ``gap`` of it (clustering splits one long object, a trowel's blade and
    handle, and boxed as obstacles they cover the target's own grasps). The hand is not among the segments:
    FoundationGraspSystem cuts it out of the cloud."""
    target = ranked.target
    near = None if target is None else cKDTree(target.points)
    kept = []
    for segment in ranked.segments:
        if segment is target:
            continue
        if near is not None and near.query(segment.points, distance_upper_bound=gap)[0].min() <= gap:
            continue
        kept.append(segment)
    return kept
