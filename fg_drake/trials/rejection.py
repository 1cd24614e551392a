"""What other reject thresholds would have done in TOG trials already run, read from their records.

By the score rule (``tog.rejection: score``) a trial rejects its instruction when the best task score over the
candidates is below ``tog.reject_threshold``; by the knowledge rule when the (class, task) pair's affordance
score (recorded as ``affordance``) is below the affordance check's threshold, its task is not a generic one
(``generic_task``) and the checkpoint did not train on the pair as compatible (``known_pair``). The ranking does
not depend on either, so the records answer for any threshold T of either rule, over the trials that passed
grounding:

- a compatible trial is kept when its value (best task score, or affordance) reaches T, and then passes
  perception when its top-ranked candidate is task-compatible by ground truth (``ranked_candidates``' label);
- an incompatible trial ("use the hammer to pour") passes when T rejects it. One with no candidate at all is
  never rejected by the score rule, as in the trials: the evaluator had nothing to score.

`fg-drake calibrate` reads the dataset's validation pairs (their build's poses and 25 grasps); this reads the
candidates the robot saw. Records written before ``best_task_score`` existed lack the labels of rejected
trials, and those before ``affordance`` its score; those trials are counted as left out.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from fg_drake.errors import FgDrakeError
from fg_drake.learning.calibration import TABLE_THRESHOLDS
from fg_drake.trials.records import TrialRecord
from fg_drake.trials.report import run_records
from fg_drake.trials.tog_config import REJECTIONS

KNOWLEDGE_THRESHOLDS = (-1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0)  # affordance scores are z-scores


@dataclass
class _Trial:
    compatible: bool
    value: float | None  # what the rule compares with T: the best task score (None: no candidate was scored)
    top_compatible: bool


@dataclass
class SweepRow:
    threshold: float
    compatible_kept: int
    compatible_first: int  # kept, with a compatible grasp ranked first: the perception stage passes
    incompatible_rejected: int


@dataclass
class RejectionSweep:
    compatible: int
    incompatible: int
    left_out: int  # grounded trials whose records cannot say (older records of rejected trials)
    rows: list[SweepRow]

    def to_dict(self) -> dict:
        return asdict(self)


def _trial(record: TrialRecord, rule: str) -> _Trial | None:
    """The trial as the sweep needs it; None when its records cannot say (see the module docstring)."""
    details = record.details
    rows = details.get("ranked_candidates") or []
    if rule == "knowledge":
        value = details.get("affordance")
        if value is None:
            return None
        if details.get("generic_task") or details.get("known_pair"):  # the check passes it whatever the threshold
            value = np.inf
    else:
        value = details.get("best_task_score", max((row[0] for row in rows), default=None))
        if value is None and details.get("candidates", 0) > 0:
            return None
    return _Trial(bool(details.get("compatible", True)), value, bool(rows and rows[0][2]))


def rejection_sweep(records: list[TrialRecord], thresholds: list[float], rule: str = "score") -> RejectionSweep:
    """Per threshold of ``rule``, over the grounded trials: compatible ones kept and passing perception,
    incompatible ones rejected."""
    if rule not in REJECTIONS:
        raise FgDrakeError(f"rejection rule '{rule}' is not one of {', '.join(REJECTIONS)}")
    grounded = [r for r in records if "perception" in r.stages]
    trials = [t for t in (_trial(r, rule) for r in grounded) if t is not None]
    compatible = [t for t in trials if t.compatible]
    incompatible = [t for t in trials if not t.compatible]
    rows = []
    for threshold in sorted(set(thresholds)):
        kept = [t for t in compatible if t.value is not None and t.value >= threshold]
        rows.append(SweepRow(threshold, len(kept), sum(t.top_compatible for t in kept),
                             sum(t.value is not None and t.value < threshold for t in incompatible)))
    return RejectionSweep(len(compatible), len(incompatible), len(grounded) - len(trials), rows)


def print_rejection_sweep(run_dirs: list[Path], thresholds: list[float], out: Path | None = None,
                          console: Console | None = None, rule: str = "score") -> RejectionSweep:
    """Read the runs' records (one checkpoint's: a held-out run and its commonsense-rejection run, say), print the
    sweep of ``rule`` over ``thresholds`` and the rule's default grid, and write it as JSON to ``out``."""
    console = console or Console()
    records = [record for run_dir in run_dirs for record in run_records(run_dir)]
    grid = KNOWLEDGE_THRESHOLDS if rule == "knowledge" else TABLE_THRESHOLDS
    sweep = rejection_sweep(records, [*grid, *thresholds], rule)
    what = "affordance threshold" if rule == "knowledge" else "reject threshold"
    table = Table(title=f"{what} over {sweep.compatible} compatible and {sweep.incompatible} incompatible "
                        f"grounded trials ({', '.join(str(d) for d in run_dirs)})")
    for column in ("threshold", "compatible kept", "kept, compatible grasp first", "incompatible rejected"):
        table.add_column(column, justify="right")
    for row in sweep.rows:
        mark = " ←" if row.threshold in thresholds else ""
        table.add_row(f"{row.threshold:.3f}{mark}", f"{row.compatible_kept}", f"{row.compatible_first}",
                      f"{row.incompatible_rejected}")
    console.print(table)
    if sweep.left_out:
        console.print(f"  {sweep.left_out} grounded trials left out: their records predate "
                      f"{'affordance' if rule == 'knowledge' else 'best_task_score'}")
    if out is not None:
        Path(out).write_text(json.dumps(sweep.to_dict(), indent=1) + "\n")
        console.print(f"sweep: {out}")
    return sweep
