"""The scene of each manipulation task: the tool on the table and the receptacle beside it.

Receptacles are generated SDF (no meshes): open containers (pot, bowl, the mug to clean) are a disc and a ring
of wall boxes, the plate a flat disc, the nail block a heavy block with the nail on a prismatic joint, the
receiver a post carrying a marker volume (the receiver's hand). Joint friction is a PD-controlled actuator with
zero stiffness, a damping gain and an effort limit: under SAP that is Coulomb friction at the effort limit plus
viscous damping, so the nail slides only when struck and the cap turns only when twisted. Those actuators need a
zero desired state, which :func:`hold_joint_friction` fixes. Beans are small spheres, each its own model.

Tools come from the part-annotated catalog (exported with fg_drake.objects.sdf_export) except the two no
catalog class has: the capped bottle (articulated: body and cap on a revolute joint), which stands in a holder
that keeps its body from turning, and the squeeze bottle.
"""

from __future__ import annotations

import dataclasses as dc
from pathlib import Path

import numpy as np
import trimesh
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Context

from fg_drake.manipulation.config import (
    CAPPED_BOTTLE,
    SQUEEZE_BOTTLE,
    TASKS,
    ManipulationConfig,
    check_config,
)
from fg_drake.objects.model import AnnotatedObject
from fg_drake.station.scene_objects import SceneObject

FRICTION = 0.8
BEAN_MASS = 0.0015  # kg, a dry bean
WALL_SEGMENTS = 16
WALL = 0.006  # m, container wall thickness
PLATE_RADIUS, PLATE_THICKNESS = 0.11, 0.012
NAIL_TRAVEL = 0.025  # m the nail can be driven
NAIL_FRICTION = 15.0  # N: the nail slides only under a larger push
NAIL_DAMPING = 2000.0  # N s/m beyond the friction (creep under the nail's own weight: 0.02 mm/s)
CAP_FRICTION = 0.05  # N m
CAP_DAMPING = 0.01  # N m s
NAIL_BLOCK_HEIGHT, NAIL_PROUD = 0.06, 0.03
NAIL_TOP = NAIL_BLOCK_HEIGHT + NAIL_PROUD  # m above the block's bottom


@dc.dataclass(frozen=True)
class Container:
    """An open cylinder in its frame R (origin at the bottom centre, +z up)."""

    inner_radius: float
    depth: float  # from the inside floor to the rim
    floor: float  # floor thickness


@dc.dataclass
class TaskScene:
    """Everything a manipulation trial places, with the geometry the primitives and checks need."""

    config: ManipulationConfig
    tool: SceneObject
    tool_object: AnnotatedObject  # parts of the tool in its frame O
    X_WO: RigidTransform  # tool's initial pose
    receptacle: SceneObject | None
    X_WR: RigidTransform | None
    container: Container | None  # the receptacle's inside when it is a pot, bowl or mug
    beans: list[SceneObject]
    bean_poses: list[RigidTransform]
    marker_R: np.ndarray | None = None  # receiver's hand proxy centre in R
    receptacle_size: np.ndarray | None = None  # bounding box (x, y, z) of the receptacle's collision geometry in R
    stand: SceneObject | None = None  # the block a flat tool rests on (stand_height > 0), or the bottle's holder
    X_WS: RigidTransform | None = None

    def receptacle_box(self) -> tuple[RigidTransform, np.ndarray] | None:
        """The receptacle as a box obstacle (X_WB at the box centre, size) for the planner."""
        if self.receptacle is None:
            return None
        return self.X_WR @ RigidTransform([0.0, 0.0, self.receptacle_size[2] / 2]), self.receptacle_size

    def scene_objects(self) -> list[SceneObject]:
        """Tool first (the grasp target), then the receptacle, the beans and the tool's stand."""
        return [self.tool, *([self.receptacle] if self.receptacle else []), *self.beans,
                *([self.stand] if self.stand else [])]

    def poses(self) -> list[RigidTransform]:
        return [self.X_WO, *([self.X_WR] if self.receptacle else []), *self.bean_poses,
                *([self.X_WS] if self.stand else [])]

    def part_points(self, parts: tuple[str, ...], count: int = 400) -> np.ndarray:
        """Surface samples of the named tool parts, in O (for contact and effect-point heuristics)."""
        mesh = trimesh.util.concatenate([self.tool_object.parts[p] for p in parts])
        return np.asarray(trimesh.sample.sample_surface(mesh, count, seed=0)[0])


