"""TOG trials: the tog section (checks, pools, draws, clutter placement), the scenarios under scenarios/tog,
the failure report and its command, and one whole trial in physics with a tiny trained checkpoint."""

import argparse
import dataclasses as dc
import json

import numpy as np
import pytest
from test_foundationgrasp_system import tiny_resources

from fg_drake.errors import FgDrakeError
from fg_drake.learning.baselines import KnownConcepts
from fg_drake.objects.annotations import compatible_tasks
from fg_drake.objects.catalog import generate
from fg_drake.objects.stable_poses import stable_poses
from fg_drake.paths import models_dir, scenarios_dir
from fg_drake.scenario import Scenario, load_scenario
from fg_drake.station.scene_objects import SceneObject
from fg_drake.trials.pick import TrialSetup
from fg_drake.trials.records import REJECTED, StageOutcome, TrialRecord, failure_mode, read_records
from fg_drake.trials.rejection import rejection_sweep
from fg_drake.trials.report import failure_report, paired_outcomes, print_report, side_by_side
from fg_drake.trials.tally import print_tally, tally
from fg_drake.trials.tog import (
    HeldOut,
    _object_configs,
    class_pool,
    clutter_poses,
    draw_trial,
    run_tog_trial,
    task_pool,
    tog_resources,
)
from fg_drake.trials.tog_config import TogConfig, check_tog_config

KNOWN = KnownConcepts(("mug", "knife", "hammer"), ("pour", "cut", "pound"), (("mug", "pour"),))


@pytest.mark.parametrize("change,message", [
    ({"method": "gpt4"}, "tog.method: 'gpt4'"),
    ({"classes_from": "list"}, "tog.classes: classes_from is 'list' but the list is empty"),
    ({"classes_from": "all"}, "tog.classes_from: 'all'"),
    ({"classes": ["toaster"], "classes_from": "list"}, "unknown object class 'toaster'"),
    ({"tasks": ["fly"], "tasks_from": "list"}, "tog.tasks: 'fly'"),
    ({"distractors": [3, 1]}, "tog.distractors"),
    ({"grounding": "clip"}, "tog.clip_path"),
    ({"ranking": "stability"}, "tog.ranking: 'stability'"),
    ({"geometry_score": "iou"}, "tog.geometry_score: 'iou'"),
    ({"end_after": "planning"}, "tog.end_after: 'planning'"),
    ({"method": "tag", "reject_fraction": 0.5}, "TAG is task-agnostic"),
    ({"colour_split": True, "segmentation": "oracle"}, "tog.colour_split: .* segmentation is 'oracle'"),
    ({"thin_clearance": 0.005}, r"tog.thin_clearance: must be in \[0, 0.005\) m"),
    ({"thin_clearance": -0.001}, "tog.thin_clearance"),
])
def test_bad_tog_sections_are_named(change, message):
    with pytest.raises(FgDrakeError, match=message):
        check_tog_config(dc.replace(TogConfig(), **change))


def test_pools_come_from_the_checkpoints_vocabulary():
    held_out = class_pool(TogConfig(classes_from="held_out"), KNOWN)
    assert "mug" not in held_out and "ladle" in held_out
    assert class_pool(TogConfig(classes_from="seen"), KNOWN) == ["hammer", "knife", "mug"]
    assert task_pool(TogConfig(tasks_from="seen"), KNOWN) == ["cut", "pound", "pour"]
    assert "scoop" in task_pool(TogConfig(tasks_from="held_out"), KNOWN)


