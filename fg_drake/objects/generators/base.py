"""What every class generator shares: materials (density, colour), parts, and the class description.

A generator is a function ``build(rng, size) -> {part name: Part}``. ``size`` holds the overall extents the
catalog drew from :attr:`ClassInfo.dimensions` ("length" along x, "width" along y, "height" along z of the
canonical pose); the generator builds to them and draws its other proportions from ``rng``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from fg_drake.objects.shapes import Solid

RGBA = tuple[float, float, float, float]


@dataclass(frozen=True)
class Material:
    """A part's material: density in kg/m^3 and display colour."""

    name: str
    density: float
    rgba: RGBA


@dataclass(frozen=True)
class Part:
    solid: Solid
    material: Material


Size = Mapping[str, float]
Build = Callable[[np.random.Generator, Size], dict[str, Part]]


@dataclass(frozen=True)
class ClassInfo:
    """One catalog class. ``dimensions`` maps "length" / "width" / "height" (bounding-box extent along x / y / z
    of the canonical pose, metres) to the (min, max) range instances are drawn from, taken from real objects."""

    name: str
    parts: tuple[str, ...]
    dimensions: Mapping[str, tuple[float, float]]
    generator: Build
    family: str


# Densities (kg/m^3) of the materials household objects are made of.
WOOD = 700.0
HARDWOOD = 800.0
STEEL = 7800.0
ALUMINIUM = 2700.0
CERAMIC = 2300.0
GLASS = 2500.0
PLASTIC = 1000.0
NYLON = 1150.0
RUBBER = 1100.0
SILICONE = 1200.0
BAKELITE = 1300.0
PAPER = 800.0
FOAM = 30.0
BRISTLE = 500.0  # a tuft is about half fibre, half air

_COLOURS: dict[str, Sequence[RGBA]] = {
    "wood": ((0.62, 0.43, 0.25, 1.0), (0.72, 0.55, 0.36, 1.0), (0.48, 0.31, 0.18, 1.0)),
    "steel": ((0.78, 0.79, 0.81, 1.0), (0.68, 0.69, 0.72, 1.0)),
    "dark": ((0.12, 0.12, 0.13, 1.0), (0.20, 0.20, 0.22, 1.0)),
    "plastic": ((0.85, 0.15, 0.12, 1.0), (0.12, 0.35, 0.75, 1.0), (0.15, 0.6, 0.25, 1.0), (0.95, 0.75, 0.1, 1.0),
                (0.55, 0.2, 0.6, 1.0), (0.1, 0.1, 0.1, 1.0), (0.95, 0.45, 0.1, 1.0)),
    "ceramic": ((0.95, 0.95, 0.93, 1.0), (0.2, 0.3, 0.55, 1.0), (0.75, 0.2, 0.18, 1.0), (0.35, 0.55, 0.45, 1.0),
                (0.9, 0.85, 0.6, 1.0)),
    "glass": ((0.75, 0.88, 0.9, 0.45), (0.55, 0.75, 0.55, 0.5), (0.6, 0.45, 0.25, 0.55)),
    "rubber": ((0.08, 0.08, 0.08, 1.0), (0.25, 0.25, 0.28, 1.0)),
    "bristle": ((0.9, 0.85, 0.7, 1.0), (0.15, 0.15, 0.15, 1.0), (0.95, 0.95, 0.95, 1.0)),
    "foam": ((0.98, 0.85, 0.2, 1.0), (0.4, 0.7, 0.95, 1.0), (0.95, 0.6, 0.7, 1.0)),
    "pad": ((0.1, 0.5, 0.2, 1.0), (0.15, 0.3, 0.7, 1.0)),
    "paper": ((0.96, 0.94, 0.88, 1.0),),
    "cover": ((0.6, 0.1, 0.1, 1.0), (0.1, 0.2, 0.45, 1.0), (0.15, 0.4, 0.25, 1.0), (0.2, 0.2, 0.2, 1.0)),
}


def material(rng: np.random.Generator, name: str, density: float, palette: str | None = None) -> Material:
    """A material whose colour is drawn from ``palette`` (default: the palette named like the material)."""
    colours = _COLOURS[palette or name]
    return Material(name, density, colours[int(rng.integers(len(colours)))])


def handle_material(rng: np.random.Generator) -> Material:
    """Kitchen and tool handles are wood, plastic or rubberised plastic in roughly equal measure."""
    kind = int(rng.integers(3))
    if kind == 0:
        return material(rng, "wood", WOOD)
    if kind == 1:
        return material(rng, "plastic", PLASTIC)
    return material(rng, "rubber", RUBBER, "dark")


def uniform(rng: np.random.Generator, low: float, high: float) -> float:
    return float(rng.uniform(low, high))


def choice(rng: np.random.Generator, options: Sequence[str]) -> str:
    return options[int(rng.integers(len(options)))]
