"""Trials on Ray: a local instance (``--workers N``) or an existing cluster (``--ray-address``).

Each trial is a Ray task; a worker process builds the scenario's TrialSetup on its first trial and keeps it.
After ``per_process`` trials Ray replaces the worker (``max_calls``), which frees what pydrake leaks per trial
(see fg_drake.trials.recycled). Trials are independent given (seed, index), so the tallies equal a serial run's.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

from fg_drake.ray_cluster import init_ray
from fg_drake.trials.records import TrialRecord
from fg_drake.trials.worker import run_trial_from_text


def run_on_ray(text: str, cache_dir: Path, todo: list[int], workers: int, ray_address: str | None,
               per_process: int) -> Iterator[TrialRecord]:
    """Yield the records of trials ``todo`` of the scenario ``text`` as workers finish them (not in index order);
    ``per_process`` 0 keeps each worker for the whole run."""
    import json

    import ray

    started = init_ray(workers, ray_address)
    try:
        task = ray.remote(num_cpus=1, max_calls=per_process)(run_trial_from_text)
        pending = [task.remote((text, str(cache_dir), index)) for index in todo]
        while pending:
            finished, pending = ray.wait(pending, num_returns=1)
            yield TrialRecord.from_dict(json.loads(ray.get(finished[0])))
    finally:
        if started:
            ray.shutdown()
