"""Trials on Ray: a local instance (``--workers N``) or an existing cluster (``--ray-address``).

Each worker loads the scenario from its file (with the same overrides) and builds its own TrialSetup once;
trials are independent given (seed, index), so the tallies equal a serial run's.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

from fg_drake.ray_cluster import init_ray
from fg_drake.trials.records import TrialRecord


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

    import ray

    started = init_ray(workers, ray_address)
    try:
        from ray.util import ActorPool

        actor = ray.remote(num_cpus=1)(_Worker)
        pool = ActorPool([actor.remote(scenario_path, overrides, str(cache_dir)) for _ in range(workers)])
        for line in pool.map_unordered(lambda a, index: a.run.remote(index), todo):
            yield TrialRecord.from_dict(json.loads(line))
    finally:
        if started:
            ray.shutdown()
