"""The Planner state machine on a real station (quickstart objects): its transitions, the next-best candidate
after a planning failure, the attempt limit, the second view and a rejection that never moves the arm.

The ranked grasps come from a ConstantValueSource holding what the pick trial's own perception found on the
same scene, so these tests need no trained checkpoint."""

import dataclasses as dc

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import EventStatus
from pydrake.systems.primitives import ConstantValueSource

from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.paths import scenarios_dir
from fg_drake.perception.grounding import Grounding
from fg_drake.perception.segmentation import Segment
from fg_drake.scenario import load_scenario
from fg_drake.systems.foundationgrasp_system import RankedGrasps
from fg_drake.systems.planner import TERMINAL, Mode, Planner, PlannerState, View, obstacles, stage_of
from fg_drake.trials.pick import Sim, TrialSetup, build_sim, draw_scene, perceive

UNREACHABLE = GraspCandidate(X_WG=np.array([[1.0, 0, 0, 2.0], [0, -1.0, 0, 0], [0, 0, -1.0, 0.3], [0, 0, 0, 1]]),
                             width=0.05, score=1.0, contacts=np.zeros((2, 3)))


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    scenario = load_scenario(scenarios_dir() / "quickstart.yaml")
    return TrialSetup.create(scenario, tmp_path_factory.mktemp("cache"))


@pytest.fixture(scope="module")
def scene(setup):
    """The objects of quickstart trial 0 and what the wrist camera's perception makes of them after settling."""
    rng = np.random.default_rng(0)
    objects, poses = draw_scene(setup, rng)
    sim = build_sim(setup, objects, poses)
    sim.advance(setup.scenario.trials.settle_seconds)
    perception = perceive(sim, setup, rng)
    assert perception.candidates, perception.reason
    return objects, poses, perception


def ranked_from(perception, candidates: list[GraspCandidate], reject: bool = False, reason: str = "",
                task_scores: np.ndarray | None = None) -> RankedGrasps:
    segments = perception.segments
    target = segments.index(perception.target)
    scores = np.linspace(0.9, 0.5, len(candidates))
    return RankedGrasps(candidates=candidates, scores=scores, task_scores=scores if task_scores is None else task_scores,
                        reject=reject, reason=reason, segments=segments,
                        grounding=Grounding(target, np.zeros(len(segments)), "test"), timings={"sampling": 0.1})


def planner_sim(setup, scene, ranked: RankedGrasps, **planner_args) -> tuple[Sim, Planner]:
    """The station commanded by a Planner that reads ``ranked`` from a constant source."""
    objects, poses, _ = scene

    def make(builder, station):
        planner = builder.AddNamedSystem("planner", Planner(setup, **planner_args))
        source = builder.AddSystem(ConstantValueSource(AbstractValue.Make(ranked)))
        builder.Connect(source.get_output_port(), planner.GetInputPort("ranked_grasps"))
        builder.Connect(station.diagram.GetOutputPort("arm.state"), planner.GetInputPort("arm_state"))
        builder.Connect(station.diagram.GetOutputPort("wrist.pose"), planner.GetInputPort("camera_pose"))
        builder.Connect(station.diagram.GetOutputPort("gripper.measured_width"), planner.GetInputPort("gripper_width"))
        return planner

    sim = build_sim(setup, objects, poses, make_commands=make)
    return sim, sim.commands


def run_until(sim: Sim, planner: Planner, stop: set[Mode], seconds: float) -> list[Mode]:
    """Advance until the Planner enters a mode in ``stop`` (or ``seconds`` pass); the modes it went through."""
    modes = [planner.state(sim.context).mode]

    def monitor(context):
        mode = planner.state(context).mode
        if mode is not modes[-1]:
            modes.append(mode)
        return EventStatus.ReachedTermination(planner, "stop") if mode in stop else EventStatus.Succeeded()

    sim.simulator.set_monitor(monitor)
    sim.simulator.AdvanceTo(seconds)
    return modes


def arm_q(sim: Sim) -> np.ndarray:
    return sim.output("arm.state")[:7]