def test_test_and_validation_pools_are_the_parts_of_what_the_checkpoint_held_out():
    classes = HeldOut("class", validation=("ladle", "whisk"), test=("spatula", "mug", "toaster"))
    assert class_pool(TogConfig(classes_from="test"), KNOWN, classes) == ["mug", "spatula"]  # catalog order, in it
    assert class_pool(TogConfig(classes_from="validation"), KNOWN, classes) == ["ladle", "whisk"]
    tasks = HeldOut("task", validation=("stir",), test=("scoop", "pour"))
    assert task_pool(TogConfig(tasks_from="test"), KNOWN, tasks) == ["pour", "scoop"]
    with pytest.raises(FgDrakeError, match="tog.tasks_from: 'test' needs a checkpoint trained for the held-out task"):
        task_pool(TogConfig(tasks_from="test"), KNOWN, classes)
    with pytest.raises(FgDrakeError, match="tog.classes_from: 'validation' needs the checkpoint's record"):
        class_pool(TogConfig(classes_from="validation"), KNOWN, None)
    draw = draw_trial(TogConfig(classes_from="test", tasks_from="seen"), KNOWN, np.random.default_rng(0), classes)
    assert draw.class_name == "mug" and draw.task == "pour"  # the only test class with a known task


def test_run_pool_flag_switches_the_held_out_part(tmp_path, capsys):
    """`fg-drake run --pool validation` turns a test-part scenario into its validation copy; a scenario that draws
    from no held-out part is refused with one line naming it."""
    from fg_drake.cli import main
    from fg_drake.trials.cli import pool_overrides

    for name, key in (("held_out_class", "classes_from"), ("held_out_task", "tasks_from")):
        path = scenarios_dir() / "tog" / f"{name}.yaml"
        assert pool_overrides(load_scenario(path).tog, "validation", path) == {f"tog.{key}": "validation"}
    path = tmp_path / "seen.yaml"
    path.write_text("tog:\n  classes_from: seen\n")
    assert main(["run", str(path), "--pool", "validation"]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and "--pool needs tog.classes_from or tog.tasks_from" in err and "seen and seen" in err


def test_draws_are_seeded_compatible_or_rejections():
    config = TogConfig(classes_from="seen", tasks_from="seen", distractors=[2, 3], instance_ids=[8, 15])
    draws = [draw_trial(config, KNOWN, np.random.default_rng([5, i])) for i in range(20)]
    assert draws == [draw_trial(config, KNOWN, np.random.default_rng([5, i])) for i in range(20)]
    for draw in draws:
        assert draw.compatible and draw.task in compatible_tasks(draw.class_name)
        assert 8 <= draw.instance <= 15 and 2 <= len(draw.distractors) <= 3
        assert draw.class_name not in [c for c, _ in draw.distractors]
        assert draw.class_name in draw.instruction.lower()
    rejection = dc.replace(config, reject_fraction=1.0)
    for i in range(10):
        draw = draw_trial(rejection, KNOWN, np.random.default_rng(i))
        assert not draw.compatible and draw.task not in compatible_tasks(draw.class_name)
    with pytest.raises(FgDrakeError, match="no class in the pool"):
        draw_trial(TogConfig(classes_from="list", classes=["mug"], tasks_from="list", tasks=["cut"]), KNOWN,
                   np.random.default_rng(0))


def resting_object(config) -> SceneObject:
    """The SceneObject fields placement needs (no SDF export: that is the station's business)."""
    obj = generate(config.class_name, config.instance)
    poses = stable_poses(obj)
    vertices = obj.combined_mesh().vertices
    radius = max(float(np.max(np.linalg.norm(vertices @ X[:2, :3].T + X[:2, 3], axis=1))) for X, _ in poses)
    return SceneObject(config.name, config.name, resting_poses=[X for X, _ in poses],
                       resting_weights=[w for _, w in poses], radius=radius, class_name=obj.class_name, annotated=obj)


def test_heavy_clutter_piles_objects_and_light_keeps_them_apart():
    draw = draw_trial(TogConfig(classes_from="list", classes=["mug"], tasks_from="list", tasks=["pour"],
                                distractors=[4, 4], distractor_classes=["cup", "saltshaker", "sponge", "bottle"]),
                      KNOWN, np.random.default_rng(0))
    for level in ("light", "heavy"):
        config = TogConfig(clutter=level, area_x=[0.42, 0.66], area_y=[-0.12, 0.12])
        configs = _object_configs(draw, config)
        objects = [resting_object(c) for c in configs]
        poses = clutter_poses(objects, configs, level, np.random.default_rng(1), 0.0)
        assert poses[0] is not None  # the target always has room
        placed = [(o, X) for o, X in zip(objects, poses) if X is not None]
        if level == "light":
            for i, (a, Xa) in enumerate(placed):
                for b, Xb in placed[i + 1:]:
                    gap = np.linalg.norm(Xa.translation()[:2] - Xb.translation()[:2])
                    assert gap > a.radius + b.radius
        else:
            assert len(placed) == 5 and max(X.translation()[2] for _, X in placed) > 0.03  # dropped on others


def test_tog_scenarios_load_and_check():
    files = sorted((scenarios_dir() / "tog").glob("*.yaml"))
    assert {f.stem for f in files} >= {"held_out_instance", "held_out_class", "held_out_task", "clutter_light",
                                       "clutter_medium", "clutter_heavy"}
    for path in files:
        scenario = load_scenario(path)
        assert scenario.tog.setting == path.stem and scenario.trials.count >= 50
        low, high = scenario.tog.distractors
        if path.stem.startswith("clutter"):
            assert 3 <= low + 1 and high + 1 <= 10


def record(trial: int, stage: str | None, reason: str = "", score: float | None = None) -> TrialRecord:
    result = TrialRecord("s.yaml", 0, trial, setting="held_out_class/foundationgrasp", object_class="mug",
                         task="pour", instruction="Use the mug to pour.")
    for name in ("grounding", "perception", "planning", "action"):
        result.stages[name] = StageOutcome(name != stage, reason if name == stage else "")
        if name == stage:
            break
    if score is not None:
        result.details["top_score"] = score
    return result


def test_failure_report_counts_modes_and_orders_the_worst(tmp_path, capsys):
    records = [record(0, None), record(1, "action", "object not lifted (rose 1.2 cm)"),
               record(2, "action", "object not lifted (rose 3.4 cm)"),
               record(3, "perception", "touches body, which pour needs free", score=0.4),
               record(4, "perception", "touches body, which pour needs free", score=0.9)]
    assert failure_mode(records[0]) is None and failure_mode(records[1]) == "action: object not lifted (rose # cm)"
    report = failure_report(records, worst=3)
    entry = report["settings"]["held_out_class/foundationgrasp"]
    assert entry["trials"] == 5 and entry["failed"] == 4
    assert entry["modes"] == {"action: object not lifted (rose # cm)": 2,
                              "perception: touches body, which pour needs free": 2}
    assert [case["trial"] for case in report["worst"]] == [4, 3, 1]
    assert entry["ranking"] == {}  # these records predate the candidate census
    for r, rank in zip(records[3:], (3, None)):
        r.details.update(compatible_candidates=0 if rank is None else 2, first_compatible_rank=rank)
    records[0].details.update(compatible_candidates=5, first_compatible_rank=1)
    records[3].details["ranked_candidates"] = [[0.9, 0.2, 0], [0.5, 0.9, 1], [0.1, 0.8, 0]]  # task, stability, truth
    records[1].details.update(compatible=False, compatible_candidates=0, first_compatible_rank=None)  # not counted
    entry = failure_report(records)["settings"]["held_out_class/foundationgrasp"]
    assert entry["ranking"] == {"ranked first": 1, "ranked lower": 1, "none offered": 1}
    assert entry["rerank"] == {"task": 0, "stability": 1, "task_x_stability": 1}
    for r, feasible in zip(records, (True, False, True, True, True)):
        r.details.update(feasible=feasible, candidates=3)
    records[2].details["candidates"] = 0  # failed in the action: what it had at perception does not matter
    entry = failure_report(records)["settings"]["held_out_class/foundationgrasp"]
    assert entry["feasible"] == 4
    assert entry["where_feasible"] == {"action": 1, "ranked lower": 1, "none compatible offered": 1}
    (tmp_path / "trials.jsonl").write_text("".join(r.to_json() + "\n" for r in records))
    from fg_drake.trials.report_cli import register

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    args = parser.parse_args(["report", str(tmp_path), "--worst", "2"])
    assert args.func(args) == 0
    printed = capsys.readouterr().out
    assert "object not lifted (rose # cm)" in printed and "ranked lower 1" in printed
    assert "failed where a task-compatible grasp exists (ground truth): 3 of 4" in printed.replace("\n", " ")
    with pytest.raises(FgDrakeError, match="no trial records"):
        print_report(tmp_path / "missing")


def test_compare_puts_methods_side_by_side(tmp_path, capsys):
    for method, stage in (("foundationgrasp", None), ("tag", "perception")):
        run = tmp_path / method
        run.mkdir()
        rows = [record(k, stage if k else None) for k in range(3)]
        for row in rows:
            row.setting = f"held_out_class/{method}"
        (run / "trials.jsonl").write_text("".join(r.to_json() + "\n" for r in rows))
    from fg_drake.trials.report_cli import register

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    args = parser.parse_args(["compare", str(tmp_path / "foundationgrasp"), str(tmp_path / "tag"),
                              "--out", str(tmp_path / "both")])
    assert args.func(args) == 0
    settings = json.loads((tmp_path / "both" / "summary.json").read_text())["settings"]
    assert {k: v["success"] for k, v in settings.items()} == {"held_out_class/foundationgrasp": 3,
                                                             "held_out_class/tag": 1}
    assert (tmp_path / "both" / "summary.png").stat().st_size > 0
    assert "held_out_class/tag" in capsys.readouterr().out
    again = tmp_path / "tag_again"  # the same setting run again (after a change): its own row
    again.mkdir()
    (again / "trials.jsonl").write_text((tmp_path / "tag" / "trials.jsonl").read_text())
    both = side_by_side([tmp_path / "tag", again])["settings"]
    assert {k: v["trials"] for k, v in both.items()} == {f"held_out_class/tag ({tmp_path / 'tag'})": 3,
                                                         f"held_out_class/tag ({again})": 3}
    with pytest.raises(FgDrakeError, match="no trial records"):
        side_by_side([tmp_path / "tag", tmp_path / "missing"])


def test_compare_pairs_runs_trial_by_trial_and_tests_the_split(tmp_path, capsys):
    """Two runs of the same draws: the later one passes 8 trials the first failed and fails none it passed, an
    exact McNemar p of 2 / 2^8; a trial drawn differently (another task) is not paired."""
    first = [record(k, "perception" if k < 10 else None) for k in range(20)]
    other = [record(k, "perception" if k < 2 else None) for k in range(20)]
    other[19].task = "handover"
    pair = paired_outcomes(first, other)
    assert (pair["paired"], pair["unpaired"], pair["both"], pair["only_first"], pair["only_other"]) == (19, 2, 9, 0, 8)
    assert pair["p_value"] == pytest.approx(2 / 2 ** 8) and pair["discordant_pairs"] == 1  # all "mug, pour"
    assert paired_outcomes(first, first)["p_value"] == 1.0
    for name, rows in (("a", first), ("b", other)):
        (tmp_path / name).mkdir()
        (tmp_path / name / "trials.jsonl").write_text("".join(r.to_json() + "\n" for r in rows))
    side_by_side([tmp_path / "a", tmp_path / "b"])
    out = " ".join(capsys.readouterr().out.split())  # rich wraps long lines
    assert ("only the first 0, only this one 8 (McNemar exact p = 0.008; the discordant trials draw 1 (class, task) "
            "pairs); 2 trials unpaired") in out


def judged_trial(k: int, compatible: bool, rows: list, **details) -> TrialRecord:
    """A grounded trial's record with its labelled candidates ([task score, sampler score, compatible])."""
    result = record(k, None)
    result.stages = {"grounding": StageOutcome(True), "perception": StageOutcome(True)}
    result.details.update({"compatible": compatible, "candidates": len(rows), "ranked_candidates": rows, **details})
    return result


def test_rejection_sweep_counts_what_each_threshold_keeps_and_rejects(tmp_path, capsys):
    trial = judged_trial
    records = [trial(0, True, [[0.6, 0.5, 1], [0.7, 0.1, 0]]),  # best 0.7 (older record: from its rows)
               trial(1, True, [[0.3, 0.9, 0]], best_task_score=0.3),
               trial(2, False, [[0.4, 0.5, 0]], best_task_score=0.4),
               trial(3, False, []),  # nothing to score: never rejected
               trial(4, True, [], candidates=3),  # an older record of a rejected trial: cannot say
               record(5, "grounding", "no object segment above the table")]
    sweep = rejection_sweep(records, [0.2, 0.5, 0.8])
    assert (sweep.compatible, sweep.incompatible, sweep.left_out) == (2, 2, 1)
    assert [(r.compatible_kept, r.compatible_first, r.incompatible_rejected) for r in sweep.rows] == [
        (2, 1, 0), (1, 1, 1), (0, 0, 1)]
    run = tmp_path / "run"
    run.mkdir()
    (run / "trials.jsonl").write_text("".join(r.to_json() + "\n" for r in records))
    from fg_drake.trials.report_cli import register

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    args = parser.parse_args(["rejection", str(run), "--threshold", "0.25", "--out", str(tmp_path / "sweep.json")])
    assert args.func(args) == 0
    assert "0.250 ←" in capsys.readouterr().out
    saved = json.loads((tmp_path / "sweep.json").read_text())
    assert {row["threshold"] for row in saved["rows"]} >= {0.25, 0.02, 0.5}


def test_the_knowledge_rule_sweeps_over_the_recorded_affordance_scores():
    """The knowledge rule rejects on the pair alone, so an incompatible trial without candidates is rejected too;
    a record without an affordance score (TAG, or older) cannot say."""
    trial = judged_trial
    records = [trial(0, True, [[0.6, 0.5, 1]], affordance=0.8),
               trial(1, True, [], affordance=-0.2),  # kept at -0.5, with nothing to pass perception on
               trial(2, False, [[0.4, 0.5, 0]], affordance=-0.6),
               trial(3, False, [], affordance=0.1),
               trial(4, True, [[0.2, 0.3, 1]]),
               trial(5, True, [[0.5, 0.5, 1]], affordance=-3.0, generic_task=True),  # handover: always kept
               trial(6, True, [[0.5, 0.5, 0]], affordance=-3.0, known_pair=True)]  # trained on: always kept
    sweep = rejection_sweep(records, [-0.5, 0.0, 0.5], rule="knowledge")
    assert (sweep.compatible, sweep.incompatible, sweep.left_out) == (4, 2, 1)
    assert [(r.compatible_kept, r.compatible_first, r.incompatible_rejected) for r in sweep.rows] == [
        (4, 2, 1), (3, 2, 1), (3, 2, 2)]
    with pytest.raises(FgDrakeError, match="rule 'oracle' is not one of"):
        rejection_sweep(records, [0.0], rule="oracle")


def test_tog_resources_build_the_grounding_prototypes_of_the_pool_up_front(tmp_path):
    from fg_drake.objects.catalog import list_classes
    from fg_drake.perception.grounding import class_prototypes, other_prototypes

    def prototypes_built(config: TogConfig) -> int:
        scenario.tog = config
        class_prototypes.cache_clear()
        other_prototypes.cache_clear()  # other tests may have built them: each count starts from nothing
        tog_resources(setup)
        return class_prototypes.cache_info().currsize

    scenario = Scenario()
    scenario.source_path = str(tmp_path / "tog.yaml")
    config = TogConfig(method="tag", classes_from="list", classes=["mug", "toaster"], tasks_from="list",
                       tasks=["pour"])
    setup = TrialSetup.create(scenario, tmp_path / "cache")
    # The contrast (the default) weighs the mug against every other catalog class; a toaster has no catalog
    # geometry to ground by.
    assert prototypes_built(config) == len(list_classes())
    assert prototypes_built(dc.replace(config, geometry_score="distance")) == 1  # the mug's alone
    assert prototypes_built(dc.replace(config, grounding="oracle")) == 0
    scenario.tog = dc.replace(config, grounding="oracle")
    scenario.tog = dc.replace(scenario.tog, tasks_from="test")  # the default checkpoint held out classes
    with pytest.raises(FgDrakeError, match="this one was trained for the held-out class setting"):
        tog_resources(setup)  # before any trial


def test_a_whole_tog_trial_in_physics(tmp_path):
    resources, _ = tiny_resources(tmp_path / "model")
    scenario = Scenario()
    scenario.source_path = str(tmp_path / "tog.yaml")
    scenario.tog = TogConfig(setting="test", classes_from="list", classes=["mug"], tasks_from="list",
                             tasks=["pour", "handover"], distractors=[1, 1],
                             distractor_classes=["saltshaker"], instance_ids=[8, 8])
    setup = TrialSetup.create(scenario, tmp_path / "run" / "cache")
    result = run_tog_trial(setup, 0, resources=resources)
    assert result.setting == "test/foundationgrasp" and result.object_instance == "mug_008"
    assert result.task in ("pour", "handover") and "mug" in result.instruction.lower()
    assert next(iter(result.stages)) == "grounding" and set(result.stages) <= {"grounding", "perception", "planning",
                                                                           "action"}
    assert result.details["distractors"] == ["saltshaker"]
    assert isinstance(result.details["feasible"], bool) and result.details["feasible_tries"] >= 1
    assert np.asarray(result.details["target_pose"]).shape == (3, 4)
    assert set(result.details["timings"]) >= {"knowledge", "segmentation", "grounding"}
    assert isinstance(result.details["affordance"], float)  # the knowledge rejection's score of (mug, task)
    assert result.details["generic_task"] is True  # the tiny dataset has every class pour and hand over
    assert result.details["known_pair"] is True  # and trained on the mug with both
    if not result.success:
        assert result.stages[result.failed_stage].reason
        assert (tmp_path / "run" / "snapshots" / "trial_0000.png").stat().st_size > 0
    path = tmp_path / "trials.jsonl"
    path.write_text(result.to_json() + "\n")
    (again,) = read_records(path)
    assert json.loads(again.to_json()) == json.loads(result.to_json())


def test_a_rejected_trial_keeps_its_labelled_candidates_for_the_threshold_sweep(tmp_path):
    """"Use the cup to <a task it is not used for>" at a threshold above every score: rejected, and the record
    still holds the best task score and every candidate's ground-truth label, which `fg-drake rejection` reads."""
    resources, _ = tiny_resources(tmp_path / "model")
    scenario = Scenario()
    scenario.source_path = str(tmp_path / "tog.yaml")
    scenario.tog = TogConfig(setting="test", classes_from="list", classes=["cup"], reject_fraction=1.0,
                             rejection="score", reject_threshold=0.999, segmentation="oracle", grounding="oracle", instance_ids=[8, 8])
    setup = TrialSetup.create(scenario, tmp_path / "run" / "cache")
    result = run_tog_trial(setup, 0, resources=resources)
    assert not result.details["compatible"] and list(result.stages) == ["grounding", "perception"]
    assert result.success and result.stages["perception"].reason == REJECTED
    assert "feasible" not in result.details  # no grasp of a cup is compatible with the task: nothing to search
    rows = result.details["ranked_candidates"]
    assert len(rows) == result.details["candidates"] > 0
    assert result.details["best_task_score"] == max(row[0] for row in rows) < 0.999
    assert result.details["compatible_candidates"] == sum(row[2] for row in rows)
    sweep = rejection_sweep([result], [0.0, 1.0])
    assert (sweep.incompatible, sweep.left_out) == (1, 0)
    assert [row.incompatible_rejected for row in sweep.rows[-2:]] == [0, 1]


def lone_cup_for_tag(tmp_path, **change) -> TrialSetup:
    """TAG on a lone cup for "pick up" (any grasp on its body counts), oracle segmentation and grounding."""
    scenario = Scenario()
    scenario.source_path = str(tmp_path / "tog.yaml")
    scenario.tog = TogConfig(setting="test", method="tag", classes_from="list", classes=["cup"], tasks_from="list",
                             tasks=["pick up"], segmentation="oracle", grounding="oracle", instance_ids=[8, 8],
                             **change)
    return TrialSetup.create(scenario, tmp_path / "run" / "cache")


def test_a_trial_told_to_end_after_perception_succeeds_there_and_the_tally_says_so(tmp_path, capsys):
    """tog.end_after: perception stops the simulation once the top grasp is judged: no planning, no physics
    after it, and the success is perception's (the tally tells those successes apart)."""
    result = run_tog_trial(lone_cup_for_tag(tmp_path, end_after="perception"), 0)
    assert list(result.stages) == ["grounding", "perception"], result.stages
    assert result.success and result.details["ended_after"] == "perception"
    assert result.chosen_grasp is None and result.details["first_compatible_rank"] == 1
    top = result.details["ranked_candidates"][0]  # [task score, stability, compatible, stable]
    assert len(top) == 4 and top[2] == 1 and result.details["top_stable"] == bool(top[3])
    failed = dc.replace(record(1, "perception", "touches handle"), setting=result.setting)
    summary = tally([result, failed])["test/tag"]
    assert (summary["success"], summary["ended_after"]) == (1, {"perception": 1})
    print_tally(tally([result, failed]), "t")
    assert "1 of the successes ended after perception" in capsys.readouterr().out


@pytest.mark.slow
def test_a_tog_trial_runs_through_the_planner_to_the_hold(tmp_path):
    """TAG on a lone cup for "pick up" (any grasp on its body counts), with oracle segmentation and grounding:
    the one simulation goes through planning and the action, and the record says so like a pick trial's."""
    setup = lone_cup_for_tag(tmp_path)
    scenario = setup.scenario
    result = run_tog_trial(setup, 0)
    assert list(result.stages) == ["grounding", "perception", "planning", "action"], result.stages
    assert result.details["first_compatible_rank"] == 1 <= result.details["compatible_candidates"]
    assert len(result.details["ranked_candidates"]) == result.details["candidates"]
    assert result.details["planning_attempts"] >= 1 and result.chosen_grasp["rank"] < result.details["candidates"]
    assert {"closed_width", "held_width", "rise"} <= set(result.details) or "approach_shift" in result.details
    assert result.success == result.stages["action"].passed
    if result.success:
        assert result.details["rise"] >= scenario.trials.lift_success_height
        assert result.sim_seconds > scenario.trials.settle_seconds + scenario.trials.hold_seconds


@pytest.mark.parametrize("path", sorted((models_dir() / "checkpoints").glob("*.pt")), ids=lambda p: p.name)
def test_shipped_checkpoints_load_and_their_cards_name_what_they_never_saw(path):
    """Each shipped checkpoint loads with weights_only and has a model card; the classes or tasks the card
    says it never saw are truly absent from its training vocabulary (an instance checkpoint's card names the
    catalog ids no dataset holds)."""
    import re

    from fg_drake.learning.calibration import calibrated_threshold
    from fg_drake.learning.checkpoint import load_checkpoint

    meta = load_checkpoint(path)["meta"]
    card = path.with_suffix(".md").read_text()
    assert path.name in card and meta["method"] in card.lower()
    assert f"reject threshold**: {calibrated_threshold(path):.3f}" in card  # beside it, for this very file
    kind, names = re.search(r"Held-out test (classes|tasks|instances) the model never saw\*\*: ([^.]+)\.", card).groups()
    if kind == "instances":
        from fg_drake.objects.catalog import instances_per_class

        assert meta["setting"] == "instance" and "catalog instance with id 8-15" in names.replace("\n", " ")
        assert instances_per_class() == 8  # the dataset builder's default: ids 0-7
        return
    unseen = {name.strip() for name in names.replace("\n", " ").split(",")}
    known = KnownConcepts.from_dict(meta["known"])
    assert len(unseen) >= 5 and not unseen & set(known.classes if kind == "classes" else known.tasks)
    held_out = HeldOut.from_meta(meta)  # what the held-out scenarios draw from: the card's test part
    trained = set(known.classes if kind == "classes" else known.tasks)
    assert set(held_out.test) == unseen and held_out.validation and not set(held_out.validation) & (unseen | trained)