# --- SDF pieces ---------------------------------------------------------------------------------------------

def _inertia(mass: float, size: tuple[float, float, float]) -> str:
    x, y, z = size
    ixx, iyy, izz = mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12, mass * (x * x + y * y) / 12
    return (f"<inertial><pose>0 0 {z / 2} 0 0 0</pose><mass>{mass}</mass><inertia><ixx>{ixx:.6g}</ixx>"
            f"<iyy>{iyy:.6g}</iyy><izz>{izz:.6g}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>")


def _proximity(rigid_hydroelastic: bool = False) -> str:
    """Point contact (no hydroelastic representation): robust for thin walls and small beans. A part the 2F-85
    grips (the bottle's cap) is rigid hydroelastic instead: against the compliant pads that is a pressure patch
    as stiff as the pads, where point contact on a light body is soft (the pads sank 7 mm into the cap and held
    the bottle's neck too)."""
    hydro = "<drake:rigid_hydroelastic/><drake:mesh_resolution_hint>0.004</drake:mesh_resolution_hint>"
    return (f"<drake:proximity_properties>{hydro if rigid_hydroelastic else ''}"
            f"<drake:mu_dynamic>{FRICTION}</drake:mu_dynamic>"
            f"<drake:mu_static>{FRICTION}</drake:mu_static></drake:proximity_properties>")


def _shape(name: str, pose: tuple[float, ...], geometry: str, rgba: str, collide: bool = True,
           rigid_hydroelastic: bool = False) -> str:
    p = " ".join(f"{v:.6g}" for v in pose)
    visual = (f'<visual name="{name}_visual"><pose>{p}</pose><geometry>{geometry}</geometry>'
              f"<material><diffuse>{rgba}</diffuse></material></visual>")
    if not collide:
        return visual
    return visual + (f'<collision name="{name}"><pose>{p}</pose><geometry>{geometry}</geometry>'
                     f"{_proximity(rigid_hydroelastic)}</collision>")


def _box(x: float, y: float, z: float) -> str:
    return f"<box><size>{x:.6g} {y:.6g} {z:.6g}</size></box>"


def _cylinder(radius: float, length: float) -> str:
    return f"<cylinder><radius>{radius:.6g}</radius><length>{length:.6g}</length></cylinder>"


def _model(name: str, links: str) -> str:
    return (f'<?xml version="1.0"?>\n<sdf version="1.9" xmlns:drake="http://drake.mit.edu">'
            f'<model name="{name}">{links}</model></sdf>\n')


def _friction_joint(name: str, kind: str, parent: str, child: str, axis_pose: str, lower: float, upper: float,
                    effort: float, damping: float) -> str:
    return (f'<joint name="{name}" type="{kind}"><pose>{axis_pose}</pose><parent>{parent}</parent>'
            f"<child>{child}</child><axis><xyz>0 0 1</xyz><limit><lower>{lower}</lower><upper>{upper}</upper>"
            f"<effort>{effort}</effort></limit></axis>"
            f'<drake:controller_gains p="0" d="{damping}"/></joint>')


def container_sdf(name: str, container: Container, mass: float, rgba: str) -> str:
    """A disc floor and a ring of wall boxes: an open container whose inside is really empty."""
    wall = WALL
    r, depth, floor = container.inner_radius, container.depth, container.floor
    height = floor + depth
    parts = [_shape("floor", (0, 0, floor / 2, 0, 0, 0), _cylinder(r + wall, floor), rgba)]
    chord = 2 * (r + wall) * np.tan(np.pi / WALL_SEGMENTS) + 0.002
    for k in range(WALL_SEGMENTS):
        angle = 2 * np.pi * k / WALL_SEGMENTS
        c = r + wall / 2
        pose = (c * np.cos(angle), c * np.sin(angle), floor + depth / 2, 0, 0, angle)
        parts.append(_shape(f"wall_{k}", pose, _box(wall, chord, depth), rgba))
    diameter = 2 * (r + wall)
    link = f'<link name="{name}">{_inertia(mass, (diameter, diameter, height))}{"".join(parts)}</link>'
    return _model(name, link)


