"""Evaluator latency (25 and 100 candidates) for the fast and faithful configurations side by side, and
training throughput, measured in one run on this machine. Prints the figures and the fast/faithful ratios.

Latency is one robot-time scoring call: encode the object (cloud, image, pre-encoded texts) once and
score all candidates against it. Text encoding is not included (the knowledge layer caches it).

    python benchmarks/bench_evaluator.py [--threads N] [--repeats R] [--train-batch B]

With ``--dataset DIR`` (a SimTaskGrasp folder, splits included) it also measures training throughput on real
data: balanced batches of held-out-class fold 0 through the trainer's loader (cloud resampling, augmentation,
text lookups and the optimiser step all counted), with the MiniLM encoder through ``--text-cache``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace

import numpy as np
import torch
from scipy.spatial.transform import Rotation

from fg_drake.learning.evaluator import (
    EvaluatorConfig,
    GraspScorer,
    ObjectInputs,
    TokenBatch,
    count_parameters,
    foundationgrasp,
    preset,
)

TEXT_DIM = 384  # MiniLM
TOKENS = {"instruction": 12, "object": 100, "task": 80}
IMAGE_SIZE = 128


def object_inputs(config: EvaluatorConfig, batch: int, rng: np.random.Generator) -> ObjectInputs:
    def text(length: int) -> TokenBatch:
        return TokenBatch(torch.from_numpy(rng.standard_normal((batch, length, TEXT_DIM), dtype=np.float32)),
                          torch.ones(batch, length, dtype=torch.bool))

    points = rng.standard_normal((batch, config.num_points, 3)).astype(np.float32) * [0.1, 0.02, 0.02]
    return ObjectInputs(
        points=torch.from_numpy(points.astype(np.float32)),
        colours=torch.from_numpy(rng.random((batch, config.num_points, 3 * config.point_colour), dtype=np.float32)),
        image=torch.from_numpy(rng.random((batch, 3, IMAGE_SIZE, IMAGE_SIZE), dtype=np.float32)),
        instruction=text(TOKENS["instruction"]), object_semantic=text(TOKENS["object"]),
        task_semantic=text(TOKENS["task"]), object_geometric=text(1), task_geometric=text(1),
        class_ids=torch.zeros(batch, dtype=torch.long), task_ids=torch.zeros(batch, dtype=torch.long),
        class_words=text(1).tokens[:, 0], task_words=text(1).tokens[:, 0],
    )


def grasps(batch: int, count: int, rng: np.random.Generator) -> torch.Tensor:
    X = np.tile(np.eye(4), (batch, count, 1, 1))
    X[..., :3, :3] = Rotation.random(batch * count, random_state=rng).as_matrix().reshape(batch, count, 3, 3)
    X[..., :3, 3] = rng.normal(0, 0.05, (batch, count, 3))
    return torch.from_numpy(X).float()


def median_seconds(fn, repeats: int, warmup: bool = True) -> float:
    if warmup:
        fn()  # allocator and oneDNN kernel warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def latency(model: GraspScorer, objects: ObjectInputs, X_OG: torch.Tensor, repeats: int,
            warmup: bool) -> tuple[float, float]:
    """(encode + score, score only with a cached encoding) in seconds."""
    with torch.inference_mode():
        total = median_seconds(lambda: model.score_grasps(model.encode_object(objects), X_OG), repeats, warmup)
        encoding = model.encode_object(objects)
        score_only = median_seconds(lambda: model.score_grasps(encoding, X_OG), repeats, warmup=False)
    return total, score_only


def train_throughput(model: GraspScorer, objects: ObjectInputs, X_OG: torch.Tensor, steps: int) -> float:
    """Samples per second of full optimiser steps (forward, BCE, backward, Adam)."""
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-4, weight_decay=1e-4)
    labels = (torch.arange(len(X_OG)) % 2).float()
    model.train()

    def step() -> None:
        loss = torch.nn.functional.binary_cross_entropy_with_logits(model(objects, X_OG), labels)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()

    seconds = median_seconds(step, steps)
    model.eval()
    return len(X_OG) / seconds


def real_data_throughput(dataset: str, text_cache: str | None, samples: int, configs: list[str]
                         ) -> dict[str, float]:
    """Samples per second of one capped epoch of ``fg-drake train`` per evaluator config on real data."""
    import tempfile
    from pathlib import Path

    from fg_drake.knowledge.base import KnowledgeBase
    from fg_drake.knowledge.encoders import EncodingCache, MiniLMEncoder
    from fg_drake.knowledge.templates import random_instruction
    from fg_drake.learning.text_features import TextFeatures
    from fg_drake.learning.train import TrainConfig, Trainer

    features = TextFeatures(MiniLMEncoder(), EncodingCache(text_cache or Path(dataset) / ".text_cache"))
    result = {}
    for name in configs:
        config = TrainConfig(epochs=1, max_samples_per_epoch=samples, max_val_pairs=0)
        with tempfile.TemporaryDirectory() as out:
            trainer = Trainer("foundationgrasp", name, "class", 0, Path(dataset), Path(out), preset(name), config,
                              features, KnowledgeBase(), random_instruction)
            result[name] = trainer.train_epoch(progress=False)["samples_per_s"]
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=None, help="torch intra-op threads (default: torch's)")
    parser.add_argument("--repeats", type=int, default=5, help="timed repeats of the fast model")
    parser.add_argument("--faithful-repeats", type=int, default=1, help="timed repeats of the faithful model")
    parser.add_argument("--train-batch", type=int, default=8, help="batch of the throughput measurement")
    parser.add_argument("--train-steps", type=int, default=2)
    parser.add_argument("--dataset", default=None, help="SimTaskGrasp folder: also time training on real data")
    parser.add_argument("--text-cache", default=None, help="text feature cache for --dataset")
    parser.add_argument("--train-samples", type=int, default=64, help="samples of the real-data epoch")
    parser.add_argument("--real-configs", nargs="+", choices=("fast", "faithful"), default=["fast"],
                        help="configs timed on real data (each encodes its texts once into the cache)")
    args = parser.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    rows = {}
    for name in ("fast", "faithful"):
        config = replace(preset(name), text_dim=TEXT_DIM)
        model = foundationgrasp(config).eval()
        objects = object_inputs(config, 1, rng)
        repeats = args.repeats if name == "fast" else args.faithful_repeats
        row = {"params": count_parameters(model)}
        for count in (25, 100):  # the slow faithful model warms up once, on the first measurement
            warmup = name == "fast" or count == 25
            row[count] = latency(model, objects, grasps(1, count, rng), repeats, warmup)
        batch = object_inputs(config, args.train_batch, rng)
        row["train"] = train_throughput(model, batch, grasps(args.train_batch, 1, rng)[:, 0], args.train_steps)
        rows[name] = row
        print(f"{name:9s} params {row['params']:,}  25 grasps {row[25][0]:.3f} s (score only {row[25][1]:.3f} s)"
              f"  100 grasps {row[100][0]:.3f} s (score only {row[100][1]:.3f} s)"
              f"  training {row['train']:.1f} samples/s (batch {args.train_batch})", flush=True)
    fast, faithful = rows["fast"], rows["faithful"]
    print(f"threads {torch.get_num_threads()}")
    for count in (25, 100):
        print(f"{count} candidates: fast {fast[count][0]:.3f} s vs faithful {faithful[count][0]:.3f} s "
              f"-> fast is {faithful[count][0] / fast[count][0]:.1f}x faster")
    print(f"training throughput: fast {fast['train']:.1f} vs faithful {faithful['train']:.1f} samples/s "
          f"-> {fast['train'] / faithful['train']:.1f}x")
    if args.dataset:
        real = real_data_throughput(args.dataset, args.text_cache, args.train_samples, args.real_configs)
        rates = ", ".join(f"{name} {rate:.1f} samples/s" for name, rate in real.items())
        print(f"training on {args.dataset} (class fold 0, {args.train_samples} samples, batch 32): {rates}")


if __name__ == "__main__":
    main()
