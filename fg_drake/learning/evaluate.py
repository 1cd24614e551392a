"""Evaluation of trained runs and TAG: instance / class / task mAP per setting and fold, tables and plots.

Runs live as ``RUNS/<label>/<setting>/fold<k>/best.pt`` (train.py writes them); TAG needs no run. Every
method is scored on the same pairs of the same split: the compatible object-task pairs of the held-out test
units (or of the validation or training part, when asked), each object encoded once and its grasps scored together.
"""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import torch

from fg_drake.errors import FgDrakeError
from fg_drake.learning.baselines import (
    KnownConcepts,
    build_model,
    part_oracle_prediction,
    sampler_score_prediction,
)
from fg_drake.learning.checkpoint import load_checkpoint
from fg_drake.learning.dataset_format import UNLABELLED, read_index, shard_path
from fg_drake.learning.evaluator import GraspScorer, config_from_dict
from fg_drake.learning.image_features import ImageFeatures, check_image_encoder
from fg_drake.learning.metrics import GROUPINGS, METRICS, ScoredPair, pair_metrics
from fg_drake.learning.samples import (
    Collator,
    GraspSamples,
    InstructionFn,
    ItemSpec,
    KnowledgeSource,
    ShardStore,
    dataset_texts,
    evaluation_specs,
)
from fg_drake.learning.splits import NUM_FOLDS, SETTINGS, Split, items, load_split
from fg_drake.learning.text_features import TextFeatures

CHECKPOINT_NAME = "best.pt"


def run_dir(runs: Path, label: str, setting: str, fold: int) -> Path:
    return Path(runs) / label / setting / f"fold{fold}"


def _to_pair(item: dict[str, Any], scores: np.ndarray) -> ScoredPair:
    return ScoredPair(item["instance_id"], item["class_name"], item["task"], scores, item["labels"])


@torch.no_grad()
def score_pairs(model: GraspScorer | None, samples: GraspSamples, collator: Collator | None,
                batch_size: int = 16) -> list[ScoredPair]:
    """Scores of every evaluation item (all labelled grasps of a pair); ``model`` None scores with TAG."""
    items = [samples[i] for i in range(len(samples))]
    if model is None or collator is None:
        return [_to_pair(item, sampler_score_prediction(item["sampler_scores"])) for item in items]
    was_training = model.training
    device = next(model.parameters()).device
    model.eval()
    pairs = []
    start = 0
    while start < len(items):  # batch consecutive pairs with the same number of grasps
        end = start + 1
        while end < len(items) and end - start < batch_size and len(items[end]["X_OG"]) == len(items[start]["X_OG"]):
            end += 1
        chunk = items[start:end]
        X_OG = torch.from_numpy(np.stack([item["X_OG"] for item in chunk])).to(device)
        stability = torch.from_numpy(np.stack([item["sampler_scores"] for item in chunk]).astype(np.float32))
        encoding = model.encode_object(collator.objects(chunk).to(device))
        scores = torch.sigmoid(model.score_grasps(encoding, X_OG, stability.to(device))).cpu()
        pairs += [_to_pair(item, s.numpy()) for item, s in zip(chunk, scores)]
        start = end
    model.train(was_training)
    return pairs


def model_from_checkpoint(path: Path, device: str = "cpu") -> tuple[GraspScorer, dict[str, Any]]:
    """Rebuild a trained model from its checkpoint alone (config and vocabulary travel in ``meta``)."""
    payload = load_checkpoint(path)
    meta = payload["meta"]
    try:
        config = config_from_dict(meta["evaluator_config"])
        model = build_model(meta["method"], config, KnownConcepts.from_dict(meta["known"]))
        missing, unexpected = model.load_state_dict(payload["model"], strict=False)
    except (KeyError, RuntimeError) as error:
        first_line = str(error).strip().splitlines()[0]
        raise FgDrakeError(f"checkpoint {path} does not match its recorded method/config: {first_line}") from error
    if missing or unexpected:
        raise FgDrakeError(f"checkpoint {path} does not fit the {meta['method']} model of this fg_drake "
                           f"({len(missing)} missing, {len(unexpected)} unexpected weights, e.g. "
                           f"{(missing or unexpected)[0]}); retrain it")
    return model.to(device).eval(), meta


