"""The paper's baselines, as context encoders plugged into the shared grasp scorer (same point encoder,
same head, same loss), plus TAG, which learns nothing.

- TAG: the task-agnostic sampler's own score is the prediction.
- SGN: learned class and task embeddings from the training vocabulary; a novel name gets the unknown row.
- SGN+we: word embeddings of the class and task names from the offline text encoder.
- GCNGrasp-ow: a class-task graph (edges: pairs with a positive grasp in training), a two-layer GCN on the
  name embeddings; a novel node is linked to its nearest known node of the same kind by cosine similarity.
- GraspGPT: semantic knowledge only, i.e. the TGE with the geometric branch switched off.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import torch
from torch import nn

from fg_drake.errors import FgDrakeError
from fg_drake.learning.evaluator import EvaluatorConfig, GraspScorer, ObjectInputs, foundationgrasp

METHODS: tuple[str, ...] = ("foundationgrasp", "graspgpt", "sgn", "sgn_we", "gcngrasp_ow", "tag")
LEARNED: tuple[str, ...] = tuple(m for m in METHODS if m != "tag")
EMBED_DIM = 64


@dataclass(frozen=True)
class KnownConcepts:
    """What training saw: class and task names (id = position + 1; 0 is unknown) and positive pairs."""

    classes: tuple[str, ...]
    tasks: tuple[str, ...]
    pairs: tuple[tuple[str, str], ...]

    def class_id(self, name: str) -> int:
        return self.classes.index(name) + 1 if name in self.classes else 0

    def task_id(self, name: str) -> int:
        return self.tasks.index(name) + 1 if name in self.tasks else 0

    def to_dict(self) -> dict[str, list]:
        return {"classes": list(self.classes), "tasks": list(self.tasks), "pairs": [list(p) for p in self.pairs]}

    @staticmethod
    def from_dict(data: dict[str, list]) -> KnownConcepts:
        return KnownConcepts(tuple(data["classes"]), tuple(data["tasks"]), tuple(tuple(p) for p in data["pairs"]))


def sampler_score_prediction(sampler_scores: np.ndarray) -> np.ndarray:
    """TAG: rank grasps by the task-agnostic sampler's own score (the same for every task)."""
    return np.asarray(sampler_scores, dtype=float)


def part_oracle_prediction(part_labels: np.ndarray, sampler_scores: np.ndarray) -> np.ndarray:
    """The ceiling of part knowledge (a reference row, not a method): the grasps whose pads touch only the task's
    parts (the shard's part_labels) first, each group in the sampler's order. What is left below 100 % is the
    stability the sampler's score does not predict."""
    return (np.asarray(part_labels) == 1) + np.asarray(sampler_scores, dtype=float)


class LabelEmbedding(nn.Module):
    """SGN's context: learned embeddings of the class and task ids (row 0 = unknown)."""

    def __init__(self, known: KnownConcepts) -> None:
        super().__init__()
        self.classes = nn.Embedding(len(known.classes) + 1, EMBED_DIM)
        self.tasks = nn.Embedding(len(known.tasks) + 1, EMBED_DIM)
        self.out_dim = 2 * EMBED_DIM

    def forward(self, obj: ObjectInputs) -> torch.Tensor:
        return torch.cat([self.classes(obj.class_ids), self.tasks(obj.task_ids)], dim=-1)


class WordEmbedding(nn.Module):
    """SGN+we's context: projected text-encoder embeddings of the class and task names."""

    def __init__(self, text_dim: int) -> None:
        super().__init__()
        self.project = nn.Sequential(nn.Linear(2 * text_dim, 2 * EMBED_DIM), nn.ReLU(inplace=True))
        self.out_dim = 2 * EMBED_DIM

    def forward(self, obj: ObjectInputs) -> torch.Tensor:
        return self.project(torch.cat([obj.class_words, obj.task_words], dim=-1))


def normalised_adjacency(adjacency: torch.Tensor) -> torch.Tensor:
    """D^-1/2 (A + I) D^-1/2, the GCN propagation matrix."""
    a = adjacency + torch.eye(adjacency.shape[0], dtype=adjacency.dtype, device=adjacency.device)
    d = a.sum(dim=1).rsqrt()
    return d[:, None] * a * d[None, :]


