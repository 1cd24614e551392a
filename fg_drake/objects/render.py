"""Multi-view RGB, depth and per-part label renders of one object with Drake's RenderEngineVtk (headless).

The dataset builder renders every instance from rings of cameras around it. No SDF export (and so no convex
decomposition) is needed: the part meshes go straight into a SceneGraph as in-memory visuals, each part with
the render label ``PART_LABEL_BASE + part index`` as in :mod:`fg_drake.objects.sdf_export`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from fg_drake.objects.model import AnnotatedObject
from fg_drake.objects.sdf_export import PART_LABEL_BASE, part_color

ELEVATIONS_DEG = (15.0, 40.0, 65.0)  # camera rings above the object's equator: a table-top robot's views
FOV_Y = np.deg2rad(45.0)
FIRST_AZIMUTH = np.pi / 4  # the first view looks three-quarter on, not straight down an axis
_RENDERER = "fg_drake_vtk"


@dataclass
class View:
    """One rendered view: images, intrinsics K (3x3, pixels) and the camera pose X_OC (4x4, Drake camera
    convention: +z_C forward, +x_C right, +y_C down).

    ``part_ids`` holds the index into ``part_names`` per pixel, -1 where no part is seen.
    """

    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32, metres along +z_C, inf where nothing is seen
    part_ids: np.ndarray  # (H, W) int16
    part_names: list[str]
    K: np.ndarray
    X_OC: np.ndarray


def look_at(p_OC: np.ndarray, p_OT: np.ndarray) -> np.ndarray:
    """Camera pose X_OC at p_OC looking at p_OT with the image's up as close to +z_O as possible."""
    z = p_OT - p_OC
    z = z / np.linalg.norm(z)
    up = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    X = np.eye(4)
    X[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    X[:3, 3] = p_OC
    return X


def view_poses(obj: AnnotatedObject, n_views: int = 24) -> list[np.ndarray]:
    """Camera poses on a sphere around the object's box centre: rings at ELEVATIONS_DEG, far enough that the
    whole object fits the vertical field of view."""
    if n_views < 1:
        raise ValueError(f"n_views must be positive, got {n_views}")
    bounds = obj.bounds()
    center = bounds.mean(axis=0)
    radius = 0.5 * float(np.linalg.norm(bounds[1] - bounds[0]))
    distance = 1.05 * radius / np.sin(FOV_Y / 2)
    rings = ELEVATIONS_DEG if n_views >= len(ELEVATIONS_DEG) else ELEVATIONS_DEG[1:2]
    counts = [n_views // len(rings) + (1 if i < n_views % len(rings) else 0) for i in range(len(rings))]
    poses = []
    for ring, (elevation, count) in enumerate(zip(rings, counts)):
        offset = FIRST_AZIMUTH + ring * np.pi / max(count, 1)  # stagger rings so views do not line up
        for k in range(count):
            azimuth = offset + 2 * np.pi * k / count
            e = np.deg2rad(elevation)
            direction = np.array([np.cos(e) * np.cos(azimuth), np.cos(e) * np.sin(azimuth), np.sin(e)])
            poses.append(look_at(center + distance * direction, center))
    return poses


def _obj_text(mesh: trimesh.Trimesh) -> str:
    return trimesh.exchange.obj.export_obj(mesh, include_normals=True, include_texture=False)


def render_views(obj: AnnotatedObject, n_views: int = 24, width: int = 160, height: int = 120) -> list[View]:
    """Render ``n_views`` views of ``obj`` (see :func:`view_poses`) at ``width`` x ``height`` pixels."""
    from pydrake.common import MemoryFile
    from pydrake.geometry import (
        ClippingRange,
        ColorRenderCamera,
        DepthRange,
        DepthRenderCamera,
        FramePoseVector,
        GeometryInstance,
        InMemoryMesh,
        MakePhongIllustrationProperties,
        MakeRenderEngineVtk,
        Mesh,
        PerceptionProperties,
        RenderCameraCore,
        RenderEngineVtkParams,
        RenderLabel,
        Rgba,
        SceneGraph,
    )
    from pydrake.math import RigidTransform
    from pydrake.systems.sensors import CameraInfo

    scene_graph = SceneGraph()
    scene_graph.AddRenderer(_RENDERER, MakeRenderEngineVtk(RenderEngineVtkParams()))
    source = scene_graph.RegisterSource("fg_drake_render")
    names = list(obj.parts)
    for index, name in enumerate(names):
        memory = MemoryFile(_obj_text(obj.parts[name]), ".obj", f"{name}.obj")
        instance = GeometryInstance(RigidTransform(), Mesh(InMemoryMesh(mesh_file=memory)), name)
        props = PerceptionProperties()
        props.AddProperty("phong", "diffuse", Rgba(*part_color(obj, index, name)))
        props.AddProperty("label", "id", RenderLabel(PART_LABEL_BASE + index))
        instance.set_perception_properties(props)
        instance.set_illustration_properties(MakePhongIllustrationProperties(part_color(obj, index, name)))
        scene_graph.RegisterAnchoredGeometry(source, instance)
    context = scene_graph.CreateDefaultContext()
    scene_graph.get_source_pose_port(source).FixValue(context, FramePoseVector())
    query = scene_graph.get_query_output_port().Eval(context)
    world = scene_graph.model_inspector().world_frame_id()

    info = CameraInfo(width, height, FOV_Y)
    bounds = obj.bounds()
    far = 4.0 * float(np.linalg.norm(bounds[1] - bounds[0])) / np.sin(FOV_Y / 2) + 0.1
    core = RenderCameraCore(_RENDERER, info, ClippingRange(0.005, far), RigidTransform())
    color_camera = ColorRenderCamera(core, False)
    depth_camera = DepthRenderCamera(core, DepthRange(0.006, far - 0.01))
    K = np.array(info.intrinsic_matrix())
    views = []
    for X_OC in view_poses(obj, n_views):
        X = RigidTransform(X_OC)
        rgb = np.array(query.RenderColorImage(color_camera, world, X).data)[..., :3].copy()
        depth = np.array(query.RenderDepthImage(depth_camera, world, X).data)[..., 0].copy()
        label = np.array(query.RenderLabelImage(color_camera, world, X).data)[..., 0].astype(np.int32)
        part_ids = np.where(
            (label >= PART_LABEL_BASE) & (label < PART_LABEL_BASE + len(names)), label - PART_LABEL_BASE, -1
        ).astype(np.int16)
        views.append(View(rgb, depth, part_ids, names, K, X_OC))
    return views
