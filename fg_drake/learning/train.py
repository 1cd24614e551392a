"""Training of the evaluator and the learned baselines on one setting and fold of a SimTaskGrasp dataset.

Adam (lr 1e-4, weight decay 1e-4), LambdaLR step decay x0.7 per 20k samples with a 1e-5 floor, batch 32,
positive/negative-balanced sampling, the spec's augmentation, one knowledge draw per item. Text features are
encoded once before the first epoch.

Items are single grasps (``item="grasp"``, the paper's protocol) or whole pairs (``item="pair"``): every
labelled grasp of an (instance, task) pair scored against one object encoding. With the cached-object
(``fast``) geometry a pair costs about what one grasp does, so a CPU epoch sees ~20x more labels; the loss
then balances positives and negatives inside each batch (half the weight each) instead of by sampling.
``rank_weight`` adds, for pair items, a pairwise logistic (RankNet) term over the compatible and incompatible
grasps of the same pair: a trial needs the compatible grasp ranked above the others of its own object, while the
balanced BCE also rewards telling pairs apart (the handle is right for most tasks and wrong for a handover).
Each epoch is seeded from (seed, epoch), so resuming from the last checkpoint continues exactly as an
uninterrupted run would; a checkpoint is written after every epoch.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch.nn import functional as F
from torch.utils.data import DataLoader, WeightedRandomSampler

from fg_drake.errors import FgDrakeError
from fg_drake.learning.baselines import build_model
from fg_drake.learning.checkpoint import load_checkpoint, save_checkpoint
from fg_drake.learning.dataset_format import GRASP_SETS, LABEL_KINDS, read_index
from fg_drake.learning.evaluate import CHECKPOINT_NAME, score_pairs
from fg_drake.learning.evaluator import (
    EvaluatorConfig,
    GraspScorer,
    ObjectInputs,
    config_from_dict,
    config_to_dict,
)
from fg_drake.learning.image_features import ImageFeatures
from fg_drake.learning.metrics import mean_ap
from fg_drake.learning.samples import (
    NAME_LENGTH,
    AugmentConfig,
    Collator,
    GraspSamples,
    InstructionFn,
    KnowledgeSource,
    PairCollator,
    ShardStore,
    dataset_texts,
    evaluation_specs,
    known_concepts,
    pair_training_specs,
    training_specs,
)
from fg_drake.learning.splits import items, load_split
from fg_drake.learning.text_features import TextFeatures

ITEMS: tuple[str, ...] = ("grasp", "pair")
LAST_NAME = "last.pt"
LOG_NAME = "log.jsonl"


@dataclass(frozen=True)
class TrainConfig:
    """Optimisation and budget settings; the defaults are the paper's, the budget fields shrink a run."""

    epochs: int = 50
    batch_size: int = 32
    lr: float = 1e-4
    weight_decay: float = 1e-4
    lr_decay: float = 0.7
    decay_every_samples: int = 20_000
    lr_floor: float = 1e-5
    max_samples_per_epoch: int | None = None
    max_val_pairs: int | None = 200
    paragraphs_per_name: int = 10
    instructions_per_pair: int = 4
    seed: int = 0
    num_workers: int = 0
    item: str = "grasp"
    rank_weight: float = 0.0
    labels: str = "positive"  # the grasp labels trained on: positive or parts (dataset_format.LABEL_KINDS)
    grasps: str = "all"  # the grasps trained on: all or stable ones (dataset_format.GRASP_SETS)
    augment: AugmentConfig = field(default_factory=AugmentConfig)

    def __post_init__(self) -> None:
        if self.item not in ITEMS:
            raise FgDrakeError(f"train config: item must be one of {ITEMS}, got '{self.item}'")
        if self.labels not in LABEL_KINDS:
            raise FgDrakeError(f"train config: labels must be one of {LABEL_KINDS}, got '{self.labels}'")
        if self.grasps not in GRASP_SETS:
            raise FgDrakeError(f"train config: grasps must be one of {GRASP_SETS}, got '{self.grasps}'")
        if self.rank_weight < 0.0 or (self.rank_weight > 0.0 and self.item != "pair"):
            raise FgDrakeError(f"train config: rank_weight must be >= 0 and needs pair items, got "
                               f"{self.rank_weight} with item '{self.item}'")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class TrainResult:
    run_dir: Path
    best: Path
    history: list[dict[str, Any]]


