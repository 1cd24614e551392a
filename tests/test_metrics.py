"""AP equals scikit-learn's, pooling per instance / class / task, and skipping groups without positives."""

import numpy as np
import pytest
from sklearn.metrics import average_precision_score

from fg_drake.errors import FgDrakeError
from fg_drake.learning.metrics import (
    ScoredPair,
    average_precision,
    group_ap,
    mean_ap,
    pair_metrics,
    top1_rate,
)


def test_ap_equals_sklearn_on_random_data():
    rng = np.random.default_rng(0)
    for _ in range(50):
        n = int(rng.integers(2, 60))
        labels = rng.integers(0, 2, n)
        labels[0] = 1
        scores = np.round(rng.random(n), 1)  # ties included
        assert average_precision(labels, scores) == pytest.approx(average_precision_score(labels, scores))


def test_no_positive_is_undefined_and_shape_mismatch_refused():
    assert average_precision(np.zeros(5), np.arange(5.0)) is None
    with pytest.raises(FgDrakeError):
        average_precision(np.ones(3), np.ones(4))


def _pairs():
    return [
        ScoredPair("mug_0", "mug", "pour", np.array([0.9, 0.1, 0.5]), np.array([1, 0, 0])),
        ScoredPair("mug_0", "mug", "drink", np.array([0.2, 0.8]), np.array([1, 0])),
        ScoredPair("mug_1", "mug", "pour", np.array([0.3, 0.6]), np.array([0, 1])),
        ScoredPair("knife_0", "knife", "cut", np.array([0.4, 0.7]), np.array([0, 0])),
    ]


def test_pooling_per_group():
    pairs = _pairs()
    per_instance = group_ap(pairs, "instance")
    pooled_mug0 = average_precision_score([1, 0, 0, 1, 0], [0.9, 0.1, 0.5, 0.2, 0.8])
    assert per_instance["mug_0"] == pytest.approx(pooled_mug0)
    assert per_instance["mug_1"] == pytest.approx(1.0)
    assert "knife_0" not in per_instance  # no positive: skipped
    per_class = group_ap(pairs, "class")
    assert per_class["mug"] == pytest.approx(
        average_precision_score([1, 0, 0, 1, 0, 0, 1], [0.9, 0.1, 0.5, 0.2, 0.8, 0.3, 0.6]))
    assert set(per_class) == {"mug"}
    per_task = group_ap(pairs, "task")
    assert set(per_task) == {"pour", "drink"}
    assert per_task["drink"] == pytest.approx(average_precision_score([1, 0], [0.2, 0.8]))


def test_mean_ap():
    result = mean_ap(_pairs())
    assert result["instance"] == pytest.approx(np.mean(list(group_ap(_pairs(), "instance").values())))
    assert set(result) == {"instance", "class", "task"}
    assert np.isnan(mean_ap([_pairs()[3]])["class"])
    with pytest.raises(FgDrakeError):
        group_ap(_pairs(), "shelf")


def test_top1_counts_the_best_scored_grasp_of_each_pair_with_a_positive():
    pairs = _pairs()  # mug_0/pour: best 0.9 positive; mug_0/drink: best 0.8 negative; mug_1: 0.6 positive
    assert top1_rate(pairs) == pytest.approx(2 / 3)  # knife_0 has no positive: not counted
    assert np.isnan(top1_rate([pairs[3]]))
    # a ranking with a high AP can still put a negative first: the two metrics answer different questions
    first_wrong = ScoredPair("cup_0", "cup", "pour", np.array([0.9, 0.8, 0.7, 0.1]), np.array([0, 1, 1, 0]))
    assert average_precision(first_wrong.labels, first_wrong.scores) > 0.5 and top1_rate([first_wrong]) == 0.0
    assert set(pair_metrics(pairs)) == {"instance", "class", "task", "top1"}
