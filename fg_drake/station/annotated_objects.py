"""Catalog and custom objects as scene objects: generate or load, export to SDF (cached), rest poses, labels."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fg_drake.errors import ScenarioError
from fg_drake.objects.catalog import generate, instances_per_class
from fg_drake.objects.custom import load_custom_object
from fg_drake.objects.model import AnnotatedObject
from fg_drake.objects.sdf_export import export_sdf, model_name
from fg_drake.objects.stable_poses import stable_poses
from fg_drake.scenario import ObjectConfig, Scenario
from fg_drake.station.scene_objects import SceneObject


def _load(config: ObjectConfig, scenario: Scenario, rng: np.random.Generator) -> AnnotatedObject:
    if config.source == "catalog":
        instance = config.instance if config.instance >= 0 else int(rng.integers(instances_per_class()))
        return generate(config.class_name, instance)
    folder = Path(config.path)
    if not folder.is_absolute():
        folder = Path(scenario.source_path).parent / folder
    if not folder.is_dir():
        raise ScenarioError(f"{scenario.source_path}: objects ({config.name}).path: no folder {folder}")
    return load_custom_object(folder)


def annotated_scene_object(
    config: ObjectConfig, scenario: Scenario, rng: np.random.Generator, cache_dir: Path
) -> SceneObject:
    """A SceneObject for a catalog or custom entry; its SDF is exported once into ``cache_dir``."""
    obj = _load(config, scenario, rng)
    sdf_path = export_sdf(obj, cache_dir / "objects")
    poses = stable_poses(obj)
    vertices = obj.combined_mesh().vertices
    radius = max(float(np.max(np.linalg.norm((vertices @ X[:2, :3].T) + X[:2, 3], axis=1))) for X, _ in poses)
    return SceneObject(
        name=config.name,
        body_name=model_name(obj),
        sdf_path=sdf_path,
        resting_poses=[X for X, _ in poses],
        resting_weights=[w for _, w in poses],
        radius=radius,
        class_name=obj.class_name,
        annotated=obj,
    )
