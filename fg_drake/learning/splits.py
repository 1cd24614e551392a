"""Held-out instance / class / task splits (4 folds, 65/10/25 train/val/test of the held-out unit).

The unit of a setting (an instance id, a class name or a task name) is shuffled once with the seed and cut
into four disjoint test chunks of floor(25%) each, as TaskGrasp does (47 instances, 18 classes, 14 tasks);
of the rest, 10% go to validation. A split whose test units reach training (or validation) is refused, both
when it is made and when a saved one is loaded, because a leaking split silently inflates every mAP.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fg_drake.errors import FgDrakeError
from fg_drake.learning.dataset_format import SPLITS_FILE, DatasetIndex

SETTINGS: tuple[str, ...] = ("instance", "class", "task")
NUM_FOLDS = 4
TEST_FRACTION, VAL_FRACTION = 0.25, 0.10
PARTS: tuple[str, ...] = ("train", "val", "test")


@dataclass(frozen=True)
class Split:
    """One fold of one setting: the held-out units of each part."""

    setting: str
    fold: int
    train: tuple[str, ...]
    val: tuple[str, ...]
    test: tuple[str, ...]

    def part(self, name: str) -> tuple[str, ...]:
        if name not in PARTS:
            raise FgDrakeError(f"split part must be one of {PARTS}, got '{name}'")
        return getattr(self, name)


def units(index: DatasetIndex, setting: str) -> tuple[str, ...]:
    """The held-out unit names of a setting in this dataset."""
    if setting == "instance":
        return tuple(record.instance_id for record in index.instances)
    if setting == "class":
        return index.classes
    if setting == "task":
        return index.tasks
    raise FgDrakeError(f"setting must be one of {SETTINGS}, got '{setting}'")


def make_splits(index: DatasetIndex, seed: int = 0) -> dict[str, list[Split]]:
    """All folds of all settings for a dataset, deterministic in ``seed``."""
    result: dict[str, list[Split]] = {}
    for offset, setting in enumerate(SETTINGS):
        names = units(index, setting)
        n = len(names)
        n_test = max(1, math.floor(TEST_FRACTION * n))
        n_val = max(1, round(VAL_FRACTION * n))
        if n - n_test - n_val < 1 or NUM_FOLDS * n_test > n:
            raise FgDrakeError(f"setting '{setting}': {n} units are too few for {NUM_FOLDS} folds")
        order = [names[i] for i in np.random.default_rng([seed, offset]).permutation(n)]
        folds = []
        for fold in range(NUM_FOLDS):
            test = order[fold * n_test : (fold + 1) * n_test]
            rest = [name for name in order if name not in test]
            val = [rest[i] for i in np.random.default_rng([seed, offset, fold]).permutation(len(rest))[:n_val]]
            train = [name for name in rest if name not in val]
            folds.append(Split(setting, fold, tuple(sorted(train)), tuple(sorted(val)), tuple(sorted(test))))
        result[setting] = folds
    for folds in result.values():
        for split in folds:
            check_split(split, index)
    return result


def check_split(split: Split, index: DatasetIndex) -> None:
    """Refuse a split that leaks held-out units into training/validation or names unknown units."""
    known = set(units(index, split.setting))
    for name in PARTS:
        unknown = sorted(set(split.part(name)) - known)
        if unknown:
            raise FgDrakeError(f"{split.setting} split fold {split.fold}: {name} names unknown units {unknown}")
    for a, b in (("test", "train"), ("test", "val"), ("val", "train")):
        leaked = sorted(set(split.part(a)) & set(split.part(b)))
        if leaked:
            raise FgDrakeError(
                f"{split.setting} split fold {split.fold} leaks: {a} units {leaked} are also in {b}"
            )
    if not split.train or not split.test:
        raise FgDrakeError(f"{split.setting} split fold {split.fold}: train and test must both be non-empty")


def items(split: Split, index: DatasetIndex, part: str) -> list[tuple[int, int]]:
    """(instance position in the index, task column) pairs that belong to one part of the split.

    Pairs whose instance or task is in another part are dropped; in the instance and class settings every
    task of a held-out object is held out with it, in the task setting every object of a held-out task.
    """
    wanted = set(split.part(part))
    pairs = []
    for i, record in enumerate(index.instances):
        for j, task in enumerate(index.tasks):
            unit = {"instance": record.instance_id, "class": record.class_name, "task": task}[split.setting]
            if unit in wanted:
                pairs.append((i, j))
    return pairs


def save_splits(root: Path, splits: dict[str, list[Split]], seed: int) -> Path:
    """Write the splits next to the dataset index (``splits.json``)."""
    payload = {
        "seed": seed,
        "settings": {
            setting: [{"fold": s.fold, "train": s.train, "val": s.val, "test": s.test} for s in folds]
            for setting, folds in splits.items()
        },
    }
    path = Path(root) / SPLITS_FILE
    path.write_text(json.dumps(payload, indent=1))
    return path


def load_split(index: DatasetIndex, setting: str, fold: int) -> Split:
    """Read one fold from the dataset's ``splits.json`` and check it for leaks."""
    path = index.root / SPLITS_FILE
    if not path.is_file():
        raise FgDrakeError(f"splits file {path} is missing; write it with fg_drake.learning.splits.save_splits")
    try:
        payload = json.loads(path.read_text())
        entry = payload["settings"][setting][fold]
        split = Split(setting, fold, tuple(entry["train"]), tuple(entry["val"]), tuple(entry["test"]))
    except json.JSONDecodeError as error:
        raise FgDrakeError(f"splits file {path} is not valid JSON: {error}") from error
    except (KeyError, IndexError, TypeError) as error:
        raise FgDrakeError(f"splits file {path} has no setting '{setting}' fold {fold} ({error})") from error
    check_split(split, index)
    return split
