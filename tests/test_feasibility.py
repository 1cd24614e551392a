"""The ground-truth search for a task-compatible grasp: what it finds is positive, it respects the table and the
task's parts, and the tally counts the trials it found one for."""

from __future__ import annotations

import numpy as np
import pytest

from fg_drake.grasping.feasibility import find_compatible_grasp
from fg_drake.grasping.ground_truth import TablePlane, label_grasp
from fg_drake.objects.catalog import generate
from fg_drake.objects.model import AnnotatedObject
from fg_drake.objects.stable_poses import stable_poses
from fg_drake.trials.records import StageOutcome, TrialRecord
from fg_drake.trials.tally import tally


@pytest.fixture(scope="module")
def mug() -> AnnotatedObject:
    return generate("coffee mug", 9)


def _posed(obj: AnnotatedObject, X_WO: np.ndarray) -> AnnotatedObject:
    return AnnotatedObject(obj.class_name, obj.instance_id, {n: m.copy().apply_transform(X_WO) for n, m in obj.parts.items()})


@pytest.mark.parametrize("task, part", [("drink", "handle"), ("handover", "body")])
def test_an_upright_mug_has_a_grasp_for_each_task_and_the_one_found_is_positive(mug, task, part) -> None:
    table = TablePlane.level(0.0)
    found = find_compatible_grasp(mug, task, table, np.random.default_rng(0))
    assert found.found and 1 <= found.tries < 3000
    label = label_grasp(mug, found.X_OG, found.width, task, table)
    assert label.positive and label.touched_parts == {part}


@pytest.mark.parametrize("class_name, instance, task", [
    ("bottle", 5, "drink"),  # hollow: the ray across the body first leaves the wall, 2 mm in
    ("slicer", 7, "slice"),  # a 12 mm handle lying flat: the pads have a window of a few millimetres
])
def test_hollow_bodies_and_flat_handles_lying_down_are_found_in_a_few_hundred_tries(class_name, instance, task):
    obj = generate(class_name, instance)
    lying, _ = stable_poses(obj)[0]
    posed = _posed(obj, lying)
    table = TablePlane.level(0.0)
    found = find_compatible_grasp(posed, task, table, np.random.default_rng(0))
    assert found.found and found.tries < 500
    assert label_grasp(posed, found.X_OG, found.width, task, table).positive


def test_a_table_above_the_object_leaves_no_grasp(mug) -> None:
    found = find_compatible_grasp(mug, "drink", TablePlane.level(0.2), np.random.default_rng(0), tries=500)
    assert not found.found and found.tries == 500 and found.X_OG is None


def test_an_upside_down_bowl_wider_than_the_stroke_has_no_grasp() -> None:
    """A 15 cm cereal bowl resting on its rim: a dome no parallel pinch can hold; upright, its rim is easy."""
    bowl = generate("cereal bowl", 15)
    (upright, _), (upside_down, _) = stable_poses(bowl)[:2]
    assert upside_down[2, 2] < 0 < upright[2, 2]
    table = TablePlane.level(0.0)
    assert find_compatible_grasp(_posed(bowl, upright), "handover", table, np.random.default_rng(0)).found
    assert not find_compatible_grasp(_posed(bowl, upside_down), "handover", table, np.random.default_rng(0),
                                     tries=3000).found


def test_a_task_the_class_is_not_used_for_has_nothing_to_search(mug) -> None:
    found = find_compatible_grasp(mug, "stab", TablePlane.level(0.0), np.random.default_rng(0))
    assert (found.found, found.tries) == (False, 0)


def test_the_tally_counts_successes_where_a_grasp_exists_and_where_none_was_found() -> None:
    records = []
    for trial, (feasible, success) in enumerate([(True, True), (True, False), (False, False), (None, False)]):
        record = TrialRecord("s.yaml", 0, trial, setting="held_out_class")
        stages = ("grounding", "perception", "planning", "action") if success else ("grounding",)
        record.stages = {name: StageOutcome(True) for name in stages}
        if not success:
            record.stages["perception"] = StageOutcome(False, "touches body, not a part to hold for drink")
        if feasible is not None:  # an incompatible trial, or a record from before the search, has no flag
            record.details["feasible"] = feasible
        records.append(record)
    feasibility = tally(records)["held_out_class"]["feasibility"]
    assert feasibility == {"feasible": 2, "feasible_success": 1, "not_found": 1, "not_found_success": 0}
    assert "feasibility" not in tally(records[3:])["held_out_class"]
