"""Where the commonsense rejection sits for a checkpoint, read off its own validation pairs.

A trial rejects an instruction when every candidate's task score is below ``tog.reject_threshold``. The
threshold trades compatible pairs wrongly rejected against incompatible ones ("use the hammer to pour")
wrongly accepted, so it is read off the split part the checkpoint chose its epoch on (validation), never off
the test part: per labelled object-task pair, the best score over its grasps, compatible against incompatible.
The chosen threshold is the highest one that still keeps ``keep`` of the compatible pairs.

``fg-drake calibrate`` writes the table beside the checkpoint (``<name>.calibration.json``, with the checkpoint's
SHA-256, so a retrained file is not read with a stale threshold); a TOG scenario with ``reject_threshold: 0``
reads the threshold from there.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from fg_drake.errors import FgDrakeError
from fg_drake.learning.checkpoint import load_checkpoint
from fg_drake.learning.dataset_format import read_index
from fg_drake.learning.evaluate import score_with_checkpoint
from fg_drake.learning.image_features import ImageFeatures
from fg_drake.learning.samples import InstructionFn, KnowledgeSource, ShardStore, evaluation_specs
from fg_drake.learning.splits import items, load_split
from fg_drake.learning.text_features import TextFeatures

TABLE_THRESHOLDS = (0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5)
SUFFIX = ".calibration.json"


@dataclass
class Calibration:
    """What each threshold keeps and rejects, and the one chosen for ``keep``."""

    checkpoint: str
    checkpoint_sha256: str
    setting: str
    fold: int
    part: str
    keep: float
    threshold: float  # the chosen one
    compatible_pairs: int
    incompatible_pairs: int
    rows: list[dict[str, float]]  # threshold, compatible_kept, incompatible_rejected (fractions)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def file_sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def calibration_path(checkpoint: Path) -> Path:
    """Where a checkpoint's calibration lives: beside it, ``<name>.calibration.json``."""
    checkpoint = Path(checkpoint)
    return checkpoint.with_name(checkpoint.stem + SUFFIX)


def write_calibration(calibration: Calibration, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(calibration.to_dict(), indent=1) + "\n")


def calibrated_threshold(checkpoint: Path) -> float:
    """The reject threshold ``fg-drake calibrate`` chose for this very checkpoint file. Every TOG trial asks;
    the checkpoint is hashed again only when it or its calibration changed on disk."""
    path = calibration_path(checkpoint)
    if not path.is_file():
        raise FgDrakeError(f"{checkpoint}: no calibration {path.name} beside it; run `fg-drake calibrate "
                           f"{checkpoint} --dataset DATASET` or set tog.reject_threshold")
    stamps = tuple((f.stat().st_size, f.stat().st_mtime_ns) for f in (Path(checkpoint), path))
    return _checked_threshold(str(checkpoint), str(path), stamps)


@lru_cache(maxsize=8)
def _checked_threshold(checkpoint: str, path_name: str, stamps: tuple) -> float:
    """The calibration's threshold once its SHA-256 matches the checkpoint's (``stamps``: the files' size and
    modification time, the cache key)."""
    path = Path(path_name)
    try:
        record = json.loads(path.read_text())
        threshold, sha = float(record["threshold"]), record["checkpoint_sha256"]
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as error:
        raise FgDrakeError(f"{path}: not a calibration written by fg-drake calibrate ({error})") from error
    if sha != file_sha256(checkpoint):
        raise FgDrakeError(f"{path}: calibrated for another version of {Path(checkpoint).name}; rerun "
                           "`fg-drake calibrate` on it")
    return threshold


def rejection_rates(best: np.ndarray, compatible: np.ndarray, threshold: float) -> dict[str, float]:
    """The fraction of compatible pairs a threshold keeps and of incompatible pairs it rejects."""
    kept = float(np.mean(best[compatible] >= threshold)) if compatible.any() else float("nan")
    rejected = float(np.mean(best[~compatible] < threshold)) if (~compatible).any() else float("nan")
    return {"threshold": float(threshold), "compatible_kept": kept, "incompatible_rejected": rejected}


def _check_keep(keep: float) -> None:
    if not 0.0 < keep <= 1.0:
        raise FgDrakeError(f"keep: the share of compatible pairs to keep must be in (0, 1], got {keep}")


def choose_threshold(best: np.ndarray, compatible: np.ndarray, keep: float) -> float:
    """The highest threshold that keeps at least ``keep`` of the compatible pairs' best scores."""
    _check_keep(keep)
    scores = np.sort(best[compatible])
    if not len(scores):
        raise FgDrakeError("calibration needs at least one compatible labelled pair")
    return float(scores[int(np.floor((1.0 - keep) * len(scores)))])


def calibrate(checkpoint: Path, dataset: Path, features: TextFeatures, knowledge: KnowledgeSource,
              instruction: InstructionFn, keep: float = 0.9, part: str = "val", max_incompatible: int = 1000,
              seed: int = 0, device: str = "cpu", images: ImageFeatures | None = None) -> Calibration:
    """Score the part's labelled pairs (every compatible one, up to ``max_incompatible`` others, drawn with
    ``seed``) with the checkpoint on the split it was trained on, and choose the threshold for ``keep``."""
    _check_keep(keep)  # before minutes of scoring
    meta = load_checkpoint(checkpoint)["meta"]
    index = read_index(dataset)
    store = ShardStore(index)
    split = load_split(index, meta["setting"], int(meta["fold"]))
    specs = evaluation_specs(store, items(split, index, part), compatible_only=False)
    compatible = np.array([bool(store[s.instance].compatible[s.task]) for s in specs], dtype=bool)
    others = np.flatnonzero(~compatible)
    others = np.random.default_rng(seed).permutation(others)[:max_incompatible]
    chosen = np.sort(np.concatenate([np.flatnonzero(compatible), others]))
    specs, compatible = [specs[i] for i in chosen], compatible[chosen]
    pairs = score_with_checkpoint(checkpoint, store, specs, features, knowledge, instruction, seed, device, images)
    best = np.array([float(np.max(p.scores)) for p in pairs])
    threshold = choose_threshold(best, compatible, keep)
    rows = [rejection_rates(best, compatible, t) for t in sorted({*TABLE_THRESHOLDS, threshold})]
    return Calibration(str(checkpoint), file_sha256(checkpoint), meta["setting"], int(meta["fold"]), part, keep,
                       threshold, int(compatible.sum()), int((~compatible).sum()), rows)


def print_calibration(calibration: Calibration) -> None:
    """The threshold table, the chosen row marked."""
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"reject threshold, {calibration.setting} fold {calibration.fold} {calibration.part}: "
                        f"{calibration.compatible_pairs} compatible, {calibration.incompatible_pairs} "
                        "incompatible pairs")
    for column in ("threshold", "compatible kept", "incompatible rejected"):
        table.add_column(column, justify="right")
    for row in calibration.rows:
        mark = " ←" if row["threshold"] == calibration.threshold else ""
        table.add_row(f"{row['threshold']:.3f}{mark}", f"{row['compatible_kept']:.2f}",
                      f"{row['incompatible_rejected']:.2f}")
    Console().print(table)
    print(f"reject_threshold: {calibration.threshold:.3f} (keeps {calibration.keep:.0%} of compatible pairs)")
