"""Tally bars and the top-grasp grid write real PNGs of the expected size; bad input is one clear error."""

from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest
from learning_doubles import synthetic_shard, write_synthetic_dataset

from fg_drake.errors import FgDrakeError
from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.trials.plots import plot_tally
from fg_drake.trials.records import StageOutcome, TrialRecord
from fg_drake.trials.tally import success_interval, tally
from fg_drake.viz.grasp_grid import ObjectGrasps, plot_dataset_grasps, plot_top_grasps, shard_grasps


def _record(trial: int, setting: str, stages: dict[str, bool]) -> TrialRecord:
    record = TrialRecord("s.yaml", 0, trial, setting=setting)
    record.stages = {name: StageOutcome(passed, "" if passed else "why") for name, passed in stages.items()}
    return record


def _not_blank(path: Path) -> np.ndarray:
    image = mpimg.imread(path)
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    assert image[..., :3].std() > 0.05, f"{path} is a blank picture"
    return image


def test_plot_tally_writes_bars_per_setting(tmp_path):
    records = [
        _record(0, "held_out_class", {"grounding": True, "perception": True, "planning": True, "action": True}),
        _record(1, "held_out_class", {"grounding": True, "perception": False}),
        _record(2, "held_out_task", {"grounding": False}),
        _record(3, "held_out_task", {"grounding": True, "perception": True, "planning": True, "action": False}),
    ]
    summary = tally(records)
    path = plot_tally(summary, tmp_path / "out" / "summary.png", title="test run")
    image = _not_blank(path)
    assert image.shape[1] > image.shape[0]  # a wide bar chart, five groups


def test_the_success_rate_comes_with_its_wilson_interval():
    """100 trials at 60 % leave about 10 points either way: two runs a few successes apart are not told apart."""
    low, high = success_interval(60, 100)
    assert low == pytest.approx(0.502, abs=1e-3) and high == pytest.approx(0.691, abs=1e-3)
    assert success_interval(0, 10)[0] == 0.0 < success_interval(0, 10)[1] < 0.35
    assert success_interval(10, 10)[1] == pytest.approx(1.0) and success_interval(0, 0) == (0.0, 1.0)
    records = [_record(i, "held_out_class", {"grounding": True, "perception": i < 3}) for i in range(3)]
    records.append(_record(3, "held_out_class", dict.fromkeys(("grounding", "perception", "planning", "action"), True)))
    assert sum(r.success for r in records) == 1
    assert tally(records)["held_out_class"]["success_interval"] == pytest.approx(success_interval(1, 4), abs=1e-4)


def test_plot_tally_refuses_what_is_not_a_tally(tmp_path):
    with pytest.raises(FgDrakeError, match="no settings"):
        plot_tally({}, tmp_path / "a.png")
    with pytest.raises(FgDrakeError, match="lacks key 'stages'"):
        plot_tally({"x": {"trials": 1, "success": 0}}, tmp_path / "a.png")


def _grasp(x: float, score: float) -> GraspCandidate:
    X = np.eye(4)
    X[:3, :3] = np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]])  # approach straight down
    X[:3, 3] = [x, 0.0, 0.05]
    return GraspCandidate(X, 0.04, score, np.zeros((2, 3)))


def test_top_grasps_ranks_by_score_and_writes_a_grid(tmp_path):
    rng = np.random.default_rng(0)
    cloud = rng.uniform([-0.1, -0.02, 0.0], [0.1, 0.02, 0.05], (3000, 3))
    row = ObjectGrasps("bar", cloud, [_grasp(x, s) for x, s in zip((-0.05, 0.0, 0.05), (0.2, 0.9, 0.5))])
    best, scores = row.ranked(2)
    assert [g.position[0] for g in best] == [0.0, 0.05] and list(scores) == [0.9, 0.5]
    evaluator = ObjectGrasps("bar, evaluator scores", cloud, row.grasps, scores=[0.7, 0.1, 0.3])
    assert evaluator.ranked(1)[0][0].position[0] == -0.05
    path = plot_top_grasps([row, evaluator], tmp_path / "grid.png", k=4)  # fewer grasps than k: empty panels
    image = _not_blank(path)
    assert image.shape[0] > 300 and image.shape[1] > 700  # two rows, four columns


def test_top_grasps_bad_input(tmp_path):
    with pytest.raises(FgDrakeError, match="no objects"):
        plot_top_grasps([], tmp_path / "a.png")
    with pytest.raises(FgDrakeError, match="N x 3"):
        plot_top_grasps([ObjectGrasps("flat", np.zeros((5, 2)), [])], tmp_path / "a.png")
    with pytest.raises(FgDrakeError, match="2 scores for 1 grasps"):
        plot_top_grasps([ObjectGrasps("x", np.zeros((5, 3)), [_grasp(0, 0.5)], [0.1, 0.2])], tmp_path / "a.png")
    with pytest.raises(FgDrakeError, match="in \\[0, 1\\]"):
        plot_top_grasps([ObjectGrasps("x", np.zeros((5, 3)), [_grasp(0, 1.5)])], tmp_path / "a.png")


def test_shard_rows_use_sampler_scores_or_task_labels():
    shard = synthetic_shard("mug", "mug_0", np.random.default_rng(1))
    row = shard_grasps(shard)
    assert len(row.grasps) == len(shard.X_OG)
    np.testing.assert_allclose([g.score for g in row.grasps], shard.sampler_scores, rtol=1e-6)
    cut = shard_grasps(shard, task="cut")  # one grasp is unlabelled for 'cut' in the double
    assert len(cut.grasps) == len(shard.X_OG) - 1 and {g.score for g in cut.grasps} == {0.0, 1.0}
    assert cut.name.endswith(": cut")
    with pytest.raises(FgDrakeError, match="task 'fly'"):
        shard_grasps(shard, task="fly")


def test_plot_dataset_grasps_reads_shards(tmp_path):
    dataset = write_synthetic_dataset(tmp_path / "data", instances_per_class=1)
    path = plot_dataset_grasps(dataset, ["mug_0", "knife_0"], tmp_path / "top.png", k=3, task="pour")
    _not_blank(path)
    with pytest.raises(FgDrakeError, match="no instance 'cup_9'"):
        plot_dataset_grasps(dataset, ["cup_9"], tmp_path / "top.png")


def test_frames_figure_is_drawn(tmp_path):
    from fg_drake.viz.frames_figure import plot_gripper_frames

    path = plot_gripper_frames(tmp_path / "frames.png")
    assert path.stat().st_size > 10_000
