"""The one place that finds the data files fg_drake ships (robot models, scenarios, knowledge, checkpoints).

In a source checkout (editable install) they live at the repository root; in a wheel they are copied into
``fg_drake/_data``. Every other module asks here instead of building relative paths.
"""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent


@cache
def _root_for(name: str) -> Path:
    for candidate in (_PACKAGE_DIR / "_data" / name, _PACKAGE_DIR.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"fg_drake data folder '{name}' not found next to {_PACKAGE_DIR}")


def models_dir() -> Path:
    """Folder holding package.xml and the robot/environment models (package name ``fg_drake``)."""
    return _root_for("models")


def scenarios_dir() -> Path:
    """Folder of the shipped scenario YAML files."""
    return _root_for("scenarios")


def package_data(*parts: str) -> Path:
    """A file inside the fg_drake Python package itself (knowledge base, annotation tables)."""
    return _PACKAGE_DIR.joinpath(*parts)


def user_cache_dir() -> Path:
    """fg_drake's cache root (derived data only: convex hulls, resting poses, LLM answers):
    $FG_DRAKE_CACHE_DIR, else $XDG_CACHE_HOME/fg_drake, else ~/.cache/fg_drake."""
    if os.environ.get("FG_DRAKE_CACHE_DIR"):
        return Path(os.environ["FG_DRAKE_CACHE_DIR"]).expanduser()
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache").expanduser() / "fg_drake"
