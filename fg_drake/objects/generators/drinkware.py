"""Drinkware: mugs, cups, measuring cups and pitchers — hollow revolved bodies, most with a handle loop on +x."""

from __future__ import annotations

import numpy as np

from fg_drake.objects.generators.base import (
    CERAMIC,
    GLASS,
    PLASTIC,
    STEEL,
    ClassInfo,
    Part,
    Size,
    choice,
    material,
    uniform,
)
from fg_drake.objects.shapes import Solid, loop_handle, rounded_box, tube, vessel


def _tapered(radius_top: float, height: float, taper: float, belly: float = 0.0) -> list[tuple[float, float]]:
    """Outer outline of a cup-like body: bottom radius ``radius_top * (1 - taper)``, optional belly at 40 %."""
    bottom = radius_top * (1.0 - taper)
    mid = (bottom + radius_top) / 2.0 + belly * radius_top
    return [(bottom, 0.0), (mid, 0.45 * height), (radius_top, height)]


def _radius_at(outline: list[tuple[float, float]], z: float) -> float:
    rs, zs = zip(*outline)
    return float(np.interp(z, zs, rs))


def _with_loop(rng: np.random.Generator, outline: list[tuple[float, float]], envelope: Solid, styles: tuple[str, ...],
               reach: tuple[float, float], tube_radius: tuple[float, float]) -> Solid:
    """A handle loop on +x, attached between 70-85 % and 15-35 % of the height and trimmed to the body surface."""
    height = outline[-1][1]
    z_top, z_bottom = height * uniform(rng, 0.7, 0.85), height * uniform(rng, 0.15, 0.35)
    radius = uniform(rng, *tube_radius)
    top = (_radius_at(outline, z_top) - radius, z_top)
    bottom = (_radius_at(outline, z_bottom) - radius, z_bottom)
    centre_line = loop_handle(top, bottom, uniform(rng, *reach) + radius, choice(rng, styles))
    return tube(centre_line, radius) - envelope


def _mug(rng: np.random.Generator, size: Size, *, taper: tuple[float, float], wall: tuple[float, float],
         base: tuple[float, float], styles: tuple[str, ...], glass: bool = False) -> dict[str, Part]:
    outline = _tapered(size["width"] / 2.0, size["height"], uniform(rng, *taper))
    body, envelope = vessel(outline, uniform(rng, *wall), uniform(rng, *base))
    handle = _with_loop(rng, outline, envelope, styles, reach=(0.022, 0.035), tube_radius=(0.005, 0.0075))
    mat = material(rng, "glass", GLASS) if glass else material(rng, "ceramic", CERAMIC)
    return {"body": Part(body, mat), "handle": Part(handle, mat)}


def mug(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _mug(rng, size, taper=(0.0, 0.15), wall=(0.0035, 0.005), base=(0.006, 0.01), styles=("C", "D", "ear"))


def coffee_mug(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _mug(rng, size, taper=(0.0, 0.05), wall=(0.004, 0.0055), base=(0.007, 0.011), styles=("C", "ear"))


def beer_mug(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _mug(rng, size, taper=(0.0, 0.1), wall=(0.004, 0.0055), base=(0.01, 0.016), styles=("D",), glass=True)


def cup(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A drinking glass / tumbler: no handle, narrower at the foot."""
    outline = _tapered(size["width"] / 2.0, size["height"], uniform(rng, 0.08, 0.25))
    body, _ = vessel(outline, uniform(rng, 0.002, 0.003), uniform(rng, 0.005, 0.01))
    return {"body": Part(body, material(rng, "glass", GLASS))}


def measuring_cup(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A cup with a straight stick handle at the rim, steel or plastic."""
    steel = rng.random() < 0.5
    outline = _tapered(size["width"] / 2.0, size["height"], uniform(rng, 0.0, 0.15))
    wall = uniform(rng, 0.001, 0.0015) if steel else uniform(rng, 0.002, 0.003)
    body, envelope = vessel(outline, wall)
    radius = size["width"] / 2.0
    length = uniform(rng, 0.07, 0.11)
    thick = uniform(rng, 0.004, 0.007)
    bar = rounded_box((length, uniform(rng, 0.016, 0.024), thick), thick / 2.0)
    bar = bar.rotate((0.0, -uniform(rng, 0.0, 15.0), 0.0)).translate(
        (radius + length / 2.0 - 0.006, 0.0, size["height"] - thick * 1.5))
    mat = material(rng, "steel", STEEL) if steel else material(rng, "plastic", PLASTIC)
    return {"body": Part(body, mat), "handle": Part(bar - envelope, mat)}


def pitcher(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A jug: bellied body, slightly narrower neck, large D or ear handle."""
    radius_max = size["width"] / 2.0
    height = size["height"]
    bottom = radius_max * uniform(rng, 0.75, 0.9)
    neck = radius_max * uniform(rng, 0.82, 0.95)
    outline = [(bottom, 0.0), (radius_max, height * uniform(rng, 0.3, 0.5)), (neck, height * 0.85), (neck * 1.03, height)]
    glass = rng.random() < 0.4
    body, envelope = vessel(outline, uniform(rng, 0.003, 0.004) if glass else uniform(rng, 0.0025, 0.0035))
    handle = _with_loop(rng, outline, envelope, ("D", "ear"), reach=(0.035, 0.05), tube_radius=(0.006, 0.009))
    mat = material(rng, "glass", GLASS) if glass else material(rng, "plastic", PLASTIC)
    return {"body": Part(body, mat), "handle": Part(handle, mat)}


_FAMILY = "drinkware"
CLASSES: tuple[ClassInfo, ...] = (
    ClassInfo("mug", ("body", "handle"), {"height": (0.08, 0.12), "width": (0.07, 0.09)}, mug, _FAMILY),
    ClassInfo("coffee mug", ("body", "handle"), {"height": (0.085, 0.11), "width": (0.075, 0.09)}, coffee_mug,
              _FAMILY),
    ClassInfo("beer mug", ("body", "handle"), {"height": (0.12, 0.17), "width": (0.075, 0.095)}, beer_mug, _FAMILY),
    ClassInfo("cup", ("body",), {"height": (0.08, 0.13), "width": (0.06, 0.085)}, cup, _FAMILY),
    ClassInfo("measuring cup", ("body", "handle"), {"height": (0.045, 0.075), "width": (0.065, 0.095)},
              measuring_cup, _FAMILY),
    ClassInfo("pitcher", ("body", "handle"), {"height": (0.16, 0.23), "width": (0.09, 0.125)}, pitcher, _FAMILY),
)