class GraphEmbedding(nn.Module):
    """GCNGrasp-ow's context: GCN embeddings of the item's class and task nodes in the open-world graph.

    Known nodes carry their name embeddings as buffers (saved with the checkpoint). Per batch, each distinct
    novel name is added as a node with one edge to its most similar known node of the same kind.
    """

    def __init__(self, known: KnownConcepts, text_dim: int) -> None:
        super().__init__()
        self.known = known
        n_c, n_t = len(known.classes), len(known.tasks)
        adjacency = torch.zeros(n_c + n_t, n_c + n_t)
        for c, t in known.pairs:
            if c in known.classes and t in known.tasks:
                i, j = known.classes.index(c), n_c + known.tasks.index(t)
                adjacency[i, j] = adjacency[j, i] = 1.0
        self.register_buffer("adjacency", adjacency)
        self.register_buffer("class_vectors", torch.zeros(n_c, text_dim))
        self.register_buffer("task_vectors", torch.zeros(n_t, text_dim))
        self.layer1 = nn.Linear(text_dim, 2 * EMBED_DIM)
        self.layer2 = nn.Linear(2 * EMBED_DIM, EMBED_DIM)
        self.out_dim = 2 * EMBED_DIM

    def set_name_vectors(self, class_vectors: torch.Tensor, task_vectors: torch.Tensor) -> None:
        """Fill the known nodes' features (name embeddings from the text encoder) before training."""
        self.class_vectors.copy_(class_vectors)
        self.task_vectors.copy_(task_vectors)

    def forward(self, obj: ObjectInputs) -> torch.Tensor:
        n_c = len(self.known.classes)
        features = [self.class_vectors, self.task_vectors]
        adjacency = self.adjacency
        nodes = []
        for ids, words, known_vectors, offset in (
            (obj.class_ids, obj.class_words, self.class_vectors, 0),
            (obj.task_ids, obj.task_words, self.task_vectors, n_c),
        ):
            node = (ids - 1 + offset).clone()
            novel = ids == 0
            if novel.any():
                unique, inverse = torch.unique(words[novel], dim=0, return_inverse=True)
                nearest = torch.cosine_similarity(unique[:, None], known_vectors[None], dim=-1).argmax(dim=1)
                base = adjacency.shape[0]
                grown = adjacency.new_zeros(base + len(unique), base + len(unique))
                grown[:base, :base] = adjacency
                rows = torch.arange(base, base + len(unique), device=adjacency.device)
                grown[rows, nearest + offset] = grown[nearest + offset, rows] = 1.0
                adjacency = grown
                features.append(unique)
                node[novel] = base + inverse
            nodes.append(node)
        propagate = normalised_adjacency(adjacency)
        h = torch.relu(propagate @ self.layer1(torch.cat(features, dim=0)))
        h = propagate @ self.layer2(h)
        return torch.cat([h[nodes[0]], h[nodes[1]]], dim=-1)


def build_model(
    method: str,
    config: EvaluatorConfig,
    known: KnownConcepts,
    name_vectors: tuple[torch.Tensor, torch.Tensor] | None = None,
) -> GraspScorer:
    """A learned method's model; TAG has none (see :func:`sampler_score_prediction`).

    ``name_vectors`` (class and task name embeddings, in ``known`` order) seed the graph baseline's nodes;
    a loaded checkpoint restores them instead.
    """
    if method == "foundationgrasp":
        return foundationgrasp(config)
    if method == "graspgpt":
        return foundationgrasp(replace(config, geometric=False, semantic=True))
    if method == "sgn":
        return GraspScorer(replace(config, geometric=False), LabelEmbedding(known))
    if method == "sgn_we":
        return GraspScorer(replace(config, geometric=False), WordEmbedding(config.text_dim))
    if method == "gcngrasp_ow":
        graph = GraphEmbedding(known, config.text_dim)
        if name_vectors is not None:
            graph.set_name_vectors(*name_vectors)
        return GraspScorer(replace(config, geometric=False), graph)
    raise FgDrakeError(f"method must be one of {LEARNED} (tag learns nothing), got '{method}'")
