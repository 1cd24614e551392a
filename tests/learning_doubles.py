"""Test doubles for the learning tests: a hashing text encoder, a fixed knowledge source, tiny configs and
a tiny synthetic SimTaskGrasp dataset whose labels depend on where the grasp is (learnable in a few steps)."""

from __future__ import annotations

import hashlib
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch

from fg_drake.learning.dataset_format import InstanceShard, PointParts, write_index, write_shard
from fg_drake.learning.evaluator import EvaluatorConfig, ObjectInputs, TokenBatch, preset
from fg_drake.learning.pointnet2 import MsgSpec
from fg_drake.learning.splits import make_splits, save_splits

# One intra-op thread: the test machine's two cores are shared, and OpenMP spin-waiting under contention
# makes the tiny models here twenty times slower with two threads.
torch.set_num_threads(1)

CLASSES = ("mug", "knife", "spatula", "hammer", "ladle")
TASKS = ("pour", "cut", "handover", "scoop")
TEXT_DIM = 16


class HashingEncoder:
    """Deterministic word-hash embeddings: one token per word (plus a start token), padded to max_length."""

    dim = TEXT_DIM
    identity = "hashing-test-encoder"

    @staticmethod
    def _vector(word: str) -> torch.Tensor:
        seed = int.from_bytes(hashlib.sha256(word.encode()).digest()[:8], "little")
        return torch.from_numpy(np.random.default_rng(seed).standard_normal(TEXT_DIM).astype(np.float32))

    def encode(self, texts: list[str], max_length: int) -> tuple[torch.Tensor, torch.Tensor]:
        tokens = torch.zeros(len(texts), max_length, TEXT_DIM)
        mask = torch.zeros(len(texts), max_length, dtype=torch.bool)
        for i, text in enumerate(texts):
            words = ["[start]", *text.lower().split()][:max_length]
            for j, word in enumerate(words):
                tokens[i, j] = self._vector(word)
                mask[i, j] = True
        return tokens, mask


class FixedKnowledge:
    """Paragraphs that name the element, so a model can tell classes and tasks apart."""

    def paragraphs(self, name: str, kind: str, kind_of_knowledge: str = "semantic", n: int = 1,
                   seed: int = 0) -> list[str]:
        return [f"the {name} {kind} has {kind_of_knowledge} trait {i} {name}" for i in range(n)]


def instruction(obj: str, task: str, rng: np.random.Generator) -> str:
    return ["use the {o} to {t}", "{t} with the {o}"][int(rng.integers(2))].format(o=obj, t=task)


def tiny_config(name: str = "fast", **overrides) -> EvaluatorConfig:
    """A small evaluator for tests (a few thousand parameters' worth of compute per item)."""
    base = preset(name)
    patch = {"grasp_patch": 8, "grasp_patch_mlp": (8, 16)} if base.grasp_patch else {}
    return replace(
        base,
        num_points=64,
        sa1=MsgSpec(16, (0.2, 0.4), (8, 16), ((8, 16), (8, 16))),
        sa2=MsgSpec(8, (0.4, 0.8), (8, 8), ((16, 16), (16, 16))),
        sa3_mlp=(32, 32),
        point_head=(),
        point_dim=24,
        sem_dim=16,
        img_dim=8,
        geo_text_dim=8,
        heads=2,
        ffn_dim=16,
        head_dims=(16, 16),
        image_channels=(4, 8),
        image_grid=2,
        text_dim=TEXT_DIM,
        text_lengths={"instruction": 8, "object": 12, "task": 12, "geometric": 12},
        **{**patch, **overrides},
    )


