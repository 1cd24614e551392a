"""Trial outcome records: one JSON line per finished trial, appended as it ends, so a killed run resumes.

A record says, stage by stage, whether the trial passed and why not; later stages of a failed trial are absent.
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import json
import re
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from fg_drake.errors import FgDrakeError, PhysicsDiverged

REJECTED = "rejected"  # the perception outcome of a trial whose instruction was rejected (knowledge or score rule)
ENDED_AFTER = "ended_after"  # details key: the stage a trial was told to end after (tog.end_after), if not the last
STAGES = ("grounding", "perception", "planning", "action", "manipulation")


@dc.dataclass
class StageOutcome:
    passed: bool
    reason: str = ""
    seconds: float = 0.0


@dc.dataclass
class TrialRecord:
    """What happened in one trial (the DESIGN's outcome record)."""

    scenario: str
    seed: int
    trial: int
    setting: str = "task_agnostic"
    object_class: str = ""
    object_instance: str = ""
    task: str = ""
    instruction: str = ""
    stages: dict[str, StageOutcome] = dc.field(default_factory=dict)
    chosen_grasp: dict | None = None
    details: dict = dc.field(default_factory=dict)
    wall_seconds: float = 0.0
    sim_seconds: float = 0.0

    @property
    def success(self) -> bool:
        """Every stage passed and the trial reached its end: the action, a correct commonsense rejection, or the
        stage it was told to end after."""
        if not self.stages or not all(s.passed for s in self.stages.values()):
            return False
        perception = self.stages.get("perception")
        ended = self.details.get(ENDED_AFTER)
        return ("action" in self.stages or (perception is not None and perception.reason == REJECTED)
                or (ended is not None and ended in self.stages))

    @property
    def failed_stage(self) -> str | None:
        for name, outcome in self.stages.items():
            if not outcome.passed:
                return name
        return None

    def record(self, stage: str, passed: bool, reason: str = "", seconds: float = 0.0) -> bool:
        self.stages[stage] = StageOutcome(passed, reason, round(seconds, 4))
        return passed

    def choose_grasp(self, X_WG: np.ndarray, width: float, score: float, **extra) -> None:
        """Keep the executed grasp in the record (rounded: the records are read by people and diffed)."""
        self.chosen_grasp = {"X_WG": np.round(X_WG, 5).tolist(), "width": round(float(width), 5),
                             "score": round(float(score), 4), **extra}

    def to_json(self) -> str:
        data = dc.asdict(self)
        data["success"] = self.success
        return json.dumps(data)

    @classmethod
    def from_dict(cls, data: dict) -> TrialRecord:
        data = dict(data)
        data.pop("success", None)
        data["stages"] = {k: StageOutcome(**v) for k, v in data.get("stages", {}).items()}
        return cls(**data)


@contextlib.contextmanager
def divergence_recorded(record: TrialRecord, stages: tuple[str, ...]) -> Iterator[None]:
    """Inside: a diverged simulation fails the first of ``stages`` not yet recorded, and the trial ends there
    (its process, and the run, go on)."""
    try:
        yield
    except PhysicsDiverged as error:
        stage = next((s for s in stages if s not in record.stages), stages[-1])
        record.record(stage, False, str(error))


_NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


def failure_mode(record: TrialRecord) -> str | None:
    """'stage: reason' of the first failed stage with numbers replaced by '#', so that alike failures group;
    None for a trial that did not fail."""
    stage = record.failed_stage
    if stage is None:
        return None
    return f"{stage}: {_NUMBER.sub('#', record.stages[stage].reason) or '(no reason given)'}"


def read_records(path: Path) -> list[TrialRecord]:
    """All complete records in a trials.jsonl; a torn last line (killed mid-write) is ignored."""
    if not path.exists():
        return []
    records = []
    lines = path.read_text().splitlines()
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            records.append(TrialRecord.from_dict(json.loads(line)))
        except (json.JSONDecodeError, TypeError) as error:
            if number == len(lines):
                break
            raise FgDrakeError(f"{path}:{number}: not a trial record ({error})") from None
    return records


def append_record(path: Path, record: TrialRecord) -> None:
    """Append one record and flush it to disk before the next trial starts."""
    with path.open("a") as stream:
        stream.write(record.to_json() + "\n")
        stream.flush()
