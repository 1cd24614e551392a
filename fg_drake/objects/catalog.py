"""The catalog of procedural, part-annotated object classes (names as in :data:`fg_drake.vocabulary.CLASSES`).

``generate(class, instance, seed)`` draws an instance's overall size from the class's real-object ranges, lets the
family generator build named parts, then puts the object in its frame O: +z up in the canonical resting pose,
origin at the bottom centre of the bounding box. The result depends only on (class, instance, seed).
"""

from __future__ import annotations

import difflib
import zlib

import numpy as np
import trimesh

from fg_drake.errors import FgDrakeError
from fg_drake.objects.generators import ALL_CLASSES
from fg_drake.objects.generators.base import ClassInfo
from fg_drake.objects.model import AnnotatedObject
from fg_drake.objects.shapes import to_trimesh
from fg_drake.vocabulary import slug

__all__ = ["ClassInfo", "class_info", "generate", "instances_per_class", "list_classes"]

_INSTANCES_PER_CLASS = 8
_AXES = {"length": 0, "width": 1, "height": 2}
# A generator builds to the drawn extents up to rounding of ends and rims; the final fit scales by at most this.
_MAX_FIT = 0.15

_REGISTRY: dict[str, ClassInfo] = {info.name: info for info in ALL_CLASSES}


def list_classes() -> list[str]:
    """The catalog's class names, sorted."""
    return sorted(_REGISTRY)


def instances_per_class() -> int:
    """How many instances each class offers for datasets and splits (instance ids 0 .. n-1)."""
    return _INSTANCES_PER_CLASS


def class_info(name: str) -> ClassInfo:
    """The class's description; an unknown name raises FgDrakeError listing close matches."""
    info = _REGISTRY.get(name)
    if info is None:
        close = difflib.get_close_matches(name, list(_REGISTRY), n=4, cutoff=0.5)
        hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
        raise FgDrakeError(f"unknown object class '{name}' (not in the catalog of {len(_REGISTRY)} classes){hint}")
    return info


def _rng(name: str, instance: int, seed: int) -> np.random.Generator:
    return np.random.default_rng([zlib.crc32(name.encode()), instance, seed])


def generate(class_name: str, instance: int, seed: int = 0) -> AnnotatedObject:
    """Instance ``instance`` of ``class_name`` (id like "mug_003"), deterministic for (class, instance, seed)."""
    info = class_info(class_name)
    if instance < 0 or seed < 0:
        raise FgDrakeError(f"instance and seed must be >= 0 (got instance={instance}, seed={seed})")
    rng = _rng(class_name, instance, seed)
    size = {key: float(rng.uniform(low, high)) for key, (low, high) in info.dimensions.items()}
    parts = info.generator(rng, size)
    if tuple(parts) != info.parts:
        raise RuntimeError(f"generator for '{class_name}' made parts {tuple(parts)}, expected {info.parts}")
    meshes = {name: to_trimesh(part.solid) for name, part in parts.items()}
    _to_object_frame(class_name, meshes, size)
    volumes = {name: float(mesh.volume) for name, mesh in meshes.items()}
    mass = sum(parts[name].material.density * volume for name, volume in volumes.items())
    return AnnotatedObject(
        class_name=class_name,
        instance_id=f"{slug(class_name)}_{instance:03d}",
        parts=meshes,
        density=mass / sum(volumes.values()),
        mass=mass,
        color_rgba={name: part.material.rgba for name, part in parts.items()},
    )


def _to_object_frame(class_name: str, meshes: dict[str, trimesh.Trimesh], size: dict[str, float]) -> None:
    """Move the bottom centre of the bounding box to the origin and fit the drawn extents exactly."""
    bounds = trimesh.util.concatenate(list(meshes.values())).bounds
    offset = -np.array([(bounds[0, 0] + bounds[1, 0]) / 2.0, (bounds[0, 1] + bounds[1, 1]) / 2.0, bounds[0, 2]])
    scale = np.ones(3)
    extents = bounds[1] - bounds[0]
    for key, target in size.items():
        axis = _AXES[key]
        scale[axis] = target / extents[axis]
        if abs(scale[axis] - 1.0) > _MAX_FIT:
            raise RuntimeError(f"generator for '{class_name}' built {key} {extents[axis]:.4f} m for {target:.4f} m")
    transform = np.diag([*scale, 1.0]) @ trimesh.transformations.translation_matrix(offset)
    for mesh in meshes.values():
        mesh.apply_transform(transform)
