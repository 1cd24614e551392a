"""Long runs recycle their trial processes (pydrake leaks every station diagram) without changing any record."""

import os
import subprocess
import sys
import time
from pathlib import Path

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


def test_a_killed_run_leaves_no_trial_process_behind(tmp_path):
    """SIGKILL the parent (no clean-up runs): its child, mid-item, exits on its own within seconds."""
    note = tmp_path / "child.pid"
    code = ("import sys; sys.path.insert(0, sys.argv[1]); from recycled_items import note_pid_and_sleep; "
            "from fg_drake.trials.recycled import map_in_fresh_processes; "
            "list(map_in_fresh_processes(note_pid_and_sleep, [sys.argv[2]], per_process=1))")
    parent = subprocess.Popen([sys.executable, "-c", code, str(Path(__file__).parent), str(note)])
    try:
        deadline = time.monotonic() + 60
        while not (note.is_file() and note.read_text()) and time.monotonic() < deadline:
            time.sleep(0.1)
        child = int(note.read_text())
    finally:
        parent.kill()
        parent.wait()
    deadline = time.monotonic() + 10
    while _alive(child) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _alive(child), f"trial process {child} outlived its killed run"


def _alive(pid: int) -> bool:
    """Running, not gone or a zombie (an orphan's exit is reaped by whatever adopted it, maybe never here)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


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
