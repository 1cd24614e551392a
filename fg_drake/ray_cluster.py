"""Starting or joining Ray for trials and dataset builds: checks that fail fast and clearly, and one init.

``--workers N`` starts a local instance with N CPUs (at most the machine's cores); ``--ray-address HOST:PORT``
joins an existing cluster, after a short TCP connect shows something answers there (ray.init would hang).
"""

from __future__ import annotations

import os
import socket

from fg_drake.errors import FgDrakeError

CONNECT_TIMEOUT_S = 3.0
WORKER_ENV = {"env_vars": {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}}


def check_reachable(address: str, timeout: float = CONNECT_TIMEOUT_S) -> None:
    """Raise FgDrakeError, naming the address, when nothing answers at HOST:PORT (or ray://HOST:PORT)."""
    host, _, port = address.split("://", 1)[-1].rpartition(":")
    if not host or not port.isdigit():
        raise FgDrakeError(f"--ray-address '{address}': expected HOST:PORT (for example 127.0.0.1:6379)")
    try:
        with socket.create_connection((host, int(port)), timeout=timeout):
            pass
    except OSError as error:
        raise FgDrakeError(f"--ray-address '{address}': no Ray cluster reachable there ({error})") from None


def check_workers(workers: int, ray_address: str | None) -> None:
    """A local run cannot use more workers than the machine has cores; a cluster address must answer."""
    if ray_address is not None:
        check_reachable(ray_address)
    if workers < 1:
        raise FgDrakeError(f"--workers: must be at least 1, got {workers}")
    cores = os.cpu_count() or 1
    if ray_address is None and workers > cores:
        raise FgDrakeError(f"--workers {workers}: this machine has {cores} CPU cores; use at most {cores}")


def init_ray(workers: int, ray_address: str | None) -> bool:
    """Start or join Ray unless it is already up; returns whether this call started it (then shut it down)."""
    import ray

    if ray.is_initialized():
        return False
    if ray_address is not None:
        ray.init(address=ray_address, runtime_env=WORKER_ENV, log_to_driver=False)
    else:
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, runtime_env=WORKER_ENV)
    return True
