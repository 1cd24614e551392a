"""Average precision pooled per instance, class and task, as TaskGrasp / GraspGPT / FoundationGrasp report it.

AP is scikit-learn's ``average_precision_score``. Scores of all compatible object-task pairs of a group
(an instance, a class or a task) are pooled into one ranking; a group without a positive is skipped
(its AP is undefined), and the group mAP is the mean over the remaining groups.

Top-1 is what a robot executes: the share of compatible pairs with a positive grasp whose best-scored grasp
is positive. It can disagree with mAP (a model can order positives above most negatives yet put a negative
first), and it is the offline counterpart of the trials' perception stage.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np
from sklearn.metrics import average_precision_score

from fg_drake.errors import FgDrakeError

GROUPINGS: tuple[str, ...] = ("instance", "class", "task")
METRICS: tuple[str, ...] = (*GROUPINGS, "top1")  # what pair_metrics returns: each grouping's mAP, top-1


@dataclass(frozen=True)
class ScoredPair:
    """The evaluator's scores for the grasps of one object-task pair and their labels (0/1)."""

    instance_id: str
    class_name: str
    task: str
    scores: np.ndarray
    labels: np.ndarray


def average_precision(labels: np.ndarray, scores: np.ndarray) -> float | None:
    """AP of one ranking; None when there is no positive (undefined, so the group is skipped)."""
    labels = np.asarray(labels).astype(int)
    if labels.shape != np.shape(scores):
        raise FgDrakeError(f"labels {labels.shape} and scores {np.shape(scores)} differ in shape")
    if not (labels == 1).any():
        return None
    return float(average_precision_score(labels, np.asarray(scores, dtype=float)))


def _key(pair: ScoredPair, grouping: str) -> str:
    return {"instance": pair.instance_id, "class": pair.class_name, "task": pair.task}[grouping]


def group_ap(pairs: list[ScoredPair], grouping: str) -> dict[str, float]:
    """AP per group (instance id, class name or task), pooling every pair of the group; no-positive groups omitted."""
    if grouping not in GROUPINGS:
        raise FgDrakeError(f"grouping must be one of {GROUPINGS}, got '{grouping}'")
    scores: dict[str, list[np.ndarray]] = defaultdict(list)
    labels: dict[str, list[np.ndarray]] = defaultdict(list)
    for pair in pairs:
        scores[_key(pair, grouping)].append(np.asarray(pair.scores, dtype=float).ravel())
        labels[_key(pair, grouping)].append(np.asarray(pair.labels).ravel())
    result = {}
    for key in sorted(scores):
        ap = average_precision(np.concatenate(labels[key]), np.concatenate(scores[key]))
        if ap is not None:
            result[key] = ap
    return result


def mean_ap(pairs: list[ScoredPair]) -> dict[str, float]:
    """Instance, class and task mAP (NaN for a grouping where no group has a positive)."""
    result = {}
    for grouping in GROUPINGS:
        values = list(group_ap(pairs, grouping).values())
        result[grouping] = float(np.mean(values)) if values else float("nan")
    return result


def top1_rate(pairs: list[ScoredPair]) -> float:
    """Share of the pairs holding a positive whose highest-scored grasp is positive (NaN when none does)."""
    hits = [np.asarray(p.labels).ravel()[np.argmax(np.asarray(p.scores, dtype=float).ravel())] == 1
            for p in pairs if (np.asarray(p.labels) == 1).any()]
    return float(np.mean(hits)) if hits else float("nan")


def pair_metrics(pairs: list[ScoredPair]) -> dict[str, float]:
    """Instance, class and task mAP and the top-1 rate, keyed as ``METRICS``."""
    return {**mean_ap(pairs), "top1": top1_rate(pairs)}
