"""Manipulation primitives: each task's motion as a sequence of motion primitives on the hand pose X_WG.

Motion primitives (move to a pose, move along a line, rotate about an axis, hold) produce hand poses; a task
primitive chains them from rule-based heuristics as in the paper: the tool's operating direction (which tool
axis must point where) and the effect point on the receptacle (where the working part must go). The hand holds
the tool rigidly, so a desired tool pose X_WO maps to the hand pose X_WG = X_WO X_OG of the executed grasp.
The same segments drive the robot (IK per pose, fg_drake.manipulation.trial) and a scripted hand in tests.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
import trimesh
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RotationMatrix

from fg_drake.manipulation.config import TASKS
from fg_drake.manipulation.rotations import rotation_taking
from fg_drake.manipulation.scenes import (
    NAIL_TOP,
    PLATE_THICKNESS,
    RECEIVER_MARKER,
    WALL,
    TaskScene,
)
from fg_drake.manipulation.scoop import SpoonInPot, hand_corners_O, hull_vertices

_Z = np.array([0.0, 0.0, 1.0])
APPROACH_CLEARANCE = 0.08  # m above the effect point before descending
PRESS_DEPTH = 0.008  # m the working part is pushed into a surface it scrubs (the arm and the grip give way some)
ROBOT_BASE_W = np.zeros(3)  # the Gen3's base is welded at W's origin (fg_drake.scenario's default directives)
MUG_STROKE_BELOW_RIM = 0.03  # m: the brush scrubs the mug's outer wall this far below the rim
# rad: the arcs about the mug's axis (3 rad of wall in all), centred on the tool's side or to either side of it.
# Arcs of +-0.5 rad had no IK on one side for 3 of 10 grasps (all_tasks trials 70, 79, 88).
MUG_ARCS = ((0.3, -0.6, 0.6, -0.6, 0.6, -0.3), (0.6, -0.6, 0.6, -0.6, 0.6), (-0.6, 0.6, -0.6, 0.6, -0.6))
# m: the stirring head's lowest point above the pot's floor. Pressed on the floor (its centre 2.5 cm up), the
# dragged head turned a wooden spoon 30 deg in the grip and the stir fell to a tenth of a turn about the axis.
STIR_FLOOR_GAP = 0.008
SCOOP_LOW = 0.003  # m: the spoon bowl's lowest point above the pot's floor while it pushes the beans
SCOOP_SLIDE = 0.07  # m: the push starts with the bowl's tip this far short of the wall ahead, and ends at it
SCOOP_LIFT = 0.05  # m: the bowl's lowest point ends this far above the rim (10 cm: no IK at the top for a grasp)
SCOOP_LEVEL = np.radians(-6.0)  # on the way up the bowl levels to this pitch (its tip slightly up) at most


@dc.dataclass
class Segment:
    """One motion primitive: the hand passes through ``X_WG`` (from where the previous segment ended)."""

    name: str
    X_WG: list[RigidTransform]
    speed: float = 1.0  # fraction of the robot's velocity scale
    free: bool = False  # a free-space move: plan around obstacles to the last pose
    hold_seconds: float = 0.0  # wait at the end
    grip_force: float | None = None  # N commanded from the start of this segment (None: keep)
    precise: bool = False  # a contact motion whose depth matters: IK within tighter tolerances (trial.PRECISE)


@dc.dataclass
class ToolMotion:
    """Builds segments on desired tool poses, starting from the tool's pose in the hand."""

    X_OG: RigidTransform
    X_WO: RigidTransform
    segments: list[Segment] = dc.field(default_factory=list)

    def through(self, name: str, poses: list[RigidTransform], **kwargs) -> None:
        """Pass the tool through the given poses."""
        self.segments.append(Segment(name, [X @ self.X_OG for X in poses], **kwargs))
        self.X_WO = poses[-1]

    def move_to(self, name: str, X_WO: RigidTransform, **kwargs) -> None:
        self.through(name, [X_WO], free=True, **kwargs)

    def line(self, name: str, p_WO: np.ndarray, steps: int = 4, R_WO: RotationMatrix | None = None, **kwargs) -> None:
        """Straight line of the tool origin to ``p_WO`` (orientation slerped to ``R_WO``)."""
        start = self.X_WO
        q0, q1 = start.rotation().ToQuaternion(), (R_WO or start.rotation()).ToQuaternion()
        poses = [RigidTransform(RotationMatrix(q0.slerp(s, q1)), (1 - s) * start.translation() + s * np.asarray(p_WO))
                 for s in np.linspace(0, 1, steps + 1)[1:]]
        self.through(name, poses, **kwargs)

    def rotate_about(self, name: str, p_W: np.ndarray, axis_W: np.ndarray, angle: float, steps: int = 6,
                     **kwargs) -> None:
        """Rotate the tool by ``angle`` about the line through ``p_W`` along ``axis_W``."""
        start = self.X_WO
        axis = np.asarray(axis_W) / np.linalg.norm(axis_W)
        poses = []
        for s in np.linspace(0, 1, steps + 1)[1:]:
            R = RotationMatrix(AngleAxis(s * angle, axis))
            X_rot = RigidTransform(p_W) @ RigidTransform(R) @ RigidTransform(-np.asarray(p_W))
            poses.append(X_rot @ start)
        self.through(name, poses, **kwargs)

    def hold(self, name: str, seconds: float, **kwargs) -> None:
        self.through(name, [self.X_WO], hold_seconds=seconds, **kwargs)


