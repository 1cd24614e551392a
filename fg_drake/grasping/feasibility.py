"""Whether a task-compatible grasp exists at all for an object as it lies: a ground-truth search, independent of
any sampler or evaluator, that tells the trials' poses no method could grasp for the task (a mug on its side
rests on its handle's tip, with the body's bulge over the loop, so "lift the mug by the handle" has no grasp the
2F-85 closes without hitting the body) from the method's own misses.

Each try is an antipodal pair on the true mesh: from a surface sample of one of the rule's grasp parts, the
closing axis is the inward normal turned at random (``AXIS_JITTER``), and a ray along it finds where it leaves
the object; G is midway, the opening that distance plus a random clearance, and pairs wider than the stroke are
dropped. The approach is perpendicular to the axis, within ``MAX_TILT_DEG`` of the most downward such
direction, and G slides along it by up to half a pad. The ground-truth labeller closes each grasp with the
table there (``GraspLabeler.contact``) and applies the task's rule; the search stops at the first positive.
It is geometric: whether the arm reaches the grasp, and what other objects are in the way, are not asked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d
import trimesh

from fg_drake.grasping import gripper
from fg_drake.grasping.ground_truth import TablePlane, labeler_for
from fg_drake.objects.annotations import task_rule
from fg_drake.objects.model import AnnotatedObject

SEARCH_TRIES = 10000  # a knife-edge case (a pitcher on its side, by the handle) is 1 positive in ~3000
AXIS_JITTER = 0.25  # size of the random turn of the closing axis off the inward normal (about 14 deg)
MAX_TILT_DEG = 75.0  # approach within this of the most downward direction perpendicular to the closing axis
CLEARANCE = (0.006, 0.03)  # m, opening beyond the pair's distance, uniform in this range


@dataclass(frozen=True)
class Feasibility:
    """The search's outcome: a positive grasp (X_OG, opening) when ``found``, and how many tries it took."""

    found: bool
    tries: int
    X_OG: np.ndarray | None = None
    width: float = 0.0


def _tries(obj: AnnotatedObject, points: np.ndarray, normals: np.ndarray, down: np.ndarray,
           rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Grasp poses X_OG (N, 4, 4) and openings (N,) at the surface samples (see the module docstring)."""
    n = len(points)
    x = -normals + AXIS_JITTER * rng.standard_normal((n, 3))
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    mesh = obj.combined_mesh()
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(np.asarray(mesh.vertices, np.float32)),
                        o3d.core.Tensor(np.asarray(mesh.faces, np.uint32)))
    rays = np.hstack([points + 1e-4 * x, x]).astype(np.float32)
    distance = scene.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy().astype(float)
    keep = distance <= gripper.MAX_OPENING - CLEARANCE[0]
    points, x, distance, n = points[keep], x[keep], distance[keep], int(keep.sum())
    u = down - (x @ down)[:, None] * x
    flat = np.linalg.norm(u, axis=1) < 1e-6  # the closing axis is vertical: any perpendicular will do
    u[flat] = np.cross(x[flat], rng.standard_normal((int(flat.sum()), 3)))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    phi = np.radians(MAX_TILT_DEG) * rng.uniform(-1.0, 1.0, n)
    z = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * np.cross(x, u)
    X_OG = np.tile(np.eye(4), (n, 1, 1))
    X_OG[:, :3, 0], X_OG[:, :3, 1], X_OG[:, :3, 2] = x, np.cross(z, x), z
    slide = rng.uniform(-0.5, 0.5, n) * gripper.PAD_LENGTH
    X_OG[:, :3, 3] = points + (distance / 2)[:, None] * x + slide[:, None] * z
    return X_OG, np.minimum(distance + rng.uniform(*CLEARANCE, n), gripper.MAX_OPENING)


def find_compatible_grasp(obj: AnnotatedObject, task: str, table: TablePlane, rng: np.random.Generator,
                          tries: int = SEARCH_TRIES) -> Feasibility:
    """The first positive grasp for ``task``, with the table at ``table``, among ``tries`` random pairs on the
    task's grasp parts (fewer are closed: those wider than the stroke are dropped); not found when the class is
    not used for the task or none is positive."""
    rule = task_rule(obj.class_name, task)
    parts = [obj.parts[name] for name in (rule.grasp if rule else ()) if name in obj.parts]
    if not parts or tries < 1:
        return Feasibility(False, 0)
    mesh = trimesh.util.concatenate(parts)
    points, faces = trimesh.sample.sample_surface(mesh, tries, seed=int(rng.integers(1 << 31)))
    X_OG, widths = _tries(obj, np.asarray(points), mesh.face_normals[faces], -table.up_O, rng)
    labeler = labeler_for(obj)
    for k, (X, width) in enumerate(zip(X_OG, widths), start=1):
        if labeler.label(labeler.contact(X, float(width), table), task).positive:
            return Feasibility(True, k, X, float(width))
    return Feasibility(False, tries)
