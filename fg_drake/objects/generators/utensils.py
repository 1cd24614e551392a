"""Kitchen utensils lying flat: handle from x = 0 along +x, working end (blade, bowl, head, wires) beyond it."""

from __future__ import annotations

import numpy as np
from manifold3d import OpType

from fg_drake.objects.generators.base import (
    PLASTIC,
    SILICONE,
    STEEL,
    WOOD,
    ClassInfo,
    Part,
    Size,
    choice,
    handle_material,
    material,
    uniform,
)
from fg_drake.objects.shapes import (
    Section,
    Solid,
    along_x,
    arc,
    bowl,
    box,
    capsule,
    ellipsoid,
    extrude,
    grid,
    holes,
    plate,
    polygon,
    round_handle,
    rounded_box,
    tube,
    union,
)


def _grip(rng: np.random.Generator, length: float, width: float, thick: float, kind: str | None = None) -> Solid:
    """A handle from x = 0 to ``length``: turned ("round") or a flat rounded bar ("flat")."""
    kind = kind or choice(rng, ("round", "flat"))
    if kind == "round":
        return round_handle(length, width / 2.0 * uniform(rng, 0.8, 1.0), width / 2.0 * uniform(rng, 0.7, 0.9))
    return rounded_box((length, width, thick), thick * 0.45).translate((length / 2.0, 0.0, 0.0))


def _stamped_handle(length: float, end_width: float, neck_width: float, thick: float) -> Solid:
    """A flat stamped cutlery handle: rounded wide end at x = 0, narrowing to the neck at x = ``length``."""
    outline = [(0.0, -end_width / 2.0), (0.35 * length, -end_width * 0.45), (length, -neck_width / 2.0),
               (length, neck_width / 2.0), (0.35 * length, end_width * 0.45), (0.0, end_width / 2.0)]
    return plate(outline, thick, corner_radius=min(end_width, neck_width) * 0.4)