def plate_sdf(name: str, radius: float, thickness: float, mass: float) -> str:
    shape = _shape("plate", (0, 0, thickness / 2, 0, 0, 0), _cylinder(radius, thickness), "0.95 0.95 0.92 1")
    return _model(name, f'<link name="{name}">{_inertia(mass, (2 * radius, 2 * radius, thickness))}{shape}</link>')


def nail_block_sdf(name: str) -> str:
    """A 2 kg wooden block with a nail standing NAIL_PROUD above it on a prismatic joint with friction."""
    block_h, proud = NAIL_BLOCK_HEIGHT, NAIL_PROUD
    block = (f'<link name="{name}">{_inertia(2.0, (0.10, 0.10, block_h))}'
             f'{_shape("block", (0, 0, block_h / 2, 0, 0, 0), _box(0.10, 0.10, block_h), "0.72 0.55 0.36 1")}</link>')
    shank = _shape("shank", (0, 0, -0.015, 0, 0, 0), _cylinder(0.003, 0.05), "0.6 0.6 0.62 1", collide=False)
    head = _shape("head", (0, 0, proud - 0.002, 0, 0, 0), _cylinder(0.010, 0.004), "0.6 0.6 0.62 1")
    nail = (f'<link name="nail"><pose>0 0 {block_h} 0 0 0</pose><inertial><mass>0.005</mass><inertia>'
            "<ixx>1e-6</ixx><iyy>1e-6</iyy><izz>1e-7</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>"
            f"{shank}{head}</link>")
    joint = _friction_joint("nail_slide", "prismatic", name, "nail", "0 0 0 0 0 0", -NAIL_TRAVEL, 0.0,
                            NAIL_FRICTION, NAIL_DAMPING)
    return _model(name, block + nail + joint)


def receiver_sdf(name: str, marker_R: np.ndarray) -> str:
    """A heavy post with the receiver's hand as a visual-only marker box on top."""
    post_h = marker_R[2] - 0.03
    post = _shape("post", (0, 0, post_h / 2, 0, 0, 0), _cylinder(0.025, post_h), "0.3 0.3 0.35 1")
    base = _shape("base", (0, 0, 0.005, 0, 0, 0), _cylinder(0.08, 0.01), "0.3 0.3 0.35 1")
    hand = _shape("hand", (*marker_R, 0, 0, 0), _box(0.09, 0.08, 0.04), "0.95 0.75 0.6 0.6", collide=False)
    return _model(name, f'<link name="{name}">{_inertia(4.0, (0.16, 0.16, post_h))}{base}{post}{hand}</link>')


def bean_sdf(name: str, radius: float) -> str:
    i = 2 * BEAN_MASS * radius**2 / 5
    geometry = f"<sphere><radius>{radius}</radius></sphere>"
    return _model(name, (
        f'<link name="{name}"><inertial><mass>{BEAN_MASS}</mass><inertia><ixx>{i:.4g}</ixx><iyy>{i:.4g}</iyy>'
        f"<izz>{i:.4g}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>"
        f'<visual name="v"><geometry>{geometry}</geometry><material><diffuse>0.45 0.2 0.1 1</diffuse></material>'
        f'</visual><collision name="c"><geometry>{geometry}</geometry>{_proximity()}</collision></link>'
    ))


# --- own tools ------------------------------------------------------------------------------------------------

FOOT = 0.003  # m, radius of the capped bottle's base feet
_BOTTLE = {"radius": 0.032, "height": 0.15, "neck_radius": 0.013, "neck": 0.03, "cap_radius": 0.018, "cap": 0.022,
           "base": 0.066, "base_height": 0.02}