def score_with_checkpoint(path: Path, store: ShardStore, specs: list[ItemSpec], features: TextFeatures,
                          knowledge: KnowledgeSource, instruction: InstructionFn, seed: int = 0,
                          device: str = "cpu", images: ImageFeatures | None = None) -> list[ScoredPair]:
    """Scores of the ``specs`` items by a trained checkpoint, with the texts and points its training used
    (and, for a checkpoint that reads precomputed image tokens, ``images`` of the same CLIP)."""
    model, meta = model_from_checkpoint(path, device)
    check_image_encoder(path, meta, model.config, images)
    train_config = meta["train_config"]
    texts = dataset_texts(store, knowledge, instruction, features, model.config,
                          train_config["paragraphs_per_name"], train_config["instructions_per_pair"],
                          train_config["seed"])
    samples = GraspSamples(store, texts, model.config.num_points, specs, None, seed, colours=model.config.point_colour)
    known = KnownConcepts.from_dict(meta["known"])
    return score_pairs(model, samples, Collator(features, known, model.config, images))


ORACLE_LABEL = "oracle_parts"  # the part-knowledge ceiling's row (baselines.part_oracle_prediction)


def part_oracle_pairs(store: ShardStore, specs: list[ItemSpec]) -> list[ScoredPair]:
    """The ceiling of part knowledge on the ``specs`` pairs: needs part labels, and positive labels to rank
    against (on part labels it would be perfect by construction)."""
    if store.labels != "positive":
        raise FgDrakeError(f"the {ORACLE_LABEL} row ranks by part labels, so it is measured against the positive "
                           f"labels only, not '{store.labels}'")
    pairs = []
    for spec in specs:
        shard = store[spec.instance]
        if shard.part_labels is None:
            raise FgDrakeError(f"shard {shard_path(store.index.root, store.index.instances[spec.instance])} has no "
                               f"part_labels (built before 2026-12-22): rebuild it for the {ORACLE_LABEL} row")
        labelled = shard.labels[:, spec.task] != UNLABELLED
        scores = part_oracle_prediction(shard.part_labels[labelled, spec.task], shard.sampler_scores[labelled])
        pairs.append(ScoredPair(shard.instance_id, shard.class_name, shard.tasks[spec.task], scores,
                                shard.labels[labelled, spec.task].astype(float)))
    return pairs


def evaluate_split(split: Split, store: ShardStore, runs: dict[str, Path], features: TextFeatures,
                   knowledge: KnowledgeSource, instruction: InstructionFn, seed: int = 0, device: str = "cpu",
                   part: str = "test", oracle: bool = False, images: ImageFeatures | None = None
                   ) -> dict[str, list[ScoredPair]]:
    """Scored pairs of one part of a split (the test part; "val" is what picked the epochs, "train" shows how well
    a run fits its own data) per method label, TAG always included, the part-knowledge ceiling with ``oracle``."""
    specs = evaluation_specs(store, items(split, store.index, part))
    if not specs:
        raise FgDrakeError(f"{split.setting} fold {split.fold}: the {part} part has no compatible labelled pairs")
    results = {"tag": score_pairs(None, GraspSamples(store, None, 1, specs, None, seed), None)}
    if oracle:
        results[ORACLE_LABEL] = part_oracle_pairs(store, specs)
    for label, path in runs.items():
        results[label] = score_with_checkpoint(path, store, specs, features, knowledge, instruction, seed, device,
                                               images)
    return results


def discover_runs(runs: Path, setting: str, fold: int, labels: list[str] | None = None) -> dict[str, Path]:
    """Method label -> checkpoint of that setting and fold, for every run folder that has one."""
    found = {}
    for folder in sorted(Path(runs).iterdir()) if Path(runs).is_dir() else []:
        if labels is not None and folder.name not in labels:
            continue
        path = run_dir(runs, folder.name, setting, fold) / CHECKPOINT_NAME
        if path.is_file():
            found[folder.name] = path
    return found


def summarise(per_fold: dict[str, dict[str, dict[int, dict[str, float]]]]) -> dict[str, Any]:
    """mean and std over folds: label -> setting -> metric (a grouping's mAP, top1) -> {mean, std, folds}."""
    summary: dict[str, Any] = {}
    for label, settings in per_fold.items():
        for setting, folds in settings.items():
            for metric in METRICS:
                values = [folds[f][metric] for f in sorted(folds)]
                summary.setdefault(label, {}).setdefault(setting, {})[metric] = {
                    "mean": float(np.nanmean(values)) if values else float("nan"),
                    "std": float(np.nanstd(values)) if values else float("nan"),
                    "folds": len(values),
                }
    return summary