def knife(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A chef's / utility knife: handle, blade split along its length into spine (top) and edge (bottom) bands."""
    length, height = size["length"], size["width"]
    handle_length = float(np.clip(length * uniform(rng, 0.38, 0.45), 0.09, 0.14))
    blade_length = length - handle_length
    thick = uniform(rng, 0.0018, 0.0025)
    h = height / 2.0
    tip_drop = uniform(rng, 0.55, 0.8)
    outline = [(0.0, -h), (0.55 * blade_length, -h), (0.82 * blade_length, -h + 0.25 * height),
               (blade_length, h - tip_drop * height), (0.75 * blade_length, h - 0.08 * height), (0.0, h)]
    blade = plate(outline, thick).translate((handle_length - 0.004, 0.0, 0.0))
    split = h - uniform(rng, 0.35, 0.5) * height
    spine, edge = blade.split_by_plane((0.0, 1.0, 0.0), split)
    grip_width = min(uniform(rng, 0.019, 0.025), height * 0.95)
    grip = rounded_box((handle_length, grip_width, uniform(rng, 0.014, 0.019)), 0.006)
    grip = grip.translate((handle_length / 2.0, h - grip_width / 2.0, 0.0)) - blade
    steel = material(rng, "steel", STEEL)
    return {"handle": Part(grip, handle_material(rng)), "blade_spine": Part(spine, steel),
            "blade_edge": Part(edge, steel)}


def fork(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A table fork: stamped handle and a head of 3-4 tines."""
    length, width = size["length"], size["width"]
    thick = uniform(rng, 0.002, 0.003)
    handle_length = length * uniform(rng, 0.58, 0.65)
    head_length = length - handle_length
    count = int(rng.integers(3, 5))
    neck = uniform(rng, 0.007, 0.009)
    head = polygon([(0.0, -neck / 2.0), (0.3 * head_length, -width / 2.0), (head_length, -width / 2.0),
                    (head_length, width / 2.0), (0.3 * head_length, width / 2.0), (0.0, neck / 2.0)])
    slot = width / count * uniform(rng, 0.3, 0.45)
    pitch = width / count
    slots = [Section.square((0.62 * head_length, slot)).translate(
        (0.4 * head_length, -width / 2.0 + pitch * k - slot / 2.0)) for k in range(1, count)]
    head = head - Section.batch_boolean(slots, OpType.Add)
    tines = extrude(head.offset(-0.0005).offset(0.0005, circular_segments=8), thick).translate((handle_length, 0, 0))
    handle = _stamped_handle(handle_length + 0.002, width * uniform(rng, 0.7, 0.9), neck, thick)
    steel = material(rng, "steel", STEEL)
    return {"handle": Part(handle - tines, steel), "tines": Part(tines, steel)}


def _spoon(rng: np.random.Generator, size: Size, *, bowl_length: tuple[float, float], depth: tuple[float, float],
           wall: float, grip: str, bowl_material: str) -> dict[str, Part]:
    """A bowl (rim at z = 0, concave up) at the +x end of a handle that reaches into the back of the bowl."""
    length, width = size["length"], size["width"]
    a = length * uniform(rng, *bowl_length) / 2.0
    b = width / 2.0
    c = uniform(rng, *depth)
    head = bowl((a, b, c), wall).translate((length - a, 0.0, 0.0))
    handle_length = length - 2.0 * a + a * 0.5
    if grip == "stamped":
        handle = _stamped_handle(handle_length, width * uniform(rng, 0.5, 0.7), 0.008, uniform(rng, 0.002, 0.003))
        handle_mat = material(rng, "steel", STEEL)
    else:
        radius = uniform(rng, 0.006, 0.01)
        handle = round_handle(handle_length, radius, radius * 0.8).translate((0.0, 0.0, radius * 0.3))
        handle_mat = material(rng, "wood", WOOD) if grip == "wood" else handle_material(rng)
    handle = handle - ellipsoid((a, b, c)).translate((length - a, 0.0, 0.0))
    mats = {"steel": material(rng, "steel", STEEL), "wood": handle_mat}
    return {"bowl": Part(head, mats[bowl_material]), "handle": Part(handle, handle_mat)}


def tablespoon(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _spoon(rng, size, bowl_length=(0.32, 0.4), depth=(0.008, 0.012), wall=0.0015, grip="stamped",
                  bowl_material="steel")


def wooden_spoon(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _spoon(rng, size, bowl_length=(0.22, 0.3), depth=(0.008, 0.014), wall=0.004, grip="wood",
                  bowl_material="wood")


def ice_cream_scoop(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A thick hemispherical scoop on a chunky handle."""
    return _spoon(rng, size, bowl_length=(0.26, 0.32), depth=(0.022, 0.03), wall=0.0025, grip="any",
                  bowl_material="steel")


def _dipper(rng: np.random.Generator, size: Size, depth_ratio: tuple[float, float], perforated: bool
            ) -> dict[str, Part]:
    """Ladle and skimmer: a bowl (deep or shallow, perforated) and a rod handle that climbs from its rim."""
    length, width = size["length"], size["width"]
    radius = width / 2.0
    depth = radius * uniform(rng, *depth_ratio)
    head = bowl((radius, radius, depth), 0.0012 if not perforated else 0.0015)
    if perforated:
        head = holes(head, grid(width, width, 0.009, inside=radius * 0.75), 0.0022)
    rod = uniform(rng, 0.0035, 0.005)
    rise = uniform(rng, 0.05, 0.09)
    reach = length - 2.0 * radius
    path = [(radius - rod, 0.0, 0.0), (radius + 0.3 * reach, 0.0, rise * 0.75), (radius + 0.8 * reach, 0.0, rise),
            (length - radius - rod * 1.5, 0.0, rise * 0.9)]
    handle = tube(path, rod) - ellipsoid((radius, radius, depth))
    steel = material(rng, "steel", STEEL)
    return {"bowl": Part(head.translate((radius, 0, 0)), steel),
            "handle": Part(handle.translate((radius, 0, 0)), steel)}


def ladle(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _dipper(rng, size, (0.7, 0.95), perforated=False)


def skimmer(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _dipper(rng, size, (0.15, 0.25), perforated=True)


def _flat_head_tool(rng: np.random.Generator, size: Size, *, head_ratio: tuple[float, float],
                    thickness: tuple[float, float], head_material: str, rounded_tip: bool,
                    slots: int = 0, drop: float = 0.0) -> dict[str, Part]:
    """Spatulas, turners and slicers: a handle and a flat head plate of the class's width beyond it. With
    ``drop`` the head sits that much lower than the handle, joined by a neck (pancake turners)."""
    length, width = size["length"], size["width"]
    head_length = length * uniform(rng, *head_ratio)
    handle_length = length - head_length
    thick = uniform(rng, *thickness)
    w = width / 2.0
    if rounded_tip:
        outline = [(0.0, -0.3 * w), (0.35 * head_length, -w), (head_length, -w), (head_length, w),
                   (0.35 * head_length, w), (0.0, 0.3 * w)]
    else:
        outline = [(0.0, -0.25 * w), (0.3 * head_length, -w), (head_length, -w * 0.9), (head_length, w * 0.9),
                   (0.3 * head_length, w), (0.0, 0.25 * w)]
    section = polygon(outline).offset(-w * 0.2).offset(w * 0.2, circular_segments=24)
    for k in range(slots):
        y = -w * 0.55 + 1.1 * w * (k + 0.5) / slots
        section = section - Section.square((0.5 * head_length, 1.1 * w / slots * 0.35), True).translate(
            (0.6 * head_length, y))
    head = extrude(section, thick).translate((handle_length, 0.0, -drop))
    if drop > 0.0:
        head = union([head, capsule((handle_length + 0.01, 0.0, -drop), (handle_length - 0.01, 0.0, 0.0), 0.004)])
    grip = _grip(rng, handle_length, uniform(rng, 0.018, 0.026), uniform(rng, 0.012, 0.018)) - head
    mats = {"silicone": material(rng, "plastic", SILICONE), "steel": material(rng, "steel", STEEL),
            "nylon": material(rng, "dark", PLASTIC), "wood": material(rng, "wood", WOOD)}
    return {"handle": Part(grip, handle_material(rng)), "head": Part(head, mats[head_material])}


def spatula(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _flat_head_tool(rng, size, head_ratio=(0.3, 0.38), thickness=(0.003, 0.005),
                           head_material=choice(rng, ("silicone", "wood")), rounded_tip=True)


def flat_spatula(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """An icing spatula / palette knife: long narrow round-ended steel blade."""
    return _flat_head_tool(rng, size, head_ratio=(0.5, 0.6), thickness=(0.001, 0.0015), head_material="steel",
                           rounded_tip=True)


def pancake_turner(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A slotted turner whose wide head sits below the handle on an angled neck."""
    return _flat_head_tool(rng, size, head_ratio=(0.3, 0.36), thickness=(0.0015, 0.003),
                           head_material=choice(rng, ("steel", "nylon")), rounded_tip=False,
                           slots=int(rng.integers(3, 5)), drop=uniform(rng, 0.015, 0.025))


def slicer(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A cheese plane: trapezoid steel head with a cutting slot across it."""
    return _flat_head_tool(rng, size, head_ratio=(0.38, 0.45), thickness=(0.0015, 0.0025), head_material="steel",
                           rounded_tip=False, slots=1)


def whisk(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A balloon whisk: 4-6 wire loops through the axis, ends held inside the handle."""
    length, width = size["length"], size["width"]
    handle_length = length * uniform(rng, 0.38, 0.45)
    wire = uniform(rng, 0.0009, 0.0013)
    loop_length = length - handle_length - wire
    s = np.linspace(0.0, 1.0, 15)
    x = handle_length - 0.015 + (loop_length + 0.015) * np.sin(s * np.pi / 2.0)
    r = np.maximum(width / 2.0 * np.sin(s * np.pi) ** 0.7 * (1.0 - 0.25 * s), 0.003)
    r[-1] = 0.0
    half = np.column_stack([x, r, np.zeros_like(s)])
    loop = np.concatenate([half, half[-2::-1] * np.array([1.0, -1.0, 1.0])])
    count = int(rng.integers(4, 7))
    wires = union([tube(loop, wire, 8).rotate((180.0 * k / count + 7.0, 0.0, 0.0)) for k in range(count)])
    grip = round_handle(handle_length, uniform(rng, 0.01, 0.013), uniform(rng, 0.008, 0.011))
    return {"handle": Part(grip, handle_material(rng)), "wires": Part(wires, material(rng, "steel", STEEL))}


def masher(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A potato masher standing on its perforated plate; two rods carry the upright handle."""
    height, width = size["height"], size["width"]
    thick = uniform(rng, 0.004, 0.006)
    head_plate = extrude(Section.circle(width / 2.0, 40).scale((uniform(rng, 0.6, 1.0), 1.0)), thick)
    head_plate = holes(head_plate, grid(width, width, 0.012, inside=width / 2.0 - 0.008), 0.0035)
    handle_length = height * uniform(rng, 0.4, 0.5)
    z_handle = height - handle_length
    rod = uniform(rng, 0.0025, 0.0035)
    spread = width * 0.3
    rods = [tube([(0.0, sy * spread, thick / 2.0), (0.0, sy * 0.006, z_handle + 0.01)], rod) for sy in (-1, 1)]
    head = union([head_plate.translate((0.0, 0.0, thick / 2.0)), *rods])
    grip = round_handle(handle_length, uniform(rng, 0.012, 0.016), uniform(rng, 0.01, 0.013))
    grip = grip.rotate((0.0, -90.0, 0.0)).translate((0.0, 0.0, z_handle)) - head
    return {"handle": Part(grip, handle_material(rng)), "head": Part(head, material(rng, "steel", STEEL))}


def peeler(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A Y-peeler: handle, U-shaped frame, and the blade strung between the frame's arms."""
    length, width = size["length"], size["width"]
    handle_length = length * uniform(rng, 0.55, 0.65)
    rod = uniform(rng, 0.002, 0.003)
    w = width / 2.0 - rod
    arm = [(length - rod, w, 0.0), (handle_length + 0.02, w * 0.95, 0.0), (handle_length + 0.004, w * 0.3, 0.0),
           (handle_length - 0.012, 0.0, 0.0)]
    frame = tube(arm + [(p[0], -p[1], p[2]) for p in arm[-2::-1]], rod, 10)
    blade = box((0.008, 2.0 * w, 0.001)).rotate((0.0, 25.0, 0.0)).translate((length - rod - 0.004, 0.0, 0.0))
    grip = rounded_box((handle_length, uniform(rng, 0.02, 0.028), uniform(rng, 0.01, 0.015)), 0.005)
    grip = grip.translate((handle_length / 2.0, 0.0, 0.0))
    frame = frame - grip - blade
    steel = material(rng, "steel", STEEL)
    return {"handle": Part(grip, handle_material(rng)), "frame": Part(frame, steel), "blade": Part(blade, steel)}


def scissors(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """Closed kitchen scissors lying flat: two finger loops behind the pivot, two stacked pointed blades."""
    length, width = size["length"], size["width"]
    blade_length = length * uniform(rng, 0.5, 0.58)
    thick = uniform(rng, 0.0015, 0.002)
    root = uniform(rng, 0.011, 0.015)
    blade_section = polygon([(-0.01, -root / 2.0), (blade_length * 0.7, -root * 0.35), (blade_length, 0.0),
                             (blade_length * 0.7, root * 0.35), (-0.01, root / 2.0)])
    blades = union([extrude(blade_section, thick).translate((length - blade_length, 0.0, sz * thick * 0.55))
                    for sz in (-1.0, 1.0)])
    rod = uniform(rng, 0.003, 0.004)
    loop_small = uniform(rng, 0.009, 0.012)
    loop_large = width / 2.0 - rod - 0.001
    rings = []
    for sign, radius in ((1.0, loop_small), (-1.0, loop_large)):
        centre = (radius + rod, sign * (width / 2.0 - radius - rod), 0.0)
        ring = arc(centre, radius, 0.0, 360.0, 25, plane="xy")
        rings.append(tube(ring, rod, 10, closed=True))
        rings.append(capsule((centre[0] + radius * 0.7, centre[1] * 0.6, 0.0),
                             (length - blade_length + 0.005, 0.0, 0.0), rod, 10))
    handles = union(rings) - blades
    return {"handles": Part(handles, material(rng, "plastic", PLASTIC)),
            "blades": Part(blades, material(rng, "steel", STEEL))}


def rolling_pin(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A wooden barrel with a turned handle at each end."""
    length, width = size["length"], size["width"]
    radius = width / 2.0
    handle_length = uniform(rng, 0.07, 0.1)
    barrel_length = length - 2.0 * handle_length
    barrel = along_x(Solid.cylinder(barrel_length, radius, radius, 48)).translate((handle_length, 0.0, 0.0))
    grip_r = uniform(rng, 0.011, 0.015)
    left = round_handle(handle_length + 0.01, grip_r * 0.9, grip_r)
    right = left.mirror((1.0, 0.0, 0.0)).translate((length, 0.0, 0.0))
    handles = union([left, right]) - barrel
    return {"barrel": Part(barrel, material(rng, "wood", WOOD)), "handles": Part(handles, material(rng, "wood", WOOD))}


def tongs(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """Spring tongs lying on their side, slightly open: two strip arms from a hinge at x = 0, cupped tips."""
    length, width = size["length"], size["width"]
    strip = uniform(rng, 0.014, 0.02)
    gauge = uniform(rng, 0.0012, 0.0018)
    tip_length = length * uniform(rng, 0.25, 0.32)
    half_angle = np.degrees(np.arctan2(width / 2.0 - 0.004, length))
    arms = []
    for sign in (-1.0, 1.0):
        arm = box((length, gauge, strip)).translate((length / 2.0, 0.0, 0.0))
        arms.append(arm.rotate((0.0, 0.0, sign * half_angle)))
        pad = box((tip_length * 0.5, 0.004, strip)).translate((length - tip_length * 0.3, 0.0, 0.0))
        arms.append(pad.rotate((0.0, 0.0, sign * half_angle)))
    hinge = Solid.cylinder(strip, 0.008, 0.008, 24, True).translate((0.004, 0.0, 0.0))
    whole = union([*arms, hinge])
    handle, tips = whole.split_by_plane((-1.0, 0.0, 0.0), -(length - tip_length))
    steel = material(rng, "steel", STEEL)
    return {"handle": Part(handle, steel), "tips": Part(tips, steel)}


def grater(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A flat rasp grater: perforated steel blade in a frame, on a handle."""
    length, width = size["length"], size["width"]
    blade_length = length * uniform(rng, 0.58, 0.66)
    handle_length = length - blade_length
    thick = uniform(rng, 0.001, 0.0015)
    half = blade_length / 2.0
    blade = plate([(-half, -width / 2), (half, -width / 2), (half, width / 2), (-half, width / 2)], thick,
                  corner_radius=0.004)
    blade = holes(blade, grid(blade_length - 0.02, width - 0.012, 0.007), 0.0014)
    rails = [box((blade_length, 0.003, 0.004)).translate((0.0, sy * (width / 2.0 - 0.0015), 0.0)) for sy in (-1, 1)]
    blade = union([blade.translate((blade_length / 2.0, 0.0, 0.0)), *rails]).translate((handle_length, 0.0, 0.0))
    grip = _grip(rng, handle_length + 0.005, uniform(rng, 0.022, 0.028), uniform(rng, 0.014, 0.02), "flat") - blade
    return {"handle": Part(grip, handle_material(rng)), "blade": Part(blade, material(rng, "steel", STEEL))}


def reamer(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A hand citrus reamer: turned handle and a ribbed cone."""
    length, width = size["length"], size["width"]
    head_length = length * uniform(rng, 0.45, 0.55)
    handle_length = length - head_length
    ribs = int(rng.integers(7, 11))
    r = width / 2.0
    star = [(r * (1.0 if k % 2 == 0 else 0.72) * np.cos(np.pi * k / ribs),
             r * (1.0 if k % 2 == 0 else 0.72) * np.sin(np.pi * k / ribs)) for k in range(2 * ribs)]
    head = along_x(polygon(star).extrude(head_length, 0, 0.0, (0.08, 0.08))).translate((handle_length, 0.0, 0.0))
    grip = round_handle(handle_length + 0.004, uniform(rng, 0.011, 0.014), uniform(rng, 0.012, 0.016)) - head
    wood = material(rng, "wood", WOOD)
    return {"handle": Part(grip, wood), "head": Part(head, wood)}


def garlic_press(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """Two flat arms in a shallow V and, at the hinge end, the hollow chamber with its plunger."""
    length, width = size["length"], size["width"]
    head_length = length * uniform(rng, 0.3, 0.38)
    arm_length = length - head_length
    thick = uniform(rng, 0.008, 0.012)
    bar = uniform(rng, 0.012, 0.018)
    spread = np.degrees(np.arctan2(width / 2.0 - bar / 2.0, arm_length))
    arms = [rounded_box((arm_length, bar, thick), thick * 0.45).translate((-arm_length / 2.0, 0.0, 0.0)).rotate(
        (0.0, 0.0, sign * spread)).translate((arm_length, 0.0, 0.0)) for sign in (-1.0, 1.0)]
    depth = uniform(rng, 0.022, 0.03)
    chamber_width = min(width, uniform(rng, 0.03, 0.04))
    chamber = box((head_length, chamber_width, depth)) - box((head_length - 0.006, chamber_width - 0.006, depth))\
        .translate((0.0, 0.0, 0.003))
    chamber = chamber.translate((arm_length + head_length / 2.0, 0.0, 0.0))
    handles = union(arms) - chamber
    alloy = material(rng, "steel", 2700.0)
    return {"handles": Part(handles, alloy), "head": Part(chamber, alloy)}


_FAMILY = "utensils"
CLASSES: tuple[ClassInfo, ...] = (
    ClassInfo("knife", ("handle", "blade_spine", "blade_edge"), {"length": (0.20, 0.33), "width": (0.022, 0.05)},
              knife, _FAMILY),
    ClassInfo("fork", ("handle", "tines"), {"length": (0.17, 0.21), "width": (0.022, 0.03)}, fork, _FAMILY),
    ClassInfo("tablespoon", ("bowl", "handle"), {"length": (0.17, 0.21), "width": (0.035, 0.045)}, tablespoon,
              _FAMILY),
    ClassInfo("wooden spoon", ("bowl", "handle"), {"length": (0.25, 0.35), "width": (0.045, 0.065)}, wooden_spoon,
              _FAMILY),
    ClassInfo("ice cream scoop", ("bowl", "handle"), {"length": (0.17, 0.22), "width": (0.05, 0.065)},
              ice_cream_scoop, _FAMILY),
    ClassInfo("ladle", ("bowl", "handle"), {"length": (0.27, 0.36), "width": (0.07, 0.10)}, ladle, _FAMILY),
    ClassInfo("skimmer", ("bowl", "handle"), {"length": (0.30, 0.40), "width": (0.09, 0.13)}, skimmer, _FAMILY),
    ClassInfo("spatula", ("handle", "head"), {"length": (0.25, 0.33), "width": (0.045, 0.065)}, spatula, _FAMILY),
    ClassInfo("flat spatula", ("handle", "head"), {"length": (0.24, 0.35), "width": (0.025, 0.04)}, flat_spatula,
              _FAMILY),
    ClassInfo("pancake turner", ("handle", "head"), {"length": (0.28, 0.36), "width": (0.065, 0.10)},
              pancake_turner, _FAMILY),
    ClassInfo("slicer", ("handle", "head"), {"length": (0.20, 0.26), "width": (0.055, 0.08)}, slicer, _FAMILY),
    ClassInfo("whisk", ("handle", "wires"), {"length": (0.22, 0.32), "width": (0.05, 0.08)}, whisk, _FAMILY),
    ClassInfo("masher", ("handle", "head"), {"height": (0.22, 0.28), "width": (0.07, 0.10)}, masher, _FAMILY),
    ClassInfo("peeler", ("handle", "frame", "blade"), {"length": (0.14, 0.19), "width": (0.055, 0.075)}, peeler,
              _FAMILY),
    ClassInfo("scissors", ("handles", "blades"), {"length": (0.18, 0.24), "width": (0.06, 0.085)}, scissors,
              _FAMILY),
    ClassInfo("rolling pin", ("barrel", "handles"), {"length": (0.38, 0.48), "width": (0.045, 0.065)}, rolling_pin,
              _FAMILY),
    ClassInfo("tongs", ("handle", "tips"), {"length": (0.22, 0.32), "width": (0.04, 0.07)}, tongs, _FAMILY),
    ClassInfo("grater", ("handle", "blade"), {"length": (0.26, 0.33), "width": (0.03, 0.045)}, grater, _FAMILY),
    ClassInfo("reamer", ("handle", "head"), {"length": (0.15, 0.20), "width": (0.04, 0.055)}, reamer, _FAMILY),
    ClassInfo("garlic press", ("handles", "head"), {"length": (0.16, 0.21), "width": (0.045, 0.065)}, garlic_press,
              _FAMILY),
)
