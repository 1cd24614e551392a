"""Ground-truth label of a 2F-85 grasp on a part-annotated object for a task.

The close is simulated geometrically, once per grasp: each pad moves along x_G toward the centre until rays
cast over its area hit the object; the hits give each pad's contact patch and the parts it lies on. A grasp
is *stable* when the hand (palm, fingers, pads at the opening width) is free of the object and the table,
both pads touch, the closed gap stays positive and the contacts are antipodal within the friction cone. It is
*compatible* with a task when the pads touch only parts the class's task rule lets the hand hold
(``rule.grasp``) and none it must leave free (``rule.free``), and *positive* when it is also stable: the
dataset's label. The TOG trials judge their perception stage by compatibility and leave stability to physics,
as the paper's real-robot stages do (a person judges the part, the lift judges the hold). Task rules come from
:func:`fg_drake.objects.annotations.task_rule`; applying them is cheap, so one grasp's geometry serves all
56 tasks.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import open3d as o3d
import trimesh

from fg_drake.errors import FgDrakeError
from fg_drake.grasping import gripper
from fg_drake.objects.annotations import default_table
from fg_drake.objects.model import AnnotatedObject
from fg_drake.objects.sdf_export import FRICTION
from fg_drake.vocabulary import TASKS

FRICTION_HALF_ANGLE = float(np.arctan(FRICTION))
PATCH_TOLERANCE = 0.0015  # m: hits this far behind the first one still touch (pad rubber, curvature)
MIN_CLOSED_GAP = 0.001  # m: pads closer than this have squeezed past the object
COLLISION_MARGIN = 0.0005  # m: hand boxes shrink by this so that grazing the surface is not a collision
TABLE_CLEARANCE = 0.002  # m: how far above the table every hand box must stay
# Pad rays are this far apart both ways, finer than the thinnest catalog part (a 1 mm spatula blade): a grid of
# 5 x 9 (5.2 mm, 4.5 mm) missed 2 mm knife blades lying across the pad and, on a 1 cm mug handle, often let
# one or two rays stand for a pad's patch, whose centroid then sat millimetres off the other pad's.
RAY_PITCH = 0.0008  # m
RAY_INSET = 0.95  # rays span this fraction of the pad, staying inside its edges
SURFACE_SAMPLES = 4000
BOX_SAMPLES = 4  # per axis: grid points inside each hand box tested for lying inside the object
_HAND_BOX_NAMES = ("palm", "finger +x", "finger -x", "pad +x", "pad -x")


@dataclass(frozen=True)
class TablePlane:
    """The table top in the object's frame O: a point p_O lies ``up_O @ p_O - height`` above it.

    An object lying in any pose has its own plane: a knife standing on its edge has O's z axis horizontal, so
    the table is not a plane z_O = const for it.
    """

    up_O: np.ndarray  # unit +z_W, expressed in O
    height: float  # m, the table's offset along up_O

    @staticmethod
    def level(z: float) -> TablePlane:
        """The table z_O = z under an object standing upright in O."""
        return TablePlane(np.array([0.0, 0.0, 1.0]), z)

    @staticmethod
    def under(X_WO: np.ndarray, table_z: float) -> TablePlane:
        """The table z_W = ``table_z`` seen from an object posed at X_WO (4 x 4)."""
        X_WO = np.asarray(X_WO, dtype=float)
        return TablePlane(X_WO[2, :3].copy(), table_z - float(X_WO[2, 3]))


@dataclass(frozen=True)
class GraspContact:
    """The task-independent outcome of closing one grasp: stable or why not, and what the pads touch."""

    stable: bool
    reason: str
    touched_parts: frozenset[str]
    closed_width: float  # m, gap between the pads after closing (0 when they do not both touch)
    contacts_O: np.ndarray = field(repr=False)  # (k, 3) contact points on both pads, in O


@dataclass(frozen=True)
class GraspLabel:
    """A grasp's label for one task: positive means stable and on the parts the task needs (compatible)."""

    task: str
    positive: bool
    stable: bool
    reason: str  # why positive or not: the close's failure first, else the parts'
    touched_parts: frozenset[str]
    closed_width: float
    compatible: bool  # the pads touch only parts the task lets the hand hold, however stable the close
    part_reason: str  # why compatible or not (the close's failure where the pads touch nothing)


