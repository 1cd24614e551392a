"""Containers: bottles, vases, bowls, shakers, mills, spray cans, watering cans and funnels (revolved about +z)."""

from __future__ import annotations

import numpy as np

from fg_drake.objects.generators.base import (
    CERAMIC,
    GLASS,
    PLASTIC,
    STEEL,
    WOOD,
    ClassInfo,
    Part,
    Size,
    material,
    uniform,
)
from fg_drake.objects.shapes import (
    Solid,
    cylinder_z,
    grid,
    holes,
    revolve_shell,
    revolve_solid,
    tube,
    union,
    vessel,
)


def _neck_and_cap(z0: float, neck_length: float, neck_radius: float, wall: float,
                  cap_height: float) -> tuple[Solid, Solid]:
    """An open neck tube from ``z0`` and a screw cap over its top, the cap trimmed to sit around the neck."""
    r = neck_radius - wall / 2.0
    neck = revolve_shell([(r, z0), (r, z0 + neck_length)], wall)
    top = z0 + neck_length + wall / 2.0
    cap_outer = neck_radius + 0.0025
    cap = cylinder_z(cap_height, cap_outer).translate((0.0, 0.0, top + 0.002 - cap_height))
    return neck, cap - cylinder_z(neck_length + wall, neck_radius).translate((0.0, 0.0, z0))


