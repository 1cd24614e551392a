"""Training and evaluation samples from SimTaskGrasp shards: cloud resampling, augmentation, text draws.

A training item is one labelled grasp of one (instance, task) pair (the paper's protocol) or, with pair
items, the pair with all its labelled grasps; an evaluation item is the pair with all its grasps. Each training item draws, from its own seeded generator (seed, epoch, position), one view, one
semantic and one geometric paragraph per class and per task, and one instruction, so a run is reproducible
and a resumed run continues identically whatever the number of workers.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import torch
from scipy.spatial.transform import Rotation
from torch.utils.data import Dataset

from fg_drake.errors import FgDrakeError
from fg_drake.learning.baselines import KnownConcepts
from fg_drake.learning.dataset_format import (
    GRASP_SETS,
    LABEL_KINDS,
    UNLABELLED,
    DatasetIndex,
    InstanceShard,
    read_shard,
    shard_path,
)
from fg_drake.learning.evaluator import EvaluatorConfig, ObjectInputs
from fg_drake.learning.image_features import ImageFeatures
from fg_drake.learning.text_features import TextFeatures

NAME_LENGTH = 16  # tokens for class / task names (word-embedding and graph baselines)


class KnowledgeSource(Protocol):
    """fg_drake.knowledge.base.KnowledgeBase's paragraph lookup."""

    def paragraphs(self, name: str, kind: str, kind_of_knowledge: str = "semantic", n: int = 1,
                   seed: int = 0) -> list[str]: ...


InstructionFn = Callable[[str, str, np.random.Generator], str]


@dataclass(frozen=True)
class AugmentConfig:
    """Point-cloud augmentation (spec): scale, rotation about all axes, small translation, jitter, dropout.

    Translation and jitter are fractions of the object's max radius (the public code applies them to the
    normalised cloud). ``partial_prob``: chance of training on the single-view cloud of the drawn view
    instead of the fused cloud, closer to what the robot's camera gives. ``colour_shuffle`` (for a model that
    reads point colours): what is left of the colours is where they change, not which colour a part is, so
    that a model cannot learn a class's palette in place of its parts. ``mirror``: chance of reflecting cloud
    and grasps through a plane, so that a model sees each object's mirror image too (a left-handed pair of
    scissors, a pitcher with its spout on the other side); the 2F-85 is symmetric about its y-z plane, so a
    mirrored grasp is the real grasp with x_G turned round.
    """

    scale: tuple[float, float] = (0.8, 1.25)
    rotate: bool = True
    translate: float = 0.05
    jitter: float = 0.01
    max_dropout: float = 0.875
    partial_prob: float = 0.3
    colour_shuffle: bool = False  # point colours: channels in a random order, brightness x U(0.7, 1.3) per item
    mirror: float = 0.0  # chance per item of the reflection; drawn last, so 0 keeps older recipes' draws


@dataclass
class KnowledgeTexts:
    """Every text an item can draw: paragraphs per (kind, name, knowledge) and instructions per pair."""

    paragraphs: dict[tuple[str, str, str], list[str]]
    instructions: dict[tuple[str, str], list[str]]

    @staticmethod
    def build(knowledge: KnowledgeSource, instruction: InstructionFn, classes: list[str], tasks: list[str],
              pairs: list[tuple[str, str]], paragraphs_per_name: int, instructions_per_pair: int,
              seed: int) -> KnowledgeTexts:
        paragraphs = {}
        for kind, names in (("class", classes), ("task", tasks)):
            for name in names:
                for knowledge_kind in ("semantic", "geometric"):
                    paragraphs[(kind, name, knowledge_kind)] = knowledge.paragraphs(
                        name, kind, knowledge_kind, paragraphs_per_name, seed
                    )
        rng = np.random.default_rng(seed)
        instructions = {
            pair: [instruction(pair[0], pair[1], rng) for _ in range(instructions_per_pair)] for pair in pairs
        }
        return KnowledgeTexts(paragraphs, instructions)

    def encode(self, features: TextFeatures, config: EvaluatorConfig) -> None:
        """Encode every drawable text at the lengths the evaluator config asks for."""
        lengths = config.text_lengths
        for (kind, name, knowledge_kind), texts in self.paragraphs.items():
            if knowledge_kind == "geometric":
                features.add(texts, lengths["geometric"], pooled=True)
            else:
                features.add(texts, lengths["object" if kind == "class" else "task"])
        features.add([t for texts in self.instructions.values() for t in texts], lengths["instruction"])
        names = {name for (_, name, _) in self.paragraphs}
        features.add(sorted(names), NAME_LENGTH, pooled=True)


