"""Run a scenario's trials: progress, one JSON line per finished trial, a summary, and resume after a kill."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from pathlib import Path

import yaml
from pydrake.geometry import Meshcat, MeshcatParams
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from fg_drake.errors import FgDrakeError
from fg_drake.ray_cluster import check_workers
from fg_drake.scenario import Scenario
from fg_drake.trials.distributed import run_on_ray
from fg_drake.trials.pick import TrialSetup, run_pick_trial
from fg_drake.trials.plots import plot_tally
from fg_drake.trials.records import TrialRecord, append_record, read_records
from fg_drake.trials.recycled import map_in_fresh_processes
from fg_drake.trials.tally import print_tally, tally, wide_console
from fg_drake.trials.tog_config import run_checkpoint
from fg_drake.trials.worker import run_trial_from_text, scenario_text

RECORDS_FILE, SUMMARY_FILE, PLOT_FILE = "trials.jsonl", "summary.json", "summary.png"
SCENARIO_FILE = "scenario.yaml"  # the scenario the folder's trials ran, overrides included
INPUTS_FILE = "inputs.json"  # SHA-256 of the files that scenario names (its TOG checkpoint)
# what a resumed run may change: how many trials, how processes are recycled, where the file and folder are
RESUMABLE_KEYS = ("source_path", "trials.count", "trials.trials_per_process", "trials.output_dir")


def start_meshcat() -> Meshcat:
    """Meshcat bound to localhost only."""
    params = MeshcatParams()
    params.host = "localhost"
    return Meshcat(params)


def _resume(path: Path) -> list[TrialRecord]:
    """Finished records; a torn last line from a killed run is dropped from the file too."""
    records = read_records(path)
    if path.exists() and len([l for l in path.read_text().splitlines() if l.strip()]) != len(records):
        path.write_text("".join(r.to_json() + "\n" for r in records))
    return records


class _TagsAsKeys(yaml.SafeLoader):
    """Reads Drake's tagged YAML (``!Rpy``, ``!UniformDiscrete``) with each tag as a key "!" of its mapping."""


def _tag_as_key(loader: yaml.SafeLoader, tag: str, node: yaml.Node) -> object:
    if isinstance(node, yaml.MappingNode):
        return {"!": tag, **loader.construct_mapping(node, deep=True)}
    if isinstance(node, yaml.SequenceNode):
        return loader.construct_sequence(node, deep=True)
    return loader.construct_scalar(node)


_TagsAsKeys.add_multi_constructor("!", _tag_as_key)


def _flat(data: object, prefix: str = "") -> dict[str, object]:
    if not isinstance(data, dict):
        return {prefix: data}
    flat: dict[str, object] = {}
    for key, value in data.items():
        flat.update(_flat(value, f"{prefix}.{key}" if prefix else str(key)))
    return flat


def check_same_scenario(out_dir: Path, scenario: Scenario, finished: bool) -> None:
    """Record the scenario a folder's trials run; a resumed run (``finished`` trials there) must run the same
    one, up to ``RESUMABLE_KEYS``, or its trials would mix draws or settings with those already there."""
    path, text = out_dir / SCENARIO_FILE, scenario_text(scenario)
    if finished and path.is_file():
        recorded, current = (
            {k: v for k, v in _flat(yaml.load(t, Loader=_TagsAsKeys)).items() if k not in RESUMABLE_KEYS}
            for t in (path.read_text(), text)
        )
        changed = sorted(k for k in set(recorded) | set(current) if recorded.get(k) != current.get(k))
        if changed:
            key = changed[0]
            raise FgDrakeError(f"{path}: the trials in {out_dir} ran another scenario ({key}: {recorded.get(key)!r} "
                               f"there, {current.get(key)!r} now, {len(changed)} keys differ); run into another "
                               "--out folder, or with the same settings")
    path.write_text(text)
    _check_same_inputs(out_dir, scenario, finished)


def input_fingerprints(scenario: Scenario) -> dict[str, dict[str, str]]:
    """The files a scenario names but does not hold, by key: path and SHA-256. A checkpoint replaced under the same
    name is another model, which the scenario's text alone would not show."""
    if scenario.tog is None or (checkpoint := run_checkpoint(scenario.tog)) is None:
        return {}
    from fg_drake.learning.calibration import file_sha256

    return {"tog.checkpoint": {"path": str(checkpoint), "sha256": file_sha256(checkpoint)}}


def _check_same_inputs(out_dir: Path, scenario: Scenario, finished: bool) -> None:
    """Record the input files' fingerprints; a resumed run must read the same files as its finished trials."""
    path, current = out_dir / INPUTS_FILE, input_fingerprints(scenario)
    if finished and path.is_file():
        recorded = json.loads(path.read_text())
        for key in sorted(set(recorded) | set(current)):
            before, now = recorded.get(key, {}), current.get(key, {})
            if before.get("sha256") != now.get("sha256"):
                raise FgDrakeError(f"{now.get('path', before.get('path'))} ({key}): the file changed since the trials "
                                   f"in {out_dir} ran (sha256 {before.get('sha256', 'none')[:12]} there, "
                                   f"{now.get('sha256', 'none')[:12]} now); run into another --out folder, or "
                                   "restore the file")
    path.write_text(json.dumps(current, indent=1))


