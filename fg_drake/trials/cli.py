"""`fg-drake run SCENARIO`: the main job."""

from __future__ import annotations

import argparse
from pathlib import Path

from fg_drake.errors import FgDrakeError
from fg_drake.trials.tog_config import END_AFTER, HELD_OUT_PARTS, METHODS, TogConfig


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("run", help="run a scenario's trials and print the stage tallies")
    parser.add_argument("scenario", type=Path, help="scenario YAML (see docs/scenario.md)")
    parser.add_argument("--trials", type=int, help="number of trials (overrides trials.count)")
    parser.add_argument("--seed", type=int, help="random seed (overrides random_seed)")
    parser.add_argument("--out", type=Path, help="output folder (overrides trials.output_dir)")
    parser.add_argument("--only", type=parse_trial_ids, metavar="IDS", help="run only these trials (e.g. 3,18,40-45), "
                        "each drawn exactly as in the whole run: rerun a run's failures after a change and compare "
                        "them with `fg-drake compare`; each must be below the trial count")
    parser.add_argument("--trials-per-process", type=int, help="trials a process runs before a fresh one replaces "
                        "it; 0 runs all in one (overrides trials.trials_per_process)")
    parser.add_argument("--method", choices=METHODS, help="TOG scenarios: score with this method instead "
                        "(overrides tog.method; the default output folder gets _METHOD appended)")
    parser.add_argument("--checkpoint", help="TOG scenarios: the checkpoint of --method (overrides tog.checkpoint)")
    parser.add_argument("--end-after", choices=END_AFTER, help="TOG scenarios: end each trial after this stage "
                        "(perception: no planning or physics after it; overrides tog.end_after)")
    parser.add_argument("--pool", choices=HELD_OUT_PARTS, help="TOG scenarios: draw from this part of what the "
                        "checkpoint held out (test, or validation for choosing a ranking or a checkpoint); overrides "
                        "tog.classes_from / tasks_from where the scenario draws from one of them (the default "
                        "output folder gets _POOL appended)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="settings",
                        help="override any scenario key by its dotted name, the value read as YAML (repeatable; "
                        "e.g. --set sampler.rim_pinch=true --set tog.distractors=[2,4]); the flags above win")
    parser.add_argument("--meshcat", action="store_true", help="show the run live in meshcat (localhost)")
    parser.add_argument("--workers", type=int, default=1, help="run trials on a local Ray instance with N workers")
    parser.add_argument("--ray-address", help="run trials on an existing Ray cluster at HOST:PORT")
    parser.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from fg_drake.ray_cluster import check_workers
    from fg_drake.scenario import load_scenario
    from fg_drake.trials.runner import run_trials, start_meshcat

    check_workers(args.workers, args.ray_address)

    overrides = parse_settings(args.settings)
    if args.trials is not None:
        if args.trials < 1:
            raise FgDrakeError(f"--trials: must be at least 1, got {args.trials}")
        overrides["trials.count"] = args.trials
    if args.seed is not None:
        overrides["random_seed"] = args.seed
    if args.trials_per_process is not None:
        overrides["trials.trials_per_process"] = args.trials_per_process
    for flag, key in (("method", "tog.method"), ("checkpoint", "tog.checkpoint"), ("end_after", "tog.end_after")):
        if getattr(args, flag) is not None:
            overrides[key] = getattr(args, flag)
    if any(key.startswith("tog.") for key in overrides) or args.pool:
        tog = load_scenario(args.scenario).tog
        if tog is None:
            raise FgDrakeError(f"{args.scenario}: --method / --checkpoint / --end-after / --pool / --set tog.* need "
                               "a scenario with a tog section")
        if args.pool:
            overrides.update(pool_overrides(tog, args.pool, args.scenario))
    scenario = load_scenario(args.scenario, overrides)
    suffix = "".join(f"_{value}" for value in (args.method, args.pool) if value)
    out_dir = args.out or Path(scenario.trials.output_dir + suffix)
    meshcat = None
    if args.meshcat:
        meshcat = start_meshcat()
        print(f"meshcat: {meshcat.web_url()}")
    run_trials(scenario, out_dir, meshcat, workers=args.workers, ray_address=args.ray_address, only=args.only)
    return 0


def parse_trial_ids(text: str) -> list[int]:
    """``3,18,40-45`` as sorted unique trial indices; a malformed item is an error naming it."""
    ids = set()
    for item in text.split(","):
        low, dash, high = item.strip().partition("-")
        if not low.isdigit() or (dash and not high.isdigit()) or (dash and int(high) < int(low)):
            raise argparse.ArgumentTypeError(f"'{item}' is not a trial index or a range LOW-HIGH (in '{text}')")
        ids.update(range(int(low), int(high if dash else low) + 1))
    return sorted(ids)


def parse_settings(settings: list[str]) -> dict:
    """``--set KEY=VALUE`` items as overrides; each value is read as YAML (true, 0.5, [2, 4], a string)."""
    import yaml

    overrides = {}
    for item in settings:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise FgDrakeError(f"--set '{item}': expected KEY=VALUE, e.g. sampler.rim_pinch=true")
        try:
            overrides[key.strip()] = yaml.safe_load(text)
        except yaml.YAMLError as error:
            raise FgDrakeError(f"--set '{item}': the value is not valid YAML ({error})") from None
    return overrides


def pool_overrides(tog: TogConfig, part: str, scenario: Path) -> dict:
    """tog.classes_from / tasks_from set to ``part`` where the scenario draws from test or validation."""
    keys = [key for key in ("classes_from", "tasks_from") if getattr(tog, key) in HELD_OUT_PARTS]
    if not keys:
        raise FgDrakeError(f"{scenario}: --pool needs tog.classes_from or tog.tasks_from to be one of "
                           f"{', '.join(HELD_OUT_PARTS)} (they are {tog.classes_from} and {tog.tasks_from})")
    return {f"tog.{key}": part for key in keys}
