"""Whether a task-compatible grasp exists at all for an object as it lies: a ground-truth search, independent of
any sampler or evaluator, that tells the trials' poses no method could grasp for the task from the method's own
misses. A mug on its side rests on its handle's tip with the body's bulge over the loop: "lift the mug by the
handle" then has no grasp the 2F-85 closes without hitting the body (none in 10,000 tries for mug 1, two for
coffee mug 9), and a bowl upside down wider than the stroke has none at all.

Each try is an antipodal pair on the true mesh: from a surface sample of one of the rule's grasp parts, the
closing axis is the inward normal turned at random (``AXIS_JITTER``), and a ray along it finds where it leaves
the object (one of the exits, at random: across a container's wall or across its whole body); G is midway, the
opening that distance plus a random clearance, and pairs wider than the stroke are dropped. The approach is
perpendicular to the axis, within ``MAX_TILT_DEG`` of the most downward such direction; G slides along it by
up to half a pad, then back until the hand clears the table. The ground-truth labeller closes each grasp with
the table there (``GraspLabeler.contact``) and applies the task's rule; the search stops at the first positive.
So "found" means a positive rate of roughly 1 in ``SEARCH_TRIES`` or more (an upright mug's handle: 2 %, a
flat handle lying down: 1-3 %, a pitcher on its side by the handle: 0.5 %). It is geometric: whether the arm
reaches the grasp, and what other objects are in the way, are not asked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d
import trimesh

from fg_drake.grasping import gripper
from fg_drake.grasping.collision import lowest_z
from fg_drake.grasping.ground_truth import TABLE_CLEARANCE, TablePlane, labeler_for
from fg_drake.objects.annotations import task_rule
from fg_drake.objects.model import AnnotatedObject

SEARCH_TRIES = 10000
AXIS_JITTER = 0.25  # size of the random turn of the closing axis off the inward normal (about 14 deg)
MAX_TILT_DEG = 75.0  # approach within this of the most downward direction perpendicular to the closing axis
CLEARANCE = (0.006, 0.03)  # m, opening beyond the pair's distance, uniform in this range
MIN_RISE = 0.2  # a try is slid back off the table only when its approach descends at least this steeply


@dataclass(frozen=True)
class Feasibility:
    """The search's outcome: a positive grasp (X_OG, opening) when ``found``, and how many tries it took."""

    found: bool
    tries: int
    X_OG: np.ndarray | None = None
    width: float = 0.0


def _exits(hits: dict, limit: float, rng: np.random.Generator) -> np.ndarray:
    """Per ray (starting just inside the surface), the distance to one of the points where it leaves the
    object within ``limit``, drawn at random (inf where there is none): a hollow container's wall ends after a
    few millimetres and its whole body on the far side, and both are pairs a hand may pinch."""
    splits, t_hit = hits["ray_splits"].numpy(), hits["t_hit"].numpy().astype(float)
    distance = np.full(len(splits) - 1, np.inf)
    for ray in range(len(distance)):
        exits = np.sort(t_hit[splits[ray]:splits[ray + 1]])[0::2]  # leave, enter, leave, ...
        exits = exits[exits <= limit]
        if len(exits):
            distance[ray] = exits[rng.integers(len(exits))]
    return distance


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
    distance = _exits(scene.list_intersections(o3d.core.Tensor(rays)), gripper.MAX_OPENING - CLEARANCE[0], rng)
    keep = np.isfinite(distance)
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
    widths = np.minimum(distance + rng.uniform(*CLEARANCE, n), gripper.MAX_OPENING)
    return X_OG, widths


def _above_table(X_OG: np.ndarray, widths: np.ndarray, table: TablePlane) -> np.ndarray:
    """Each try slid back along its approach, where that rises, until the hand clears the table: a flat handle
    lying on the table leaves the pads a window of a few millimetres, which random slides seldom hit."""
    up = table.up_O
    side = np.cross(up, [1.0, 0.0, 0.0]) if abs(up[0]) < 0.9 else np.cross(up, [0.0, 1.0, 0.0])
    side /= np.linalg.norm(side)
    R_TO = np.stack([side, np.cross(up, side), up])  # a frame T whose z is the table's up
    X_TG = X_OG.copy()
    X_TG[:, :3, :] = R_TO @ X_OG[:, :3, :]
    room = lowest_z(X_TG, widths) - (table.height + TABLE_CLEARANCE + 1e-4)
    rise = -(X_OG[:, :3, 2] @ up)  # height gained per metre back along -z_G
    back = np.where((room < 0) & (rise > MIN_RISE), -room / np.maximum(rise, MIN_RISE), 0.0)
    raised = X_OG.copy()
    raised[:, :3, 3] -= back[:, None] * X_OG[:, :3, 2]
    return raised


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
    X_OG = _above_table(X_OG, widths, table)
    labeler = labeler_for(obj)
    for k, (X, width) in enumerate(zip(X_OG, widths), start=1):
        if labeler.label(labeler.contact(X, float(width), table), task).positive:
            return Feasibility(True, k, X, float(width))
    return Feasibility(False, tries)
