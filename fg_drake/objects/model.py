"""The annotated object: a class name, an instance id and named parts, each a closed mesh in the object frame.

This is the contract the catalog generators, custom-object import, SDF export, ground-truth labels and the
station share. The object frame O has +z up when the object rests in its canonical pose; units are metres.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh


@dataclass
class AnnotatedObject:
    """One object instance. ``parts`` maps a part name ("handle", "body", "head", ...) to a watertight mesh in O.

    A custom object without part annotation has a single part named "whole". ``mass`` is in kg; when None it
    is computed from ``density`` (kg/m^3) and the meshes' volume.
    """

    class_name: str
    instance_id: str
    parts: dict[str, trimesh.Trimesh]
    density: float = 500.0
    mass: float | None = None
    color_rgba: dict[str, tuple[float, float, float, float]] = field(default_factory=dict)
    annotated: bool = True

    def combined_mesh(self) -> trimesh.Trimesh:
        """All parts as one mesh (for sampling surfaces and rendering)."""
        return trimesh.util.concatenate(list(self.parts.values()))

    def total_mass(self) -> float:
        if self.mass is not None:
            return float(self.mass)
        return float(self.density * sum(mesh.volume for mesh in self.parts.values()))

    def bounds(self) -> np.ndarray:
        """Axis-aligned bounds in O, shape (2, 3)."""
        return self.combined_mesh().bounds
