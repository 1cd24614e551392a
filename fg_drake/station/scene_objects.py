"""Objects a scenario places on the table: simple primitives, part-annotated catalog objects, custom folders.

Every source ends as a :class:`SceneObject`: an SDF to parse, the name of its body, the resting poses it may be
dropped in, and (for annotated objects) the AnnotatedObject that ground-truth labels need.
"""

from __future__ import annotations

import dataclasses as dc
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from fg_drake.errors import ScenarioError
from fg_drake.scenario import ObjectConfig, Scenario

FRICTION = 0.8


@dc.dataclass
class SceneObject:
    """One object model ready to add to a plant."""

    name: str  # model instance name in the plant
    body_name: str
    sdf_text: str | None = None  # inline SDF (primitives)
    sdf_path: Path | None = None  # exported file (catalog, custom)
    resting_poses: list[np.ndarray] = dc.field(default_factory=list)  # X_TO 4x4 with z_min = 0 on the table
    resting_weights: list[float] = dc.field(default_factory=list)
    radius: float = 0.05  # m, footprint radius used to keep objects apart
    class_name: str = ""
    annotated: object | None = None  # fg_drake.objects.model.AnnotatedObject where parts are known


def _inertia_box(mass: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    return mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12, mass * (x * x + y * y) / 12


def _primitive_geometry(obj: ObjectConfig) -> tuple[str, tuple[float, float, float], float, float]:
    """SDF geometry element, principal inertia, footprint radius and height for a primitive."""
    m = obj.mass
    if obj.shape == "box":
        x, y, z = obj.size
        return f"<box><size>{x} {y} {z}</size></box>", _inertia_box(m, x, y, z), 0.5 * np.hypot(x, y), z
    if obj.shape == "cylinder":
        r, length = obj.size
        i_xy = m * (3 * r * r + length * length) / 12
        return (
            f"<cylinder><radius>{r}</radius><length>{length}</length></cylinder>",
            (i_xy, i_xy, m * r * r / 2),
            r,
            length,
        )
    (r,) = obj.size
    i = 2 * m * r * r / 5
    return f"<sphere><radius>{r}</radius></sphere>", (i, i, i), r, 2 * r


def primitive_object(obj: ObjectConfig) -> SceneObject:
    """An SDF box/cylinder/sphere; its frame O has its origin at the bottom centre so z_min = 0."""
    geometry, (ixx, iyy, izz), radius, height = _primitive_geometry(obj)
    r, g, b, a = obj.color
    half = height / 2
    sdf = f"""<?xml version="1.0"?>
<sdf version="1.9">
  <model name="{obj.name}">
    <link name="{obj.name}_body">
      <inertial>
        <pose>0 0 {half} 0 0 0</pose>
        <mass>{obj.mass}</mass>
        <inertia><ixx>{ixx}</ixx><iyy>{iyy}</iyy><izz>{izz}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <visual name="visual">
        <pose>0 0 {half} 0 0 0</pose>
        <geometry>{geometry}</geometry>
        <material><diffuse>{r} {g} {b} {a}</diffuse></material>
      </visual>
      <collision name="collision">
        <pose>0 0 {half} 0 0 0</pose>
        <geometry>{geometry}</geometry>
        <drake:proximity_properties>
          <drake:rigid_hydroelastic/>
          <drake:mesh_resolution_hint>0.005</drake:mesh_resolution_hint>
          <drake:mu_dynamic>{FRICTION}</drake:mu_dynamic>
          <drake:mu_static>{FRICTION}</drake:mu_static>
        </drake:proximity_properties>
      </collision>
    </link>
  </model>
</sdf>
"""
    return SceneObject(
        name=obj.name,
        body_name=f"{obj.name}_body",
        sdf_text=sdf,
        resting_poses=[np.eye(4)],
        resting_weights=[1.0],
        radius=radius,
        class_name=obj.shape,
    )


def scene_object(obj: ObjectConfig, scenario: Scenario, rng: np.random.Generator, cache_dir: Path) -> SceneObject:
    """Make the SceneObject for one scenario entry (catalog instances drawn from ``rng`` when instance < 0)."""
    if obj.source == "primitive":
        return primitive_object(obj)
    from fg_drake.station.annotated_objects import annotated_scene_object  # needs the catalog stack

    return annotated_scene_object(obj, scenario, rng, cache_dir)


def draw_poses(
    objects: list[SceneObject], obj_configs: list[ObjectConfig], rng: np.random.Generator, table_z: float
) -> list[RigidTransform]:
    """Initial poses X_WO: a resting pose, a random yaw and a position in the placement box, objects kept apart."""
    poses: list[RigidTransform] = []
    placed: list[tuple[np.ndarray, float]] = []
    for scene_obj, config in zip(objects, obj_configs):
        placement = config.placement
        weights = np.asarray(scene_obj.resting_weights, dtype=float)
        choice = rng.choice(len(scene_obj.resting_poses), p=weights / weights.sum()) if placement.stable_pose else 0
        X_TO = RigidTransform(scene_obj.resting_poses[choice])
        for _ in range(200):
            xy = np.array([rng.uniform(*placement.x), rng.uniform(*placement.y)])
            if all(np.linalg.norm(xy - other) > scene_obj.radius + r + 0.01 for other, r in placed):
                break
        else:
            raise ScenarioError(
                f"objects: could not place '{scene_obj.name}' apart from the others inside x={placement.x}, "
                f"y={placement.y}; widen the placement box or use fewer objects"
            )
        yaw = np.deg2rad(rng.uniform(*placement.yaw_deg))
        X_WT = RigidTransform(RotationMatrix(RollPitchYaw(0, 0, yaw)), [xy[0], xy[1], table_z + 0.002])
        poses.append(X_WT @ X_TO)
        placed.append((xy, scene_obj.radius))
    return poses
