"""Checkpoints: a dict of tensors and plain values, written atomically and read with weights_only=True.

``weights_only`` refuses pickled code, so a checkpoint from elsewhere cannot run anything on load; the
method's configuration travels as a JSON string inside the same file.
"""

from __future__ import annotations

import json
import pickle
import zipfile
from pathlib import Path
from typing import Any

import torch

from fg_drake.errors import FgDrakeError

FORMAT = "fg_drake.checkpoint"
VERSION = 1


def save_checkpoint(path: Path, *, meta: dict[str, Any], model: dict[str, torch.Tensor],
                    optimizer: dict[str, Any] | None = None, scheduler: dict[str, Any] | None = None) -> Path:
    """Write model (+ optimizer/scheduler) state dicts and JSON-able ``meta`` (method, configs, epoch ...)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {"format": FORMAT, "version": VERSION, "meta": json.dumps(meta), "model": model}
    if optimizer is not None:
        payload["optimizer"] = optimizer
    if scheduler is not None:
        payload["scheduler"] = scheduler
    tmp = path.with_name(path.name + ".tmp")
    torch.save(payload, tmp)
    tmp.replace(path)
    return path


def load_checkpoint(path: Path) -> dict[str, Any]:
    """Read a checkpoint; ``meta`` comes back as a dict. Missing or corrupt files are FgDrakeErrors naming it."""
    path = Path(path)
    if not path.is_file():
        raise FgDrakeError(f"checkpoint {path} is missing")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except (RuntimeError, EOFError, OSError, ValueError, zipfile.BadZipFile, pickle.UnpicklingError) as error:
        raise FgDrakeError(f"checkpoint {path} is corrupt or not a torch file: {error}") from error
    if not isinstance(payload, dict) or payload.get("format") != FORMAT or "model" not in payload:
        raise FgDrakeError(f"checkpoint {path} is not an fg_drake checkpoint")
    if payload.get("version") != VERSION:
        raise FgDrakeError(f"checkpoint {path} has version {payload.get('version')}, this fg_drake reads {VERSION}")
    try:
        payload["meta"] = json.loads(payload["meta"])
    except (KeyError, TypeError, json.JSONDecodeError) as error:
        raise FgDrakeError(f"checkpoint {path} has no readable 'meta' entry: {error}") from error
    return payload
