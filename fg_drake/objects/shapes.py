"""Reusable part builders: closed solids (manifold3d) for revolved bodies, swept tubes, extruded outlines, bowls,
tines and bristle blocks.

Every builder returns a ``manifold3d.Manifold``, which is closed and oriented by construction, so booleans
between pieces stay watertight; :func:`to_trimesh` converts a finished part for the catalog. Units are metres.
Conventions: revolved bodies turn about +z; long tools lie along +x starting at x = 0.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import manifold3d
import numpy as np
import trimesh

Solid = manifold3d.Manifold
Section = manifold3d.CrossSection

REVOLVE_SEGMENTS = 48
TUBE_SEGMENTS = 12
# Revolved and swept solids start their vertex rings at this odd angle, so that their seams never lie in the
# symmetry planes other pieces have vertices in; coinciding seams make booleans leave pinched vertices.
SEAM_DEG = 3.7


def to_trimesh(solid: Solid) -> trimesh.Trimesh:
    """The solid as a trimesh with manifold's own vertex indexing, so it is watertight exactly when the solid is.

    Not re-processed: where a boolean leaves two distinct vertices at one position (a pinch, e.g. where a handle
    meets a bowl rim), merging them would make the edge non-manifold although the solid is closed.
    """
    mesh = solid.to_mesh64()
    return trimesh.Trimesh(vertices=np.asarray(mesh.vert_properties)[:, :3], faces=np.asarray(mesh.tri_verts),
                           process=False)


def union(solids: Sequence[Solid]) -> Solid:
    return Solid.batch_boolean(list(solids), manifold3d.OpType.Add)


def difference(solid: Solid, cutters: Sequence[Solid]) -> Solid:
    if not cutters:
        return solid
    return solid - union(cutters)


def polygon(points: Sequence[Sequence[float]]) -> Section:
    """A 2-D region from one closed outline (either orientation)."""
    return Section([np.asarray(points, dtype=float)], manifold3d.FillRule.NonZero)


def stroke(path: Sequence[Sequence[float]], width: float, segments: int = TUBE_SEGMENTS) -> Section:
    """A 2-D band of constant ``width`` along a polyline, with round ends (a 2-D capsule chain)."""
    pts = np.asarray(path, dtype=float)
    disk = Section.circle(width / 2.0, segments)
    links = [Section.batch_hull([disk.translate(tuple(a)), disk.translate(tuple(b))]) for a, b in itertools.pairwise(pts)]
    return Section.batch_boolean(links, manifold3d.OpType.Add)


def revolve_solid(profile_rz: Sequence[Sequence[float]], segments: int = REVOLVE_SEGMENTS) -> Solid:
    """Turn a closed (r, z) outline with r >= 0 about +z."""
    return polygon(profile_rz).revolve(segments).rotate((0.0, 0.0, SEAM_DEG))


def revolve_shell(path_rz: Sequence[Sequence[float]], thickness: float, segments: int = REVOLVE_SEGMENTS) -> Solid:
    """A thin-walled body of revolution: the wall follows ``path_rz`` (from the axis outwards and up to the rim),
    has constant ``thickness`` and a rounded rim. This is how mugs, bowls, pans and bottles get a real cavity."""
    band = stroke(path_rz, thickness, segments=16)
    half = Section.square((10.0, 10.0)).translate((0.0, -5.0))
    return (band ^ half).revolve(segments).rotate((0.0, 0.0, SEAM_DEG))


def extrude(section: Section, thickness: float) -> Solid:
    """Extrude a 2-D region along +z, centred on z = 0."""
    return section.extrude(thickness).translate((0.0, 0.0, -thickness / 2.0))


def plate(outline: Sequence[Sequence[float]], thickness: float, corner_radius: float = 0.0) -> Solid:
    """A flat part (blade, spatula head, dustpan floor) from a 2-D outline, corners rounded by ``corner_radius``."""
    section = polygon(outline)
    if corner_radius > 0.0:
        section = section.offset(-corner_radius).offset(corner_radius, circular_segments=16)
    return extrude(section, thickness)


def tube(points: Sequence[Sequence[float]], radius: float, segments: int = TUBE_SEGMENTS,
         closed: bool = False) -> Solid:
    """A round rod of ``radius`` swept along a 3-D polyline: handle loops, wires, hooks, rims.

    The circle is carried along the path with a rotation-minimising frame; an open rod gets domed ends, a
    ``closed`` one joins its last ring to its first. Bends must be gentler than the radius (they are here).
    """
    pts = np.asarray(points, dtype=float)
    if closed and np.allclose(pts[0], pts[-1]):
        pts = pts[:-1]
    count = len(pts)
    if closed:
        tangents = np.roll(pts, -1, axis=0) - np.roll(pts, 1, axis=0)
    else:
        tangents = np.gradient(pts, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    helper = np.eye(3)[int(np.argmin(np.abs(tangents[0])))]
    normal = np.cross(tangents[0], helper)
    normal /= np.linalg.norm(normal)
    angles = 2.0 * np.pi * np.arange(segments) / segments + np.radians(SEAM_DEG)
    rings = []
    for point, tangent in zip(pts, tangents):
        normal = normal - np.dot(normal, tangent) * tangent
        normal /= np.linalg.norm(normal)
        binormal = np.cross(tangent, normal)
        rings.append(point + radius * (np.outer(np.cos(angles), normal) + np.outer(np.sin(angles), binormal)))
    vertices = list(np.concatenate(rings))
    faces = []
    links = count if closed else count - 1
    for i in range(links):
        a, b = i * segments, ((i + 1) % count) * segments
        for k in range(segments):
            k1 = (k + 1) % segments
            faces += [(a + k, b + k, b + k1), (a + k, b + k1, a + k1)]
    if not closed:
        for ring, sign in ((0, -1.0), (count - 1, 1.0)):
            vertices.append(pts[ring] + sign * 0.6 * radius * tangents[ring])
            tip, base = len(vertices) - 1, ring * segments
            for k in range(segments):
                k1 = (k + 1) % segments
                faces.append((base + k, base + k1, tip) if sign < 0 else (base + k1, base + k, tip))
    return _solid(np.asarray(vertices), np.asarray(faces))


def _solid(vertices: np.ndarray, faces: np.ndarray) -> Solid:
    """A manifold from a closed triangle mesh, flipped if it came out inside-out."""
    if _signed_volume(vertices, faces) < 0.0:
        faces = faces[:, ::-1]
    return Solid(manifold3d.Mesh64(vert_properties=np.ascontiguousarray(vertices, dtype=np.float64),
                                   tri_verts=np.ascontiguousarray(faces, dtype=np.uint64)))


def _signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def capsule(start: Sequence[float], end: Sequence[float], radius: float, segments: int = TUBE_SEGMENTS) -> Solid:
    return tube([start, end], radius, segments)


def rounded_box(size: Sequence[float], radius: float, segments: int = TUBE_SEGMENTS) -> Solid:
    """A box of outer ``size`` centred on the origin whose edges are rounded by ``radius`` (handles, blocks)."""
    half = np.asarray(size, dtype=float) / 2.0
    r = min(radius, *(half * 0.999))
    ball = Solid.sphere(r, segments)
    corners = [ball.translate((sx * (half[0] - r), sy * (half[1] - r), sz * (half[2] - r)))
               for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    return Solid.batch_hull(corners)


def box(size: Sequence[float]) -> Solid:
    return Solid.cube(tuple(float(s) for s in size), True)


def cylinder_z(height: float, radius: float, radius_top: float | None = None,
               segments: int = REVOLVE_SEGMENTS) -> Solid:
    """A (possibly tapered) cylinder along +z from z = 0."""
    return Solid.cylinder(height, radius, radius if radius_top is None else radius_top, segments)


def ellipsoid(radii: Sequence[float], segments: int = 32) -> Solid:
    return Solid.sphere(1.0, segments).scale(tuple(float(r) for r in radii))


def bowl(radii: Sequence[float], thickness: float, segments: int = 32) -> Solid:
    """A concave bowl: the lower half of an ellipsoidal shell (semi-axes ``radii``), rim at z = 0, opening +z.
    Spoon, ladle and scoop heads."""
    a, b, c = (float(r) for r in radii)
    outer = ellipsoid((a, b, c), segments)
    inner = ellipsoid((a - thickness, b - thickness, c - thickness), segments)
    return (outer - inner).trim_by_plane((0.0, 0.0, -1.0), 0.0)


def along_x(solid: Solid) -> Solid:
    """Turn a part built along +z so that it runs along +x."""
    return solid.rotate((0.0, 90.0, 0.0))


def round_handle(length: float, r_start: float, r_end: float, r_mid: float | None = None,
                 segments: int = 24) -> Solid:
    """A round (turned) handle from x = 0 to x = ``length``, radius ``r_start`` -> ``r_mid`` -> ``r_end``,
    ends rounded. Wooden spoon, screwdriver, rolling-pin and brush handles."""
    mid = (r_start + r_end) / 2.0 if r_mid is None else r_mid
    cap = min(r_start, r_end) * 0.6
    profile = [(0.0, 0.0), (r_start - cap, 0.0), (r_start, cap), (mid, length / 2.0), (r_end, length - cap),
               (r_end - cap, length), (0.0, length)]
    return along_x(revolve_solid(profile, segments))


def arc(center: Sequence[float], radius: float, start_deg: float, end_deg: float, count: int,
        plane: str = "xz") -> np.ndarray:
    """Points on a circular arc in the ``plane`` ("xy", "xz" or "yz") around ``center``."""
    angles = np.radians(np.linspace(start_deg, end_deg, count))
    u, v = radius * np.cos(angles), radius * np.sin(angles)
    points = np.tile(np.asarray(center, dtype=float), (count, 1))
    axes = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}[plane]
    points[:, axes[0]] += u
    points[:, axes[1]] += v
    return points


def holes(solid: Solid, centers: Sequence[Sequence[float]], radius: float, depth: float = 0.2,
          segments: int = 10) -> Solid:
    """Cut round through-holes along z at ``centers`` (x, y): colander, skimmer and masher plates."""
    drill = Solid.cylinder(depth, radius, radius, segments, True)
    return difference(solid, [drill.translate((float(x), float(y), 0.0)) for x, y in centers])


def grid(extent_x: float, extent_y: float, pitch: float, inside: float | None = None) -> np.ndarray:
    """Points of a square grid centred on the origin; with ``inside``, only those within that radius."""
    xs = np.arange(-extent_x / 2.0, extent_x / 2.0 + 1e-9, pitch)
    ys = np.arange(-extent_y / 2.0, extent_y / 2.0 + 1e-9, pitch)
    xs += (extent_x / 2.0 - xs[-1]) / 2.0 if len(xs) else 0.0
    ys += (extent_y / 2.0 - ys[-1]) / 2.0 if len(ys) else 0.0
    points = np.array([(x, y) for x in xs for y in ys])
    if inside is not None and len(points):
        points = points[np.linalg.norm(points, axis=1) <= inside]
    return points


def bristles(centers: Sequence[Sequence[float]], tuft_radius: float, length: float, segments: int = 8) -> Solid:
    """Tufts of bristles: one cylinder per (x, y) centre, from z = 0 down to z = -length."""
    tuft = Solid.cylinder(length, tuft_radius, tuft_radius * 0.8, segments).translate((0.0, 0.0, -length))
    return union([tuft.translate((float(x), float(y), 0.0)) for x, y in centers])


def tines(count: int, length: float, spread: float, radius: float, taper: float = 0.6,
          segments: int = 10) -> Solid:
    """``count`` parallel round tines along +x from x = 0, spread over ``spread`` in y, tapering to a point."""
    ys = np.linspace(-spread / 2.0, spread / 2.0, count) if count > 1 else np.zeros(1)
    tine = along_x(Solid.cylinder(length, radius, radius * taper, segments))
    return union([tine.translate((0.0, float(y), 0.0)) for y in ys])


def trough(solid: Solid, depth: float, half_width: float) -> Solid:
    """Dish a flat plate across y into a shallow trough (trowel blades, litter scoops): z += depth * (y/w)^2."""
    refined = solid.refine_to_length(0.008)

    def warp(points: np.ndarray) -> np.ndarray:
        out = np.array(points, dtype=float)
        out[:, 2] += depth * (out[:, 1] / half_width) ** 2
        return out

    return refined.warp_batch(warp)


def vessel(outer_rz: Sequence[Sequence[float]], wall: float, base: float | None = None,
           segments: int = REVOLVE_SEGMENTS) -> tuple[Solid, Solid]:
    """An open-topped thin-walled body of revolution (mug, bowl, pan, bottle) from its outer outline.

    ``outer_rz`` runs from the outer bottom edge (r0, 0) to the rim (R, h); the wall has ``wall`` thickness and the
    floor ``base`` (default ``wall``). Returns (body, envelope): the envelope is the solid the outline encloses,
    used to trim handles so that they end on the body's surface instead of inside it.
    """
    pts = np.asarray(outer_rz, dtype=float)
    half = wall / 2.0
    height = pts[-1, 1]
    path = [(0.0, half)] + [(max(r - half, half), min(max(z, half), height - half)) for r, z in pts]
    body = revolve_shell(path, wall, segments)
    if base is not None and base > wall:
        # The floor disc reaches into the wall and starts inside the bottom, so no faces coincide.
        floor_radius = max(pts[0, 0] - half, wall)
        floor = cylinder_z(base - half, floor_radius, segments=segments).translate((0.0, 0.0, half))
        body = union([body, floor])
    # Above the rim the envelope continues straight up, so handles level with the rim are not cut flush.
    above = height + 0.02
    envelope = revolve_solid([(0.0, 0.0), *map(tuple, pts), (pts[-1, 0], above), (0.0, above)], segments)
    return body, envelope


def loop_handle(attach_top: Sequence[float], attach_bottom: Sequence[float], reach: float, style: str,
                count: int = 16) -> np.ndarray:
    """Centre line (in the xz plane, y = 0) of a handle loop between two wall points (r, z) on the +x side.

    Styles: "C" (half ellipse), "D" (straight grip with rounded corners), "ear" (fuller at the top).
    """
    (rt, zt), (rb, zb) = attach_top, attach_bottom
    t = np.linspace(0.0, np.pi, count)
    zc, hz = (zt + zb) / 2.0, (zt - zb) / 2.0
    if style == "C":
        bulge = np.sin(t)
    elif style == "D":
        bulge = np.clip(np.sin(t) * 2.2, 0.0, 1.0)
    elif style == "ear":
        bulge = np.sin(t) * (1.0 + 0.35 * np.cos(t)) / 1.12
    else:
        raise ValueError(f"unknown handle style {style!r}")
    base_r = rt + (rb - rt) * (1.0 - np.cos(t)) / 2.0
    return np.column_stack([base_r + reach * bulge, np.zeros(count), zc + hz * np.cos(t)])
