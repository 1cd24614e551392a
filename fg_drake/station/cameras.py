"""RGB-D cameras from CameraConfig, without the LCM publishers that ApplyCameraConfig adds.

The station renders images only when a port is evaluated, so a simulation that does not look at the cameras
runs at physics speed.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import MakeRenderEngineVtk, RenderEngineVtkParams, SceneGraph
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraConfig, CameraInfo, RgbdSensor

from fg_drake.errors import ScenarioError


def ensure_renderer(scene_graph: SceneGraph, name: str) -> None:
    """Add a headless VTK renderer (EGL) under ``name`` unless the scene graph already has it."""
    if not scene_graph.HasRenderer(name):
        scene_graph.AddRenderer(name, MakeRenderEngineVtk(RenderEngineVtkParams()))


def _frame(plant: MultibodyPlant, scoped_name: str):
    if not scoped_name or scoped_name == "world":
        return plant.world_frame()
    if "::" not in scoped_name:
        raise ScenarioError(f"camera base_frame '{scoped_name}' must be scoped as model::frame")
    model, frame = scoped_name.split("::", 1)
    if not plant.HasModelInstanceNamed(model):
        raise ScenarioError(f"camera base_frame '{scoped_name}': no model named '{model}' in the scene")
    instance: ModelInstanceIndex = plant.GetModelInstanceByName(model)
    if not plant.HasFrameNamed(frame, instance):
        raise ScenarioError(f"camera base_frame '{scoped_name}': model '{model}' has no frame '{frame}'")
    return plant.GetFrameByName(frame, instance)


def add_camera(
    builder: DiagramBuilder, plant: MultibodyPlant, scene_graph: SceneGraph, config: CameraConfig
) -> RgbdSensor:
    """Add one RgbdSensor attached to the frame named by ``config.X_PB.base_frame`` and return it."""
    ensure_renderer(scene_graph, config.renderer_name)
    color_camera, depth_camera = config.MakeCameras()
    frame = _frame(plant, config.X_PB.base_frame or "world")
    X_FB = config.X_PB.GetDeterministicValue()
    X_PB = frame.GetFixedPoseInBodyFrame() @ X_FB
    body_frame_id = plant.GetBodyFrameIdOrThrow(frame.body().index())
    sensor = builder.AddNamedSystem(
        f"rgbd_sensor_{config.name}", RgbdSensor(body_frame_id, X_PB, color_camera, depth_camera)
    )
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    return sensor


def intrinsics(config: CameraConfig) -> CameraInfo:
    """The depth camera's pinhole model (fx, fy, cx, cy, width, height)."""
    return config.MakeCameras()[1].core().intrinsics()


def camera_pose(sensor: RgbdSensor, sensor_context, config: CameraConfig) -> RigidTransform:
    """X_WC of the depth camera frame C (+z forward, +x right, +y down)."""
    X_WB = sensor.body_pose_in_world_output_port().Eval(sensor_context)
    X_BC = config.MakeCameras()[1].core().sensor_pose_in_camera_body()
    return X_WB @ X_BC


def image_array(image) -> np.ndarray:
    """A Drake image as a numpy array without the trailing channel axis for 1-channel images."""
    data = np.array(image.data, copy=True)
    return data[..., 0] if data.shape[-1] == 1 else data
