"""Load a user's own object from a folder with ``object.yaml`` (format in docs/objects.md).

Users bring meshes from anywhere, so every input is checked here and a mistake ends in one FgDrakeError naming
the file and key, not in a failure deep inside Drake. Two repairs are made with a warning rather than an error:
a non-watertight mesh whose holes cannot be filled is replaced by its convex hull, and an inside-out mesh is
flipped.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
import yaml

from fg_drake.errors import FgDrakeError
from fg_drake.objects.model import AnnotatedObject

UNITS: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001}
MESH_SUFFIXES = (".obj", ".stl", ".ply")
WHOLE = "whole"
_KEYS = {"class", "instance", "parts", "mesh", "units", "scale", "mass", "density", "colors"}
_SIZE_RANGE = (0.005, 2.0)  # m: an object outside this is almost surely a units mistake


class ObjectYamlError(FgDrakeError):
    """A problem in one key of an ``object.yaml`` file."""

    def __init__(self, file: Path, key: str, problem: str):
        super().__init__(f"{file}: key '{key}': {problem}")


def load_custom_object(folder: str | Path) -> AnnotatedObject:
    """The AnnotatedObject described by ``folder/object.yaml``, meshes scaled to metres."""
    folder = Path(folder)
    file = folder / "object.yaml"
    if not file.is_file():
        raise FgDrakeError(f"{file}: not found (a custom object folder needs an object.yaml)")
    try:
        spec = yaml.safe_load(file.read_text())
    except yaml.YAMLError as error:
        raise FgDrakeError(f"{file}: not valid YAML ({error})") from None
    if not isinstance(spec, dict):
        raise FgDrakeError(f"{file}: expected a mapping of keys, got {type(spec).__name__}")
    unknown = sorted(set(spec) - _KEYS)
    if unknown:
        raise ObjectYamlError(file, unknown[0], f"unknown key (allowed: {', '.join(sorted(_KEYS))})")

    class_name = spec.get("class")
    if not isinstance(class_name, str) or not class_name.strip():
        raise ObjectYamlError(file, "class", "required: the object's class name, e.g. 'mug'")
    scale = _scale(file, spec)
    part_files, annotated = _part_files(file, spec)
    parts = {name: _load_mesh(file, key, folder / rel, scale) for name, (key, rel) in part_files.items()}
    _check_size(file, "scale" if "scale" in spec else "units", parts)

    mass = _positive(file, spec, "mass")
    density = _positive(file, spec, "density")
    if mass is not None and density is not None:
        raise ObjectYamlError(file, "mass", "give either mass or density, not both")
    colors = _colors(file, spec.get("colors"), parts)
    return AnnotatedObject(
        class_name=class_name.strip().lower(),
        instance_id=str(spec.get("instance", folder.name)),
        parts=parts,
        density=density if density is not None else AnnotatedObject.density,
        mass=mass,
        color_rgba=colors,
        annotated=annotated,
    )


def _scale(file: Path, spec: dict[str, Any]) -> float:
    if "units" in spec and "scale" in spec:
        raise ObjectYamlError(file, "scale", "give either units or scale, not both")
    if "scale" in spec:
        scale = spec["scale"]
        if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not scale > 0:
            raise ObjectYamlError(
                file, "scale", f"must be a positive number (metres per mesh unit), got {scale!r}"
            )
        return float(scale)
    units = spec.get("units", "m")
    if units not in UNITS:
        raise ObjectYamlError(file, "units", f"must be one of {', '.join(UNITS)}, got {units!r}")
    return UNITS[units]


def _part_files(file: Path, spec: dict[str, Any]) -> tuple[dict[str, tuple[str, str]], bool]:
    """Part name -> (yaml key, relative mesh path), and whether the object is part-annotated."""
    if ("parts" in spec) == ("mesh" in spec):
        raise ObjectYamlError(
            file, "parts", "give either parts (name: mesh file) or a single mesh, one of them"
        )
    if "mesh" in spec:
        if not isinstance(spec["mesh"], str):
            raise ObjectYamlError(file, "mesh", "must be a mesh file name")
        return {WHOLE: ("mesh", spec["mesh"])}, False
    parts = spec["parts"]
    if not isinstance(parts, dict) or not parts:
        raise ObjectYamlError(file, "parts", "must map part names to mesh files, e.g. {handle: handle.obj}")
    for name, rel in parts.items():
        if not isinstance(name, str) or not isinstance(rel, str):
            raise ObjectYamlError(file, f"parts.{name}", "part name and mesh file must both be strings")
    return {name: (f"parts.{name}", rel) for name, rel in parts.items()}, True


def _load_mesh(file: Path, key: str, path: Path, scale: float) -> trimesh.Trimesh:
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise ObjectYamlError(
            file, key, f"{path.name}: unsupported mesh format (use {', '.join(MESH_SUFFIXES)})"
        )
    if not path.is_file():
        raise ObjectYamlError(file, key, f"mesh file {path} not found")
    try:
        mesh = trimesh.load(path, force="mesh", process=True)
    except Exception as error:  # noqa: BLE001 (trimesh raises many types for unreadable files)
        raise ObjectYamlError(file, key, f"cannot read mesh {path.name} ({error})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ObjectYamlError(file, key, f"mesh {path.name} has no triangles")
    mesh.apply_scale(scale)
    return _repaired(file, key, path, mesh)


def _repaired(file: Path, key: str, path: Path, mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """A closed, outward-facing mesh with volume; convex hull as the documented repair for open meshes."""
    if not mesh.is_watertight:
        trimesh.repair.fill_holes(mesh)
    if not mesh.is_watertight:
        warnings.warn(
            f"{file}: key '{key}': {path.name} is not watertight; using its convex hull", stacklevel=3
        )
        mesh = mesh.convex_hull
    if mesh.volume < 0:
        warnings.warn(f"{file}: key '{key}': {path.name} faces point inward; flipped", stacklevel=3)
        mesh.invert()
    if not mesh.volume > 1e-6 * float(np.max(mesh.extents)) ** 3:
        raise ObjectYamlError(file, key, f"mesh {path.name} encloses no volume (flat or degenerate)")
    return mesh


def _check_size(file: Path, key: str, parts: dict[str, trimesh.Trimesh]) -> None:
    extent = float(np.max(trimesh.util.concatenate(list(parts.values())).extents))
    low, high = _SIZE_RANGE
    if not low <= extent <= high:
        raise ObjectYamlError(
            file,
            "units",
            f"object is {extent:.4g} m across after scaling; expected {low}-{high} m (wrong units?)",
        )


def _positive(file: Path, spec: dict[str, Any], key: str) -> float | None:
    if key not in spec:
        return None
    value = spec[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise ObjectYamlError(file, key, f"must be a positive number, got {value!r}")
    return float(value)


def _colors(
    file: Path, colors: Any, parts: dict[str, trimesh.Trimesh]
) -> dict[str, tuple[float, float, float, float]]:
    if colors is None:
        return {}
    if not isinstance(colors, dict):
        raise ObjectYamlError(file, "colors", "must map part names to [r, g, b] or [r, g, b, a] in 0..1")
    result: dict[str, tuple[float, float, float, float]] = {}
    for part, rgba in colors.items():
        if part not in parts:
            raise ObjectYamlError(file, f"colors.{part}", f"unknown part (parts are {', '.join(parts)})")
        values = rgba if isinstance(rgba, list) else None
        if (
            values is None
            or len(values) not in (3, 4)
            or not all(isinstance(v, (int, float)) and 0 <= v <= 1 for v in values)
        ):
            raise ObjectYamlError(
                file, f"colors.{part}", f"must be [r, g, b] or [r, g, b, a] in 0..1, got {rgba!r}"
            )
        result[part] = tuple(float(v) for v in (*values, 1.0)[:4])
    return result