def random_inputs(config: EvaluatorConfig, batch: int, seed: int = 0) -> ObjectInputs:
    g = torch.Generator().manual_seed(seed)

    def text(length: int) -> TokenBatch:
        mask = torch.ones(batch, length, dtype=torch.bool)
        mask[:, length // 2 + 1 :] = torch.rand(batch, length - length // 2 - 1, generator=g) > 0.5
        return TokenBatch(torch.randn(batch, length, config.text_dim, generator=g) * mask[..., None], mask)

    return ObjectInputs(
        points=torch.randn(batch, config.num_points, 3, generator=g) * 0.05,
        colours=torch.rand(batch, config.num_points, 3 * config.point_colour, generator=g),
        image=torch.rand(batch, 3, 16, 16, generator=g),
        instruction=text(6), object_semantic=text(10), task_semantic=text(9),
        object_geometric=text(1), task_geometric=text(1),
        class_ids=torch.randint(0, 3, (batch,), generator=g), task_ids=torch.randint(0, 3, (batch,), generator=g),
        class_words=torch.randn(batch, config.text_dim, generator=g),
        task_words=torch.randn(batch, config.text_dim, generator=g),
    )


def random_grasps(batch: int, grasps: int, seed: int = 0) -> torch.Tensor:
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    X = np.tile(np.eye(4), (batch, grasps, 1, 1))
    X[..., :3, :3] = Rotation.random(batch * grasps, random_state=rng).as_matrix().reshape(batch, grasps, 3, 3)
    X[..., :3, 3] = rng.normal(0, 0.05, (batch, grasps, 3))
    return torch.from_numpy(X).float()


def _rotation_about_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def synthetic_shard(class_name: str, instance_id: str, rng: np.random.Generator, grasps: int = 10) -> InstanceShard:
    """A bar 20 cm long along x; tasks 'pour'/'scoop' want grasps on the x < 0 half, the others x > 0."""
    length = rng.uniform(0.16, 0.24)
    points = np.column_stack([rng.uniform(-length / 2, length / 2, 300), rng.normal(0, 0.01, (300, 2))])
    views = 2
    partial = [points[points[:, 1] > 0], points[points[:, 1] <= 0]]
    X_OG = np.tile(np.eye(4), (grasps, 1, 1))
    xs = np.linspace(-length / 2 * 0.9, length / 2 * 0.9, grasps)
    for g in range(grasps):
        X_OG[g, :3, :3] = _rotation_about_z(rng.uniform(-np.pi, np.pi))
        X_OG[g, :3, 3] = [xs[g], 0.0, 0.0]
    labels = np.zeros((grasps, len(TASKS)), dtype=np.int8)
    for j, task in enumerate(TASKS):
        labels[:, j] = (xs < 0) if task in ("pour", "scoop") else (xs > 0)
    labels[0, 1] = -1  # one unlabelled grasp-task pair
    compatible = np.ones(len(TASKS), dtype=bool)
    compatible[3] = class_name != "knife"  # knives cannot scoop: all negative
    if not compatible[3]:
        labels[:, 3] = 0
    # The grasp nearest the middle slips when closed: negative for every task, but on the parts of each compatible one.
    middle = int(np.argmin(np.abs(xs)))
    part_labels = labels.copy()
    part_labels[middle, compatible & (labels[middle] != -1)] = 1
    labels[middle][labels[middle] != -1] = 0
    stable = np.arange(grasps) != middle
    rgb = rng.integers(0, 255, (views, 16, 16, 3), dtype=np.uint8)
    rgb[..., CLASSES.index(class_name) % 3] = 255
    left_held = np.array([task in ("pour", "scoop") for task in TASKS])  # parts "left" (x < 0) and "right"
    point_parts = PointParts(
        names=("left", "right"),
        fused=(points[:, 0] > 0).astype(np.int8),
        partial=(np.concatenate(partial)[:, 0] > 0).astype(np.int8),
        grasp=np.stack([left_held, ~left_held]) & compatible,
    )
    def colours(xyz: np.ndarray) -> np.ndarray:  # the two halves are of different materials
        return np.where(xyz[:, :1] > 0, [[40, 60, 200]], [[200, 60, 40]]).astype(np.uint8)

    return InstanceShard(
        class_name=class_name, instance_id=instance_id, tasks=TASKS,
        fused_cloud=points.astype(np.float32),
        fused_colours=colours(points), partial_colours=colours(np.concatenate(partial)),
        partial_points=np.concatenate(partial).astype(np.float32),
        partial_offsets=np.array([0, len(partial[0]), len(points)], dtype=np.int64),
        rgb=rgb, intrinsics=np.tile(np.eye(3), (views, 1, 1)), X_OC=np.tile(np.eye(4), (views, 1, 1)),
        X_OG=X_OG, widths=np.full(grasps, 0.04, dtype=np.float32),
        sampler_scores=rng.random(grasps).astype(np.float32), labels=labels, compatible=compatible,
        part_labels=part_labels, point_parts=point_parts, stable=stable,
    )


def write_synthetic_dataset(root: Path, instances_per_class: int = 2, seed: int = 0) -> Path:
    """Shards, index and splits of a tiny dataset (5 classes x instances_per_class, 4 tasks)."""
    rng = np.random.default_rng(seed)
    records = [
        write_shard(root, synthetic_shard(c, f"{c}_{k}", rng)) for c in CLASSES for k in range(instances_per_class)
    ]
    write_index(root, TASKS, records)
    from fg_drake.learning.dataset_format import read_index

    save_splits(root, make_splits(read_index(root), seed=seed), seed=seed)
    return root
