"""Splitting a merged cluster by colour, for grounding in clutter.

Euclidean clustering joins objects that touch: in heavy clutter the named object is often one cluster with its
neighbours, and then no segment looks like its class (or a distractor looks more like it). The paper's
GroundingDINO + SAM separates them by appearance. Here a cluster is cut into **colour pieces**: the connected
components of its points where neighbours within ``radius`` join only if their colours are alike (CIELAB,
lightness weighted by ``lightness_weight`` since shading changes it along one surface; ΔE below
``tolerance``), on the ``voxel`` grid that clustering uses. Pieces under ``min_piece`` grid points are absorbed
by the piece they touch most.

An object is often several pieces (a knife's blade and handle), so the proposals are the connected unions of up
to ``max_union`` pieces. The best proposal replaces its cluster only when its grounding score for the named class
(fg_drake.perception.grounding's ``ShapeScore``: the contrast, or the distance) beats every whole segment's by the
margin: a single object that matches its class stays whole. The cluster's other pieces become segments of their
own (obstacles for the planner).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import open3d as o3d
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from fg_drake.perception.grounding import ShapeScore
from fg_drake.perception.segmentation import Segment

ABSORB_ROUNDS = 5  # small pieces may join other small ones first; a few rounds settle them
MARGINS = {"contrast": 0.25, "distance": 1.0}  # ColourSplit.margin per grounding score (docs/results.md)


@dataclass(frozen=True)
class ColourSplit:
    """Parameters of the colour pieces and of when a union of them replaces its cluster (module doc)."""

    tolerance: float = 12.0  # CIELAB ΔE between neighbours of one piece (L scaled by lightness_weight)
    lightness_weight: float = 0.5
    voxel: float = 0.004  # m, grid the pieces are found on (segmentation's clustering grid)
    radius: float = 0.01  # m, neighbours in space (segmentation's clustering radius)
    min_piece: int = 10  # grid points; smaller pieces join the piece they touch most
    max_union: int = 3  # pieces per proposal
    min_points: int = 50  # a smaller proposal is not an object
    margin: float | None = None  # score a proposal must beat every whole segment by; None: MARGINS[score]


def _lab(rgb: np.ndarray, pixels: np.ndarray, lightness_weight: float) -> np.ndarray:
    """[N, 3] CIELAB colours of the pixels, lightness scaled."""
    rows, cols = pixels[:, 0], pixels[:, 1]
    colours = np.ascontiguousarray(np.asarray(rgb)[rows, cols, :3], dtype=np.float32)[None] / 255.0
    lab = cv2.cvtColor(colours, cv2.COLOR_RGB2LAB)[0]
    lab[:, 0] *= lightness_weight
    return lab


def colour_pieces(segment: Segment, rgb: np.ndarray, split: ColourSplit = ColourSplit()
                  ) -> tuple[np.ndarray, set[tuple[int, int]]]:
    """Piece id per point of the segment (0..K-1) and the pairs of pieces that touch in space.

    The pieces are found on a ``voxel`` grid of the points with their mean colours (as clustering runs on one);
    every point then takes the piece of its nearest grid point."""
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(segment.points, dtype=float)))
    cloud.colors = o3d.utility.Vector3dVector(_lab(rgb, segment.pixels, split.lightness_weight).astype(float))
    coarse = cloud.voxel_down_sample(split.voxel)
    points, lab = np.asarray(coarse.points), np.asarray(coarse.colors)
    n = len(points)
    tree = cKDTree(points)
    pairs = tree.query_pairs(split.radius, output_type="ndarray").reshape(-1, 2)
    alike = np.linalg.norm(lab[pairs[:, 0]] - lab[pairs[:, 1]], axis=1) < split.tolerance
    graph = coo_matrix((np.ones(int(alike.sum())), (pairs[alike, 0], pairs[alike, 1])), shape=(n, n))
    piece = connected_components(graph, directed=False)[1]
    for _ in range(ABSORB_ROUNDS):  # each piece under min_piece joins the piece it shares most neighbour pairs with
        counts = np.bincount(piece)
        a, b = piece[pairs[:, 0]], piece[pairs[:, 1]]
        small_a = (a != b) & (counts[a] < split.min_piece)
        small_b = (a != b) & (counts[b] < split.min_piece)
        into = np.concatenate([np.stack([a[small_a], b[small_a]], 1), np.stack([b[small_b], a[small_b]], 1)])
        if not len(into):
            break
        links, shared = np.unique(into, axis=0, return_counts=True)
        order = np.lexsort((-shared, links[:, 0]))  # per small piece, its most shared neighbour first
        first = np.unique(links[order, 0], return_index=True)[1]
        target = np.arange(len(counts))
        target[links[order[first], 0]] = links[order[first], 1]
        piece = target[piece]
    piece = np.unique(piece, return_inverse=True)[1]
    a, b = piece[pairs[:, 0]], piece[pairs[:, 1]]
    cut = a != b
    touching = {(int(min(x, y)), int(max(x, y))) for x, y in zip(a[cut], b[cut])}
    return piece[tree.query(segment.points)[1]], touching


def connected_unions(count: int, touching: set[tuple[int, int]], most: int) -> list[frozenset[int]]:
    """Every set of at most ``most`` pieces that is connected by ``touching`` and is not all ``count`` pieces."""
    neighbours: dict[int, set[int]] = {i: set() for i in range(count)}
    for x, y in touching:
        neighbours[x].add(y)
        neighbours[y].add(x)
    found = {frozenset([i]) for i in range(count)}
    frontier = list(found)
    for _ in range(most - 1):
        grown = {s | {j} for s in frontier for i in s for j in neighbours[i] - s} - found
        found |= grown
        frontier = list(grown)
    return sorted((s for s in found if len(s) < count), key=sorted)


def _subset(segment: Segment, mask: np.ndarray) -> Segment:
    return Segment(segment.label, segment.points[mask], segment.normals[mask], segment.pixels[mask])


def _remainders(segment: Segment, taken: np.ndarray, piece: np.ndarray, touching: set[tuple[int, int]],
                min_points: int) -> list[Segment]:
    """The segment's pieces outside ``taken`` grouped by touch, those of ``min_points`` or more (segmentation
    drops specks too)."""
    rest = set(np.unique(piece[~taken]).tolist())
    kept = [(x, y) for x, y in touching if x in rest and y in rest]
    count = int(piece.max()) + 1
    graph = coo_matrix((np.ones(len(kept)), ([x for x, _ in kept], [y for _, y in kept])), shape=(count, count))
    group = connected_components(graph, directed=False)[1]
    parts = [_subset(segment, ~taken & (group[piece] == g)) for g in sorted({group[p] for p in rest})]
    return [part for part in parts if len(part.points) >= min_points]


def split_for_grounding(segments: list[Segment], rgb: np.ndarray, class_name: str, table_z: float,
                        split: ColourSplit = ColourSplit(), score: str = "contrast") -> list[Segment]:
    """The segments with at most one cluster replaced by its best colour proposal for ``class_name`` and the
    remainders of its other pieces (module doc); unchanged when no proposal's ``score`` beats every whole
    segment's by the margin. Largest first, as segmentation returns them."""
    shape = ShapeScore(class_name, table_z, score)
    margin = MARGINS[score] if split.margin is None else split.margin

    def rank(segment: Segment) -> float:
        return shape(segment)[1]

    best, choice = min((rank(s) for s in segments), default=np.inf) - margin, None
    for k, segment in enumerate(segments):
        piece, touching = colour_pieces(segment, rgb, split)
        for union in connected_unions(int(piece.max()) + 1, touching, split.max_union):
            mask = np.isin(piece, list(union))
            if mask.sum() >= split.min_points and (d := rank(_subset(segment, mask))) < best:
                best, choice = d, (k, mask, piece, touching)
    if choice is None:
        return segments
    k, mask, piece, touching = choice
    cut = [_subset(segments[k], mask), *_remainders(segments[k], mask, piece, touching, split.min_points)]
    return sorted([*segments[:k], *cut, *segments[k + 1:]], key=lambda s: -len(s.points))
