"""Hand tools and household items: hammers, screwdrivers, garden tools, rollers, clamps, hangers, lights, books."""

from __future__ import annotations

import numpy as np

from fg_drake.objects.generators.base import (
    ALUMINIUM,
    NYLON,
    PAPER,
    PLASTIC,
    RUBBER,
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
    Solid,
    along_x,
    arc,
    box,
    capsule,
    plate,
    polygon,
    revolve_solid,
    round_handle,
    rounded_box,
    tines,
    trough,
    tube,
    union,
)


def hammer(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A claw hammer lying on its side: handle along x (grip end and neck), head across y at the far end."""
    length, head_length = size["length"], size["width"]
    head_thick = uniform(rng, 0.022, 0.028)
    face_radius = uniform(rng, 0.012, 0.016)
    face_length = head_length * uniform(rng, 0.45, 0.55)
    x_head = length - head_thick / 2.0
    face = Solid.cylinder(face_length, face_radius, face_radius * 0.9, 32).rotate((-90.0, 0.0, 0.0))
    claw_length = head_length - face_length
    claw = plate([(-head_thick / 2.0, 0.0), (head_thick / 2.0, 0.0), (head_thick * 0.1, -claw_length),
                  (-head_thick * 0.45, -claw_length * 0.9)], face_radius * 1.6)
    slot = box((head_thick * 2.0, claw_length * 1.2, face_radius * 0.35)).translate((0.0, -claw_length * 0.7, 0.0))
    head = union([face, claw - slot]).translate((x_head, face_length - head_length / 2.0, 0.0))
    handle_length = length - head_thick * 0.2
    handle = rounded_box((handle_length, uniform(rng, 0.026, 0.032), uniform(rng, 0.018, 0.024)), 0.008)
    handle = handle.translate((handle_length / 2.0, 0.0, 0.0)) - head
    grip_end, neck = handle.split_by_plane((-1.0, 0.0, 0.0), -handle_length * uniform(rng, 0.55, 0.65))
    wood = handle_material(rng)
    return {"handle_end": Part(grip_end, wood), "handle_neck": Part(neck, wood),
            "head": Part(head, material(rng, "steel", STEEL))}


def screwdriver(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A fluted plastic handle and a steel shaft ending in a flat or cross tip."""
    length, width = size["length"], size["width"]
    handle_length = length * uniform(rng, 0.42, 0.55)
    shaft_length = length - handle_length
    radius = width / 2.0
    flutes = 6
    star = [((radius if k % 2 == 0 else radius * 0.85) * np.cos(np.pi * k / flutes + 0.2),
             (radius if k % 2 == 0 else radius * 0.85) * np.sin(np.pi * k / flutes + 0.2)) for k in range(2 * flutes)]
    body = along_x(polygon(star).offset(-0.002).offset(0.002, circular_segments=8).extrude(handle_length))
    shaft_r = uniform(rng, 0.0025, 0.004)
    shaft = along_x(Solid.cylinder(shaft_length + 0.01, shaft_r, shaft_r * 0.7, 16)).translate(
        (handle_length - 0.01, 0.0, 0.0))
    tip = box((0.012, shaft_r * 2.2, 0.001)).translate((length - 0.006, 0.0, 0.0))
    shaft = union([shaft.trim_by_plane((-1.0, 0.0, 0.0), -(length - 0.01)), tip])
    return {"handle": Part(body - shaft, material(rng, "plastic", PLASTIC)),
            "shaft": Part(shaft, material(rng, "steel", STEEL))}


def _garden_tool(rng: np.random.Generator, size: Size, forked: bool) -> dict[str, Part]:
    """Trowel and hand fork: a handle, a neck, and a dished blade or a row of curved tines."""
    length, width = size["length"], size["width"]
    handle_length = length * uniform(rng, 0.4, 0.48)
    head_length = length - handle_length - 0.02
    x0 = handle_length + 0.02
    if forked:
        count = int(rng.integers(3, 6))
        rod = uniform(rng, 0.003, 0.0045)
        head = union([tines(count, head_length, width - 2 * rod, rod, 0.5),
                      capsule((0.0, -(width / 2 - rod), 0.0), (0.0, width / 2 - rod, 0.0), rod)])
    else:
        w = width / 2.0
        head = plate([(0.0, -w * 0.6), (0.35 * head_length, -w), (0.75 * head_length, -w * 0.7), (head_length, 0.0),
                      (0.75 * head_length, w * 0.7), (0.35 * head_length, w), (0.0, w * 0.6)], 0.0018, 0.004)
        head = trough(head, uniform(rng, 0.01, 0.018), w)
    neck = capsule((handle_length - 0.01, 0.0, 0.0), (x0 + 0.01, 0.0, 0.0), uniform(rng, 0.004, 0.006))
    head = union([head.translate((x0, 0.0, 0.0)), neck])
    grip = round_handle(handle_length, uniform(rng, 0.014, 0.017), uniform(rng, 0.012, 0.015)) - head
    return {"handle": Part(grip, handle_material(rng)), "head": Part(head, material(rng, "steel", STEEL))}


def trowel(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _garden_tool(rng, size, forked=False)


def tiller_fork(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _garden_tool(rng, size, forked=True)


def flashlight(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A torch lying along x: battery barrel and a wider head with the lens at +x."""
    length, width = size["length"], size["width"]
    head_r = width / 2.0
    body_r = head_r * uniform(rng, 0.6, 0.8)
    head_length = length * uniform(rng, 0.2, 0.3)
    x_head = length - head_length
    body = revolve_solid([(0.0, 0.0), (body_r * 0.9, 0.0), (body_r, 0.004), (body_r, x_head), (0.0, x_head)])
    head = revolve_solid([(0.0, x_head), (body_r, x_head), (head_r, x_head + head_length * 0.6),
                          (head_r, length), (0.0, length)])
    full = material(rng, "aluminium with batteries", 1500.0, "dark")
    return {"body": Part(along_x(body), full), "head": Part(along_x(head), material(rng, "steel", ALUMINIUM))}


def hair_straightener(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A flat iron, closed: two arms forming the handle, heated plates in the front half."""
    length, width = size["length"], size["width"]
    thick = uniform(rng, 0.024, 0.032)
    handle_length = length * uniform(rng, 0.5, 0.58)
    arms = rounded_box((length, width, thick), thick * 0.4).translate((length / 2.0, 0.0, 0.0))
    handle, front = arms.split_by_plane((-1.0, 0.0, 0.0), -handle_length)
    gap = box((length, width * 1.2, 0.002)).translate((length / 2.0, 0.0, 0.0))
    return {"handle": Part(handle - gap, material(rng, "plastic", PLASTIC)),
            "plates": Part(front - gap, material(rng, "ceramic", 2000.0))}


def coat_hanger(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A wire hanger lying flat: triangular frame (shoulders along y, bar at the bottom) and the hook at +x."""
    span, depth = size["width"], size["length"]
    wire = uniform(rng, 0.0015, 0.0025)
    hook_r = uniform(rng, 0.018, 0.024)
    frame_depth = depth - 2.0 * hook_r - 0.03
    w = span / 2.0 - wire
    neck = (frame_depth + 0.025, 0.0, 0.0)
    frame = tube([neck, (frame_depth, 0.006, 0.0), (wire * 3, w, 0.0), (wire, w - 0.01, 0.0), (wire, -w + 0.01, 0.0),
                  (wire * 3, -w, 0.0), (frame_depth, -0.006, 0.0)], wire, 8, closed=True)
    hook = tube(np.concatenate([[neck], arc((neck[0] + hook_r, 0.0, 0.0), hook_r, 180.0, -90.0, 13, plane="xy")]),
                wire, 8)
    mat = material(rng, "steel", STEEL)
    return {"hook": Part(hook - frame, mat), "frame": Part(frame, mat)}


def backscratcher(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A long wooden rod with a small curled claw hand at +x."""
    length, width = size["length"], size["width"]
    head_length = uniform(rng, 0.04, 0.06)
    rod_r = uniform(rng, 0.006, 0.009)
    shaft = round_handle(length - head_length + 0.01, rod_r * 1.2, rod_r)
    w = width / 2.0
    claw = plate([(0.0, -w * 0.5), (head_length * 0.4, -w), (head_length, -w), (head_length, w),
                  (head_length * 0.4, w), (0.0, w * 0.5)], 0.004, 0.003)
    claw = trough(claw, -0.008, w).translate((length - head_length, 0.0, 0.0))
    wood = material(rng, "wood", WOOD)
    return {"handle": Part(shaft - claw, wood), "head": Part(claw, wood)}


def _roller(rng: np.random.Generator, size: Size, frame_wire: bool) -> dict[str, Part]:
    """Paint and lint rollers: a handle along x and a roller along y at +x (paint rollers on a bent wire frame)."""
    length, roller_length = size["length"], size["width"]
    roller_r = uniform(rng, 0.022, 0.03)
    handle_length = length * uniform(rng, 0.45, 0.55)
    x_roller = length - roller_r
    roller = Solid.cylinder(roller_length, roller_r, roller_r, 40, True).rotate((90.0, 0.0, 0.0)).translate(
        (x_roller, 0.0, 0.0))
    grip = round_handle(handle_length, uniform(rng, 0.013, 0.016), uniform(rng, 0.014, 0.018))
    rod = uniform(rng, 0.0025, 0.0035)
    y_end = roller_length / 2.0 + 0.006
    if frame_wire:
        path = [(handle_length - 0.02, 0.0, 0.0), (handle_length + 0.03, 0.0, 0.0),
                (x_roller - 0.02, -y_end, 0.0), (x_roller, -y_end, 0.0), (x_roller, roller_length / 2.0 - 0.01, 0.0)]
    else:
        path = [(handle_length - 0.02, 0.0, 0.0), (x_roller - roller_r - 0.012, 0.0, 0.0),
                (x_roller - roller_r - 0.012, -y_end, 0.0), (x_roller, -y_end, 0.0), (x_roller, 0.0, 0.0)]
    frame = tube(path, rod, 10) - grip - roller
    cover = material(rng, "paint roller cover", 150.0, "paper") if frame_wire \
        else material(rng, "adhesive roll", 600.0, "paper")
    parts = {"handle": Part(grip, material(rng, "plastic", PLASTIC)), "frame": Part(frame, material(rng, "steel", STEEL)),
             "roller": Part(roller, cover)}
    return parts


def paint_roller(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _roller(rng, size, frame_wire=True)


def lint_roller(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    return _roller(rng, size, frame_wire=False)


def clamp(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A spring clamp lying flat: two handles in a V behind the pivot, two padded jaws in front."""
    length, width = size["length"], size["width"]
    jaw_length = length * uniform(rng, 0.35, 0.42)
    handle_length = length - jaw_length
    bar = uniform(rng, 0.012, 0.018)
    thick = uniform(rng, 0.012, 0.018)
    spread = np.degrees(np.arctan2(width / 2.0 - bar / 2.0, handle_length))
    handles = union([rounded_box((handle_length, bar, thick), thick * 0.4).translate((-handle_length / 2.0, 0, 0))
                     .rotate((0.0, 0.0, sign * spread)) for sign in (-1.0, 1.0)]).translate((handle_length, 0, 0))
    jaws = union([rounded_box((jaw_length, bar * 0.8, thick), thick * 0.3).translate(
        (handle_length + jaw_length / 2.0 - 0.004, sign * bar * 0.45, 0.0)) for sign in (-1.0, 1.0)])
    spring = tube(arc((handle_length, 0.0, 0.0), thick * 0.7, 0.0, 330.0, 12, plane="yz"), 0.0015, 8)
    jaws = union([jaws, spring]) - handles
    return {"handles": Part(handles, material(rng, "plastic", NYLON)),
            "jaws": Part(jaws, material(rng, "rubber", RUBBER, "dark"))}


def charger(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A wall phone charger: a rounded brick with two flat prongs on its -x face."""
    length, width, height = size["length"], size["width"], size["height"]
    prong_length = uniform(rng, 0.015, 0.019)
    body_length = length - prong_length
    body = rounded_box((body_length, width, height), min(width, height) * 0.15).translate(
        (prong_length + body_length / 2.0, 0.0, height / 2.0))
    spacing = uniform(rng, 0.0125, 0.019) / 2.0
    prongs = union([box((prong_length + 0.002, 0.0015, 0.0065)).translate(
        (prong_length / 2.0 + 0.001, sy * spacing, height / 2.0)) for sy in (-1.0, 1.0)]) - body
    return {"body": Part(body, material(rng, "plastic", 1400.0, choice(rng, ("paper", "dark")))),
            "prongs": Part(prongs, material(rng, "steel", 8500.0))}


def book(rng: np.random.Generator, size: Size) -> dict[str, Part]:
    """A closed hardback lying flat: boards and spine (cover) around the page block, spine on -y."""
    length, width, height = size["length"], size["width"], size["height"]
    board = uniform(rng, 0.002, 0.003)
    overhang = 0.003
    cover = union([box((length, width, board)).translate((0.0, 0.0, board / 2.0)),
                   box((length, width, board)).translate((0.0, 0.0, height - board / 2.0)),
                   box((length, board, height)).translate((0.0, -width / 2.0 + board / 2.0, height / 2.0))])
    pages = box((length - 2 * overhang, width - board - overhang, height - 2 * board)).translate(
        (0.0, board / 2.0 - overhang / 2.0, height / 2.0))
    return {"cover": Part(cover, material(rng, "cover board", 700.0, "cover")),
            "pages": Part(pages, material(rng, "paper", PAPER))}


_FAMILY = "tools"
CLASSES: tuple[ClassInfo, ...] = (
    ClassInfo("hammer", ("handle_end", "handle_neck", "head"), {"length": (0.25, 0.35), "width": (0.10, 0.14)},
              hammer, _FAMILY),
    ClassInfo("screwdriver", ("handle", "shaft"), {"length": (0.15, 0.30), "width": (0.025, 0.04)}, screwdriver,
              _FAMILY),
    ClassInfo("trowel", ("handle", "head"), {"length": (0.26, 0.36), "width": (0.06, 0.10)}, trowel, _FAMILY),
    ClassInfo("tiller fork", ("handle", "head"), {"length": (0.25, 0.35), "width": (0.06, 0.10)}, tiller_fork,
              _FAMILY),
    ClassInfo("flashlight", ("body", "head"), {"length": (0.12, 0.30), "width": (0.03, 0.055)}, flashlight, _FAMILY),
    ClassInfo("hair straightener", ("handle", "plates"), {"length": (0.25, 0.32), "width": (0.028, 0.04)},
              hair_straightener, _FAMILY),
    ClassInfo("coat hanger", ("hook", "frame"), {"length": (0.17, 0.23), "width": (0.38, 0.45)}, coat_hanger,
              _FAMILY),
    ClassInfo("backscratcher", ("handle", "head"), {"length": (0.35, 0.48), "width": (0.035, 0.06)}, backscratcher,
              _FAMILY),
    ClassInfo("paint roller", ("handle", "frame", "roller"), {"length": (0.25, 0.35), "width": (0.10, 0.23)},
              paint_roller, _FAMILY),
    ClassInfo("lint roller", ("handle", "frame", "roller"), {"length": (0.20, 0.28), "width": (0.10, 0.16)},
              lint_roller, _FAMILY),
    ClassInfo("clamp", ("handles", "jaws"), {"length": (0.10, 0.23), "width": (0.05, 0.09)}, clamp, _FAMILY),
    ClassInfo("charger", ("body", "prongs"), {"length": (0.04, 0.07), "width": (0.035, 0.05),
                                              "height": (0.025, 0.035)}, charger, _FAMILY),
    ClassInfo("book", ("cover", "pages"), {"length": (0.15, 0.25), "width": (0.11, 0.18), "height": (0.01, 0.035)},
              book, _FAMILY),
)
