"""Commonsense rejection from the knowledge alone: is a class used for a task at all?

The paper rejects an instruction ("use the hammer to pour") when every grasp's task score is below a threshold.
The evaluator's scores on tasks it never trained on sit lower than on the validation tasks that set the
threshold, so that rule rejected 27 of 98 compatible test-task trials (docs/results.md). The knowledge base
already says what a class does (its O2T answers: function and usage) and which objects do a task (the task's
T2O answers). Their **affordance score** is the mean cosine similarity between the two sets of answers (MiniLM
paragraph embeddings), as a z-score against the same class's similarity to every task of the vocabulary:
classes with long or generic descriptions then compare alike, and a task ranks among what the class is for.

Nothing here is trained: the threshold is the quantile of the scores of the (class, task) pairs a checkpoint
trained on as compatible (its ``known.pairs``) that keeps ``keep`` of them. A task those pairs hold for at least
``GENERIC_SHARE`` of their classes (pick up, lift, handover: almost any object affords them, while the next most
common, pour, holds for under a third) always passes: answers about what a grater is for do not mention handing
it over, and the z-score put about 40 % of the classes' handovers below the threshold. So does a pair the
checkpoint trained on as compatible (``known``): by construction the threshold rejects the ``1 - keep`` of them
that score lowest, and a robot shown coffee mugs that hang should not doubt it of the next coffee mug.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from fg_drake.errors import FgDrakeError
from fg_drake.knowledge.base import KnowledgeBase
from fg_drake.knowledge.encoders import EncodingCache, TextEncoder, sentence_vectors
from fg_drake.vocabulary import TASKS

GENERIC_SHARE = 0.5  # of the training pairs' classes; pick up, lift and handover 0.74-0.95, pour 0.21-0.31
MAX_TOKENS = 128  # an answer paragraph is 40-90 MiniLM tokens
CLASS_ANSWERS = "O2T"  # what the class is used for, and how
TASK_ANSWERS = "T2O"  # which objects do the task


class AffordanceScorer:
    """Affordance scores of (class, task) pairs from a knowledge base; embeddings are computed once per name."""

    def __init__(self, knowledge: KnowledgeBase, encoder: TextEncoder, cache: EncodingCache | None = None,
                 tasks: Sequence[str] = TASKS) -> None:
        self._knowledge, self._encoder, self._cache = knowledge, encoder, cache
        self._tasks = tuple(tasks)
        self._vectors: dict[tuple[str, str], np.ndarray] = {}
        self._agreement_with_vocabulary: dict[str, np.ndarray] = {}

    def _answer_vectors(self, name: str, kind: str) -> np.ndarray:
        """Unit embeddings [A, D] of every answer of the element's class or task prompt set."""
        key = (kind, name)
        if key not in self._vectors:
            answers = self._knowledge.describe(name, kind).answers[CLASS_ANSWERS if kind == "class" else TASK_ANSWERS]
            texts = [paragraph for prompt in answers for paragraph in prompt]
            if self._cache is None:
                tokens, mask = self._encoder.encode(texts, MAX_TOKENS)
            else:
                tokens, mask = self._cache.encode(self._encoder, texts, MAX_TOKENS)
            self._vectors[key] = sentence_vectors(tokens, mask).numpy()
        return self._vectors[key]

    def _agreement(self, class_name: str, task: str) -> float:
        return float((self._answer_vectors(class_name, "class") @ self._answer_vectors(task, "task").T).mean())

    def score(self, class_name: str, task: str) -> float:
        """How far the task's agreement with the class stands above the class's mean over the vocabulary's
        tasks, in standard deviations of those."""
        if class_name not in self._agreement_with_vocabulary:
            self._agreement_with_vocabulary[class_name] = np.array([self._agreement(class_name, t) for t in self._tasks])
        reference = self._agreement_with_vocabulary[class_name]
        return float((self._agreement(class_name, task) - reference.mean()) / max(reference.std(), 1e-9))


@dataclass(frozen=True)
class AffordanceCheck:
    """The rejection rule: a pair whose affordance score is below ``threshold`` is rejected, unless its task is
    one of the ``generic`` ones or the pair is one of the ``known`` compatible ones."""

    scorer: AffordanceScorer
    threshold: float
    generic: frozenset[str] = frozenset()
    known: frozenset[tuple[str, str]] = frozenset()

    def score(self, class_name: str, task: str) -> float:
        return self.scorer.score(class_name, task)

    def always_passes(self, class_name: str, task: str) -> bool:
        """Whether the pair passes whatever its score: a generic task, or a pair trained on as compatible."""
        return task in self.generic or (class_name, task) in self.known

    def rejects(self, class_name: str, task: str, score: float) -> bool:
        return not self.always_passes(class_name, task) and score < self.threshold


def calibrated_check(scorer: AffordanceScorer, compatible_pairs: Iterable[tuple[str, str]], keep: float
                     ) -> AffordanceCheck:
    """The check whose threshold keeps the share ``keep`` of ``compatible_pairs`` (a checkpoint's training
    pairs), whose generic tasks are those the pairs hold for at least ``GENERIC_SHARE`` of their classes, and
    which passes the pairs themselves."""
    if not 0.0 < keep <= 1.0:
        raise FgDrakeError(f"the share of compatible pairs the affordance check keeps must be in (0, 1], got {keep}")
    pairs = list(compatible_pairs)
    if not pairs:
        raise FgDrakeError("the affordance check needs compatible (class, task) pairs to set its threshold")
    scores = [scorer.score(class_name, task) for class_name, task in pairs]
    classes = {class_name for class_name, _ in pairs}
    per_task = Counter(task for _, task in set(pairs))
    generic = frozenset(task for task, count in per_task.items() if count >= GENERIC_SHARE * len(classes))
    known = frozenset(tuple(pair) for pair in pairs)
    return AffordanceCheck(scorer, float(np.quantile(scores, 1.0 - keep)), generic, known)