# The holder the capped bottle stands in: a heavy square sleeve around the bottle's square base. The base turns
# freely by about 7 deg before its corners meet the walls; from then on the sleeve, held by its weight's friction
# on the table (about 0.8 N m), takes the cap's joint friction (0.05 N m + damping). The sleeve is taller than the
# grasp's 10 cm lift (planning.lift_height): the base never leaves it, so setting the bottle back needs no aim (a
# bottle hanging a few degrees askew in the grip misses a low holder by a centimetre).
HOLDER_CLEARANCE, HOLDER_WALL, HOLDER_HEIGHT, HOLDER_MASS = 0.004, 0.012, 0.13, 3.0


def _cylinder_mesh(radius: float, height: float, z0: float) -> trimesh.Trimesh:
    mesh = trimesh.creation.cylinder(radius=radius, height=height, sections=32)
    mesh.apply_translation([0, 0, z0 + height / 2])
    return mesh


def capped_bottle_object() -> AnnotatedObject:
    b = _BOTTLE
    base_top = FOOT + b["base_height"]
    base = trimesh.creation.box([b["base"], b["base"], base_top])  # the feet included
    base.apply_translation([0, 0, base_top / 2])
    parts = {
        "body": trimesh.util.concatenate([base, _cylinder_mesh(b["radius"], b["height"] - base_top, base_top)]),
        "neck": _cylinder_mesh(b["neck_radius"], b["neck"], b["height"]),
        "cap": _cylinder_mesh(b["cap_radius"], b["cap"], b["height"] + b["neck"]),
    }
    return AnnotatedObject(CAPPED_BOTTLE, "capped_bottle_000", parts, mass=1.2)


def capped_bottle_sdf(name: str) -> str:
    """The bottle (a square base, the round body and the neck, 1.2 kg, filled) and its cap on a revolute joint
    with friction."""
    b = _BOTTLE
    base_top = FOOT + b["base_height"]
    body = _shape("body", (0, 0, (b["height"] + base_top) / 2, 0, 0, 0), _cylinder(b["radius"], b["height"] - base_top),
                  "0.2 0.5 0.3 0.9")
    base = _shape("base", (0, 0, b["base_height"] / 2 + FOOT, 0, 0, 0), _box(b["base"], b["base"], b["base_height"]),
                  "0.2 0.5 0.3 0.9")
    neck_z = b["height"] + b["neck"] / 2
    neck = _shape("neck", (0, 0, neck_z, 0, 0, 0), _cylinder(b["neck_radius"], b["neck"]), "0.2 0.5 0.3 0.9")
    top = b["height"] + b["neck"]
    cap = _shape("cap", (0, 0, b["cap"] / 2, 0, 0, 0), _cylinder(b["cap_radius"], b["cap"]), "0.9 0.9 0.9 1",
                 rigid_hydroelastic=True)
    # A foot under each corner of the base: a flat box on the table is one point contact (it rocks); four
    # points stand it still.
    corner = b["base"] / 2 - FOOT
    feet = "".join(
        _shape(f"foot_{k}", (sx * corner, sy * corner, FOOT, 0, 0, 0), f"<sphere><radius>{FOOT}</radius></sphere>",
               "0.2 0.5 0.3 0.9")
        for k, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1)))
    )
    links = (
        f'<link name="{name}">{_inertia(1.2, (2 * b["radius"], 2 * b["radius"], b["height"]))}{body}{base}{neck}'
        f"{feet}</link>"
        f'<link name="cap"><pose>0 0 {top} 0 0 0</pose>{_inertia(0.01, (0.036, 0.036, b["cap"]))}{cap}</link>'
        + _friction_joint("cap_turn", "revolute", name, "cap", "0 0 0 0 0 0", -1e3, 1e3, CAP_FRICTION, CAP_DAMPING)
    )
    return _model(name, links)


