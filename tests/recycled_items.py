"""Helpers of tests/test_recycled.py and tests/test_distributed.py: a spawned child imports these by name, so this is
kept free of heavy imports and each child starts in well under a second."""

import json
import os
import time
from pathlib import Path


def pid_of(item: int) -> tuple[int, int]:
    return item, os.getpid()


def note_pid_and_sleep(path: str) -> None:
    """Write this process's id to ``path``, then sleep: a trial that outlives a killed run."""
    Path(path).write_text(str(os.getpid()))
    time.sleep(60)


def fail_on_two(item: int) -> int:
    if item == 2:
        raise ValueError("item 2 is bad")
    return item


def records_without_times(out: Path) -> list[dict]:
    """A run's trial records in trial order, without the wall-clock times that differ between runs."""
    records = sorted((json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()),
                     key=lambda r: r["trial"])
    for record in records:
        record.pop("wall_seconds")
        for stage in record["stages"].values():
            stage.pop("seconds", None)
    return records
