"""The knowledge rejection's affordance score on the shipped knowledge base with MiniLM: it separates the
(class, task) pairs the annotation table calls compatible from the others, and its threshold keeps what it says."""

import numpy as np
import pytest
from learning_doubles import HashingEncoder
from sklearn.metrics import roc_auc_score

from fg_drake.errors import FgDrakeError
from fg_drake.knowledge.affordance import AffordanceScorer, calibrated_check
from fg_drake.knowledge.base import KnowledgeBase
from fg_drake.knowledge.encoders import EncodingCache, MiniLMEncoder
from fg_drake.objects.annotations import load_annotations
from fg_drake.vocabulary import TASKS


@pytest.fixture(scope="module")
def minilm_scorer():
    return AffordanceScorer(KnowledgeBase(), MiniLMEncoder())


def test_a_class_ranks_what_it_is_for_above_what_it_is_not(minilm_scorer):
    score = minilm_scorer.score
    assert score("hammer", "pound") > 1.0 > score("hammer", "pour")
    assert score("mug", "pour") > 1.0 > score("mug", "cut")
    assert score("knife", "cut") > 1.0 > score("knife", "sift")
    assert abs(np.mean([score("mug", task) for task in TASKS])) < 1e-6  # a z-score over the vocabulary


def test_it_separates_the_annotation_tables_compatible_pairs(minilm_scorer):
    """Every (class, task) pair of the table, compatible or not: the knowledge alone ranks them with an AUC of
    0.89 (0.86 on the 15 held-out test classes of class fold 0; the evaluator's best score, 0.74 there in trials)."""
    table = load_annotations()
    pairs = [(c, t) for c in sorted(table.rules) for t in TASKS]
    compatible = [table.task_rule(c, t) is not None for c, t in pairs]
    scores = [minilm_scorer.score(c, t) for c, t in pairs]
    assert roc_auc_score(compatible, scores) > 0.85


def test_the_calibrated_threshold_keeps_its_share_of_the_compatible_pairs(minilm_scorer):
    pairs = [("mug", "pour"), ("mug", "handover"), ("hammer", "pound"), ("knife", "cut"), ("ladle", "scoop"),
             ("spatula", "flip"), ("whisk", "mix"), ("sponge", "scrub"), ("bottle", "pour"), ("funnel", "pour")]
    scores = sorted(minilm_scorer.score(c, t) for c, t in pairs)
    assert calibrated_check(minilm_scorer, pairs, 1.0).threshold == pytest.approx(scores[0])
    check = calibrated_check(minilm_scorer, pairs, 0.8)
    assert sum(s >= check.threshold for s in scores) >= 8 > sum(s >= check.threshold + 1e-6 for s in scores[:3])
    assert check.generic == frozenset()  # no task of these pairs holds for half their classes
    for keep in (0.0, 1.5):
        with pytest.raises(FgDrakeError, match="must be in"):
            calibrated_check(minilm_scorer, pairs, keep)
    with pytest.raises(FgDrakeError, match="needs compatible"):
        calibrated_check(minilm_scorer, [], 0.9)


def test_cached_encodings_give_the_same_scores(tmp_path):
    """The trials share the text cache with the evaluator's features: scores do not depend on it."""
    cache = EncodingCache(tmp_path / "text")
    first = AffordanceScorer(KnowledgeBase(), HashingEncoder(), cache).score("ladle", "scoop")
    assert cache.size_bytes() > 0
    assert AffordanceScorer(KnowledgeBase(), HashingEncoder(), cache).score("ladle", "scoop") == pytest.approx(first)
    assert AffordanceScorer(KnowledgeBase(), HashingEncoder()).score("ladle", "scoop") == pytest.approx(first)


def test_a_task_most_training_classes_afford_always_passes(minilm_scorer):
    """Handover holds for every class, but a grater's answers say nothing of handing it over: a task the training
    pairs hold for half their classes or more is generic, and the check never rejects it."""
    classes = ["mug", "hammer", "knife", "ladle", "grater", "sponge"]
    pairs = [(c, "handover") for c in classes] + [("mug", "pour"), ("hammer", "pound"), ("knife", "cut"),
                                                   ("ladle", "pour"), ("ladle", "scoop")]
    check = calibrated_check(minilm_scorer, pairs, 0.9)
    assert check.generic == frozenset({"handover"})  # pour holds for 2 of the 6 classes
    assert check.rejects("sponge", "pour", check.threshold - 0.1) and not check.rejects("sponge", "pour", check.threshold)
    assert not check.rejects("grater", "handover", -10.0)


def test_a_pair_trained_on_as_compatible_always_passes(minilm_scorer):
    """The threshold rejects the lowest-scoring tenth of the training pairs by construction; the checkpoint has
    seen those pairs' positive grasps, so they pass, and an unseen pair with the same score does not."""
    pairs = [("mug", "pour"), ("hammer", "pound"), ("knife", "cut"), ("ladle", "scoop"), ("spatula", "flip"),
             ("whisk", "mix"), ("sponge", "scrub"), ("bottle", "pour"), ("funnel", "pour"), ("frying pan", "hang")]
    check = calibrated_check(minilm_scorer, pairs, 0.8)
    lowest = min(pairs, key=lambda pair: minilm_scorer.score(*pair))
    assert minilm_scorer.score(*lowest) < check.threshold
    assert check.always_passes(*lowest) and not check.rejects(*lowest, minilm_scorer.score(*lowest))
    assert check.rejects("hammer", "pour", check.threshold - 0.1) and not check.always_passes("hammer", "pour")
