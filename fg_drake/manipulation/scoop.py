"""Where a spoon can be in a deep pot: poses of the spoon whose handle clears the rim it leans over.

A spoon in a pot leans its handle over the rim behind the bowl, so the handle's pitch is bounded below by that
rim: in the scene's pot (8 cm deep, 15 cm across) a wooden spoon with its bowl on the floor needs 30-45 deg,
more than its shallow bowl can hold a bean at (a bowl 8 mm deep over a 34 mm half-length holds one up to about
27 deg). A scoop in the middle of the pot at a fixed pitch (the first version: 34 deg, 3 cm short of the
centre) laid the handle on the rim and turned the spoon in the hand. So the scoop pushes the beans across the
floor against the wall ahead of the bowl, where the handle has the most room over the rim behind, and rises
along that wall, the wall holding the beans in the bowl, levelling the bowl as fast as the rim allows.
"""

from __future__ import annotations

import numpy as np
import trimesh
from pydrake.math import RigidTransform, RotationMatrix

from fg_drake.grasping import gripper
from fg_drake.manipulation.rotations import rotation_taking
from fg_drake.manipulation.scenes import Container

_Z = np.array([0.0, 0.0, 1.0])
RIM_MARGIN = 0.012  # m the handle's underside stays above the rim where it crosses the wall
WALL_GAP = 0.004  # m the bowl stays inside the pot's wall
HAND_GAP = 0.03  # m: the fingers' gap on a spoon handle, a little wider than any catalog handle
PITCHES = np.radians(np.arange(-6.0, 60.5, 0.5))  # bowl-down pitches tried, smallest first


def _pitched(u_W: np.ndarray, R_WO: RotationMatrix, pitch: float) -> RotationMatrix:
    """R_WO turned about the horizontal axis across the spoon so that handle -> bowl points ``pitch`` below level."""
    h = np.array([u_W[0], u_W[1], 0.0]) / np.hypot(u_W[0], u_W[1])
    return rotation_taking(u_W, h * np.cos(pitch) - _Z * np.sin(pitch)) @ R_WO


class SpoonInPot:
    """Spoon poses in a pot, the spoon along the pot's diameter in the direction ``out`` (handle -> bowl: the
    bowl pushes toward the wall ahead along ``out``, the handle leans over the rim behind).

    ``R_WO`` is the spoon's orientation with handle -> bowl pointing along ``out`` (level or not); ``bowl_O``
    holds the bowl's vertices in O and ``clear_O`` the points that must clear the rim (the handle's and the
    hand's corners), also in O; convex hulls are enough, only extremes matter.
    """

    def __init__(self, R_WO: RotationMatrix, u_O: np.ndarray, bowl_O: np.ndarray, clear_O: np.ndarray,
                 floor_W: np.ndarray, container: Container):
        self.R_WO, self.u_O = R_WO, u_O
        self.bowl_O, self.clear_O = bowl_O, clear_O
        self.floor_W, self.container = np.asarray(floor_W, float), container
        u_W = R_WO @ u_O
        self.out = np.array([u_W[0], u_W[1], 0.0]) / np.hypot(u_W[0], u_W[1])

    def orientation(self, pitch: float) -> RotationMatrix:
        return _pitched(self.R_WO @ self.u_O, self.R_WO, pitch)

    def pose(self, pitch: float, low: float, reach: float) -> RigidTransform:
        """The spoon at ``pitch`` with the bowl's lowest point ``low`` above the floor and its farthest point along
        ``out`` ``reach`` beyond the pot's axis (the bowl on the diameter along ``out``), pulled back where the
        curved wall would otherwise come closer than WALL_GAP to the bowl."""
        R = self.orientation(pitch)
        a = self.bowl_O @ R.matrix().T  # bowl vertices, W orientation, relative to the tool origin
        side = np.cross(_Z, self.out)
        p = self.floor_W + _Z * (low - a[:, 2].min()) - side * (np.mean(a, axis=0) @ side)
        p = p + self.out * (reach - float(np.max(a @ self.out)))
        for _ in range(3):  # the bowl's outline is curved: its corners may meet the wall before its tip
            radial = np.hypot(*((a + p - self.floor_W)[:, :2].T))
            p = p + self.out * min(0.0, self.container.inner_radius - WALL_GAP - float(radial.max()))
        return RigidTransform(R, p)

    def rim_clearance(self, X_WO: RigidTransform) -> float:
        """Height of the handle's and hand's lowest point above the rim over the wall ring and beyond (negative:
        they hit it)."""
        c = self.container
        points = self.clear_O @ X_WO.rotation().matrix().T + X_WO.translation()
        radial = np.hypot(*((points - self.floor_W)[:, :2].T))
        over = radial >= c.inner_radius - 0.005
        if not over.any():
            return np.inf
        return float(points[over, 2].min() - (self.floor_W[2] + c.depth))

    def least_pitch(self, low: float, reach: float, floor_pitch: float = PITCHES[0]) -> float:
        """The smallest pitch (not below ``floor_pitch``) whose handle clears the rim by RIM_MARGIN; the steepest
        tried when none does."""
        for pitch in PITCHES[PITCHES >= floor_pitch]:
            if self.rim_clearance(self.pose(pitch, low, reach)) >= RIM_MARGIN:
                return float(pitch)
        return float(PITCHES[-1])


def hull_vertices(mesh: trimesh.Trimesh) -> np.ndarray:
    """The vertices of a part's convex hull (what the pose search needs, a fraction of the mesh)."""
    return np.asarray(mesh.convex_hull.vertices, dtype=float)


def hand_corners_O(X_OG: RigidTransform, finger_gap: float = HAND_GAP) -> np.ndarray:
    """The corners of the 2F-85's boxes (palm, fingers, pads) for a finger gap, in O for the grasp X_OG."""
    corners = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
    p_G = np.concatenate([box.center + corners * box.size for box in gripper.collision_boxes(finger_gap)])
    return p_G @ X_OG.rotation().matrix().T + X_OG.translation()
