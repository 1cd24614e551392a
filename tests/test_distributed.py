"""Trials on Ray give the serial run's tallies; bad worker counts and dead addresses fail fast and clearly."""

import json
import time

import pytest
from recycled_items import records_without_times

from fg_drake.cli import main
from fg_drake.errors import FgDrakeError
from fg_drake.paths import scenarios_dir
from fg_drake.ray_cluster import check_reachable, check_workers


def test_more_workers_than_cores_is_refused():
    with pytest.raises(FgDrakeError, match="CPU cores"):
        check_workers(1000, None)


def test_unreachable_address_fails_fast():
    start = time.perf_counter()
    with pytest.raises(FgDrakeError, match="127.0.0.1:9"):
        check_reachable("127.0.0.1:9")
    assert time.perf_counter() - start < 5
    with pytest.raises(FgDrakeError, match="HOST:PORT"):
        check_reachable("nonsense")


def _tallies(out):
    settings = json.loads((out / "summary.json").read_text())["settings"]
    for entry in settings.values():
        entry.pop("mean_wall_seconds")
    return settings


def test_ray_tallies_equal_serial(tmp_path):
    """Each Ray worker process is replaced after one trial here (--trials-per-process 1)."""
    scenario = str(scenarios_dir() / "quickstart.yaml")
    assert main(["run", scenario, "--trials", "3", "--out", str(tmp_path / "serial")]) == 0
    assert main(["run", scenario, "--trials", "3", "--out", str(tmp_path / "ray"), "--workers", "2",
                 "--trials-per-process", "1"]) == 0
    assert _tallies(tmp_path / "serial") == _tallies(tmp_path / "ray")
    assert records_without_times(tmp_path / "serial") == records_without_times(tmp_path / "ray")
