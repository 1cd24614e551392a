"""Manipulation trials with the robot: the task-oriented grasp choice, one full trial in physics, and the table.

The full trial (nail pounding: perceive the hammer, grasp it by the handle end, lift, strike the nail three
times) takes 15-40 s of wall time on one core. Whether the nail is driven is measured by the trial runs, not
asserted here: the test checks that every stage ran and was recorded.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from rich.console import Console

from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.manipulation.report import print_manipulation_table, save_manipulation_summary
from fg_drake.manipulation.scenes import capped_bottle_object
from fg_drake.manipulation.trial import choose_grasp, run_manipulation_trial
from fg_drake.paths import scenarios_dir
from fg_drake.scenario import load_scenario
from fg_drake.trials.pick import TrialSetup
from fg_drake.trials.records import TrialRecord, failure_mode


def _top_down(X_WO: RigidTransform, p_O: np.ndarray, width: float, score: float) -> GraspCandidate:
    X_WG = X_WO @ RigidTransform(RotationMatrix.MakeXRotation(np.pi), p_O)
    return GraspCandidate(X_WG.GetAsMatrix4(), width, score, np.zeros((2, 3)))


def test_choose_grasp_takes_the_best_task_compatible_candidate():
    """Opening a bottle holds the cap: a grasp on nothing and one across the neck lose to the cap grasps, and
    of two cap grasps the better-scored wins."""
    bottle = capped_bottle_object()
    X_WO = RigidTransform([0.5, 0.1, 0.0])
    cap_z = float(np.mean(bottle.parts["cap"].bounds[:, 2]))
    candidates = [
        _top_down(X_WO, np.array([0.15, 0.0, 0.10]), 0.05, 0.95),  # in the air
        _top_down(X_WO, np.array([0.0, 0.0, cap_z]), 0.05, 0.40),
        _top_down(X_WO, np.array([0.0, 0.0, cap_z]), 0.05, 0.60),
        _top_down(X_WO, np.array([0.0, 0.0, 0.07]), 0.08, 0.90),  # the hand would sink into the body
    ]
    assert choose_grasp(candidates, bottle, X_WO, "bottle_opening") == 2
    assert choose_grasp([candidates[0], candidates[3]], bottle, X_WO, "bottle_opening") is None


def test_one_robot_nail_pounding_trial(tmp_path: Path):
    scenario = load_scenario(scenarios_dir() / "manipulation" / "nail_pounding.yaml")
    setup = TrialSetup.create(scenario, tmp_path)
    record = run_manipulation_trial(setup, 0)
    assert record.setting == "nail_pounding" and record.task == "pound"
    assert list(record.stages) == ["perception", "planning", "action", "manipulation"]
    assert record.stages["action"].passed, record.stages  # grasped by the handle end, lifted and held
    assert record.details["held_parts"] == ["handle_end"]
    manipulation = record.stages["manipulation"]
    # The strikes ran and the check measured the nail, or the primitive could not be planned: both recorded.
    assert "nail_depth" in record.details or manipulation.reason.startswith("primitive not plannable")
    assert manipulation.passed == (record.details.get("nail_depth", 0.0) >= scenario.manipulation[0].min_nail_depth)


def test_one_robot_knife_handover_trial(tmp_path: Path):
    """The knife stands in its rack; a rim pinch holds the spine only, and the handle is presented to the
    receiver. Trial 2 of the shipped scenario (knife_001) succeeds end to end."""
    scenario = load_scenario(scenarios_dir() / "manipulation" / "knife_handover.yaml")
    record = run_manipulation_trial(TrialSetup.create(scenario, tmp_path), 2)
    assert record.stages["action"].passed, record.stages
    assert record.details["held_parts"] == ["blade_spine"]
    assert record.stages["manipulation"].passed, record.stages
    assert record.details["handle_angle_deg"] <= scenario.manipulation[0].max_handover_angle_deg


def _record(trial: int, task: str, stages: dict[str, tuple[bool, str]]) -> TrialRecord:
    record = TrialRecord(scenario="all_tasks.yaml", seed=1, trial=trial, setting=task, object_class="hammer")
    for stage, (passed, reason) in stages.items():
        record.record(stage, passed, reason)
    return record


def test_table_counts_grasping_and_manipulation_per_task(tmp_path: Path):
    ok = {"perception": (True, ""), "planning": (True, ""), "action": (True, "")}
    records = [
        _record(0, "nail_pounding", {**ok, "manipulation": (True, "")}),
        _record(1, "nail_pounding", {**ok, "manipulation": (False, "nail driven only 3.1 mm")}),
        _record(2, "nail_pounding", {**ok, "manipulation": (False, "nail driven only 0.4 mm")}),
        _record(3, "bean_pouring", {"perception": (True, ""), "planning": (False, "no task-compatible grasp")}),
    ]
    console = Console(record=True, width=140)
    summary = print_manipulation_table(records, console)
    text = console.export_text()
    assert "Nail Pounding" in text and "3/3 (100.0%)" in text and "1/3 (33.3%)" in text
    pounding = summary["tasks"]["nail_pounding"]
    assert (pounding["trials"], pounding["grasping"], pounding["manipulation"]) == (3, 3, 1)
    assert pounding["failures"] == {"manipulation: nail driven only # mm": 2}
    assert list(summary["tasks"]) == ["nail_pounding", "bean_pouring"]  # the paper's order
    assert summary["total"]["grasping"] == 3 and summary["total"]["manipulation"] == 1
    assert failure_mode(records[0]) is None
    json_path, png_path = save_manipulation_summary(records, tmp_path)
    assert json.loads(json_path.read_text())["tasks"]["bean_pouring"]["grasping"] == 0
    assert png_path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
