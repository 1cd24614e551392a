"""Synthetic single-view RGB-D data for the perception and sampler tests: trimesh primitives on a table,
ray-cast (open3d's RaycastingScene) from a pinhole camera with D435-like intrinsics at 640 x 480.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d
import trimesh

from fg_drake.perception.cloud import Intrinsics

D435_640x480 = Intrinsics(fx=385.0, fy=385.0, cx=319.5, cy=239.5, width=640, height=480)
NO_HIT = -1  # label of pixels whose ray hits nothing


@dataclass
class View:
    """A rendered view: depth (H x W, float32 m along +z_C, inf without a return), labels (H x W, index of
    the mesh hit, NO_HIT without one), and the camera."""

    depth: np.ndarray
    labels: np.ndarray
    intrinsics: Intrinsics
    X_WC: np.ndarray

    @property
    def camera_position(self) -> np.ndarray:
        return self.X_WC[:3, 3]


def look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """X_WC of a camera at ``eye`` whose +z_C points at ``target``, +y_C down (image rows), world +z up."""
    z = np.asarray(target, float) - np.asarray(eye, float)
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    X = np.eye(4)
    X[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    X[:3, 3] = eye
    return X


def wrist_camera(
    target: tuple[float, float, float] = (0.0, 0.0, 0.0), height: float = 0.5, pitch_deg: float = 45.0
) -> np.ndarray:
    """A wrist-camera-like pose ``height`` above the table top, looking down at ``pitch_deg`` toward ``target``."""
    back = height / np.tan(np.radians(pitch_deg))
    return look_at(np.asarray(target, float) + [-back, 0.0, height], target)


def render(meshes: list[trimesh.Trimesh], X_WC: np.ndarray, intrinsics: Intrinsics = D435_640x480) -> View:
    """Ray-cast one ray per pixel; depth is the hit's z_C (the ray directions have unit z_C component)."""
    scene = o3d.t.geometry.RaycastingScene()
    for mesh in meshes:
        scene.add_triangles(
            o3d.core.Tensor(np.asarray(mesh.vertices, np.float32)),
            o3d.core.Tensor(np.asarray(mesh.faces, np.uint32)),
        )
    rows, cols = np.mgrid[0 : intrinsics.height, 0 : intrinsics.width]
    d_C = np.stack(
        [(cols - intrinsics.cx) / intrinsics.fx, (rows - intrinsics.cy) / intrinsics.fy, np.ones(rows.shape)],
        -1,
    )
    d_W = d_C @ X_WC[:3, :3].T
    origins = np.broadcast_to(X_WC[:3, 3], d_W.shape)
    rays = o3d.core.Tensor(np.concatenate([origins, d_W], -1).astype(np.float32))
    hits = scene.cast_rays(rays)
    depth = hits["t_hit"].numpy().astype(np.float32)
    ids = hits["geometry_ids"].numpy().astype(np.int64)
    labels = np.where(np.isfinite(depth), ids, NO_HIT)
    return View(depth, labels, intrinsics, X_WC)


def table(top_z: float = 0.0, size: float = 1.2) -> trimesh.Trimesh:
    """A square table slab whose top face is at ``top_z``."""
    slab = trimesh.creation.box([size, size, 0.04])
    slab.apply_translation([0.0, 0.0, top_z - 0.02])
    return slab


def upright_cylinder(radius: float, height: float, xy: tuple[float, float]) -> trimesh.Trimesh:
    """A closed cylinder standing on z = 0 (a mug-like body)."""
    mesh = trimesh.creation.cylinder(radius=radius, height=height, sections=64)
    mesh.apply_translation([xy[0], xy[1], height / 2])
    return mesh


def open_cup(outer_radius: float, wall: float, height: float, xy: tuple[float, float]) -> trimesh.Trimesh:
    """A straight-walled open cup standing on z = 0: a tube ``wall`` thick over a 5 mm base."""
    tube = trimesh.creation.annulus(r_min=outer_radius - wall, r_max=outer_radius, height=height, sections=96)
    tube.apply_translation([xy[0], xy[1], height / 2])
    base = trimesh.creation.cylinder(radius=outer_radius - wall / 2, height=0.005, sections=96)
    base.apply_translation([xy[0], xy[1], 0.0025])
    return trimesh.util.concatenate([tube, base])


def box_on_table(
    size: tuple[float, float, float], xy: tuple[float, float], yaw_deg: float = 0.0
) -> trimesh.Trimesh:
    """A box resting on z = 0, turned ``yaw_deg`` about +z."""
    mesh = trimesh.creation.box(size)
    mesh.apply_translation([0.0, 0.0, size[2] / 2])
    mesh.apply_transform(trimesh.transformations.rotation_matrix(np.radians(yaw_deg), [0, 0, 1]))
    mesh.apply_translation([xy[0], xy[1], 0.0])
    return mesh


def lying_handle(
    radius: float, length: float, xy: tuple[float, float], yaw_deg: float = 0.0
) -> trimesh.Trimesh:
    """A tool handle: a capsule lying on z = 0 along the direction ``yaw_deg`` from +x."""
    mesh = trimesh.creation.capsule(height=length - 2 * radius, radius=radius, count=[32, 32])
    mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    mesh.apply_transform(trimesh.transformations.rotation_matrix(np.radians(yaw_deg), [0, 0, 1]))
    mesh.apply_translation([xy[0], xy[1], radius])
    return mesh


def tabletop_objects() -> list[trimesh.Trimesh]:
    """The benchmark scene's objects: a mug-like cylinder, a box and a handle, a few cm apart."""
    return [
        upright_cylinder(0.035, 0.10, (0.0, -0.10)),
        box_on_table((0.05, 0.07, 0.06), (0.02, 0.05), yaw_deg=30.0),
        lying_handle(0.015, 0.16, (0.12, -0.02), yaw_deg=70.0),
    ]
