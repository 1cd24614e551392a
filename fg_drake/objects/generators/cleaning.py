"""Cleaning tools: brushes with bristle tufts, sponges, cloths, squeegees, scrapers and dustpans."""

from __future__ import annotations

import numpy as np

from fg_drake.objects.generators.base import (
    BRISTLE,
    FOAM,
    PLASTIC,
    RUBBER,
    STEEL,
    WOOD,
    ClassInfo,
    Part,
    Size,
    handle_material,
    material,
    uniform,
)
from fg_drake.objects.shapes import (
    along_x,
    box,
    bristles,
    extrude,
    grid,
    plate,
    polygon,
    revolve_solid,
    round_handle,
    rounded_box,
    tube,
    union,
)


def scrub_brush(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """An iron-shaped wooden or plastic block with a grid of bristle tufts underneath."""
    length, width, height = size["length"], size["width"], size["height"]
    tuft_length = height * uniform(rng, 0.35, 0.5)
    block_height = height - tuft_length
    w = width / 2.0
    outline = [(-length / 2.0, -w), (length * 0.2, -w), (length / 2.0, -w * 0.3), (length / 2.0, w * 0.3),
               (length * 0.2, w), (-length / 2.0, w)]
    block = extrude(polygon(outline).offset(-w * 0.3).offset(w * 0.3, circular_segments=24), block_height)
    block = block.translate((0.0, 0.0, tuft_length + block_height / 2.0))
    pitch = uniform(rng, 0.009, 0.012)
    centres = [p for p in grid(length - 0.012, width - 0.012, pitch)
               if p[0] < length * 0.2 or abs(p[1]) < w * (0.3 + 0.7 * (length / 2.0 - p[0]) / (length * 0.3)) - 0.006]
    tufts = bristles(centres, pitch * 0.35, tuft_length + 0.002).translate((0.0, 0.0, tuft_length + 0.001))
    return {"block": Part(block, handle_material(rng)),
            "bristles": Part(tufts - block, material(rng, "bristle", BRISTLE))}


def _handled_brush(rng: np.random.Generator, size: Size, *, round_head: bool) -> dict[str, Part]:
    """Bottle brushes (round bristle head on a wire stem) and basting brushes (flat bristle head in a ferrule)."""
    length, width = size["length"], size["width"]
    head_length = length * (uniform(rng, 0.3, 0.4) if round_head else uniform(rng, 0.18, 0.25))
    handle_length = length - head_length
    if round_head:
        r = width / 2.0
        z = np.linspace(0.0, head_length, 12)
        radius = r * (0.75 + 0.25 * np.cos(np.linspace(0.0, 10.0 * np.pi, 12)) ** 2)
        profile = [(0.0, 0.0), *zip(radius.tolist(), z.tolist()), (0.0, head_length)]
        head = along_x(revolve_solid(profile, 24)).translate((handle_length, 0.0, 0.0))
        stem = tube([(0.0, 0.0, 0.0), (length - 0.005, 0.0, 0.0)], uniform(rng, 0.002, 0.003), 8)
        grip = union([stem, round_handle(handle_length * 0.5, 0.008, 0.007)]) - head
        grip_mat = material(rng, "plastic", PLASTIC)
    else:
        thick = uniform(rng, 0.008, 0.012)
        head = rounded_box((head_length, width, thick), thick * 0.3).translate((handle_length + head_length / 2.0,
                                                                                0.0, 0.0))
        ferrule = rounded_box((0.02, width * 0.9, thick * 1.3), thick * 0.3).translate((handle_length, 0.0, 0.0))
        grip = union([round_handle(handle_length, uniform(rng, 0.007, 0.01), uniform(rng, 0.006, 0.008)),
                      ferrule]) - head
        grip_mat = material(rng, "wood", WOOD)
    return {"handle": Part(grip, grip_mat), "bristles": Part(head, material(rng, "bristle", BRISTLE))}


def bottlebrush(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _handled_brush(rng, size, round_head=True)


def basting_brush(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _handled_brush(rng, size, round_head=False)


def sponge(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A kitchen sponge: soft foam block with a thinner scouring pad on top."""
    length, width, height = size["length"], size["width"], size["height"]
    pad = height * uniform(rng, 0.15, 0.25)
    foam = rounded_box((length, width, height - pad), 0.004).translate((0.0, 0.0, (height - pad) / 2.0))
    scour = rounded_box((length, width, pad + 0.002), 0.001).translate((0.0, 0.0, height - pad / 2.0 - 0.001)) - foam
    return {"sponge": Part(foam, material(rng, "foam", FOAM)), "scrub_pad": Part(scour, material(rng, "pad", 150.0))}


def dustcloth(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A folded microfibre cloth: a soft slab with rounded edges and a gently rippled top."""
    length, width = size["length"], size["width"]
    height = uniform(rng, 0.006, 0.014)
    slab = rounded_box((length, width, height * 0.8), height * 0.35).refine_to_length(0.01)
    phase = uniform(rng, 0.0, 2.0 * np.pi)

    def ripple(points: np.ndarray) -> np.ndarray:
        out = np.array(points, dtype=float)
        top = out[:, 2] > 0.0
        out[top, 2] += 0.1 * height * (1.0 + np.sin(out[top, 0] * 60.0 + phase) * np.cos(out[top, 1] * 45.0))
        return out

    cloth = slab.warp_batch(ripple)
    return {"cloth": Part(cloth, material(rng, "microfibre", 250.0, "foam"))}


def squeegee(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A window squeegee lying flat: handle along x, a channel holding the rubber blade along y at +x."""
    length, width = size["length"], size["width"]
    channel = box((0.012, width, 0.012))
    blade = box((0.02, width - 0.004, 0.003)).translate((0.012, 0.0, 0.0))
    x_channel = length - 0.022
    handle_length = x_channel
    grip = union([round_handle(handle_length, uniform(rng, 0.012, 0.016), uniform(rng, 0.01, 0.013)),
                  channel.translate((x_channel, 0.0, 0.0))])
    return {"handle": Part(grip - blade.translate((x_channel, 0.0, 0.0)), material(rng, "plastic", PLASTIC)),
            "blade": Part(blade.translate((x_channel, 0.0, 0.0)), material(rng, "rubber", RUBBER))}


def scraper(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A putty knife / paint scraper: handle and a flat steel blade widening to its straight edge."""
    length, width = size["length"], size["width"]
    blade_length = length * uniform(rng, 0.38, 0.48)
    handle_length = length - blade_length
    w = width / 2.0
    blade = plate([(0.0, -0.012), (blade_length * 0.4, -w), (blade_length, -w), (blade_length, w),
                   (blade_length * 0.4, w), (0.0, 0.012)], uniform(rng, 0.0008, 0.0012), 0.002)
    blade = blade.translate((handle_length - 0.01, 0.0, 0.0))
    grip = rounded_box((handle_length, uniform(rng, 0.024, 0.032), uniform(rng, 0.016, 0.022)), 0.007)
    grip = grip.translate((handle_length / 2.0, 0.0, 0.0))
    return {"handle": Part(grip, handle_material(rng)), "blade": Part(blade - grip, material(rng, "steel", STEEL))}


def dustpan(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A plastic dustpan: floor plate with back and side walls, short handle to the rear (-x)."""
    length, width = size["length"], size["width"]
    pan_depth = uniform(rng, 0.18, 0.24)
    handle_length = length - pan_depth
    wall = uniform(rng, 0.002, 0.003)
    wall_height = uniform(rng, 0.04, 0.07)
    w = width / 2.0
    floor = box((pan_depth, width, wall)).translate((pan_depth / 2.0, 0.0, wall / 2.0))
    back = box((wall, width, wall_height)).translate((wall / 2.0, 0.0, wall_height / 2.0))
    side = extrude(polygon([(0.0, 0.0), (pan_depth, 0.0), (0.0, wall_height)]), wall).rotate((90.0, 0.0, 0.0))
    sides = [side.translate((0.0, sy * (w - wall / 2.0), 0.0)) for sy in (-1.0, 1.0)]
    pan = union([floor, back, *sides])
    grip_r = uniform(rng, 0.011, 0.015)
    grip = round_handle(handle_length + 0.01, grip_r, grip_r * 0.9).mirror((1.0, 0.0, 0.0)).translate(
        (0.01, 0.0, wall_height * 0.6)) - pan
    return {"handle": Part(grip, material(rng, "plastic", PLASTIC)), "pan": Part(pan, material(rng, "plastic", PLASTIC))}


_FAMILY = "cleaning"
CLASSES: tuple[ClassInfo, ...] = (
    ClassInfo("scrub brush", ("block", "bristles"), {"length": (0.12, 0.20), "width": (0.05, 0.075),
                                                     "height": (0.045, 0.07)}, scrub_brush, _FAMILY),
    ClassInfo("bottlebrush", ("handle", "bristles"), {"length": (0.25, 0.40), "width": (0.03, 0.06)}, bottlebrush,
              _FAMILY),
    ClassInfo("basting brush", ("handle", "bristles"), {"length": (0.18, 0.28), "width": (0.03, 0.05)},
              basting_brush, _FAMILY),
    ClassInfo("sponge", ("sponge", "scrub_pad"), {"length": (0.09, 0.15), "width": (0.06, 0.08),
                                                  "height": (0.025, 0.045)}, sponge, _FAMILY),
    ClassInfo("dustcloth", ("cloth",), {"length": (0.12, 0.20), "width": (0.10, 0.15)}, dustcloth, _FAMILY),
    ClassInfo("squeegee", ("handle", "blade"), {"length": (0.18, 0.30), "width": (0.20, 0.35)}, squeegee, _FAMILY),
    ClassInfo("scraper", ("handle", "blade"), {"length": (0.18, 0.25), "width": (0.04, 0.10)}, scraper, _FAMILY),
    ClassInfo("dustpan", ("handle", "pan"), {"length": (0.28, 0.40), "width": (0.20, 0.30)}, dustpan, _FAMILY),
)
