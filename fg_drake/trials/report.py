"""Failure analysis of a run: failure modes by count, the worst cases, and wrist-view snapshots of failures.

A failure mode is the stage a trial failed at plus its reason with the numbers taken out ("object not lifted
(rose # cm)"), so trials that failed the same way count together. The worst cases come first by how
confidently wrong the system was: a task-incompatible top grasp that the evaluator scored high, then the
other failures in stage order. Each names its trial, seed and snapshot so it can be looked at or replayed
(`run_tog_trial(setup, trial, meshcat)` with the run's scenario reruns it exactly).
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from fg_drake.errors import FgDrakeError
from fg_drake.trials.records import STAGES, TrialRecord, failure_mode, read_records
from fg_drake.trials.tog_config import RANKINGS, ranking_scores

RECORDS_FILE = "trials.jsonl"
RERANKINGS = (*RANKINGS, "stability")  # tog.ranking's choices and TAG's (the sampler's score alone)


def _badness(record: TrialRecord) -> tuple[int, float]:
    stage = record.failed_stage
    return STAGES.index(stage) if stage in STAGES else len(STAGES), -float(record.details.get("top_score", 0.0))


def _ranking_census(entry: dict, record: TrialRecord) -> None:
    """Counts, over trials whose top grasp was judged, whether a task-compatible candidate was ranked first,
    lower, or offered at all: the ranker's misses against the sampler's; and, re-ranking the recorded candidates
    (task score, stability, ground truth) offline, how often each ranking would have put a compatible one first.
    Incompatible trials ("use the hammer to pour") have no compatible grasp to find; records of older runs lack
    the labels."""
    details = record.details
    if "compatible_candidates" not in details or not details.get("compatible", True):
        return
    rank = details["first_compatible_rank"]
    key = "none offered" if rank is None else "ranked first" if rank == 1 else "ranked lower"
    entry["ranking"][key] += 1
    rows = [row[:3] for row in details.get("ranked_candidates", [])]  # older runs: 3 columns, the third compatible and stable
    rows = np.asarray(rows, dtype=float).reshape(-1, 3)
    if len(rows):
        for name in RERANKINGS:
            score = rows[:, 1] if name == "stability" else ranking_scores(name, rows[:, 0], rows[:, 1])
            entry["rerank"][name] += int(rows[int(np.argmax(score)), 2])


def _failure_kind(record: TrialRecord) -> str:
    """What a failed trial lacked: its stage, and at perception whether the instruction was rejected (by either
    rule), there were no candidates, none was compatible, or a compatible one was ranked below the top."""
    if record.failed_stage != "perception":
        return record.failed_stage
    details = record.details
    if record.stages["perception"].reason.startswith("rejected"):
        return "rejected"
    if not details.get("candidates"):
        return "no candidate"
    if "compatible_candidates" not in details:
        return "perception"
    return "none compatible offered" if details["first_compatible_rank"] is None else "ranked lower"


def failure_report(records: list[TrialRecord], worst: int = 10) -> dict:
    """Failure modes by count per setting, where the first compatible candidate was ranked, what the failed
    trials lacked where a task-compatible grasp exists, and the ``worst`` failed trials (see the module
    docstring)."""
    settings: dict[str, dict] = {}
    for record in records:
        entry = settings.setdefault(record.setting, {"trials": 0, "failed": 0, "modes": Counter(),
                                                     "ranking": Counter(), "rerank": Counter(), "feasible": 0,
                                                     "where_feasible": Counter()})
        entry["trials"] += 1
        _ranking_census(entry, record)
        if record.details.get("feasible"):
            entry["feasible"] += 1
            if record.failed_stage is not None:
                entry["where_feasible"][_failure_kind(record)] += 1
        mode = failure_mode(record)
        if mode is not None:
            entry["failed"] += 1
            entry["modes"][mode] += 1
    failed = sorted((r for r in records if r.failed_stage is not None), key=_badness)
    cases = [{
        "trial": r.trial, "seed": r.seed, "setting": r.setting, "mode": failure_mode(r),
        "object": f"{r.object_class} ({r.object_instance})", "task": r.task, "instruction": r.instruction,
        "top_score": r.details.get("top_score"), "snapshot": r.details.get("snapshot", ""),
    } for r in failed[:worst]]
    return {
        "settings": {k: {**v, "modes": dict(v["modes"].most_common()), "ranking": dict(v["ranking"]),
                         "rerank": dict(v["rerank"]), "where_feasible": dict(v["where_feasible"].most_common())}
                     for k, v in settings.items()},
        "worst": cases,
    }


def run_records(run_dir: Path) -> list[TrialRecord]:
    """The trial records of a run folder written by `fg-drake run`."""
    path = Path(run_dir) / RECORDS_FILE
    if not path.is_file():
        raise FgDrakeError(f"{path}: no trial records (is {run_dir} a run folder written by `fg-drake run`?)")
    return read_records(path)


def print_report(run_dir: Path, worst: int = 10, console: Console | None = None) -> dict:
    """Read ``run_dir``/trials.jsonl and print the failure modes and the worst cases."""
    console = console or Console()
    report = failure_report(run_records(run_dir), worst)
    for setting, entry in report["settings"].items():
        table = Table(title=f"{setting}: {entry['failed']} of {entry['trials']} trials failed")
        table.add_column("failure mode")
        table.add_column("trials", justify="right")
        for mode, count in entry["modes"].items():
            table.add_row(mode, str(count))
        console.print(table)
        if entry["ranking"]:
            judged = sum(entry["ranking"].values())
            console.print(f"  first task-compatible candidate (ground truth), over the {judged} trials whose top grasp "
                          "was judged: " + ", ".join(f"{key} {count}" for key, count in sorted(entry["ranking"].items())))
        if entry["feasible"]:
            lost = entry["where_feasible"]
            console.print(f"  failed where a task-compatible grasp exists (ground truth): {sum(lost.values())} of "
                          f"{entry['feasible']}" + "".join(f", {kind} {count}" for kind, count in lost.items()))
        if entry["rerank"]:
            console.print("  the recorded candidates re-ranked offline, a compatible one first: "
                          + ", ".join(f"by {name} {entry['rerank'].get(name, 0)}" for name in RERANKINGS))
    if report["worst"]:
        console.print("[bold]worst cases[/bold] (replay: run_tog_trial(setup, trial, meshcat) on the run's scenario)")
    for case in report["worst"]:
        score = "" if case["top_score"] is None else f" top score {case['top_score']:.2f}"
        console.print(f"  trial {case['trial']} (seed {case['seed']}, {case['setting']}): {case['mode']}{score}\n"
                      f"    {case['object']}, task {case['task']}: \"{case['instruction']}\"\n"
                      f"    snapshot: {case['snapshot'] or '(none)'}")
    return report


def _project(points_W: np.ndarray, X_WC, camera) -> np.ndarray:
    """Pixel (column, row) of world points in the depth camera (its intrinsics; Drake's camera convention)."""
    from fg_drake.station.cameras import intrinsics

    info = intrinsics(camera)
    p_C = (np.asarray(points_W) - X_WC.translation()) @ X_WC.rotation().matrix()
    z = np.maximum(p_C[:, 2], 1e-6)
    return np.column_stack([info.focal_x() * p_C[:, 0] / z + info.center_x(),
                            info.focal_y() * p_C[:, 1] / z + info.center_y()])


def save_wrist_snapshot(path: Path, rgb: np.ndarray, ranked, X_WB, camera, title: str) -> Path:
    """PNG of the wrist view: the grounded segment's pixels, and the top grasp as its fingers and approach."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    X_WC = X_WB @ camera.MakeCameras()[1].core().sensor_pose_in_camera_body()
    figure, ax = plt.subplots(figsize=(6.4, 5.2))
    ax.imshow(np.asarray(rgb)[..., :3])
    target = ranked.target
    if target is not None:
        ax.scatter(target.pixels[:, 1], target.pixels[:, 0], s=0.2, c="cyan", alpha=0.25)
    if ranked.candidates:
        best = ranked.candidates[0]
        x, z, p = best.X_WG[:3, 0], best.X_WG[:3, 2], best.X_WG[:3, 3]
        half = best.width / 2
        tips = np.array([p + half * x, p - half * x, p + half * x - 0.04 * z, p - half * x - 0.04 * z,
                         p - 0.04 * z, p - 0.12 * z])
        uv = _project(tips, X_WC, camera)
        for a, b in ((0, 2), (1, 3), (2, 3), (4, 5)):
            ax.plot(uv[[a, b], 0], uv[[a, b], 1], color="yellow", linewidth=2)
        score = f" score {ranked.scores[0]:.2f}" if len(ranked.scores) else ""
        ax.text(uv[5, 0], uv[5, 1], score, color="yellow", fontsize=8)
    ax.set_title(title, fontsize=7, wrap=True)
    ax.set_axis_off()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=80, bbox_inches="tight")
    plt.close(figure)
    return path


def _draw(record: TrialRecord) -> tuple:
    return record.seed, record.trial, record.object_class, record.object_instance, record.task, record.instruction


def paired_outcomes(first: list[TrialRecord], other: list[TrialRecord]) -> dict:
    """Success of two runs on the trials they share (same seed, index and draw): how many only one of them
    passed, and the exact two-sided McNemar p-value of that split (a binomial test on the discordant trials), so
    that "B beats A by 5 of 200" can be told from noise; and from how many (class, task) pairs the discordant
    trials come: a small pool draws the same pair again, such trials are not independent, and the p-value then
    overstates the evidence. Trials drawn differently are counted, not paired."""
    from scipy.stats import binomtest

    theirs = {_draw(r): r.success for r in other}
    pairs = [(r.success, theirs[_draw(r)], (r.object_class, r.task)) for r in first if _draw(r) in theirs]
    only_first = sum(a and not b for a, b, _ in pairs)
    only_other = sum(b and not a for a, b, _ in pairs)
    discordant = only_first + only_other
    return {"paired": len(pairs), "unpaired": len(first) + len(other) - 2 * len(pairs),
            "both": sum(a and b for a, b, _ in pairs), "only_first": only_first, "only_other": only_other,
            "discordant_pairs": len({unit for a, b, unit in pairs if a != b}),
            "p_value": binomtest(only_first, discordant).pvalue if discordant else 1.0}


def print_paired(pair: dict, first_dir: Path, console: Console) -> None:
    """One line for :func:`paired_outcomes`' result, or why nothing was paired."""
    if not pair["paired"]:
        console.print(f"{pair['run']}: no trial drawn as in {first_dir} (another seed or scenario): not paired")
        return
    console.print(f"{pair['run']} against {first_dir}, {pair['paired']} paired trials: both succeed {pair['both']}, "
                  f"only the first {pair['only_first']}, only this one {pair['only_other']} (McNemar exact p = "
                  f"{pair['p_value']:.3f}; the discordant trials draw {pair['discordant_pairs']} (class, task) pairs)"
                  + (f"; {pair['unpaired']} trials unpaired" if pair["unpaired"] else ""))


def side_by_side(run_dirs: list[Path], out_dir: Path | None = None, console: Console | None = None) -> dict:
    """One tally table over several runs (say FoundationGrasp, TAG and GraspGPT on the same scenario and seed):
    a row per setting/method, then each later run paired with the first trial by trial (:func:`paired_outcomes`).
    When two runs share a setting (before and after a change), their rows are told apart by the run folder;
    ``out_dir`` gets the summary.json and the PNG."""
    from fg_drake.trials.plots import plot_tally
    from fg_drake.trials.tally import print_tally, tally, wide_console

    console = console or wide_console()
    runs = [(Path(run_dir), run_records(run_dir)) for run_dir in run_dirs]
    owners = Counter(setting for _, records in runs for setting in {r.setting for r in records})
    records = []
    for run_dir, its_records in runs:
        for record in its_records:
            if owners[record.setting] > 1:
                record.setting = f"{record.setting} ({run_dir})"
            records.append(record)
    summary = {"runs": [str(d) for d in run_dirs], "settings": tally(sorted(records, key=lambda r: r.trial)),
               "paired": [paired_outcomes(runs[0][1], its_records) | {"run": str(run_dir)}
                          for run_dir, its_records in runs[1:]]}
    title = "side by side: " + ", ".join(Path(d).name for d in run_dirs)
    print_tally(summary["settings"], title, console)
    for pair in summary["paired"]:
        print_paired(pair, runs[0][0], console)
    if out_dir is not None:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "summary.json").write_text(json.dumps(summary, indent=2))
        console.print(f"summary: {out_dir / 'summary.json'}\nplot: {plot_tally(summary['settings'], out_dir / 'summary.png', title)}")
    return summary
