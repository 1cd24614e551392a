"""Cookware: pans, pots, mortars, sieves and colanders — revolved bodies with handles on +x."""

from __future__ import annotations

import numpy as np

from fg_drake.objects.generators.base import (
    ALUMINIUM,
    BAKELITE,
    CERAMIC,
    PLASTIC,
    STEEL,
    WOOD,
    ClassInfo,
    Material,
    Part,
    Size,
    choice,
    handle_material,
    material,
    uniform,
)
from fg_drake.objects.shapes import (
    Solid,
    arc,
    difference,
    grid,
    holes,
    revolve_shell,
    revolve_solid,
    round_handle,
    rounded_box,
    tube,
    union,
    vessel,
)


def _long_handle(rng: np.random.Generator, rim_radius: float, rim_height: float, length: float,
                 envelope: Solid) -> Solid:
    """A pan handle leaving the rim on +x, tilted up 8-20 degrees, trimmed to the body's outer surface."""
    tilt = uniform(rng, 8.0, 20.0)
    thick = uniform(rng, 0.018, 0.026)
    if rng.random() < 0.5:
        grip = rounded_box((length, uniform(rng, 0.024, 0.032), thick), thick * 0.45).translate((length / 2.0, 0, 0))
    else:
        grip = round_handle(length, thick * 0.45, thick * 0.55)
    grip = grip.rotate((0.0, -tilt, 0.0)).translate((rim_radius - 0.012, 0.0, rim_height - thick * 0.6))
    return grip - envelope


def _pan(rng: np.random.Generator, size: Size, depth: float, flare: float, wall: float,
         base: float) -> dict[str, Part]:
    radius = size["width"] / 2.0
    handle_length = (size["length"] - 2.0 * radius) / np.cos(np.radians(14.0)) + 0.012
    outline = [(radius - flare * depth, 0.0), (radius - 0.3 * flare * depth, 0.6 * depth), (radius, depth)]
    steel = rng.random() < 0.4
    if steel:  # stainless pans are about half as thick as aluminium ones
        body_mat = material(rng, "steel", STEEL)
        wall, base = wall * 0.45, base * 0.45
    else:
        body_mat = material(rng, "dark", ALUMINIUM)
    body, envelope = vessel(outline, wall, base)
    handle = _long_handle(rng, radius, depth, handle_length, envelope)
    handle_mat = material(rng, "bakelite", BAKELITE, "dark") if rng.random() < 0.7 else handle_material(rng)
    return {"body": Part(body, body_mat), "handle": Part(handle, handle_mat)}