def bottle_holder_sdf(name: str) -> str:
    """Four walls around the capped bottle's square base (no floor: the bottle stands on the table)."""
    inner = _BOTTLE["base"] + 2 * HOLDER_CLEARANCE
    c, length, h = (inner + HOLDER_WALL) / 2, inner + 2 * HOLDER_WALL, HOLDER_HEIGHT
    walls = "".join(
        _shape(f"wall_{k}", (c * np.cos(a), c * np.sin(a), h / 2, 0, 0, a), _box(HOLDER_WALL, length, h),
               "0.45 0.35 0.3 1")
        for k, a in enumerate(np.arange(4) * np.pi / 2)
    )
    return _model(name, f'<link name="{name}">{_inertia(HOLDER_MASS, (length, length, h))}{walls}</link>')


def squeeze_bottle_object() -> AnnotatedObject:
    """A ketchup bottle standing upright, its nozzle (a cone) on top."""
    body = _cylinder_mesh(0.030, 0.16, 0.0)
    nozzle = trimesh.creation.cone(radius=0.012, height=0.03, sections=24)
    nozzle.apply_translation([0, 0, 0.16])
    return AnnotatedObject(SQUEEZE_BOTTLE, "squeeze_bottle_000", {"body": body, "nozzle": nozzle}, mass=0.4)


# --- the scene ------------------------------------------------------------------------------------------------

_CONTAINERS = {
    "pot": (Container(0.075, 0.08, 0.01), 2.5, "0.35 0.35 0.38 1"),
    "bowl": (Container(0.07, 0.05, 0.008), 1.5, "0.85 0.85 0.8 1"),
    "mug": (Container(0.036, 0.09, 0.008), 0.9, "0.2 0.3 0.55 1"),
}
MUG_CAVITY = Container(0.030, 0.09, 0.01)  # the catalog mug's inside, approximately (beans start in it)
RECEIVER_MARKER = np.array([0.0, 0.0, 0.30])


def _tool(config: ManipulationConfig, rng: np.random.Generator, cache_dir: Path) -> tuple[SceneObject, AnnotatedObject]:
    if config.tool == CAPPED_BOTTLE:
        obj = capped_bottle_object()
        return SceneObject("tool", "tool", sdf_text=capped_bottle_sdf("tool"), class_name=obj.class_name,
                           annotated=obj, radius=0.04), obj
    if config.tool == SQUEEZE_BOTTLE:
        obj = squeeze_bottle_object()
    else:
        from fg_drake.objects.catalog import generate, instances_per_class

        instance = config.tool_instance if config.tool_instance >= 0 else int(rng.integers(instances_per_class()))
        obj = generate(config.tool, instance)
    from fg_drake.objects.sdf_export import export_sdf, model_name

    path = export_sdf(obj, cache_dir)
    radius = float(np.linalg.norm(obj.bounds()[1, :2] - obj.bounds()[0, :2]) / 2)
    return SceneObject("tool", model_name(obj), sdf_path=path, class_name=obj.class_name, annotated=obj,
                       radius=radius), obj


def _bean_poses(center_W: np.ndarray, inner_radius: float, radius: float, count: int) -> list[RigidTransform]:
    """Layers of beans on a square grid inside a cylinder, starting a bean above the floor."""
    pitch = 2.2 * radius
    n = int(np.floor(2 * (inner_radius - radius) / pitch))
    offsets = [(i, j) for i in range(n) for j in range(n)]
    grid = [np.array([i - (n - 1) / 2, j - (n - 1) / 2]) * pitch for i, j in offsets]
    grid = [g for g in grid if np.linalg.norm(g) <= inner_radius - 1.2 * radius]
    poses = []
    for k in range(count):
        layer, g = divmod(k, len(grid))
        p = center_W + np.array([grid[g][0], grid[g][1], radius * 1.1 + layer * pitch])
        poses.append(RigidTransform(p))
    return poses


