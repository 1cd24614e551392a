"""Training on a tiny synthetic dataset in the real on-disk format: the loss falls, resume continues
identically, leaking splits and corrupt shards/checkpoints are refused with errors naming them."""

import json
import shutil
from dataclasses import replace

import numpy as np
import pytest
import torch
from learning_doubles import (
    FixedKnowledge,
    HashingEncoder,
    instruction,
    synthetic_shard,
    tiny_config,
    write_synthetic_dataset,
)
from scipy.spatial.transform import Rotation

from fg_drake.errors import FgDrakeError
from fg_drake.grasping.gripper import control_points
from fg_drake.learning.checkpoint import load_checkpoint
from fg_drake.learning.dataset_format import read_index, read_shard, write_index, write_shard
from fg_drake.learning.evaluate import (
    ORACLE_LABEL,
    evaluate_all,
    evaluate_split,
    model_from_checkpoint,
    part_oracle_pairs,
    percent,
    run_dir,
)
from fg_drake.learning.metrics import pair_metrics
from fg_drake.learning.samples import AugmentConfig, ShardStore, augment, evaluation_specs, mirrored
from fg_drake.learning.splits import Split, check_split, items, load_split, make_splits
from fg_drake.learning.text_features import TextFeatures
from fg_drake.learning.train import (
    LAST_NAME,
    TrainConfig,
    Trainer,
    learning_rate_factor,
    within_pair_rank_loss,
)

TRAIN = TrainConfig(epochs=2, batch_size=8, lr=3e-3, max_samples_per_epoch=48, max_val_pairs=6,
                    paragraphs_per_name=2, instructions_per_pair=2, augment=AugmentConfig(partial_prob=0.5))


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    return write_synthetic_dataset(tmp_path_factory.mktemp("simtaskgrasp"))


@pytest.fixture(scope="module")
def features():
    return TextFeatures(HashingEncoder())


def trainer(dataset, features, out, method="foundationgrasp", setting="instance", train=TRAIN, name="fast"):
    return Trainer(method, method, setting, 0, dataset, run_dir(out, method, setting, 0), tiny_config(name),
                   train, features, FixedKnowledge(), instruction)


def test_dataset_round_trip(dataset):
    index = read_index(dataset)
    assert len(index.instances) == 10 and index.tasks == ("pour", "cut", "handover", "scoop")
    shard = read_shard(dataset, index.instances[0], index.tasks)
    assert shard.labels.dtype == np.int8 and shard.labels[0, 1] == -1
    assert shard.num_views == 2 and len(shard.partial_cloud(0)) + len(shard.partial_cloud(1)) == 300


def test_a_few_steps_reduce_the_loss(dataset, features, tmp_path):
    config = replace(TRAIN, epochs=1, max_samples_per_epoch=None, augment=AugmentConfig(rotate=False))
    run = trainer(dataset, features, tmp_path, train=config)
    objects, X_OG, labels, _ = run.collator([run.train_set[i] for i in range(24)])
    loss_fn = torch.nn.BCEWithLogitsLoss()
    run.model.train()
    torch.manual_seed(0)
    first = None
    for _ in range(25):
        loss = loss_fn(run.model(objects, X_OG), labels)
        first = float(loss.detach()) if first is None else first
        run.optimizer.zero_grad()
        loss.backward()
        run.optimizer.step()
    assert float(loss.detach()) < 0.6 * first


def test_pair_items_train_every_labelled_grasp_and_balance_the_loss(dataset, features, tmp_path):
    config = replace(TRAIN, epochs=1, max_samples_per_epoch=None, item="pair", augment=AugmentConfig(rotate=False))
    run = trainer(dataset, features, tmp_path, train=config)
    items = [run.train_set[i] for i in range(6)]
    objects, X_OG, labels, scores, mask = run.train_collator(items)
    assert mask.sum() == sum(len(item["labels"]) for item in items) and X_OG.shape[:2] == mask.shape
    assert torch.equal(scores[mask], torch.from_numpy(np.concatenate([i["sampler_scores"] for i in items])).float())
    run.model.train()
    torch.manual_seed(0)
    losses = []
    for _ in range(60):
        loss, labelled = run._loss(objects, X_OG, labels, scores, mask)
        losses.append(float(loss.detach()))
        run.optimizer.zero_grad()
        loss.backward()
        run.optimizer.step()
    assert labelled == int(mask.sum()) and losses[-1] < 0.6 * losses[0]
    stats = run.train_epoch(progress=False)
    assert stats["grasps_per_s"] > stats["samples_per_s"]  # several labelled grasps per pair item
    with pytest.raises(FgDrakeError, match="item"):
        replace(TRAIN, item="object")