def _o3d_scene(meshes: list[trimesh.Trimesh]) -> tuple[o3d.t.geometry.RaycastingScene, list[int]]:
    scene = o3d.t.geometry.RaycastingScene()
    ids = [
        scene.add_triangles(
            o3d.core.Tensor(np.asarray(m.vertices, dtype=np.float32)),
            o3d.core.Tensor(np.asarray(m.faces, dtype=np.uint32)),
        )
        for m in meshes
    ]
    return scene, ids


def _box_grid(box: gripper.Box, shrink: float) -> np.ndarray:
    """BOX_SAMPLES^3 points spanning a box (shrunk by ``shrink``), in G."""
    return _centred_grid(tuple(box.size), shrink) + box.center


@lru_cache(maxsize=32)
def _centred_grid(size: tuple[float, float, float], shrink: float) -> np.ndarray:
    """The grid of ``_box_grid`` about the box's centre: the hand's few box sizes repeat over every grasp."""
    half = np.maximum(np.asarray(size) / 2 - shrink, 0.0)
    axes = [np.linspace(-h, h, BOX_SAMPLES) for h in half]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    grid.flags.writeable = False
    return grid


def _ray_rows(extent: float) -> np.ndarray:
    """Evenly spaced ray coordinates across a pad extent, at most RAY_PITCH apart."""
    half = RAY_INSET * extent / 2
    return np.linspace(-half, half, int(np.ceil(2 * half / RAY_PITCH)) + 1)


def _pad_ray_origins(width: float) -> tuple[np.ndarray, np.ndarray]:
    """Ray origins on the inner faces of the +x and -x pads, in G."""
    yy, zz = _pad_face_grid()
    face = np.column_stack([np.full_like(yy, width / 2), yy, zz])
    return face, face * np.array([-1.0, 1.0, 1.0])


@lru_cache(maxsize=1)
def _pad_face_grid() -> tuple[np.ndarray, np.ndarray]:
    """The rays' (y, z) on a pad's face, the same for every grasp."""
    y, z = _ray_rows(gripper.PAD_WIDTH), _ray_rows(gripper.PAD_LENGTH)
    yy, zz = (a.ravel() for a in np.meshgrid(y, z, indexing="ij"))
    yy.flags.writeable = zz.flags.writeable = False
    return yy, zz


def _angle(u: np.ndarray, v: np.ndarray) -> float:
    cos = float(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v) + 1e-12))
    return float(np.arccos(np.clip(cos, -1.0, 1.0)))