def build_task_scene(config: ManipulationConfig, rng: np.random.Generator, cache_dir: Path, table_z: float = 0.0
                     ) -> TaskScene:
    """The task's tool, receptacle and beans at their (jittered) places on the table."""
    spec = check_config(config)
    jitter = lambda: rng.uniform(-config.placement_jitter, config.placement_jitter, 2)
    tool, tool_obj = _tool(config, rng, cache_dir)
    tool_xy = np.asarray(config.tool_xy) + jitter()
    yaw = np.deg2rad(config.tool_yaw_deg + rng.uniform(-config.yaw_jitter_deg, config.yaw_jitter_deg))
    R_WO = RotationMatrix(RollPitchYaw(np.deg2rad(config.tool_roll_deg), 0, yaw))
    z_min = float(np.min((tool_obj.combined_mesh().vertices @ R_WO.matrix().T)[:, 2]))
    X_WO = RigidTransform(R_WO, [*tool_xy, table_z + config.stand_height + 0.001 - z_min])
    stand, X_WS = None, None
    if config.stand_height > 0:
        stand, X_WS = _stand(config, tool_obj, X_WO, table_z)
    elif config.tool == CAPPED_BOTTLE:
        stand = SceneObject("stand", "stand", sdf_text=bottle_holder_sdf("stand"), class_name="bottle holder")
        X_WS = RigidTransform(R_WO, [*tool_xy, table_z + 0.0005])
    receptacle, X_WR, container, marker, size = None, None, None, None, None
    if spec.receptacle:
        xy = np.asarray(config.receptacle_xy) + jitter()
        X_WR = RigidTransform([*xy, table_z + 0.001])
        kind = spec.receptacle
        if kind in _CONTAINERS:
            container, mass, rgba = _CONTAINERS[kind]
            sdf = container_sdf("receptacle", container, mass, rgba)
            diameter = 2 * (container.inner_radius + WALL)
            size = np.array([diameter, diameter, container.floor + container.depth])
        elif kind == "plate":
            sdf = plate_sdf("receptacle", PLATE_RADIUS, PLATE_THICKNESS, 0.6)
            size = np.array([2 * PLATE_RADIUS, 2 * PLATE_RADIUS, PLATE_THICKNESS])
        elif kind == "nail block":
            sdf = nail_block_sdf("receptacle")
            size = np.array([0.10, 0.10, NAIL_TOP])
        else:
            marker = RECEIVER_MARKER
            sdf = receiver_sdf("receptacle", marker)
            size = np.array([0.16, 0.16, marker[2] - 0.03])
        receptacle = SceneObject("receptacle", "receptacle", sdf_text=sdf, class_name=kind)
    beans: list[SceneObject] = []
    bean_poses: list[RigidTransform] = []
    if spec.beans_in:
        if spec.beans_in == "tool":
            center = X_WO.translation() + X_WO.rotation() @ _cavity_center(tool_obj)
            inner, floor = MUG_CAVITY.inner_radius, MUG_CAVITY.floor
        else:
            center, inner, floor = X_WR.translation(), container.inner_radius, container.floor
        bean_poses = _bean_poses(center + [0, 0, floor], inner, config.bean_radius, config.num_beans)
        beans = [SceneObject(f"bean_{k:02d}", f"bean_{k:02d}", sdf_text=bean_sdf(f"bean_{k:02d}", config.bean_radius))
                 for k in range(config.num_beans)]
    return TaskScene(config, tool, tool_obj, X_WO, receptacle, X_WR, container, beans, bean_poses, marker, size,
                     stand, X_WS)


REST_LENGTH, REST_INSET = 0.03, 0.005  # m along the tool's long axis: each block's length, its inset from the end
SLOT_WALL, SLOT_CLEARANCE = 0.01, 0.001  # m: a slotted block's wall thickness, and the play either side of the tool


