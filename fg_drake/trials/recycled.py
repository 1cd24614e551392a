"""Run a function over items in a child process that is replaced every N items.

Why: with pydrake 1.51 a diagram that holds Python LeafSystems is never freed (a reference cycle through C++
ownership, drake #22515 / #24162), so a process grows by every trial's station (about 20 MB for a pick trial,
100 MB for a task-oriented one). A fresh process every N trials returns that memory to the system.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from typing import TypeVar

Item = TypeVar("Item")
Result = TypeVar("Result")


def map_in_fresh_processes(fn: Callable[[Item], Result], items: Iterable[Item], per_process: int) -> Iterator[Result]:
    """Yield fn(item) in the items' order, computed in a spawned child that is replaced after ``per_process`` items.

    ``fn`` must be importable by name (a module-level function). An exception in the child is raised here, at its
    item, after the items before it were yielded; items not yet started are cancelled. One pool per chunk of
    items, not ``max_tasks_per_child``: with Python 3.11 a pool that replaces its worker itself hangs.
    """
    if per_process < 1:
        raise ValueError(f"per_process must be at least 1, got {per_process}")
    items = list(items)
    context = multiprocessing.get_context("spawn")
    for start in range(0, len(items), per_process):
        pool = ProcessPoolExecutor(max_workers=1, mp_context=context, initializer=_exit_with_parent,
                                   initargs=(os.getpid(),))
        try:
            futures = [pool.submit(fn, item) for item in items[start:start + per_process]]
            for future in futures:
                yield future.result()
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _exit_with_parent(parent: int) -> None:
    """Pool initializer: when the run is killed (SIGTERM or SIGKILL skip its clean-up), the child notices that it
    was orphaned within a second and exits, instead of simulating its trial on for minutes."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()