def learning_rate_factor(config: TrainConfig):
    """Multiplier of the base lr after ``step`` optimiser steps: x decay per decay_every_samples, floored."""
    floor = config.lr_floor / config.lr

    def factor(step: int) -> float:
        return max(config.lr_decay ** (step * config.batch_size // config.decay_every_samples), floor)

    return factor


def _with_defaults(recorded: dict[str, Any] | None) -> dict[str, Any] | None:
    """A recorded evaluator config with fields added since it was written at their defaults."""
    return None if recorded is None else config_to_dict(config_from_dict(recorded))


def within_pair_rank_loss(logits: torch.Tensor, labels: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Mean softplus(s_neg - s_pos) over every (compatible, incompatible) grasp couple of the same pair
    ([B, G] logits, labels and mask); zero when no pair has both kinds."""
    positive = mask & (labels > 0.5)
    negative = mask & (labels <= 0.5)
    couples = positive[:, :, None] & negative[:, None, :]
    if not couples.any():
        return logits.sum() * 0.0
    margins = logits[:, :, None] - logits[:, None, :]
    return F.softplus(-margins[couples]).mean()


def _seed_for(*parts: int) -> int:
    return int(np.random.default_rng(list(parts)).integers(2**62))


class Trainer:
    """One run: method x setting x fold, writing checkpoints and a JSONL log into ``run_dir``."""

    def __init__(self, method: str, label: str, setting: str, fold: int, dataset: Path, run_dir: Path,
                 config: EvaluatorConfig, train_config: TrainConfig, features: TextFeatures,
                 knowledge: KnowledgeSource, instruction: InstructionFn, device: str = "cpu",
                 images: ImageFeatures | None = None) -> None:
        """``images``: the CLIP image tokens a config with ``image_source: precomputed`` reads."""
        self.device = torch.device(device)
        self.method, self.label, self.setting, self.fold = method, label, setting, fold
        self.run_dir, self.train_config = Path(run_dir), train_config
        if features.dim != config.text_dim:
            config = replace(config, text_dim=features.dim)
        if config.image_source == "precomputed":
            if images is None:
                raise FgDrakeError(f"{label}: image_source 'precomputed' needs a CLIP's image tokens "
                                   "(--image-encoder-path)")
            config = replace(config, image_token_dim=images.dim)
        self.config = config
        self.image_encoder = images.identity if config.image_source == "precomputed" else None
        index = read_index(dataset)
        split = load_split(index, setting, fold)
        self.held_out = {"val": list(split.val), "test": list(split.test)}
        self.store = ShardStore(index, train_config.labels, train_config.grasps)
        train_pairs = items(split, index, "train")
        if self.image_encoder is not None:  # every view a train or validation item can draw, encoded up front
            for position in sorted({i for i, _ in train_pairs} | {i for i, _ in items(split, index, "val")}):
                images.add(self.store[position].rgb.transpose(0, 3, 1, 2), config.image_grid)
        self.known = known_concepts(self.store, train_pairs)
        texts = dataset_texts(self.store, knowledge, instruction, features, config,
                              train_config.paragraphs_per_name, train_config.instructions_per_pair,
                              train_config.seed)
        specs = (pair_training_specs if train_config.item == "pair" else training_specs)(self.store, train_pairs)
        self.train_set = GraspSamples(self.store, texts, config.num_points, specs, train_config.augment,
                                      train_config.seed, colours=config.point_colour)
        if len(self.train_set) < 2:
            raise FgDrakeError(f"{setting} fold {fold}: fewer than two labelled training items in {dataset}")
        val_specs = evaluation_specs(self.store, items(split, index, "val"))[: train_config.max_val_pairs]
        self.val_set = GraspSamples(self.store, texts, config.num_points, val_specs, None, train_config.seed,
                                    colours=config.point_colour)
        self.collator = Collator(features, self.known, config, images)
        self.train_collator = (PairCollator(features, self.known, config, images) if train_config.item == "pair"
                               else self.collator)
        torch.manual_seed(train_config.seed)
        name_vectors = (features.vectors(list(self.known.classes), NAME_LENGTH),
                        features.vectors(list(self.known.tasks), NAME_LENGTH))
        self.model: GraspScorer = build_model(method, config, self.known, name_vectors).to(self.device)
        self.optimizer = torch.optim.Adam(self.model.parameters(), lr=train_config.lr,
                                          weight_decay=train_config.weight_decay)
        self.scheduler = torch.optim.lr_scheduler.LambdaLR(self.optimizer, learning_rate_factor(train_config))
        self.epoch, self.best_metric = 0, -float("inf")

    def meta(self) -> dict[str, Any]:
        return {
            "method": self.method, "label": self.label, "setting": self.setting, "fold": self.fold,
            "evaluator_config": config_to_dict(self.config), "train_config": self.train_config.to_dict(),
            "known": self.known.to_dict(), "held_out": self.held_out, "epoch": self.epoch,
            "best_metric": self.best_metric, "image_encoder": self.image_encoder,
        }

    def _save(self, name: str) -> Path:
        return save_checkpoint(self.run_dir / name, meta=self.meta(), model=self.model.state_dict(),
                               optimizer=self.optimizer.state_dict(), scheduler=self.scheduler.state_dict())

    def resume(self) -> bool:
        """Continue from ``last.pt`` if there is one; it must be this method, setting, fold and config."""
        path = self.run_dir / LAST_NAME
        if not path.is_file():
            return False
        payload = load_checkpoint(path)
        meta = payload["meta"]
        def same_run(train_config: dict[str, Any]) -> dict[str, Any]:
            # more epochs may be asked for; fields added since the checkpoint was written take their defaults
            defaults = TrainConfig().to_dict()
            merged = {**defaults, **train_config, "augment": {**defaults["augment"], **train_config.get("augment", {})}}
            return {k: v for k, v in merged.items() if k != "epochs"}

        for key, value, recorded in (
            ("method", self.method, meta.get("method")),
            ("setting", self.setting, meta.get("setting")),
            ("fold", self.fold, meta.get("fold")),
            ("evaluator_config", config_to_dict(self.config), _with_defaults(meta.get("evaluator_config"))),
            ("train_config", same_run(self.train_config.to_dict()), same_run(meta.get("train_config", {}))),
            ("image_encoder", self.image_encoder, meta.get("image_encoder")),
        ):
            if json.loads(json.dumps(recorded)) != json.loads(json.dumps(value)):
                raise FgDrakeError(f"cannot resume from {path}: its '{key}' differs from this run's")
        self.model.load_state_dict(payload["model"])
        self.optimizer.load_state_dict(payload["optimizer"])
        self.scheduler.load_state_dict(payload["scheduler"])
        self.epoch, self.best_metric = int(meta["epoch"]), float(meta["best_metric"])
        return True

    def _loader(self) -> DataLoader:
        tc = self.train_config
        labels = self.train_set.labels()
        positives = max(int(labels.sum()), 1)
        negatives = max(int(len(labels) - labels.sum()), 1)
        weights = torch.from_numpy(np.where(labels > 0.5, 0.5 / positives, 0.5 / negatives))
        count = len(labels) if tc.max_samples_per_epoch is None else min(len(labels), tc.max_samples_per_epoch)
        generator = torch.Generator().manual_seed(_seed_for(tc.seed, self.epoch, 1))
        sampler = WeightedRandomSampler(weights, count, replacement=True, generator=generator)
        return DataLoader(self.train_set, batch_size=tc.batch_size, sampler=sampler, collate_fn=self.train_collator,
                          num_workers=tc.num_workers, drop_last=count > tc.batch_size)

    def train_epoch(self, progress: bool = True) -> dict[str, Any]:
        """One epoch of balanced batches; returns the mean loss and throughput."""
        from tqdm import tqdm

        tc = self.train_config
        self.train_set.set_epoch(self.epoch)
        torch.manual_seed(_seed_for(tc.seed, self.epoch, 2))
        self.model.train()
        losses, samples, grasps, start = [], 0, 0, time.perf_counter()
        batches = tqdm(self._loader(), desc=f"{self.label} {self.setting} fold {self.fold} epoch {self.epoch + 1}",
                       disable=not progress, leave=False)
        for batch in batches:
            loss, labelled = self._loss(*batch)
            self.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            self.optimizer.step()
            self.scheduler.step()
            losses.append(float(loss.detach()))
            samples += batch[0].batch_size
            grasps += labelled
            batches.set_postfix(loss=f"{np.mean(losses[-20:]):.4f}")
        seconds = max(time.perf_counter() - start, 1e-9)
        return {"loss": float(np.mean(losses)), "samples": samples, "samples_per_s": samples / seconds,
                "grasps_per_s": grasps / seconds, "lr": self.optimizer.param_groups[0]["lr"]}

    def _loss(self, objects: ObjectInputs, X_OG: torch.Tensor, labels: torch.Tensor, sampler_scores: torch.Tensor,
              mask: torch.Tensor | None = None) -> tuple[torch.Tensor, int]:
        """(loss, labelled grasps): plain BCE for grasp items; for pair items, BCE with positives and
        negatives each carrying half the weight (the balance sampling gives grasp items), plus the ranking term
        when ``rank_weight`` is set."""
        objects, X_OG, labels = objects.to(self.device), X_OG.to(self.device), labels.to(self.device)
        sampler_scores = sampler_scores.to(self.device)
        if mask is None:
            return F.binary_cross_entropy_with_logits(self.model(objects, X_OG, sampler_scores), labels), len(labels)
        mask = mask.to(self.device)
        pair_logits = self.model.score_grasps(self.model.encode_object(objects), X_OG, sampler_scores)
        logits, flat_labels = pair_logits[mask], labels[mask]
        positive = flat_labels > 0.5
        weights = torch.where(positive, 0.5 / positive.sum().clamp_min(1), 0.5 / (~positive).sum().clamp_min(1))
        if not positive.any() or positive.all():
            weights = torch.full_like(flat_labels, 1.0 / len(flat_labels))
        loss = (F.binary_cross_entropy_with_logits(logits, flat_labels, reduction="none") * weights).sum()
        if self.train_config.rank_weight > 0.0:
            loss = loss + self.train_config.rank_weight * within_pair_rank_loss(pair_logits, labels, mask)
        return loss, len(flat_labels)

    def validate(self) -> dict[str, float]:
        if len(self.val_set) == 0:
            return {}
        return mean_ap(score_pairs(self.model, self.val_set, self.collator))

    def run(self, progress: bool = True) -> TrainResult:
        """Train up to ``epochs``, checkpointing every epoch and keeping the best validation mAP."""
        history = []
        while self.epoch < self.train_config.epochs:
            stats = self.train_epoch(progress)
            val = self.validate()
            self.epoch += 1
            metric = float(np.nanmean(list(val.values()))) if val else -stats["loss"]
            entry = {"epoch": self.epoch, **stats, **{f"val_{k}_map": v for k, v in val.items()}}
            improved = metric > self.best_metric
            if improved:
                self.best_metric = metric
            self._save(LAST_NAME)
            if improved:
                self._save(CHECKPOINT_NAME)
            with (self.run_dir / LOG_NAME).open("a") as log:
                log.write(json.dumps(entry) + "\n")
            history.append(entry)
        best = self.run_dir / CHECKPOINT_NAME
        if not best.is_file():
            self._save(CHECKPOINT_NAME)
        return TrainResult(self.run_dir, best, history)