def test_commands_depend_on_time_and_state_only(setup):
    """So the measured finger width feeds the Planner directly, with no algebraic loop through the driver."""
    assert not Planner(setup).HasAnyDirectFeedthrough()


def test_stages_of_modes():
    assert stage_of(Mode.SECOND_VIEW) == "perception" and stage_of(Mode.PLAN) == "planning"
    assert stage_of(Mode.CLOSE) == "action"


def test_options_are_the_candidates_whose_task_score_passes(setup, scene):
    """The ranking may mix in the sampler's score; which candidates may be tried reads the task score alone."""
    candidates = scene[2].candidates[:4]
    ranked = ranked_from(scene[2], candidates, task_scores=np.array([0.2, 0.8, 0.1, 0.5]))
    state = Planner(setup, min_score=0.3)._perceived(PlannerState(views=(View(ranked, np.zeros(3), 0.0),)), 0.0)
    assert state.mode is Mode.PLAN and [rank for rank, _ in state.options] == [1, 3]


def test_a_rejection_ends_the_trial_without_moving_the_arm(setup, scene):
    ranked = ranked_from(scene[2], [], reject=True, reason="rejected: every score is below 0.3")
    sim, planner = planner_sim(setup, scene, ranked, min_score=0.3)
    q_start = arm_q(sim)
    sim.advance(setup.scenario.trials.settle_seconds + 0.5)
    state = planner.state(sim.context)
    assert state.mode is Mode.REJECTED and len(state.views) == 1
    assert state.outcomes[0].stage == "perception" and not state.outcomes[0].passed
    assert state.outcomes[0].reason.startswith("rejected")
    desired = planner.GetOutputPort("arm_desired_state").Eval(planner.GetMyContextFromRoot(sim.context))
    np.testing.assert_allclose(desired[:7], setup.q_observe)
    assert np.max(np.abs(arm_q(sim) - q_start)) < 2e-3


def test_a_failed_plan_moves_on_to_the_next_candidate(setup, scene):
    candidates = scene[2].candidates
    sim, planner = planner_sim(setup, scene, ranked_from(scene[2], [UNREACHABLE, *candidates[:3]]))
    modes = run_until(sim, planner, {Mode.TRANSFER, *TERMINAL}, 5.0)
    state = planner.state(sim.context)
    assert modes[:3] == [Mode.OBSERVE, Mode.PLAN, Mode.TRANSFER], (modes, state.reasons)
    # the unreachable best one fails, then the perceived ones are tried in rank order until one plans
    assert state.attempts >= 2 and state.chosen_rank == state.attempts - 1
    assert len(state.reasons) == state.attempts - 1 and "pre-grasp" in state.reasons[0]
    np.testing.assert_array_equal(state.plan.candidate.X_WG, candidates[state.chosen_rank - 1].X_WG)
    assert [o.stage for o in state.outcomes] == ["perception", "planning"] and state.outcomes[1].passed
    trajectory = planner.GetOutputPort("arm_desired_state")
    later = trajectory.Eval(planner.GetMyContextFromRoot(sim.context))
    assert np.linalg.norm(later[7:]) > 0  # the transfer has started


def test_planning_gives_up_after_the_attempt_limit(setup, scene):
    limited = dc.replace(setup.scenario, planning=dc.replace(setup.scenario.planning, max_grasp_attempts=2))
    ranked = ranked_from(scene[2], [UNREACHABLE, UNREACHABLE, *scene[2].candidates[:1]])
    sim, planner = planner_sim(dc.replace(setup, scenario=limited), scene, ranked)
    modes = run_until(sim, planner, set(TERMINAL), 3.0)
    state = planner.state(sim.context)
    assert modes == [Mode.OBSERVE, Mode.PLAN, Mode.FAILED] and state.attempts == 2
    assert state.outcomes[-1].stage == "planning" and not state.outcomes[-1].passed
    assert state.outcomes[-1].reason == "no collision-free IK solution for the pre-grasp pose"
    assert np.max(np.abs(arm_q(sim) - setup.q_observe)) < 2e-3