def _centroid(scene: TaskScene, parts: tuple[str, ...]) -> np.ndarray:
    return np.mean([scene.tool_object.parts[p].centroid for p in parts], axis=0)


def _extreme(scene: TaskScene, parts: tuple[str, ...], direction_O: np.ndarray) -> np.ndarray:
    """The point of the parts farthest along ``direction_O`` (a working face), on the parts' centre line."""
    vertices = np.concatenate([scene.tool_object.parts[p].vertices for p in parts])
    center = _centroid(scene, parts)
    return center + direction_O * float(np.max((vertices - center) @ direction_O))


def _face_normal(scene: TaskScene, parts: tuple[str, ...], toward_O: np.ndarray) -> np.ndarray:
    """The normal of a flat working part's face (its thinnest oriented-bounding-box axis) on the side of
    ``toward_O``. Not hold -> work: that tilts up to 9 deg from the face of a catalog scrub brush, which then
    met the plate with one end, and the lever turned the brush 6 deg in the grip (measured)."""
    box = trimesh.util.concatenate([scene.tool_object.parts[p] for p in parts]).bounding_box_oriented
    axes = box.primitive.transform[:3, :3]
    normal = axes[:, int(np.argmin(box.primitive.extents))]
    return normal if normal @ toward_O > 0 else -normal


def _horizontal(v: np.ndarray) -> np.ndarray:
    h = np.array([v[0], v[1], 0.0])
    return h / np.linalg.norm(h)


def _posed(R_WO: RotationMatrix, p_O: np.ndarray, p_W: np.ndarray) -> RigidTransform:
    """The tool pose with orientation R_WO that puts its point p_O at p_W."""
    return RigidTransform(R_WO, np.asarray(p_W) - R_WO @ np.asarray(p_O))


def _yaw_taking(a: np.ndarray, b: np.ndarray) -> RotationMatrix:
    """The turn about the vertical that takes the horizontal part of ``a`` onto that of ``b``."""
    h, d = _horizontal(a), _horizontal(b)
    return RotationMatrix.MakeZRotation(float(np.arctan2(np.cross(h, d) @ _Z, h @ d)))


def _scoop(motion: ToolMotion, scene: TaskScene, R_WO: RotationMatrix, u_O: np.ndarray, floor_W: np.ndarray) -> None:
    """Push the beans across the pot's floor against the wall ahead of the bowl and lift them up that wall
    (fg_drake.manipulation.scoop): each pose at the least bowl-down pitch whose handle and hand clear the rim
    behind, the bowl's lowest point SCOOP_LOW above the floor, then levelling on the way up until the bowl is
    SCOOP_LIFT above the rim."""
    c, parts = scene.container, scene.tool_object.parts
    clear_O = np.concatenate([hull_vertices(parts["handle"]), hand_corners_O(motion.X_OG)])
    spoon = SpoonInPot(R_WO, u_O, hull_vertices(parts["bowl"]), clear_O, floor_W, c)
    reaches = np.linspace(c.inner_radius - SCOOP_SLIDE, c.inner_radius, 6)  # the wall pulls the last ones back
    start = spoon.pose(spoon.least_pitch(SCOOP_LOW, reaches[0]), SCOOP_LOW, reaches[0])
    above = RigidTransform(start.rotation(), start.translation() + [0, 0, c.depth + APPROACH_CLEARANCE])
    motion.move_to("above pot", above)
    motion.line("dip", start.translation(), speed=0.3, precise=True)
    motion.through("scoop", [spoon.pose(spoon.least_pitch(SCOOP_LOW, r), SCOOP_LOW, r) for r in reaches[1:]],
                   speed=0.15, precise=True)
    lows = np.linspace(SCOOP_LOW, c.depth + SCOOP_LIFT, 9)[1:]
    wall = c.inner_radius
    motion.through("lift", [spoon.pose(spoon.least_pitch(z, wall, SCOOP_LEVEL), z, wall) for z in lows], speed=0.15)
    motion.hold("show", 0.5)