def evaluate_all(dataset: Path, runs: Path, out: Path, features: TextFeatures, knowledge: KnowledgeSource,
                 instruction: InstructionFn, settings: tuple[str, ...] = SETTINGS,
                 folds: tuple[int, ...] = tuple(range(NUM_FOLDS)), labels: list[str] | None = None,
                 device: str = "cpu", part: str = "test", grasp_labels: str = "positive",
                 grasp_set: str = "all", oracle: bool = False, images: ImageFeatures | None = None) -> dict[str, Any]:
    """Evaluate every run (and TAG, and with ``oracle`` the part-knowledge ceiling) per setting and fold on one
    part of each split (the test part unless told), against the ``grasp_labels`` kind of label, on the
    ``grasp_set`` grasps (all, or the stable ones: TaskGrasp's protocol); write
    results.json, map.png, pr_<setting>.png. ``images``: the CLIP image tokens of runs that read them."""
    index = read_index(dataset)
    store = ShardStore(index, grasp_labels, grasp_set)
    per_fold: dict[str, dict[str, dict[int, dict[str, float]]]] = defaultdict(lambda: defaultdict(dict))
    pooled: dict[str, dict[str, list[ScoredPair]]] = defaultdict(lambda: defaultdict(list))
    for setting in settings:
        for fold in folds:
            split = load_split(index, setting, fold)
            runs_here = discover_runs(runs, setting, fold, labels)
            for label, pairs in evaluate_split(split, store, runs_here, features, knowledge, instruction,
                                               device=device, part=part, oracle=oracle, images=images).items():
                per_fold[label][setting][fold] = pair_metrics(pairs)
                pooled[setting][label] += pairs
    summary = summarise(per_fold)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    per_fold_plain = {k: {s: dict(v) for s, v in d.items()} for k, d in per_fold.items()}
    result = {"part": part, "labels": grasp_labels, "grasps": grasp_set, "summary": summary, "per_fold": per_fold_plain}
    (out / "results.json").write_text(json.dumps(result, indent=1))
    print_table(summary, settings, part)
    plot_map(summary, settings, out / "map.png", part)
    for setting in settings:
        plot_precision_recall(pooled[setting], setting, out / f"pr_{setting}.png", part)
    return result


def print_table(summary: dict[str, Any], settings: tuple[str, ...], part: str = "test") -> None:
    """Methods x settings, each cell instance / class / task mAP and the top-1 rate, mean ± std over folds (%)."""
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"{part} part: mAP (%) instance / class / task, and top-1 (%), mean ± std over folds "
                        "(one fold: no ±)")
    table.add_column("method")
    for setting in settings:
        table.add_column(f"held-out {setting}")
    for label in sorted(summary):
        cells = []
        for setting in settings:
            entry = summary[label].get(setting)
            if entry is None:
                cells.append("-")
                continue
            cells.append(" / ".join(percent(entry[g]) for g in GROUPINGS) + f"\ntop-1 {percent(entry['top1'])}")
        table.add_row(label, *cells)
    Console().print(table)


def percent(stat: dict[str, float]) -> str:
    """A summary statistic in %: mean ± std over folds; one fold has no spread, and ±0.0 would claim one."""
    text = f"{100 * stat['mean']:.1f}"
    return text + (f"±{100 * stat['std']:.1f}" if stat["folds"] > 1 else "")


def plot_map(summary: dict[str, Any], settings: tuple[str, ...], path: Path, part: str = "test") -> None:
    """Grouped bars: one panel per setting, bars per method and grouping, error bars = std over folds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = sorted(summary)
    fig, axes = plt.subplots(1, len(settings), figsize=(5 * len(settings), 4), squeeze=False)
    width = 0.8 / len(GROUPINGS)
    for ax, setting in zip(axes[0], settings):
        x = np.arange(len(labels))
        for k, grouping in enumerate(GROUPINGS):
            means = [100 * summary[m].get(setting, {}).get(grouping, {}).get("mean", np.nan) for m in labels]
            stds = [100 * summary[m].get(setting, {}).get(grouping, {}).get("std", np.nan) for m in labels]
            ax.bar(x + k * width, means, width, yerr=stds, label=f"{grouping} mAP")
        ax.set_xticks(x + width, labels, rotation=30, ha="right")
        ax.set_ylim(0, 100)
        ax.set_title(f"held-out {setting}, {part} part")
    axes[0][0].set_ylabel("mAP (%)")
    axes[0][0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_precision_recall(pairs_by_label: dict[str, list[ScoredPair]], setting: str, path: Path,
                          part: str = "test") -> None:
    """Precision-recall curve per method over all test pairs of the setting (folds pooled)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from sklearn.metrics import precision_recall_curve

    fig, ax = plt.subplots(figsize=(5, 4))
    for label in sorted(pairs_by_label):
        pairs = pairs_by_label[label]
        labels = np.concatenate([p.labels for p in pairs]).astype(int)
        if not labels.any():
            continue
        precision, recall, _ = precision_recall_curve(labels, np.concatenate([p.scores for p in pairs]))
        ax.plot(recall, precision, label=label)
    ax.set_xlabel("recall")
    ax.set_ylabel("precision")
    ax.set_title(f"held-out {setting}, {part} part")
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