@pytest.mark.slow
def test_the_second_view_looks_from_the_second_eye_and_comes_back(setup, scene):
    eye = [0.32, 0.22, 0.52]
    ranked = ranked_from(scene[2], [], reason="the sampler found no collision-free antipodal grasp on the target")
    sim, planner = planner_sim(setup, scene, ranked, second_eye=eye)
    modes = run_until(sim, planner, set(TERMINAL), 20.0)
    state = planner.state(sim.context)
    assert modes == [Mode.OBSERVE, Mode.SECOND_VIEW, Mode.RETURN, Mode.FAILED]
    assert len(state.views) == 2 and state.views[1].time > state.views[0].time
    # the observation IK puts the eye within 1 cm per axis of where it is asked to
    assert np.max(np.abs(state.views[1].camera_position - eye)) < 0.012
    assert np.max(np.abs(state.views[0].camera_position - setup.scenario.robot.observe_eye)) < 0.012
    assert np.max(np.abs(arm_q(sim) - setup.q_observe)) < 0.02  # back at the observation pose


@pytest.mark.slow
def test_a_whole_grasp_goes_through_every_mode(setup, scene):
    objects, _, perception = scene
    sim, planner = planner_sim(setup, scene, ranked_from(perception, perception.candidates[:5]))
    z_start = sim.body_pose(objects[0].name).translation()[2]
    modes = run_until(sim, planner, set(TERMINAL), 40.0)
    state = planner.state(sim.context)
    assert modes == [Mode.OBSERVE, Mode.PLAN, Mode.TRANSFER, Mode.APPROACH, Mode.CLOSE, Mode.LIFT, Mode.HOLD,
                     Mode.DONE], state.outcomes
    assert [o.stage for o in state.outcomes] == ["perception", "planning", "action"]
    assert state.closed_width > 0.002 and state.held_width > 0.002
    assert sim.body_pose(objects[0].name).translation()[2] - z_start > setup.scenario.trials.lift_success_height


@pytest.mark.parametrize("full_torque, force", [(100.0, 40.0), (1e-9, 120.0)])  # the light force, the full one
def test_the_close_squeezes_with_the_force_the_seen_weight_calls_for(setup, scene, full_torque, force):
    """A light force unless the target's guessed weight twists the grasp by ``robot.full_grip_torque`` or more."""
    robot = dc.replace(setup.scenario.robot, grip_force=120.0, light_grip_force=40.0, full_grip_torque=full_torque)
    light_setup = dc.replace(setup, scenario=dc.replace(setup.scenario, robot=robot))
    sim, planner = planner_sim(light_setup, scene, ranked_from(scene[2], scene[2].candidates[:5]))
    run_until(sim, planner, {Mode.LIFT, *TERMINAL}, 40.0)
    state = planner.state(sim.context)
    assert state.mode is Mode.LIFT and state.grip_force == force and state.grip_torque > 0.0
    assert planner.GetOutputPort("gripper_force").Eval(planner.GetMyContextFromRoot(sim.context))[0] == force


def test_obstacles_are_other_objects_not_pieces_of_the_target():
    def segment(label: int, x0: float, x1: float) -> Segment:
        points = np.column_stack([np.linspace(x0, x1, 20), np.zeros(20), np.full(20, 0.02)])
        return Segment(label, points, np.tile([0.0, 0.0, 1.0], (20, 1)), np.zeros((20, 2), dtype=int))

    handle, blade, mug = segment(0, 0.0, 0.10), segment(1, 0.11, 0.2), segment(2, 0.35, 0.40)
    ranked = RankedGrasps(segments=[handle, blade, mug], grounding=Grounding(0, np.zeros(3), "oracle"))
    assert obstacles(ranked) == [mug]  # the blade, 1 cm from the handle, is the same trowel
    ungrounded = dc.replace(ranked, grounding=Grounding(None, np.zeros(3), "oracle"))
    assert obstacles(ungrounded) == [handle, blade, mug]