def primitive_variants(task: str) -> int:
    """How many variants of the task's primitive ``plan_primitive`` can build (tried in order until one plans)."""
    return len(MUG_ARCS) if task == "mug_cleaning" else 1


def plan_primitive(scene: TaskScene, X_WO: RigidTransform, X_OG: RigidTransform, X_WR: RigidTransform | None,
                   hold_force: float, variant: int = 0) -> list[Segment]:
    """The task's segments, from the held tool's pose ``X_WO`` and the receptacle's pose ``X_WR``; ``variant``
    (below ``primitive_variants(task)``) picks an alternative where the arm may not follow the first."""
    config = scene.config
    use = TASKS[config.task].tools[config.tool]
    motion = ToolMotion(X_OG, X_WO)
    work_O, hold_O = _centroid(scene, use.work), _centroid(scene, use.hold)
    R_WO = X_WO.rotation()
    task = config.task
    c = scene.container
    if task == "bean_pouring":
        # The mug tilts away from its handle, turned about the vertical first so that it pours toward the robot's
        # base: the hand on the handle then tips it from the bowl's far side. Poured away from the base, a
        # handle held from above puts the wrist under the tilted mug, beyond the Gen3's reach (no IK along the
        # tilt for pour directions within about 65 deg of the outward one).
        d = _horizontal(ROBOT_BASE_W - X_WR.translation())
        R_WO = _yaw_taking(R_WO @ (work_O - hold_O), d) @ R_WO
        mouth_O = np.array([*work_O[:2], scene.tool_object.parts["body"].bounds[1, 2]])
        height = float(scene.tool_object.parts["body"].bounds[1, 2])  # the mug's bottom must clear the rim
        pivot = X_WR.translation() + [0, 0, c.floor + c.depth + height + 0.01]
        motion.move_to("above bowl", _posed(R_WO, mouth_O, pivot - 0.02 * d))
        motion.rotate_about("tilt", pivot, np.cross(_Z, d), np.deg2rad(config.pour_tilt_deg), steps=8, speed=0.4)
        motion.hold("pour", 1.5)
        motion.rotate_about("untilt", pivot, np.cross(_Z, d), -np.deg2rad(config.pour_tilt_deg), steps=4)
    elif task in ("bean_scooping", "ingredients_mixing"):
        # Scooping and stirring work in any direction about the pot's axis; the spoon is turned about the vertical
        # so that the arm reaches out from its base instead of folding back: both lean the bowl toward the robot,
        # so that the hand on the handle, beyond the pot, points away from the base. (A scoop pushing away from the
        # base, pitched 35-45 deg, points the hand back at the base: no IK above the pot for the measured grasp.)
        u = R_WO @ (work_O - hold_O)  # handle -> bowl
        outward = X_WR.translation() - ROBOT_BASE_W
        R_WO = _yaw_taking(u, -outward) @ R_WO
        u = R_WO @ (work_O - hold_O)
        floor = X_WR.translation() + [0, 0, c.floor]
        rim = c.floor + c.depth
        if task == "bean_scooping":
            _scoop(motion, scene, R_WO, work_O - hold_O, floor)
        else:
            down = rotation_taking(u, -_Z * np.cos(0.3) + _horizontal(u) * np.sin(0.3)) @ R_WO
            ring = 0.45 * c.inner_radius
            head = np.concatenate([hull_vertices(scene.tool_object.parts[p]) for p in use.work])
            low = float(np.min((down.matrix() @ (head - work_O).T)[2]))  # the head's lowest point below work_O
            center = floor + [0, 0, STIR_FLOOR_GAP - low]
            motion.move_to("above pot", _posed(down, work_O, center + [ring, 0, rim + APPROACH_CLEARANCE]))
            motion.line("dip", _posed(down, work_O, center + [ring, 0, 0]).translation(), speed=0.3)
            angles = np.linspace(0, 2.3 * np.pi, 24)[1:]
            poses = [_posed(down, work_O, center + ring * np.array([np.cos(a), np.sin(a), 0])) for a in angles]
            motion.through("stir", poses, speed=0.4)
            motion.line("lift", motion.X_WO.translation() + [0, 0, rim + 0.05], speed=0.3)
    elif task == "nail_pounding":
        y = np.array([0.0, 1.0, 0.0])
        face_dir = y if (R_WO @ y)[2] < 0 else -y  # the striking face that already points lower
        down = rotation_taking(R_WO @ face_dir, -_Z) @ R_WO
        face_O = _extreme(scene, ("head",), face_dir)
        nail_top = X_WR.translation() + [0, 0, NAIL_TOP]
        motion.move_to("raise", _posed(down, face_O, nail_top + [0, 0, 0.10]))
        for k in range(config.strikes):
            motion.line(f"strike {k + 1}", _posed(down, face_O, nail_top - [0, 0, 0.015]).translation(), steps=1,
                        speed=2.0)
            motion.line(f"raise {k + 1}", _posed(down, face_O, nail_top + [0, 0, 0.10]).translation(), steps=1)
    elif task == "knife_handover":
        hand_W = X_WR.multiply(RECEIVER_MARKER)
        toward = _horizontal(hand_W - X_WO.multiply(hold_O))
        R = rotation_taking(R_WO @ (work_O - hold_O), toward) @ R_WO
        reach = float(np.linalg.norm(work_O - hold_O))
        motion.move_to("present", _posed(R, hold_O, hand_W - toward * (reach + 0.07)))
        motion.hold("offer", 1.0)
    elif task == "bottle_opening":
        # Set the bottle back down in its holder (the grasp lifted it inside the sleeve) and upright (twisting about
        # a tilted axis would wobble it against the walls), then turn the cap counter-clockwise seen from above (a
        # right-hand thread loosens) while the holder keeps the square base from turning.
        upright = rotation_taking(R_WO.matrix()[:, 2], _Z) @ R_WO
        stood = [*scene.X_WS.translation()[:2], scene.X_WO.translation()[2]]
        motion.line("set down", stood, steps=3, R_WO=upright, speed=0.3)
        axis_point = motion.X_WO.multiply(_centroid(scene, ("cap",)))
        turn = np.deg2rad(config.min_cap_turn_deg + 30.0)
        motion.rotate_about("twist", axis_point, _Z, turn, steps=int(np.ceil(turn / np.deg2rad(20))), speed=0.5)
        motion.hold("release", 0.3)
    elif task in ("dish_washing", "mug_cleaning"):
        n_O = _face_normal(scene, use.work, work_O - hold_O)
        face_O = _extreme(scene, use.work, n_O)
        if task == "dish_washing":
            R = rotation_taking(R_WO @ n_O, -_Z) @ R_WO
            top = X_WR.translation() + [0, 0, PLATE_THICKNESS - PRESS_DEPTH]
            s = np.array([0.0, 1.0, 0.0])
            motion.move_to("above plate", _posed(R, face_O, top - 0.06 * s + [0, 0, 0.04]))
            motion.line("touch", _posed(R, face_O, top - 0.06 * s).translation(), steps=2, speed=0.2)
            for k, end in enumerate((0.06, -0.06, 0.06)):
                motion.line(f"stroke {k + 1}", _posed(R, face_O, top + end * s).translation(), steps=6, speed=0.2)
            motion.line("lift", motion.X_WO.translation() + [0, 0, 0.06], steps=1)
        else:
            # The wall on the tool's side of the mug, scrubbed in arcs about the mug's axis at one height: the hand
            # stays level and high enough for its palm to clear the table (strokes up and down the wall would take
            # the palm into it). The side facing the robot's base is out of the Gen3's reach with the hand level.
            d = _horizontal(X_WR.translation() - X_WO.translation())
            R = rotation_taking(R_WO @ n_O, d) @ R_WO
            height = c.floor + c.depth - MUG_STROKE_BELOW_RIM
            wall = X_WR.translation() - d * (c.inner_radius + WALL - PRESS_DEPTH) + [0, 0, height]
            # Turned over high above the table, then lowered beside the mug.
            motion.move_to("over mug side", _posed(R, face_O, wall - 0.04 * d + [0, 0, 0.10]))
            motion.line("beside mug", _posed(R, face_O, wall - 0.04 * d).translation(), steps=3, speed=0.4)
            motion.line("touch", _posed(R, face_O, wall).translation(), steps=2, speed=0.2)
            for k, arc in enumerate(MUG_ARCS[variant]):
                motion.rotate_about(f"stroke {k + 1}", X_WR.translation(), _Z, arc, steps=round(abs(arc) / 0.1),
                                   speed=0.2)
            motion.line("back off", motion.X_WO.translation() - 0.05 * d, steps=1)
    elif task == "ketchup_squeezing":
        R = rotation_taking(R_WO @ (work_O - hold_O), -_Z) @ R_WO
        tip_O = _extreme(scene, use.work, (work_O - hold_O) / np.linalg.norm(work_O - hold_O))
        motion.move_to("over plate", _posed(R, tip_O, X_WR.translation() + [0, 0, 0.10]))
        motion.hold("squeeze", config.squeeze_seconds + 0.3, grip_force=config.squeeze_force)
        motion.hold("relax", 0.3, grip_force=hold_force)
    return motion.segments

