"""Knowledge layer speed: warm lookup + encoding of one (class, task, instruction), cold encoding of the base.

    python benchmarks/bench_knowledge.py [--paragraphs 3] [--cache DIR] [--base DIR]

Prints: base load time and size on disk, cold encoding throughput (texts/s) and the cache size it wrote,
and the warm per-item time (goal ≤ 5 ms), which is what a training data loader pays per item.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from fg_drake.knowledge.base import KnowledgeBase
from fg_drake.knowledge.encoders import EncodingCache, MiniLMEncoder
from fg_drake.knowledge.templates import TEMPLATES, instruction

MAX_LENGTH = {"class": 300, "task": 200, "instruction": 21}  # paper / GraspGPT token budgets


def folder_bytes(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--paragraphs", type=int, default=3, help="paragraphs per element and kind of knowledge")
    parser.add_argument("--cache", type=Path, default=None, help="encoding cache folder (default: a temp dir)")
    parser.add_argument("--base", type=Path, default=None, help="knowledge base folder (default: shipped)")
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()

    start = time.perf_counter()
    base = KnowledgeBase(args.base)
    load_s = time.perf_counter() - start
    classes, tasks = base.names("class"), base.names("task")
    print(f"knowledge base: {len(classes)} classes, {len(tasks)} tasks, {folder_bytes(base.folder) / 1e6:.2f} MB "
          f"on disk, loaded and validated in {load_s * 1e3:.0f} ms")
    if not classes or not tasks:
        raise SystemExit("the knowledge base needs at least one class and one task")

    start = time.perf_counter()
    encoder = MiniLMEncoder()
    print(f"MiniLM load: {time.perf_counter() - start:.2f} s")

    with tempfile.TemporaryDirectory() as tmp:
        cache = EncodingCache(args.cache or Path(tmp) / "encodings")
        texts: dict[str, list[str]] = {"class": [], "task": []}
        for kind, names in (("class", classes), ("task", tasks)):
            for name in names:
                for knowledge in ("semantic", "geometric"):
                    texts[kind] += base.paragraphs(name, kind, knowledge, args.paragraphs, seed=0)
        start = time.perf_counter()
        for kind, batch in texts.items():
            cache.encode(encoder, batch, MAX_LENGTH[kind])
        cold_s = time.perf_counter() - start
        n_texts = sum(map(len, texts.values()))
        print(f"cold encoding: {n_texts} paragraphs in {cold_s:.1f} s ({n_texts / cold_s:.1f} texts/s), "
              f"cache on disk {cache.size_bytes() / 1e6:.1f} MB")

        obj, task = classes[0], tasks[0]
        cache.encode(encoder, [instruction(obj, task, 0)], MAX_LENGTH["instruction"])
        drawn = {kind: base.paragraphs(name, kind, "semantic", args.paragraphs, seed=0)
                 for kind, name in (("class", obj), ("task", task))}
        warm = EncodingCache(cache.folder)  # a fresh process: first lookup reads disk, then memory
        times = []
        for i in range(args.repeats):
            start = time.perf_counter()
            assert base.has(obj, "class") and base.has(task, "task")
            warm.encode(encoder, [drawn["class"][i % args.paragraphs]], MAX_LENGTH["class"])
            warm.encode(encoder, [drawn["task"][i % args.paragraphs]], MAX_LENGTH["task"])
            warm.encode(encoder, [instruction(obj, task, 0)], MAX_LENGTH["instruction"])
            times.append(time.perf_counter() - start)
        print(f"warm lookup + encoding of (class, task, instruction): median {statistics.median(times) * 1e3:.2f} ms, "
              f"first (disk) {times[0] * 1e3:.2f} ms, max {max(times) * 1e3:.2f} ms (goal <= 5 ms); "
              f"{len(TEMPLATES)} templates")


if __name__ == "__main__":
    main()
