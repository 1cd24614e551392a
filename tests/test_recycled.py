"""Long runs recycle their trial processes (pydrake leaks every station diagram) without changing any record."""

import os

import pytest
from recycled_items import fail_on_two, pid_of, records_without_times
from rich.console import Console

from fg_drake.errors import ScenarioError
from fg_drake.paths import scenarios_dir
from fg_drake.scenario import load_scenario
from fg_drake.trials.recycled import map_in_fresh_processes
from fg_drake.trials.runner import run_trials


def test_a_fresh_process_every_n_items():
    results = list(map_in_fresh_processes(pid_of, range(5), per_process=2))
    assert [item for item, _ in results] == [0, 1, 2, 3, 4]
    pids = [pid for _, pid in results]
    assert os.getpid() not in pids
    assert pids[0] == pids[1] and pids[2] == pids[3]
    assert len({pids[0], pids[2], pids[4]}) == 3


def test_a_failing_item_raises_after_the_finished_ones():
    seen: list[int] = []
    with pytest.raises(ValueError, match="item 2 is bad"):
        seen.extend(map_in_fresh_processes(fail_on_two, range(5), per_process=10))  # appends item by item
    assert seen == [0, 1]


def test_recycled_trials_equal_in_process_ones(tmp_path):
    path = scenarios_dir() / "quickstart.yaml"
    quiet = Console(quiet=True)
    here = load_scenario(path, {"trials.count": 2, "trials.trials_per_process": 0})
    run_trials(here, tmp_path / "here", console=quiet)
    recycled = load_scenario(path, {"trials.count": 2, "trials.trials_per_process": 1, "random_seed": 7})
    recycled.random_seed = here.random_seed  # set after loading: the children get this scenario, not the file's
    run_trials(recycled, tmp_path / "recycled", console=quiet)
    assert records_without_times(tmp_path / "here") == records_without_times(tmp_path / "recycled")


def test_negative_trials_per_process_is_refused():
    with pytest.raises(ScenarioError, match="trials.trials_per_process"):
        load_scenario(scenarios_dir() / "quickstart.yaml", {"trials.trials_per_process": -1})