def bottle(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A wine/water bottle: cylindrical body with shoulder, open neck tube, screw cap."""
    radius, height = size["width"] / 2.0, size["height"]
    glass = rng.random() < 0.5
    wall = uniform(rng, 0.0025, 0.0035) if glass else uniform(rng, 0.0008, 0.0012)
    neck_radius = uniform(rng, 0.011, 0.015)
    cap_height = uniform(rng, 0.014, 0.022)
    neck_length = height * uniform(rng, 0.08, 0.18)
    shoulder_top = height - cap_height - neck_length
    shoulder = shoulder_top - height * uniform(rng, 0.1, 0.25)
    outline = [(radius * 0.96, 0.0), (radius, 0.01), (radius, shoulder),
               (0.5 * (radius + neck_radius), shoulder + 0.6 * (shoulder_top - shoulder)), (neck_radius, shoulder_top)]
    body, _ = vessel(outline, wall)
    neck, cap = _neck_and_cap(shoulder_top - wall / 2.0, neck_length, neck_radius, wall, cap_height)
    mat = material(rng, "glass", GLASS) if glass else material(rng, "plastic", PLASTIC, "glass")
    cap_mat = material(rng, "plastic", PLASTIC)
    return {"body": Part(body, mat), "neck": Part(neck, mat), "cap": Part(cap, cap_mat)}


def vase(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A ceramic vase: bellied body, narrow waist, flared open neck."""
    radius, height = size["width"] / 2.0, size["height"]
    waist = radius * uniform(rng, 0.35, 0.55)
    neck_start = height * uniform(rng, 0.65, 0.8)
    wall = uniform(rng, 0.0035, 0.005)
    outline = [(radius * uniform(rng, 0.55, 0.7), 0.0), (radius, neck_start * uniform(rng, 0.35, 0.55)),
               (waist, neck_start)]
    body, _ = vessel(outline, wall, uniform(rng, 0.006, 0.01))
    flare = waist * uniform(rng, 1.15, 1.5)
    r0 = waist - wall / 2.0
    neck = revolve_shell([(r0, neck_start - wall / 2.0), (r0 * 0.95, neck_start + 0.4 * (height - neck_start)),
                          (min(flare, radius) - wall / 2.0, height - wall / 2.0)], wall)
    mat = material(rng, "ceramic", CERAMIC)
    return {"body": Part(body, mat), "neck": Part(neck, mat)}


def _bowl_outline(radius: float, height: float, foot: float, roundness: float) -> list[tuple[float, float]]:
    """A bowl's outer outline from the foot to the rim; ``roundness`` 0 = conical, 1 = quarter ellipse."""
    s = np.linspace(0.0, 1.0, 7)
    conical = foot + (radius - foot) * s
    rounded = foot + (radius - foot) * np.sin(s * np.pi / 2.0)
    r = roundness * rounded + (1.0 - roundness) * conical
    z = height * (roundness * (1.0 - np.cos(s * np.pi / 2.0)) + (1.0 - roundness) * s)
    return list(zip(r.tolist(), z.tolist()))


def cereal_bowl(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    radius, height = size["width"] / 2.0, size["height"]
    outline = _bowl_outline(radius, height, radius * uniform(rng, 0.4, 0.55), uniform(rng, 0.3, 0.9))
    body, _ = vessel(outline, uniform(rng, 0.0035, 0.005))
    ceramic = rng.random() < 0.7
    mat = material(rng, "ceramic", CERAMIC) if ceramic else material(rng, "plastic", PLASTIC)
    return {"body": Part(body, mat)}


def mixing_bowl(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A large bowl with a flat rim lip (steel, thin) or a thicker plastic wall."""
    lip = uniform(rng, 0.006, 0.012)
    radius, height = size["width"] / 2.0 - lip, size["height"]
    outline = _bowl_outline(radius, height, radius * uniform(rng, 0.35, 0.5), uniform(rng, 0.5, 1.0))
    outline.append((radius + lip, height))
    steel = rng.random() < 0.5
    body, _ = vessel(outline, uniform(rng, 0.0007, 0.001) if steel else uniform(rng, 0.002, 0.003))
    mat = material(rng, "steel", STEEL) if steel else material(rng, "plastic", PLASTIC)
    return {"body": Part(body, mat)}


def _dome_cap(radius: float, z0: float, height: float, wall: float) -> Solid:
    """A thin dome-topped screw cap over a body of ``radius`` ending at ``z0``."""
    h = wall / 2.0
    path = [(0.0, z0 + height - h), (radius * 0.6, z0 + height - h), (radius + h, z0 + height * 0.55),
            (radius + h, z0 - 0.002)]
    return revolve_shell(path, wall)


def saltshaker(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """Glass body, perforated steel cap."""
    radius, height = size["width"] / 2.0, size["height"]
    cap_height = height * uniform(rng, 0.18, 0.28)
    z_cap = height - cap_height
    outline = [(radius * uniform(rng, 0.85, 1.0), 0.0), (radius, z_cap * 0.5), (radius * 0.92, z_cap)]
    body, _ = vessel(outline, uniform(rng, 0.0025, 0.0035), uniform(rng, 0.008, 0.015))
    cap = _dome_cap(radius * 0.92, z_cap, cap_height, 0.0008)
    cap = holes(cap, grid(radius * 0.8, radius * 0.8, 0.006, inside=radius * 0.45), 0.0012)
    return {"body": Part(body, material(rng, "glass", GLASS)), "cap": Part(cap, material(rng, "steel", STEEL))}


def pepper_mill(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A turned wooden mill: waisted body, knob head with a finial."""
    radius, height = size["width"] / 2.0, size["height"]
    head_height = height * uniform(rng, 0.15, 0.22)
    z_head = height - head_height
    waist = radius * uniform(rng, 0.7, 0.85)
    body = revolve_solid([(0.0, 0.0), (radius * 0.95, 0.0), (radius, z_head * 0.15), (waist, z_head * 0.55),
                          (radius * 0.9, z_head * 0.92), (radius * 0.85, z_head), (0.0, z_head)])
    knob = revolve_solid([(0.0, z_head), (radius * 0.9, z_head), (radius * 0.95, z_head + head_height * 0.35),
                          (radius * 0.5, z_head + head_height * 0.7), (0.0, z_head + head_height * 0.7)])
    finial = Solid.sphere(head_height * 0.25, 16).translate((0.0, 0.0, height - head_height * 0.25))
    mat = material(rng, "wood", WOOD)
    return {"body": Part(body, mat), "head": Part(union([knob, finial]), mat)}


def hair_spray(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """An aerosol can (density of a full can) with a plastic cap over the valve."""
    radius, height = size["width"] / 2.0, size["height"]
    cap_height = height * uniform(rng, 0.15, 0.22)
    z_cap = height - cap_height
    dome = min(0.012, z_cap * 0.1)
    can = revolve_solid([(0.0, 0.0), (radius, 0.0), (radius, z_cap - dome), (radius * 0.75, z_cap),
                         (0.0, z_cap)])
    cap = revolve_solid([(0.0, z_cap - dome), (radius * 0.98, z_cap - dome), (radius * 0.98, height - 0.004),
                         (radius * 0.9, height), (0.0, height)]) - can
    full_can = material(rng, "aerosol can, full", 650.0, "plastic")
    return {"body": Part(can, full_can), "cap": Part(cap, material(rng, "plastic", PLASTIC))}


def watering_can(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A plastic can: closed drum with a fill hole, arched handle over the back, long spout to the front."""
    height, length = size["height"], size["length"]
    radius = uniform(rng, 0.06, 0.08)
    body_height = height * uniform(rng, 0.7, 0.8)
    wall = uniform(rng, 0.0018, 0.0025)
    h = wall / 2.0
    body = revolve_shell([(0.0, h), (radius - h, h), (radius - h, body_height - h), (radius * 0.45, body_height - h)],
                         wall)
    grip = uniform(rng, 0.009, 0.012)
    arch = [(-radius * 0.55, 0.0, body_height - h), (-radius * 0.55, 0.0, height - grip),
            (radius * 0.35, 0.0, height - grip), (radius * 0.45, 0.0, body_height - h)]
    handle = tube(arch, grip) - revolve_solid([(0.0, 0.0), (radius, 0.0), (radius, body_height), (0.0, body_height)])
    spout_radius = uniform(rng, 0.007, 0.01)
    tip = (length - radius - spout_radius * 2.2, 0.0, height * uniform(rng, 0.75, 0.9))
    spout = tube([(radius * 0.8, 0.0, body_height * 0.25), tip], spout_radius)
    rose = Solid.cylinder(0.012, spout_radius * 2.2, spout_radius * 2.2, 24, True).rotate((0.0, 50.0, 0.0))
    spout = union([spout, rose.translate(tip)]) - revolve_solid(
        [(0.0, 0.0), (radius - wall, 0.0), (radius - wall, body_height), (0.0, body_height)])
    mat = material(rng, "plastic", PLASTIC)
    return {"body": Part(body, mat), "handle": Part(handle, mat), "spout": Part(spout, mat)}


def funnel(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A kitchen funnel resting on its wide mouth: conical shell, stem pointing up."""
    radius, height = size["width"] / 2.0, size["height"]
    wall = uniform(rng, 0.0015, 0.0025)
    h = wall / 2.0
    stem_radius = uniform(rng, 0.007, 0.011)
    cone_height = height * uniform(rng, 0.5, 0.65)
    cone = revolve_shell([(radius - h, h), (stem_radius - h, cone_height)], wall)
    stem = revolve_shell([(stem_radius - h, cone_height), (stem_radius * 0.8 - h, height - h)], wall)
    mat = material(rng, "plastic", PLASTIC)
    return {"cone": Part(cone, mat), "stem": Part(stem, mat)}


_FAMILY = "containers"
CLASSES: tuple[ClassInfo, ...] = (
    ClassInfo("bottle", ("body", "neck", "cap"), {"height": (0.18, 0.30), "width": (0.06, 0.08)}, bottle, _FAMILY),
    ClassInfo("vase", ("body", "neck"), {"height": (0.15, 0.26), "width": (0.08, 0.13)}, vase, _FAMILY),
    ClassInfo("cereal bowl", ("body",), {"height": (0.05, 0.075), "width": (0.13, 0.17)}, cereal_bowl, _FAMILY),
    ClassInfo("mixing bowl", ("body",), {"height": (0.08, 0.12), "width": (0.20, 0.28)}, mixing_bowl, _FAMILY),
    ClassInfo("saltshaker", ("body", "cap"), {"height": (0.07, 0.11), "width": (0.035, 0.05)}, saltshaker, _FAMILY),
    ClassInfo("pepper mill", ("body", "head"), {"height": (0.14, 0.24), "width": (0.045, 0.065)}, pepper_mill,
              _FAMILY),
    ClassInfo("hair spray", ("body", "cap"), {"height": (0.17, 0.25), "width": (0.045, 0.06)}, hair_spray, _FAMILY),
    ClassInfo("watering can", ("body", "handle", "spout"), {"height": (0.18, 0.26), "length": (0.30, 0.42)},
              watering_can, _FAMILY),
    ClassInfo("funnel", ("cone", "stem"), {"height": (0.09, 0.15), "width": (0.09, 0.15)}, funnel, _FAMILY),
)