class GraspLabeler:
    """Ray-casting and inside tests for one object, built once and reused for all of its grasps."""

    def __init__(self, obj: AnnotatedObject):
        self.obj = obj
        self.part_names = list(obj.parts)
        meshes = [obj.parts[name] for name in self.part_names]
        self._rays, ids = _o3d_scene(meshes)
        self._part_of_id = {gid: name for gid, name in zip(ids, self.part_names)}
        # One scene per part for inside tests: occupancy counts crossings, which overlapping parts would confuse.
        self._solids = [_o3d_scene([m])[0] for m in meshes]
        self._surface = np.asarray(
            trimesh.sample.sample_surface(obj.combined_mesh(), SURFACE_SAMPLES, seed=0)[0], dtype=float
        )

    def _inside(self, p_O: np.ndarray) -> np.ndarray:
        points = o3d.core.Tensor(np.asarray(p_O, dtype=np.float32))
        inside = np.zeros(len(p_O), dtype=bool)
        for scene in self._solids:
            inside |= scene.compute_occupancy(points).numpy().astype(bool)
        return inside

    def _surface_G(self, X_OG: np.ndarray) -> np.ndarray:
        """The object's surface samples in G as rows x, y, z (3, N), computed once per grasp for all of its box
        tests: testing contiguous rows is about 7 times faster than testing (N, 3) points."""
        return np.ascontiguousarray(((self._surface - X_OG[:3, 3]) @ X_OG[:3, :3]).T)

    @staticmethod
    def _surface_in(p_GS: np.ndarray, box: gripper.Box) -> bool:
        """Whether surface samples p_GS (3, N; in G) lie inside a hand box (shrunk by COLLISION_MARGIN) given
        in G."""
        half = box.size / 2 - COLLISION_MARGIN
        inside = np.abs(p_GS[0] - box.center[0]) < half[0]
        for axis in (1, 2):
            inside &= np.abs(p_GS[axis] - box.center[axis]) < half[axis]
        return bool(inside.any())

    def _collision(self, X_OG: np.ndarray, p_GS: np.ndarray, width: float, table: TablePlane | None
                   ) -> str | None:
        """Which hand box, if any, hits the object or the table before closing."""
        boxes = gripper.collision_boxes(width)
        for name, box in zip(_HAND_BOX_NAMES, boxes):
            if self._surface_in(p_GS, box):
                return f"{name} collides with the object"
        grids = [_box_grid(box, COLLISION_MARGIN) for box in boxes]
        p_OB = np.concatenate(grids) @ X_OG[:3, :3].T + X_OG[:3, 3]
        inside = self._inside(p_OB).reshape(len(boxes), -1)
        for name, hit in zip(_HAND_BOX_NAMES, inside.any(axis=1)):
            if hit:
                return f"{name} is inside the object"
        if table is not None:
            up_G = X_OG[:3, :3].T @ table.up_O  # heights of points in G: up_G @ p_G + up_O @ p_OG
            for name, grid in zip(_HAND_BOX_NAMES, (_box_grid(b, 0.0) for b in boxes)):
                if np.min(grid @ up_G) + table.up_O @ X_OG[:3, 3] < table.height + TABLE_CLEARANCE:
                    return f"{name} collides with the table"
        return None

    def contact(self, X_OG: np.ndarray, width: float, table: TablePlane | None = None) -> GraspContact:
        """Close the grasp (X_OG, opening ``width``) on the object and report the contact geometry."""
        X_OG = np.asarray(X_OG, dtype=float)
        if X_OG.shape != (4, 4):
            raise FgDrakeError(f"grasp pose X_OG must be 4x4, got shape {X_OG.shape}")
        if not 0 < width <= gripper.MAX_OPENING + 1e-9:
            raise FgDrakeError(f"grasp width {width:.4f} m outside (0, {gripper.MAX_OPENING}] m")
        none = frozenset()
        empty = np.zeros((0, 3))
        p_GS = self._surface_G(X_OG)
        collision = self._collision(X_OG, p_GS, width, table)
        if collision is not None:
            return GraspContact(False, collision, none, 0.0, empty)

        R_OG, p_OG = X_OG[:3, :3], X_OG[:3, 3]
        origins_G = _pad_ray_origins(width)
        directions_G = (np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))
        rays = np.concatenate(
            [
                np.hstack([o @ R_OG.T + p_OG, np.tile(R_OG @ d, (len(o), 1))])
                for o, d in zip(origins_G, directions_G)
            ]
        ).astype(np.float32)
        hits = self._rays.cast_rays(o3d.core.Tensor(rays))
        t_hit = hits["t_hit"].numpy().reshape(2, -1)
        geometry = hits["geometry_ids"].numpy().reshape(2, -1)
        normals_O = hits["primitive_normals"].numpy().reshape(2, -1, 3)

        travel, patches, parts, normals_G = [], [], set(), []
        for pad, label in enumerate(("+x", "-x")):
            t = t_hit[pad]
            reach = np.isfinite(t) & (t <= width)
            if not reach.any():
                return GraspContact(False, f"pad {label} closes on nothing", none, 0.0, empty)
            d = float(t[reach].min())
            patch = reach & (t <= d + PATCH_TOLERANCE)
            travel.append(d)
            patches.append(origins_G[pad][patch] + np.outer(t[patch], directions_G[pad]))
            parts.update(self._part_of_id[int(g)] for g in geometry[pad][patch])
            normals_G.append(normals_O[pad][patch].mean(axis=0) @ R_OG)
        closed = width - travel[0] - travel[1]
        contacts_O = np.concatenate(patches) @ R_OG.T + p_OG
        touched = frozenset(parts)
        if closed < MIN_CLOSED_GAP:
            return GraspContact(False, "pads close past the object", touched, 0.0, contacts_O)
        # Each finger follows its pad; below the pad it must not run into the object on the way in.
        fingers = gripper.collision_boxes(width)[1:3]
        for finger, sign, d, label in zip(fingers, (1.0, -1.0), travel, ("+x", "-x")):
            moved = gripper.Box(finger.center - np.array([sign * d, 0.0, 0.0]), finger.size)
            if self._surface_in(p_GS, moved):
                reason = f"finger {label} hits the object before its pad does"
                return GraspContact(False, reason, touched, closed, contacts_O)
        # The +x pad pushes along -x_G, so the surface it presses must face +x_G (and the -x one, -x_G).
        for pad_axis, normal, label in zip((1.0, -1.0), normals_G, ("+x", "-x")):
            angle = _angle(normal, np.array([pad_axis, 0.0, 0.0]))
            if angle > FRICTION_HALF_ANGLE:
                reason = f"pad {label} contact normal {np.degrees(angle):.0f} deg off the closing axis"
                return GraspContact(
                    False, reason + " (outside the friction cone)", touched, closed, contacts_O
                )
        line = patches[0].mean(axis=0) - patches[1].mean(axis=0)
        angle = _angle(line, np.array([1.0, 0.0, 0.0]))
        if angle > FRICTION_HALF_ANGLE:
            reason = f"contacts not antipodal: their line is {np.degrees(angle):.0f} deg off the closing axis"
            return GraspContact(False, reason, touched, closed, contacts_O)
        return GraspContact(True, "stable", touched, closed, contacts_O)

    def label(self, contact: GraspContact, task: str) -> GraspLabel:
        """Apply the class's rule for ``task`` to a closed grasp."""
        compatible, part_reason = self._parts_verdict(contact, task)
        return GraspLabel(task, contact.stable and compatible, contact.stable,
                          part_reason if contact.stable else contact.reason, contact.touched_parts,
                          contact.closed_width, compatible, part_reason)

    def _parts_verdict(self, contact: GraspContact, task: str) -> tuple[bool, str]:
        """Whether the pads touch only the parts the class's rule for ``task`` lets the hand hold, and why."""
        if task not in TASKS:
            raise FgDrakeError(f"unknown task '{task}' (not one of the {len(TASKS)} TaskGrasp tasks)")
        if not contact.touched_parts:
            return False, contact.reason
        if not self.obj.annotated:
            return False, "object has no part annotation"
        table = default_table()
        if self.obj.class_name not in table.rules:
            return False, f"class '{self.obj.class_name}' has no task annotation"
        rule = table.task_rule(self.obj.class_name, task)
        if rule is None:
            return False, f"{self.obj.class_name} is not used to {task}"
        free = contact.touched_parts & set(rule.free)
        if free:
            return False, f"touches {', '.join(sorted(free))}, which {task} needs free"
        outside = contact.touched_parts - set(rule.grasp)
        if outside:
            return False, f"touches {', '.join(sorted(outside))}, not a part to hold for {task}"
        held = ", ".join(sorted(contact.touched_parts))
        return True, (f"stable grasp on {held}: {rule.why}" if contact.stable else f"on {held}: {rule.why}")

    def label_tasks(
        self,
        X_OG: np.ndarray,
        width: float,
        tasks: list[str] | tuple[str, ...],
        table: TablePlane | None = None,
    ) -> dict[str, GraspLabel]:
        """One grasp's labels for many tasks, closing it only once."""
        contact = self.contact(X_OG, width, table)
        return {task: self.label(contact, task) for task in tasks}


_LABELERS: OrderedDict[int, GraspLabeler] = OrderedDict()
_LABELER_CACHE_SIZE = 8


def labeler_for(obj: AnnotatedObject) -> GraspLabeler:
    """The GraspLabeler of ``obj``, cached for the last few objects (label_grasp is called per grasp)."""
    labeler = _LABELERS.get(id(obj))
    if labeler is None or labeler.obj is not obj:
        labeler = GraspLabeler(obj)
        _LABELERS[id(obj)] = labeler
    _LABELERS.move_to_end(id(obj))
    while len(_LABELERS) > _LABELER_CACHE_SIZE:
        _LABELERS.popitem(last=False)
    return labeler


def label_grasp(
    obj: AnnotatedObject, X_OG: np.ndarray, width: float, task: str, table: TablePlane | None = None
) -> GraspLabel:
    """The ground-truth label of grasp (X_OG, ``width``) on ``obj`` for ``task``; see the module docstring."""
    labeler = labeler_for(obj)
    return labeler.label(labeler.contact(X_OG, width, table), task)