def trial_function(scenario: Scenario) -> Callable[..., TrialRecord]:
    """The kind of trial a scenario asks for: manipulation, task-oriented grasping, or a task-agnostic pick."""
    if scenario.manipulation:
        from fg_drake.manipulation.trial import run_manipulation_trial

        return run_manipulation_trial
    if scenario.tog is not None:
        from fg_drake.trials.tog import run_tog_trial

        return run_tog_trial
    return run_pick_trial


def run_trials(
    scenario: Scenario,
    out_dir: Path,
    meshcat: Meshcat | None = None,
    console: Console | None = None,
    workers: int = 1,
    ray_address: str | None = None,
    only: list[int] | None = None,
) -> dict:
    """Run trials 0..count-1 (or those of ``only``) that are not yet in ``out_dir``/trials.jsonl; return the
    summary. Trial i draws its scene from (seed, i) alone, so a subset runs exactly as in the whole run.

    With ``workers`` > 1 or a ``ray_address`` the trials run on Ray. Every worker process, local or on Ray, runs
    at most ``trials.trials_per_process`` trials (see fg_drake.trials.recycled).
    """
    console = console or wide_console()
    check_workers(workers, ray_address)
    distributed = workers > 1 or ray_address is not None
    if distributed and meshcat is not None:
        raise FgDrakeError("--meshcat shows one local simulation; it cannot be combined with --workers or --ray-address")
    wanted = range(scenario.trials.count) if only is None else only
    beyond = [i for i in wanted if i >= scenario.trials.count]
    if beyond:
        raise FgDrakeError(f"--only: trial {beyond[0]} is not below the trial count {scenario.trials.count} "
                           "(trials.count, --trials)")
    out_dir.mkdir(parents=True, exist_ok=True)
    records_path = out_dir / RECORDS_FILE
    records = _resume(records_path)
    check_same_scenario(out_dir, scenario, finished=bool(records))
    done = {r.trial for r in records}
    todo = [i for i in wanted if i not in done]
    if done:
        console.print(f"resuming: {len(done)} trials already in {records_path}, {len(todo)} to run")
    cache_dir = out_dir / "cache"
    per_process = scenario.trials.trials_per_process
    if distributed:
        stream = run_on_ray(scenario_text(scenario), cache_dir, todo, workers, ray_address, per_process)
    elif meshcat is None and 0 < per_process < len(todo):
        stream = _run_recycled(scenario, cache_dir, todo, per_process)
    else:
        stream = _run_serial(scenario, cache_dir, todo, meshcat)
    columns = (TextColumn("[bold]trials"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TextColumn("{task.description}"))
    with Progress(*columns, console=console, transient=False) as progress:
        task = progress.add_task("", total=len(todo))
        for record in stream:
            append_record(records_path, record)
            records.append(record)
            wins = sum(r.success for r in records)
            progress.update(task, advance=1, description=f"success {wins}/{len(records)}")
    records.sort(key=lambda r: r.trial)
    summary = {"scenario": scenario.source_path, "seed": scenario.random_seed, "settings": tally(records)}
    (out_dir / SUMMARY_FILE).write_text(json.dumps(summary, indent=2))
    title = f"{Path(scenario.source_path).name} (seed {scenario.random_seed})"
    print_tally(summary["settings"], title, console)
    plot = plot_tally(summary["settings"], out_dir / PLOT_FILE, title)
    console.print(f"records: {records_path}\nsummary: {out_dir / SUMMARY_FILE}\nplot: {plot}")
    if scenario.manipulation:
        from fg_drake.manipulation.report import print_manipulation_table, save_manipulation_summary

        print_manipulation_table(records, console)
        table_json, table_png = save_manipulation_summary(records, out_dir)
        console.print(f"manipulation table: {table_json}, {table_png}")
    return summary


def _run_recycled(scenario: Scenario, cache_dir: Path, todo: list[int], per_process: int) -> Iterator[TrialRecord]:
    """Trials in order in a child process replaced every ``per_process`` trials (meshcat runs stay in this one)."""
    text = scenario_text(scenario)
    jobs = [(text, str(cache_dir), index) for index in todo]
    for line in map_in_fresh_processes(run_trial_from_text, jobs, per_process):
        yield TrialRecord.from_dict(json.loads(line))


def _run_serial(scenario: Scenario, cache_dir: Path, todo: list[int], meshcat: Meshcat | None) -> Iterator[TrialRecord]:
    """Set up now (so a bad scenario fails before the progress bar), then yield records one trial at a time."""
    setup = TrialSetup.create(scenario, cache_dir)
    run = trial_function(scenario)

    def records() -> Iterator[TrialRecord]:
        for index in todo:
            if meshcat is not None:
                meshcat.Delete()
            yield run(setup, index, meshcat)

    return records()