def test_within_pair_rank_loss_couples_grasps_of_one_pair_only():
    labels = torch.tensor([[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    mask = torch.tensor([[True, True, False], [True, True, False]])  # pair 1's only negative is padding
    logits = torch.tensor([[0.0, 2.0, -50.0], [-9.0, -9.0, 9.0]], requires_grad=True)
    loss = within_pair_rank_loss(logits, labels, mask)
    assert torch.isclose(loss, torch.nn.functional.softplus(torch.tensor(2.0)))  # one couple: pair 0's (0, 1)
    loss.backward()
    assert logits.grad[0, 0] < 0 < logits.grad[0, 1] and not logits.grad[1].any() and logits.grad[0, 2] == 0
    assert within_pair_rank_loss(logits, labels, mask & (labels > 0.5)) == 0.0  # no incompatible grasp left


def test_rank_weight_trains_pair_items_and_is_refused_for_grasp_items(dataset, features, tmp_path):
    config = replace(TRAIN, epochs=1, max_samples_per_epoch=None, item="pair", rank_weight=1.0,
                     augment=AugmentConfig(rotate=False))
    run = trainer(dataset, features, tmp_path, train=config)
    batch = run.train_collator([run.train_set[i] for i in range(6)])
    plain = trainer(dataset, features, tmp_path / "plain", train=replace(config, rank_weight=0.0))
    plain.model.load_state_dict(run.model.state_dict())
    run.model.eval(), plain.model.eval()
    with torch.no_grad():
        ranked, _ = run._loss(*batch)
        balanced, _ = plain._loss(*batch)
    assert ranked > balanced  # the ranking term is on and positive
    with pytest.raises(FgDrakeError, match="rank_weight"):
        replace(TRAIN, rank_weight=1.0)  # grasp items
    with pytest.raises(FgDrakeError, match="rank_weight"):
        replace(config, rank_weight=-0.5)


def test_resume_continues_identically(dataset, features, tmp_path):
    straight = trainer(dataset, features, tmp_path / "a")
    straight.run(progress=False)
    first = trainer(dataset, features, tmp_path / "b", train=replace(TRAIN, epochs=1))
    first.run(progress=False)
    resumed = trainer(dataset, features, tmp_path / "b")
    assert resumed.resume() and resumed.epoch == 1
    resumed.run(progress=False)
    for (name, a), (_, b) in zip(straight.model.state_dict().items(), resumed.model.state_dict().items()):
        torch.testing.assert_close(a, b, msg=f"parameter {name} differs after resume")
    log = (resumed.run_dir / "log.jsonl").read_text().splitlines()
    assert [json.loads(line)["epoch"] for line in log] == [1, 2]
    other = trainer(dataset, features, tmp_path / "b", train=replace(TRAIN, lr=1e-2))
    with pytest.raises(FgDrakeError, match="train_config"):
        other.resume()


def test_checkpoint_rebuilds_the_model_and_evaluation_writes_tables(dataset, features, tmp_path):
    runs = tmp_path / "runs"
    for method in ("foundationgrasp", "sgn", "gcngrasp_ow"):
        trainer(dataset, features, runs, method=method, train=replace(TRAIN, epochs=1)).run(progress=False)
    model, meta = model_from_checkpoint(run_dir(runs, "gcngrasp_ow", "instance", 0) / "best.pt")
    assert meta["method"] == "gcngrasp_ow" and not model.training
    split = load_split(read_index(dataset), "instance", 0)  # what it held out, for the trials' test pools
    assert meta["held_out"] == {"val": list(split.val), "test": list(split.test)} and split.test
    result = evaluate_all(dataset, runs, tmp_path / "eval", features, FixedKnowledge(), instruction,
                          settings=("instance",), folds=(0,))
    summary = result["summary"]
    assert set(summary) == {"tag", "foundationgrasp", "sgn", "gcngrasp_ow"}
    for entry in summary.values():
        assert 0.0 <= entry["instance"]["instance"]["mean"] <= 1.0
        assert 0.0 <= entry["instance"]["top1"]["mean"] <= 1.0  # the robot's metric beside the paper's
    for name in ("results.json", "map.png", "pr_instance.png"):
        assert (tmp_path / "eval" / name).stat().st_size > 0
    val = evaluate_split(split, ShardStore(read_index(dataset)), {"sgn": run_dir(runs, "sgn", "instance", 0) / "best.pt"},
                         features, FixedKnowledge(), instruction, part="val")
    assert {p.instance_id for pairs in val.values() for p in pairs} <= set(split.val)  # what picked the epoch
    assert set(val) == {"tag", "sgn"} and val["sgn"]
    assert percent({"mean": 0.5, "std": 0.0, "folds": 1}) == "50.0"  # one fold: no spread to show
    assert percent({"mean": 0.5, "std": 0.02, "folds": 4}) == "50.0±2.0"


def test_the_part_oracle_puts_the_grasps_on_the_right_parts_first_in_the_samplers_order(dataset, tmp_path):
    index = read_index(dataset)
    split = load_split(index, "instance", 0)
    store = ShardStore(index)
    pairs = evaluate_split(split, store, {}, None, FixedKnowledge(), instruction, oracle=True)
    assert set(pairs) == {"tag", ORACLE_LABEL} and len(pairs["tag"]) == len(pairs[ORACLE_LABEL])
    specs = evaluation_specs(store, items(split, index, "test"))
    for spec, oracle, tag in zip(specs, pairs[ORACLE_LABEL], pairs["tag"]):
        shard = store[spec.instance]
        on_parts = shard.part_labels[shard.labels[:, spec.task] != -1, spec.task] == 1
        assert (oracle.labels == tag.labels).all()
        if on_parts.any() and not on_parts.all():
            assert oracle.scores[on_parts].min() > oracle.scores[~on_parts].max()
        order = np.argsort(-oracle.scores[on_parts])
        assert (np.diff(tag.scores[on_parts][order]) <= 0).all()  # inside a group: the sampler's order
    oracle_map, tag_map = pair_metrics(pairs[ORACLE_LABEL]), pair_metrics(pairs["tag"])
    assert oracle_map["instance"] > tag_map["instance"]
    with pytest.raises(FgDrakeError, match="positive labels"):
        evaluate_split(split, ShardStore(index, "parts"), {}, None, FixedKnowledge(), instruction, oracle=True)
    old = tmp_path / "old"
    write_index(old, index.tasks, [write_shard(old, replace(store[0], part_labels=None))])
    old_index = read_index(old)
    with pytest.raises(FgDrakeError, match="part_labels"):
        part_oracle_pairs(ShardStore(old_index), evaluation_specs(ShardStore(old_index), [(0, 0)]))


def test_learning_rate_schedule():
    factor = learning_rate_factor(TrainConfig())
    assert factor(0) == 1.0
    assert factor(20_000 // 32) == pytest.approx(0.7)
    assert factor(10_000_000) == pytest.approx(0.1)


def test_splits_are_disjoint_and_leaks_refused(dataset):
    index = read_index(dataset)
    splits = make_splits(index, seed=0)
    assert make_splits(index, seed=0) == splits and make_splits(index, seed=1) != splits
    for folds in splits.values():
        assert len(folds) == 4
        tests = [set(f.test) for f in folds]
        assert all(not (a & b) for i, a in enumerate(tests) for b in tests[i + 1:])
    split = load_split(index, "class", 0)
    test_classes = set(split.test)
    train_pairs = items(split, index, "train")
    assert all(index.instances[i].class_name not in test_classes for i, _ in train_pairs)
    leaking = Split("class", 0, split.train + split.test[:1], split.val, split.test)
    with pytest.raises(FgDrakeError, match="leaks"):
        check_split(leaking, index)
    with pytest.raises(FgDrakeError, match="unknown"):
        check_split(Split("task", 0, ("fly",), ("cut",), ("pour",)), index)
    (dataset / "bad").mkdir(exist_ok=True)
    payload = json.loads((dataset / "splits.json").read_text())
    payload["settings"]["instance"][0]["train"].append(payload["settings"]["instance"][0]["test"][0])
    bad = dataset / "bad"
    (bad / "splits.json").write_text(json.dumps(payload))
    (bad / "index.json").write_text((dataset / "index.json").read_text())
    with pytest.raises(FgDrakeError, match="leaks"):
        load_split(read_index(bad), "instance", 0)


def test_corrupt_or_missing_shard_is_named(dataset, tmp_path):
    index = read_index(dataset)
    record = index.instances[0]
    copy = tmp_path / "copy"
    rng = np.random.default_rng(0)
    rec = write_shard(copy, synthetic_shard(record.class_name, record.instance_id, rng))
    (copy / rec.shard).write_bytes(b"not a zip file")
    with pytest.raises(FgDrakeError, match=str(copy / rec.shard)):
        read_shard(copy, rec)
    (copy / rec.shard).unlink()
    with pytest.raises(FgDrakeError, match="missing"):
        read_shard(copy, rec)
    bad = synthetic_shard("mug", "mug_9", rng)
    bad.labels = bad.labels[:, :2]
    with pytest.raises(FgDrakeError, match="task columns"):
        write_shard(copy, bad)


def test_part_labels_replace_the_labels_and_a_shard_without_them_is_named(dataset, features, tmp_path):
    """`--labels parts` trains and scores against part_labels; a shard built before them still reads its
    positive labels, and asking it for part labels is an error naming the file."""
    index = read_index(dataset)
    positive, parts = ShardStore(index)[0], ShardStore(index, "parts")[0]
    assert (parts.labels == positive.part_labels).all() and (parts.labels != positive.labels).any()
    assert (parts.labels[positive.labels == 1] == 1).all()
    on_parts = trainer(dataset, features, tmp_path / "parts", train=replace(TRAIN, labels="parts"))
    assert on_parts.train_set.labels().sum() > trainer(dataset, features, tmp_path).train_set.labels().sum()
    assert on_parts.meta()["train_config"]["labels"] == "parts"
    rng = np.random.default_rng(0)
    old = tmp_path / "old"
    write_index(old, index.tasks, [write_shard(old, replace(synthetic_shard("mug", "mug_0", rng), part_labels=None))])
    assert ShardStore(read_index(old))[0].part_labels is None
    with pytest.raises(FgDrakeError, match=f"{old / 'shards'}.*part_labels"):
        ShardStore(read_index(old), "parts")[0]
    with pytest.raises(FgDrakeError, match="labels 'stable'"):
        ShardStore(index, "stable")
    with pytest.raises(FgDrakeError, match="labels must be one of"):
        replace(TRAIN, labels="stable")
    cut = positive.with_tasks(["cut", "pour"])  # every per-task array follows the columns
    assert cut.tasks == ("cut", "pour") and (cut.part_labels[:, 1] == positive.part_labels[:, 0]).all()
    assert (cut.labels[:, 0] == positive.labels[:, 1]).all() and cut.compatible[1] == positive.compatible[0]
    with pytest.raises(FgDrakeError, match="no task columns"):
        positive.with_tasks(["juggle"])
    losing = synthetic_shard("mug", "mug_1", rng)
    losing.part_labels = np.zeros_like(losing.labels)  # drops the positives
    with pytest.raises(FgDrakeError, match="part_labels"):
        write_shard(tmp_path / "bad", losing)


def test_stable_grasps_only_leaves_the_grasps_whose_close_is_unstable_unlabelled(dataset, features, tmp_path):
    """`--grasps stable` (TaskGrasp's protocol: only stable grasps are labelled) trains and scores on the grasps
    whose close is stable; a shard built before the stable array is named, and so is a stable array that calls a
    positive grasp unstable."""
    index = read_index(dataset)
    shaky = tmp_path / "shaky"
    records = []
    for record in index.instances:  # grasp 2 of every shard: on its parts for some tasks, but its close slips
        shard = read_shard(dataset, record, index.tasks)
        labels, stable = shard.labels.copy(), shard.stable.copy()
        labels[2], stable[2] = 0, False
        records.append(write_shard(shaky, replace(shard, labels=labels, stable=stable)))
    write_index(shaky, index.tasks, records)
    shutil.copy(dataset / "splits.json", shaky / "splits.json")
    shaky_index = read_index(shaky)
    every, stable_only = ShardStore(shaky_index)[0], ShardStore(shaky_index, grasps="stable")[0]
    assert (stable_only.labels[2] == -1).all() and (stable_only.part_labels[2] == -1).all()
    assert (every.part_labels[2] == 1).any()  # it would be a positive of the parts labels
    assert not every.stable[2] and (~every.stable).sum() == 2  # and the double's slipping middle grasp
    assert (stable_only.labels[every.stable] == every.labels[every.stable]).all()
    assert (stable_only.labels[~every.stable] == -1).all()
    split = load_split(shaky_index, "instance", 0)
    tag = {stable: {(pair.instance_id, pair.task): len(pair.labels) for pair in evaluate_split(
        split, ShardStore(shaky_index, grasps="stable" if stable else "all"), {}, None, FixedKnowledge(),
        instruction)["tag"]} for stable in (False, True)}
    assert tag[True] and tag[True] == {pair: count - 2 for pair, count in tag[False].items()}  # both are gone
    result = evaluate_all(shaky, tmp_path / "no_runs", tmp_path / "eval", features, FixedKnowledge(), instruction,
                          settings=("instance",), folds=(0,), grasp_set="stable", oracle=True)
    assert result["grasps"] == "stable"  # on stable grasps the labels are the parts': the part oracle is exact
    assert result["summary"]["oracle_parts"]["instance"]["instance"]["mean"] == pytest.approx(1.0)
    on_stable = trainer(shaky, features, tmp_path / "stable", train=replace(TRAIN, grasps="stable"))
    assert len(on_stable.train_set.labels()) < len(trainer(shaky, features, tmp_path / "all").train_set.labels())
    assert on_stable.meta()["train_config"]["grasps"] == "stable"
    old = tmp_path / "old"
    write_index(old, index.tasks, [write_shard(old, replace(every, stable=None))])
    assert ShardStore(read_index(old))[0].stable is None
    with pytest.raises(FgDrakeError, match=f"{old / 'shards'}.*no stable array"):
        ShardStore(read_index(old), grasps="stable")[0]
    with pytest.raises(FgDrakeError, match="grasps 'shaky'"):
        ShardStore(index, grasps="shaky")
    with pytest.raises(FgDrakeError, match="grasps must be one of"):
        replace(TRAIN, grasps="shaky")
    wrong = replace(every, stable=np.zeros(len(every.labels), dtype=bool))  # positives cannot be unstable
    with pytest.raises(FgDrakeError, match="stable must be bool"):
        write_shard(tmp_path / "bad", wrong)


def test_point_parts_round_trip_follow_the_task_columns_and_bad_or_partial_ones_are_named(dataset, tmp_path):
    index = read_index(dataset)
    shard = ShardStore(index)[0]
    parts = shard.point_parts
    assert parts.names == ("left", "right") and len(parts.fused) == len(shard.fused_cloud)
    cut = shard.with_tasks(["cut", "pour"])
    assert (cut.point_parts.grasp[:, 1] == parts.grasp[:, 0]).all()
    rng = np.random.default_rng(0)
    for broken, what in ((replace(parts, fused=parts.fused[:-1]), "fused_parts"),
                         (replace(parts, partial=parts.partial + 5), "partial_parts"),
                         (replace(parts, grasp=parts.grasp[:, :2]), "grasp_parts")):
        with pytest.raises(FgDrakeError, match=what):
            write_shard(tmp_path / "bad", replace(synthetic_shard("mug", "mug_0", rng), point_parts=broken))
    old = tmp_path / "old"
    record = write_shard(old, replace(synthetic_shard("mug", "mug_0", rng), point_parts=None))
    write_index(old, index.tasks, [record])
    assert read_shard(old, record).point_parts is None  # shards built before them still read
    np.savez_compressed(tmp_path / "half.npz", **{k: v for k, v in np.load(dataset / index.instances[0].shard).items()
                                                  if k != "grasp_parts"})
    (old / record.shard).write_bytes((tmp_path / "half.npz").read_bytes())
    with pytest.raises(FgDrakeError, match=f"{old / record.shard}.*lacks.*grasp_parts"):
        read_shard(old, record)


def test_point_colours_round_trip_train_and_score_and_a_shard_without_them_is_named(dataset, features, tmp_path):
    from fg_drake.learning.scoring import TaskGraspScorer

    index = read_index(dataset)
    shard = read_shard(dataset, index.instances[0])
    assert shard.fused_colours.shape == (len(shard.fused_cloud), 3)
    assert (shard.partial_cloud_colours(1)[:, 0] == np.where(shard.partial_cloud(1)[:, 0] > 0, 40, 200)).all()
    config = tiny_config("fast", point_colour=True)
    run = Trainer("foundationgrasp", "foundationgrasp+rgb", "instance", 0, dataset, tmp_path / "rgb", config,
                  replace(TRAIN, epochs=1), features, FixedKnowledge(), instruction)
    item = run.train_set[0]
    assert item["colours"].shape == (config.num_points, 3) and 0 <= item["colours"].min() <= item["colours"].max() <= 1
    unaugmented = run.val_set[0]  # each point keeps its own colour through the resampling
    assert ((unaugmented["colours"][:, 2] > 0.7) == (unaugmented["points"][:, 0] > 0)).all()
    scorer = TaskGraspScorer(run.run(progress=False).best, features, FixedKnowledge())
    args = (shard.fused_cloud, shard.rgb[0], shard.X_OG, shard.class_name, "pour", "pour with the mug")
    scores = scorer.score(*args, colours=shard.fused_colours)
    assert not np.allclose(scores, scorer.score(*args, colours=255 - shard.fused_colours))
    with pytest.raises(FgDrakeError, match="object cloud given to the scorer has no point colours"):
        scorer.score(*args)
    old = tmp_path / "old"
    shutil.copytree(dataset, old)
    for record in index.instances:
        write_shard(old, replace(read_shard(dataset, record), fused_colours=None, partial_colours=None))
    assert read_shard(old, index.instances[0]).fused_colours is None  # shards built before them still read
    with pytest.raises(FgDrakeError, match="fused_colours and partial_colours"):
        write_shard(tmp_path / "bad", replace(shard, partial_colours=None))
    with pytest.raises(FgDrakeError, match=f"{old / 'shards'}.*no point colours"):
        Trainer("foundationgrasp", "foundationgrasp+rgb", "instance", 0, old, tmp_path / "old_rgb", config,
                replace(TRAIN, epochs=1), features, FixedKnowledge(), instruction)


def test_colour_shuffle_changes_which_colours_not_where_they_change_nor_the_geometry():
    rng = np.random.default_rng(0)
    xyz = rng.normal(0, 0.05, (200, 3))
    colours = np.where(xyz[:, :1] > 0, [[0.8, 0.3, 0.1]], [[0.1, 0.2, 0.6]])
    points, X_OG = np.concatenate([xyz, colours], axis=1).astype(np.float32), np.tile(np.eye(4), (3, 1, 1))
    plain, X_plain = augment(points, X_OG, AugmentConfig(max_dropout=0.0), np.random.default_rng(1))
    seen = set()
    for seed in range(1, 9):
        shuffled, X_shuffled = augment(points, X_OG, AugmentConfig(max_dropout=0.0, colour_shuffle=True),
                                       np.random.default_rng(seed))
        if seed == 1:  # the geometry is drawn first and does not change
            np.testing.assert_array_equal(shuffled[:, :3], plain[:, :3])
            np.testing.assert_array_equal(X_shuffled, X_plain)
        halves = [np.unique(shuffled[side, 3:].round(5), axis=0) for side in (xyz[:, 0] > 0, xyz[:, 0] <= 0)]
        assert len(halves[0]) == len(halves[1]) == 1 and not np.allclose(halves[0], halves[1])
        seen.add(int(np.argmax(halves[0][0])))  # the channel the warm half is brightest in
    assert len(seen) > 1 and (plain[:, 3:] == points[:, 3:]).all()


def test_a_mirrored_grasp_is_a_rotation_whose_gripper_is_the_reflected_gripper():
    rng = np.random.default_rng(3)
    points = np.concatenate([rng.normal(0, 0.05, (50, 3)), rng.uniform(0, 1, (50, 3))], axis=1)
    X_OG = np.tile(np.eye(4), (4, 1, 1))
    X_OG[:, :3, :3] = Rotation.random(4, random_state=rng).as_matrix()
    X_OG[:, :3, 3] = rng.normal(0, 0.05, (4, 3))
    centre = np.array([0.01, -0.02, 0.03])
    flipped, X = mirrored(points, X_OG, centre)
    np.testing.assert_allclose(np.linalg.det(X[:, :3, :3]), 1.0)
    reflect = np.array([-1.0, 1.0, 1.0])
    for before, after in zip(X_OG, X):  # the same six control points, the two fingers' swapped
        gripper = (control_points() @ before[:3, :3].T + before[:3, 3] - centre) * reflect + centre
        seen = control_points() @ after[:3, :3].T + after[:3, 3]
        np.testing.assert_allclose(np.sort(seen, axis=0), np.sort(gripper, axis=0), atol=1e-12)
    np.testing.assert_allclose(flipped[:, 0], 2 * centre[0] - points[:, 0])
    np.testing.assert_allclose(flipped[:, 1:], points[:, 1:], atol=1e-12)
    back, X_back = mirrored(flipped, X, centre)
    np.testing.assert_allclose(back, points, atol=1e-12)
    np.testing.assert_allclose(X_back, X_OG, atol=1e-12)
    # drawn last: a recipe without it keeps its draws, and with it every item is the reflection of those
    kept, X_kept = augment(points.astype(np.float32), X_OG, AugmentConfig(max_dropout=0.0), np.random.default_rng(5))
    always, X_always = augment(points.astype(np.float32), X_OG, AugmentConfig(max_dropout=0.0, mirror=1.0),
                               np.random.default_rng(5))
    assert not np.allclose(always[:, 0], kept[:, 0])
    np.testing.assert_allclose(always[:, 1:], kept[:, 1:], atol=1e-6)
    np.testing.assert_allclose(X_always[:, :3, 2] * reflect, X_kept[:, :3, 2], atol=1e-9)  # approach reflected


def test_colour_shuffle_without_point_colours_is_refused(dataset, tmp_path, capsys):
    from fg_drake.cli import main

    code = main(["train", "--setting", "class", "--fold", "0", "--colour-shuffle", "--dataset", str(dataset),
                 "--out", str(tmp_path)])
    assert code == 2 and "--colour-shuffle" in capsys.readouterr().err and not any(tmp_path.iterdir())


def test_a_mirror_chance_outside_0_to_1_is_refused(dataset, tmp_path, capsys):
    from fg_drake.cli import main

    code = main(["train", "--setting", "class", "--fold", "0", "--mirror", "1.5", "--dataset", str(dataset),
                 "--out", str(tmp_path)])
    assert code == 2 and "--mirror 1.5" in capsys.readouterr().err and not any(tmp_path.iterdir())


def test_corrupt_or_missing_checkpoint_is_named(dataset, features, tmp_path):
    run = trainer(dataset, features, tmp_path, train=replace(TRAIN, epochs=1))
    run.run(progress=False)
    path = run.run_dir / LAST_NAME
    assert load_checkpoint(path)["meta"]["epoch"] == 1
    path.write_bytes(path.read_bytes()[:100])
    with pytest.raises(FgDrakeError, match=str(path)):
        load_checkpoint(path)
    with pytest.raises(FgDrakeError, match="missing"):
        load_checkpoint(tmp_path / "none.pt")


def test_robot_time_scorer_scores_candidates(dataset, features, tmp_path):
    from fg_drake.learning.scoring import TaskGraspScorer

    run = trainer(dataset, features, tmp_path, train=replace(TRAIN, epochs=1))
    result = run.run(progress=False)
    scorer = TaskGraspScorer(result.best, features, FixedKnowledge())
    shard = read_shard(dataset, read_index(dataset).instances[0])
    args = (shard.fused_cloud, shard.rgb[0], shard.X_OG, shard.class_name, "pour", "pour with the mug")
    scores = scorer.score(*args)
    assert scores.shape == (len(shard.X_OG),) and ((scores >= 0) & (scores <= 1)).all()
    np.testing.assert_allclose(scorer.score(*args), scores)
    with pytest.raises(FgDrakeError, match="cloud"):
        scorer.score(np.zeros((0, 3)), *args[1:])
