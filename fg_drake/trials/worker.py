"""What a trial process runs: the scenario arrives as YAML text, its TrialSetup is built once per process.

The text is ``yaml_dump_typed`` of the loaded scenario (overrides included), so a child process or a Ray worker
runs exactly the scenario the parent loaded, without re-reading the file or re-applying overrides.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from fg_drake.scenario import Scenario

_SETUPS: dict[tuple[str, str], tuple[object, Callable]] = {}  # this process's (setup, trial function) per scenario


def scenario_text(scenario: Scenario) -> str:
    return yaml_dump_typed(scenario)


def run_trial_from_text(job: tuple[str, str, int]) -> str:
    """Trial ``index`` of the scenario ``text`` with its cache in ``cache_dir``; the record as a JSON line."""
    text, cache_dir, index = job
    key = (text, cache_dir)
    if key not in _SETUPS:
        from fg_drake.trials.pick import TrialSetup
        from fg_drake.trials.runner import trial_function

        scenario = yaml_load_typed(schema=Scenario, data=text)
        _SETUPS[key] = (TrialSetup.create(scenario, Path(cache_dir)), trial_function(scenario))
    setup, run = _SETUPS[key]
    return run(setup, index).to_json()