def frying_pan(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _pan(rng, size, depth=uniform(rng, 0.035, 0.055), flare=uniform(rng, 0.6, 1.0),
                wall=uniform(rng, 0.0025, 0.0035), base=uniform(rng, 0.004, 0.006))


def saucepan(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _pan(rng, size, depth=uniform(rng, 0.07, 0.11), flare=uniform(rng, 0.0, 0.1),
                wall=uniform(rng, 0.002, 0.003), base=uniform(rng, 0.003, 0.005))


def saucepot(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A stock pot: straight walls, two loop handles on +-x."""
    depth = size["height"]
    radius = uniform(rng, 0.08, 0.11)
    reach = size["length"] / 2.0 - radius
    outline = [(radius, 0.0), (radius, depth)]
    body, envelope = vessel(outline, uniform(rng, 0.0015, 0.0022), uniform(rng, 0.003, 0.004))
    rod = uniform(rng, 0.004, 0.006)
    z = depth * uniform(rng, 0.78, 0.88)
    span = uniform(rng, 0.025, 0.035)
    loop = tube([(radius - rod, -span, z), (radius + reach - rod, -span * 0.8, z + 0.006),
                 (radius + reach - rod, span * 0.8, z + 0.006), (radius - rod, span, z)], rod)
    handles = union([loop, loop.rotate((0.0, 0.0, 180.0))]) - envelope
    mat = material(rng, "steel", ALUMINIUM)
    return {"body": Part(body, mat), "handles": Part(handles, mat)}


def mortar(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A thick turned bowl with a hemispherical grinding cavity (wood, ceramic or stone)."""
    radius, height = size["width"] / 2.0, size["height"]
    wall = uniform(rng, 0.008, 0.012)
    floor = uniform(rng, 0.012, 0.02)
    inner = radius - wall
    depth = height - floor
    s = np.linspace(0.0, np.pi / 2.0, 8)
    cavity = [(inner * np.sin(a), height - depth * np.cos(a)) for a in s]
    outline = [(0.0, 0.0), (radius * uniform(rng, 0.75, 0.9), 0.0), (radius, height * 0.55), (radius * 0.97, height)]
    body = revolve_solid(outline + cavity[::-1])
    kind = choice(rng, ("wood", "ceramic", "stone"))
    mat = {"wood": material(rng, "wood", WOOD), "ceramic": material(rng, "ceramic", CERAMIC),
           "stone": Material("marble", 2700.0, (0.85, 0.85, 0.82, 1.0))}[kind]
    return {"body": Part(body, mat)}


def _rim_ring(radius: float, z: float, rod: float) -> Solid:
    return tube(arc((0.0, 0.0, z), radius, 0.0, 360.0, 33, plane="xy"), rod, 8, closed=True)


def _strainer(rng: np.random.Generator, size: Size, conical: bool) -> dict[str, Part]:
    """Mesh bowl (thin steel shell at the density of wire mesh) hanging from a rim ring, long handle on +x,
    small hook ear on -x. ``conical`` gives a chinois-like cone, otherwise a hemisphere."""
    radius = size["width"] / 2.0
    depth = radius * (uniform(rng, 1.1, 1.5) if conical else uniform(rng, 0.7, 0.95))
    s = np.linspace(0.0, 1.0, 7)
    if conical:
        outline = [(max(radius * t, 0.004), depth * t) for t in s]
    else:
        outline = [(radius * np.sin(t * np.pi / 2.0), depth * (1.0 - np.cos(t * np.pi / 2.0))) for t in s]
    outline[0] = (max(outline[0][0], 0.004), 0.0)
    shell, envelope = vessel(outline, 0.0012)
    rod = uniform(rng, 0.0018, 0.0025)
    ear = tube(arc((-radius - 0.008, 0.0, depth), 0.008, -90.0, 90.0, 7, plane="xy")[::-1], rod, 8)
    bowl_part = union([shell, _rim_ring(radius, depth, rod), ear - envelope])
    mesh = material(rng, "wire mesh", 0.35 * STEEL, "steel")
    length = size["length"] - 2.0 * radius - 0.012
    thick = uniform(rng, 0.005, 0.008)
    handle = rounded_box((length, uniform(rng, 0.014, 0.022), thick), thick * 0.45)
    handle = handle.translate((radius + length / 2.0 - 0.004, 0.0, depth - thick / 2.0)) - envelope
    return {"bowl": Part(bowl_part, mesh), "handle": Part(handle, handle_material(rng))}


def sieve(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _strainer(rng, size, conical=False)


def strainer(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _strainer(rng, size, conical=rng.random() < 0.5)


def colander(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A perforated bowl on a foot ring with two side handles."""
    radius, height = size["width"] / 2.0, size["height"]
    foot = uniform(rng, 0.008, 0.014)
    s = np.linspace(0.0, 1.0, 6)
    floor = radius * uniform(rng, 0.45, 0.6)
    outline = [(floor + (radius - floor) * np.sin(t * np.pi / 2.0), (height - foot) * t) for t in s]
    wall = uniform(rng, 0.0012, 0.0025)
    bowl_shell, envelope = vessel(outline, wall)
    lift = (0.0, 0.0, foot)
    ring = revolve_shell([(floor * 0.8, 0.0), (floor * 0.85, foot + wall)], wall)
    body = union([bowl_shell.translate(lift), ring])
    envelope = envelope.translate(lift)
    drills = []
    for z_frac, count in ((0.35, 18), (0.6, 22)):
        for k in range(count):
            drill = Solid.cylinder(radius, 0.0035, 0.0035, 8).rotate((0.0, 90.0, 360.0 * k / count))
            drills.append(drill.translate((0.0, 0.0, foot + (height - foot) * z_frac)))
    body = holes(difference(body, drills), grid(floor * 1.2, floor * 1.2, 0.012, inside=floor * 0.6), 0.003)
    rod = uniform(rng, 0.004, 0.006)
    span = uniform(rng, 0.02, 0.03)
    z = height - uniform(rng, 0.008, 0.015)
    loop = tube([(radius - 2 * rod, -span, z), (radius + 0.02, -span * 0.7, z), (radius + 0.02, span * 0.7, z),
                 (radius - 2 * rod, span, z)], rod)
    handles = union([loop, loop.rotate((0.0, 0.0, 180.0))]) - envelope
    mat = material(rng, "steel", STEEL) if rng.random() < 0.5 else material(rng, "plastic", PLASTIC)
    return {"body": Part(body, mat), "handles": Part(handles, mat)}


_FAMILY = "cookware"
CLASSES: tuple[ClassInfo, ...] = (
    ClassInfo("frying pan", ("body", "handle"), {"width": (0.20, 0.28), "length": (0.36, 0.50)}, frying_pan,
              _FAMILY),
    ClassInfo("saucepan", ("body", "handle"), {"width": (0.14, 0.20), "length": (0.30, 0.40)}, saucepan, _FAMILY),
    ClassInfo("saucepot", ("body", "handles"), {"height": (0.10, 0.16), "length": (0.22, 0.30)}, saucepot, _FAMILY),
    ClassInfo("mortar", ("body",), {"height": (0.05, 0.08), "width": (0.08, 0.12)}, mortar, _FAMILY),
    ClassInfo("sieve", ("bowl", "handle"), {"width": (0.12, 0.20), "length": (0.30, 0.42)}, sieve, _FAMILY),
    ClassInfo("strainer", ("bowl", "handle"), {"width": (0.07, 0.11), "length": (0.17, 0.25)}, strainer, _FAMILY),
    ClassInfo("colander", ("body", "handles"), {"height": (0.09, 0.13), "width": (0.20, 0.26)}, colander, _FAMILY),
)