def resample(points: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """Exactly n points: a random subset, or all points plus random repeats when there are fewer."""
    if len(points) >= n:
        return points[rng.choice(len(points), n, replace=False)]
    extra = rng.choice(len(points), n - len(points), replace=True)
    return np.concatenate([points, points[extra]])


def augment(points: np.ndarray, X_OG: np.ndarray, config: AugmentConfig, rng: np.random.Generator
            ) -> tuple[np.ndarray, np.ndarray]:
    """One random similarity transform of cloud and grasps together, then jitter and dropout of points.

    ``points`` [N, 3 + C]: columns past xyz (colours) are not transformed, and follow their point's dropout.
    """
    xyz = points[:, :3]
    centre = xyz.mean(axis=0)
    radius = float(np.linalg.norm(xyz - centre, axis=1).max()) or 1.0
    R = Rotation.random(random_state=rng).as_matrix() if config.rotate else np.eye(3)
    s = rng.uniform(*config.scale)
    t = rng.uniform(-config.translate, config.translate, 3) * radius
    xyz = s * (xyz - centre) @ R.T + centre + t
    X = X_OG.copy()
    X[..., :3, :3] = R @ X_OG[..., :3, :3]
    X[..., :3, 3] = s * (X_OG[..., :3, 3] - centre) @ R.T + centre + t
    xyz = xyz + rng.normal(0.0, config.jitter * radius * s, xyz.shape)
    points = np.concatenate([xyz, points[:, 3:]], axis=1)
    dropped = rng.random(len(points)) < rng.uniform(0.0, config.max_dropout)
    points[dropped] = points[0]  # PointNet++-style dropout keeps the count fixed
    if config.colour_shuffle and points.shape[1] > 3:
        points[:, 3:6] = np.clip(points[:, 3:6][:, rng.permutation(3)] * rng.uniform(0.7, 1.3), 0.0, 1.0)
    if config.mirror and rng.random() < config.mirror:
        points, X = mirrored(points, X, centre + t)
    return points.astype(np.float32), X


def mirrored(points: np.ndarray, X_OG: np.ndarray, centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cloud and grasps reflected through the plane x = centre[0]. A reflected grasp frame is left-handed;
    turning x_G round makes it a rotation again, and the gripper, symmetric about its y-z plane, is the same."""
    flip = np.array([-1.0, 1.0, 1.0])
    points = points.copy()
    points[:, :3] = (points[:, :3] - centre) * flip + centre
    X = X_OG.copy()
    X[..., :3, 3] = (X_OG[..., :3, 3] - centre) * flip + centre
    X[..., :3, :3] = flip[:, None] * X_OG[..., :3, :3] * flip
    return points, X


def with_colours(points: np.ndarray, colours: np.ndarray | None, where: str) -> np.ndarray:
    """[N, 6]: xyz and the points' colours scaled to [0, 1], for an evaluator that reads them
    (``point_colour``); ``where`` names the cloud's source when it has no colours."""
    if colours is None:
        raise FgDrakeError(f"{where} has no point colours, and the evaluator reads them (point_colour): "
                           "rebuild the dataset with this version (`fg-drake dataset build`)")
    return np.concatenate([points, np.asarray(colours, dtype=np.float32) / 255.0], axis=1)


class ShardStore:
    """Shards loaded once and kept (a SimTaskGrasp instance is well under a megabyte).

    With ``labels="parts"`` each shard's ``labels`` are its ``part_labels`` (on the task's parts, however
    stable the labeller's close), so that everything downstream trains and scores against them unchanged. With
    ``grasps="stable"`` the grasps whose close is not stable are unlabelled (TaskGrasp's protocol: only stable
    grasps are labelled), the same way.
    """

    def __init__(self, index: DatasetIndex, labels: str = "positive", grasps: str = "all") -> None:
        if labels not in LABEL_KINDS:
            raise FgDrakeError(f"labels '{labels}' is not one of {', '.join(LABEL_KINDS)}")
        if grasps not in GRASP_SETS:
            raise FgDrakeError(f"grasps '{grasps}' is not one of {', '.join(GRASP_SETS)}")
        self.index, self.labels, self.grasps = index, labels, grasps
        self._shards: dict[int, InstanceShard] = {}

    def __getitem__(self, position: int) -> InstanceShard:
        if position not in self._shards:
            record = self.index.instances[position]
            shard = read_shard(self.index.root, record, self.index.tasks)
            if self.labels == "parts":
                if shard.part_labels is None:
                    raise FgDrakeError(f"shard {shard_path(self.index.root, record)} has no part_labels (built before "
                                       "2026-12-22): rebuild the dataset with `fg-drake dataset build` for labels "
                                       "'parts'")
                shard = replace(shard, labels=shard.part_labels)
            if self.grasps == "stable":
                shard = _stable_grasps_only(shard, shard_path(self.index.root, record))
            self._shards[position] = shard
        return self._shards[position]


def _stable_grasps_only(shard: InstanceShard, path: Path) -> InstanceShard:
    """The shard with every grasp whose close is not stable unlabelled (labels and part labels)."""
    if shard.stable is None:
        raise FgDrakeError(f"shard {path} has no stable array (built before 2026-12-24, midday): rebuild the dataset "
                           "with `fg-drake dataset build` for grasps 'stable'")
    unstable = ~shard.stable[:, None]
    parts = None if shard.part_labels is None else np.where(unstable, UNLABELLED, shard.part_labels).astype(np.int8)
    return replace(shard, labels=np.where(unstable, UNLABELLED, shard.labels).astype(np.int8), part_labels=parts)


@dataclass
class ItemSpec:
    """One sample: an (instance, task) pair and either one grasp (training) or all labelled ones (None)."""

    instance: int
    task: int
    grasp: int | None
    label: float


class GraspSamples(Dataset):
    """Items of one split part, built on demand with seeded draws (see the module docstring)."""

    def __init__(self, store: ShardStore, texts: KnowledgeTexts | None, num_points: int, specs: list[ItemSpec],
                 augmentation: AugmentConfig | None, seed: int, colours: bool = False) -> None:
        """``texts`` None: items carry no text draws (TAG, which reads none). ``colours``: items carry their
        points' colours (an evaluator with ``point_colour``); every shard must have them."""
        self.store, self.texts, self.num_points = store, texts, num_points
        self.specs, self.augmentation, self.seed, self.colours = specs, augmentation, seed, colours
        self.epoch = 0
        if colours:
            for instance in sorted({spec.instance for spec in specs}):
                if store[instance].fused_colours is None:
                    where = f"shard {shard_path(store.index.root, store.index.instances[instance])}"
                    with_colours(store[instance].fused_cloud, None, where)

    def set_epoch(self, epoch: int) -> None:
        self.epoch = epoch

    def __len__(self) -> int:
        return len(self.specs)

    def labels(self) -> np.ndarray:
        return np.array([spec.label for spec in self.specs])

    def __getitem__(self, position: int) -> dict[str, Any]:
        spec = self.specs[position]
        rng = np.random.default_rng([self.seed, self.epoch, position])
        shard = self.store[spec.instance]
        task = shard.tasks[spec.task]
        view = int(rng.integers(len(shard.rgb)))
        cloud, colours = shard.fused_cloud, shard.fused_colours
        use_partial = self.augmentation is not None and rng.random() < self.augmentation.partial_prob
        if use_partial and view < shard.num_views and len(shard.partial_cloud(view)) > 0:
            cloud, colours = shard.partial_cloud(view), shard.partial_cloud_colours(view)
        if self.colours:
            cloud = with_colours(cloud, colours, f"shard of {shard.instance_id}")
        points = resample(cloud.astype(np.float32), self.num_points, rng)
        grasps = np.arange(len(shard.X_OG)) if spec.grasp is None else np.array([spec.grasp])
        grasps = grasps[shard.labels[grasps, spec.task] != UNLABELLED]
        X_OG = shard.X_OG[grasps]
        if self.augmentation is not None:
            points, X_OG = augment(points, X_OG, self.augmentation, rng)

        item = {
            "points": points[:, :3],
            "colours": points[:, 3:],
            "image": np.ascontiguousarray(shard.rgb[view].transpose(2, 0, 1)),
            "X_OG": X_OG.astype(np.float32),
            "labels": shard.labels[grasps, spec.task].astype(np.float32),
            "sampler_scores": shard.sampler_scores[grasps],
            "class_name": shard.class_name,
            "task": task,
            "instance_id": shard.instance_id,
        }
        if self.texts is not None:
            item.update(self._draw_texts(shard.class_name, task, rng))
        return item

    def _draw_texts(self, class_name: str, task: str, rng: np.random.Generator) -> dict[str, str]:
        def pick(options: list[str]) -> str:
            return options[int(rng.integers(len(options)))]

        paragraphs = self.texts.paragraphs
        return {
            "instruction": pick(self.texts.instructions[(class_name, task)]),
            "object_semantic": pick(paragraphs[("class", class_name, "semantic")]),
            "task_semantic": pick(paragraphs[("task", task, "semantic")]),
            "object_geometric": pick(paragraphs[("class", class_name, "geometric")]),
            "task_geometric": pick(paragraphs[("task", task, "geometric")]),
        }


class Collator:
    """Stacks items into ObjectInputs + grasps + labels, looking up the pre-encoded text features and, for a
    model with precomputed image tokens, the crops' tokens."""

    def __init__(self, features: TextFeatures, known: KnownConcepts, config: EvaluatorConfig,
                 images: ImageFeatures | None = None) -> None:
        if config.image_source == "precomputed" and images is None:
            raise FgDrakeError(f"evaluator config '{config.name}' reads precomputed image tokens: "
                               "the collator needs their ImageFeatures")
        self.features, self.known, self.lengths = features, known, config.text_lengths
        self.images, self.image_grid = (images if config.image_source == "precomputed" else None), config.image_grid
        self.point_colour = config.point_colour

    def colours(self, items: list[dict[str, Any]]) -> torch.Tensor:
        """The points' colours [B, N, 3] in [0, 1] for a ``point_colour`` model, else [B, N, 0]."""
        if not self.point_colour:
            return torch.zeros(len(items), len(items[0]["points"]), 0)
        if any(item["colours"].shape[-1] != 3 for item in items):
            raise FgDrakeError("the evaluator reads point colours (point_colour) and an item has none")
        return torch.from_numpy(np.stack([item["colours"] for item in items]).astype(np.float32))

    def image(self, items: list[dict[str, Any]]) -> torch.Tensor:
        """The crops [B, 3, H, W] in [0, 1], or their precomputed tokens [B, T, D]."""
        crops = [item["image"] for item in items]
        if self.images is not None:
            return self.images.batch(crops, self.image_grid)
        return torch.from_numpy(np.stack(crops)).float() / 255.0

    def objects(self, items: list[dict[str, Any]]) -> ObjectInputs:
        f, lengths = self.features, self.lengths
        classes = [item["class_name"] for item in items]
        tasks = [item["task"] for item in items]
        return ObjectInputs(
            points=torch.from_numpy(np.stack([item["points"] for item in items])),
            colours=self.colours(items),
            image=self.image(items),
            instruction=f.batch([i["instruction"] for i in items], lengths["instruction"]),
            object_semantic=f.batch([i["object_semantic"] for i in items], lengths["object"]),
            task_semantic=f.batch([i["task_semantic"] for i in items], lengths["task"]),
            object_geometric=f.batch([i["object_geometric"] for i in items], lengths["geometric"], pooled=True),
            task_geometric=f.batch([i["task_geometric"] for i in items], lengths["geometric"], pooled=True),
            class_ids=torch.tensor([self.known.class_id(c) for c in classes]),
            task_ids=torch.tensor([self.known.task_id(t) for t in tasks]),
            class_words=f.vectors(classes, NAME_LENGTH),
            task_words=f.vectors(tasks, NAME_LENGTH),
        )

    def __call__(self, items: list[dict[str, Any]]) -> tuple[ObjectInputs, torch.Tensor, torch.Tensor, torch.Tensor]:
        """Training batches: one grasp per item -> (objects, X_OG [B, 4, 4], labels [B], sampler scores [B])."""
        X_OG = torch.from_numpy(np.concatenate([item["X_OG"] for item in items]))
        labels = torch.from_numpy(np.concatenate([item["labels"] for item in items]))
        scores = torch.from_numpy(np.concatenate([item["sampler_scores"] for item in items]).astype(np.float32))
        return self.objects(items), X_OG, labels, scores


class PairCollator(Collator):
    """Training batches of whole pairs: every labelled grasp of an item scores against one object encoding.

    Grasp counts differ between pairs, so grasps are padded with the identity pose and masked out:
    -> (objects, X_OG [B, G, 4, 4], labels [B, G], sampler scores [B, G], mask [B, G]).
    """

    def __call__(self, items: list[dict[str, Any]]
                 ) -> tuple[ObjectInputs, torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        count = max(len(item["labels"]) for item in items)
        X_OG = torch.eye(4).repeat(len(items), count, 1, 1)
        labels, scores = torch.zeros(len(items), count), torch.zeros(len(items), count)
        mask = torch.zeros(len(items), count, dtype=torch.bool)
        for i, item in enumerate(items):
            g = len(item["labels"])
            X_OG[i, :g] = torch.from_numpy(item["X_OG"])
            labels[i, :g] = torch.from_numpy(item["labels"])
            scores[i, :g] = torch.from_numpy(np.asarray(item["sampler_scores"], dtype=np.float32))
            mask[i, :g] = True
        return self.objects(items), X_OG, labels, scores, mask


def training_specs(store: ShardStore, pairs: list[tuple[int, int]]) -> list[ItemSpec]:
    """One item per labelled grasp of every pair."""
    specs = []
    for instance, task in pairs:
        column = store[instance].labels[:, task]
        specs += [ItemSpec(instance, task, int(g), float(column[g])) for g in np.flatnonzero(column != UNLABELLED)]
    return specs


def pair_training_specs(store: ShardStore, pairs: list[tuple[int, int]]) -> list[ItemSpec]:
    """One item per pair with a labelled grasp (incompatible pairs included: they teach rejection); the
    item's label is 1 when any of its grasps is compatible, so balanced sampling can weigh pairs."""
    specs = []
    for instance, task in pairs:
        column = store[instance].labels[:, task]
        if (column != UNLABELLED).any():
            specs.append(ItemSpec(instance, task, None, float((column == 1).any())))
    return specs


def evaluation_specs(store: ShardStore, pairs: list[tuple[int, int]], compatible_only: bool = True
                     ) -> list[ItemSpec]:
    """One item per pair with at least one labelled grasp: the compatible ones are the pairs the metrics pool;
    the reject-threshold calibration needs the incompatible ones too (``compatible_only`` False)."""
    specs = []
    for instance, task in pairs:
        shard = store[instance]
        if (shard.compatible[task] or not compatible_only) and (shard.labels[:, task] != UNLABELLED).any():
            specs.append(ItemSpec(instance, task, None, float("nan")))
    return specs


def dataset_texts(store: ShardStore, knowledge: KnowledgeSource, instruction: InstructionFn,
                  features: TextFeatures, config: EvaluatorConfig, paragraphs_per_name: int,
                  instructions_per_pair: int, seed: int) -> KnowledgeTexts:
    """Texts for every class, task and labelled object-task pair of the dataset, encoded for ``config``."""
    index = store.index
    pairs = set()
    for position, record in enumerate(index.instances):
        labelled = (store[position].labels != UNLABELLED).any(axis=0)
        pairs.update((record.class_name, index.tasks[j]) for j in np.flatnonzero(labelled))
    texts = KnowledgeTexts.build(knowledge, instruction, list(index.classes), list(index.tasks), sorted(pairs),
                                 paragraphs_per_name, instructions_per_pair, seed)
    texts.encode(features, config)
    return texts


def known_concepts(store: ShardStore, pairs: list[tuple[int, int]]) -> KnownConcepts:
    """Classes, tasks and positive class-task pairs seen in training pairs (the baselines' vocabulary)."""
    index = store.index
    classes, tasks, positive = set(), set(), set()
    for instance, task in pairs:
        shard = store[instance]
        classes.add(shard.class_name)
        tasks.add(index.tasks[task])
        if (shard.labels[:, task] == 1).any():
            positive.add((shard.class_name, index.tasks[task]))
    return KnownConcepts(tuple(sorted(classes)), tuple(sorted(tasks)), tuple(sorted(positive)))
