"""Trials on Ray: a local instance (``--workers N``) or an existing cluster (``--ray-address``).

Each worker loads the scenario from its file (with the same overrides) and builds its own TrialSetup once;
trials are independent given (seed, index), so the tallies equal a serial run's.
"""

from __future__ import annotations

import os
import socket
from collections.abc import Callable, Iterator
from pathlib import Path

from fg_drake.errors import FgDrakeError
from fg_drake.trials.records import TrialRecord

CONNECT_TIMEOUT_S = 3.0


def check_workers(workers: int, ray_address: str | None) -> None:
    """A local run cannot use more workers than the machine has cores; a cluster address must answer."""
    if ray_address is not None:
        check_reachable(ray_address)
    if workers < 1:
        raise FgDrakeError(f"--workers: must be at least 1, got {workers}")
    cores = os.cpu_count() or 1
    if ray_address is None and workers > cores:
        raise FgDrakeError(f"--workers {workers}: this machine has {cores} CPU cores; use at most {cores}")


def check_reachable(address: str) -> None:
    """Fail fast, with the address named, when nothing answers at a Ray cluster address (host:port)."""
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise FgDrakeError(f"--ray-address '{address}': expected HOST:PORT (for example 127.0.0.1:6379)")
    try:
        with socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT_S):
            pass
    except OSError as error:
        raise FgDrakeError(f"--ray-address '{address}': no Ray cluster reachable there ({error})") from None


def _init_ray(workers: int, ray_address: str | None):
    import ray

    env = {"env_vars": {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}}
    if ray_address is not None:
        ray.init(address=ray_address, runtime_env=env, log_to_driver=False)
    else:
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, runtime_env=env)
    return ray


class _Worker:
    """Holds one TrialSetup; runs trials by index and returns their records as JSON lines."""

    def __init__(self, scenario_path: str, overrides: dict, cache_dir: str):
        from fg_drake.scenario import load_scenario
        from fg_drake.trials.pick import TrialSetup
        from fg_drake.trials.runner import trial_function

        scenario = load_scenario(scenario_path, overrides)
        self._setup = TrialSetup.create(scenario, Path(cache_dir))
        self._run: Callable = trial_function(scenario)

    def run(self, index: int) -> str:
        return self._run(self._setup, index).to_json()


def run_on_ray(
    scenario_path: str, overrides: dict, cache_dir: Path, todo: list[int], workers: int, ray_address: str | None
) -> Iterator[TrialRecord]:
    """Yield records as workers finish them (not in index order)."""
    import json

    ray = _init_ray(workers, ray_address)
    try:
        from ray.util import ActorPool

        actor = ray.remote(num_cpus=1)(_Worker)
        pool = ActorPool([actor.remote(scenario_path, overrides, str(cache_dir)) for _ in range(workers)])
        for line in pool.map_unordered(lambda a, index: a.run.remote(index), todo):
            yield TrialRecord.from_dict(json.loads(line))
    finally:
        ray.shutdown()