def _stand(config: ManipulationConfig, obj: AnnotatedObject, X_WO: RigidTransform, table_z: float
           ) -> tuple[SceneObject, RigidTransform]:
    """A rest of two heavy blocks, one under each end of the tool, each as high as the tool's underside above
    it: the tool lies level with its middle free, so a flat tool (a spoon, a knife) can be grasped from above
    anywhere between them without a finger meeting a block (a single block under the centre of mass is where
    the best-scored grasps are, and the fingers knocked the tool off it). With ``stand_slot`` each block also
    has two walls that hold the tool's section in a slot that deep: a knife stands on its edge in them."""
    use = TASKS[config.task].tools[config.tool]
    mesh = obj.combined_mesh()
    points = np.asarray(trimesh.sample.sample_surface(mesh, 5000, seed=0)[0])  # dense: the blocks' spans are short
    vertices = points @ X_WO.rotation().matrix().T  # in the tool's orientation, W-aligned
    com = X_WO.rotation() @ mesh.center_mass
    work = X_WO.rotation() @ np.mean([obj.parts[p].centroid for p in use.work], axis=0)
    axis = np.array([work[0] - com[0], work[1] - com[1], 0.0])
    axis /= np.linalg.norm(axis)
    across_axis = np.cross([0, 0, 1.0], axis)
    along, height = (vertices - com) @ axis, vertices[:, 2] - vertices[:, 2].min()
    across = (vertices - com) @ across_axis
    width = float(np.ptp(across)) + 0.01 + (2 * SLOT_WALL if config.stand_slot > 0 else 0.0)
    centers = [along.max() - REST_INSET - REST_LENGTH / 2, along.min() + REST_INSET + REST_LENGTH / 2]
    middle = float(np.mean(centers))
    # Slotted blocks are centred under the tool's section (their walls must lie either side of it); plain ones
    # under its centre of mass.
    offset = float(np.mean([across.min(), across.max()])) if config.stand_slot > 0 else 0.0
    blocks = []
    for k, center in enumerate(centers):
        under = np.abs(along - center) <= REST_LENGTH / 2
        h = config.stand_height + float(height[under].min())
        x = center - middle
        blocks.append(_shape(f"block_{k}", (x, 0, h / 2, 0, 0, 0), _box(REST_LENGTH, width, h), "0.55 0.4 0.3 1"))
        if config.stand_slot > 0:
            low = under & (height <= height[under].min() + config.stand_slot)
            sides = (across[low].min() - offset - SLOT_CLEARANCE - SLOT_WALL / 2,
                     across[low].max() - offset + SLOT_CLEARANCE + SLOT_WALL / 2)
            z = h + config.stand_slot / 2
            blocks += [_shape(f"slot_{k}_{j}", (x, y, z, 0, 0, 0), _box(REST_LENGTH, SLOT_WALL, config.stand_slot),
                              "0.55 0.4 0.3 1") for j, y in enumerate(sides)]
    p_W = X_WO.translation() + com + axis * middle + across_axis * offset
    X_WS = RigidTransform(RollPitchYaw(0, 0, float(np.arctan2(axis[1], axis[0]))), [p_W[0], p_W[1], table_z + 0.0005])
    size = (abs(centers[0] - centers[1]) + REST_LENGTH, width, config.stand_height + config.stand_slot)
    sdf = _model("stand", f'<link name="stand">{_inertia(3.0, size)}{"".join(blocks)}</link>')
    return SceneObject("stand", "stand", sdf_text=sdf, class_name="stand"), X_WS


def _cavity_center(obj: AnnotatedObject) -> np.ndarray:
    """The bottom centre of a mug's body (the cup without the handle), in O."""
    bounds = obj.parts["body"].bounds
    return np.array([(bounds[0, 0] + bounds[1, 0]) / 2, (bounds[0, 1] + bounds[1, 1]) / 2, 0.0])


def hold_joint_friction(plant: MultibodyPlant, context: Context, instances: list[ModelInstanceIndex]) -> None:
    """Fix a zero desired state for the friction actuators of the given instances (nail block, capped bottle)."""
    plant_context = plant.GetMyMutableContextFromRoot(context)
    for instance in instances:
        n = plant.num_actuated_dofs(instance)
        if n and not plant.get_desired_state_input_port(instance).HasValue(plant_context):
            plant.get_desired_state_input_port(instance).FixValue(plant_context, np.zeros(2 * n))
