"""Colour pieces of a merged cluster and the split that grounding asks for in clutter."""

import numpy as np
import pytest
from scipy.spatial import cKDTree
from test_grounding import seen_from_above

from fg_drake.perception.colour_split import ColourSplit, colour_pieces, connected_unions, split_for_grounding
from fg_drake.perception.grounding import ground_by_geometry
from fg_drake.perception.segmentation import Segment

DENSE = 40000  # surface samples: 1-2 mm apart, so that each object is one cluster
RED, BLUE, GREEN = (200, 40, 40), (40, 60, 200), (40, 180, 60)


def painted(parts: list[tuple[Segment, tuple[int, int, int]]]) -> tuple[Segment, np.ndarray]:
    """One segment of all the parts' points (a merged cluster), each point on its own pixel of an image that
    shows it in its part's colour."""
    points = np.concatenate([segment.points for segment, _ in parts])
    normals = np.concatenate([segment.normals for segment, _ in parts])
    index = np.arange(len(points))
    pixels = np.column_stack([index // 100, index % 100]).astype(np.int64)
    rgb = np.zeros((len(points) // 100 + 1, 100, 3), np.uint8)
    rgb[pixels[:, 0], pixels[:, 1]] = np.concatenate([np.tile(colour, (len(s.points), 1)) for s, colour in parts])
    return Segment(0, points, normals, pixels), rgb


def touching(class_name: str, other: str) -> tuple[Segment, Segment]:
    """Two catalog instances seen from above (densely, as one cluster each), the second moved along -x from
    beyond the first until some of their points are 4 mm apart."""
    first, second = (seen_from_above(name, 9, (0.5, 0.0), DENSE) for name in (class_name, other))
    second.points[:, 0] += first.points[:, 0].max() - second.points[:, 0].min() + 0.004
    tree = cKDTree(first.points)
    while tree.query(second.points)[0].min() > 0.004:
        second.points[:, 0] -= 0.001
    return first, second


@pytest.fixture(scope="module")
def hammer_and_bottle() -> tuple[Segment, Segment]:
    return touching("hammer", "bottle")


def test_pieces_follow_the_colours_and_touch_where_the_objects_do(hammer_and_bottle):
    hammer, bottle = hammer_and_bottle
    merged, rgb = painted([(hammer, RED), (bottle, BLUE)])
    piece, touches = colour_pieces(merged, rgb)
    n = len(hammer.points)
    assert len(np.unique(piece)) == 2
    assert len(np.unique(piece[:n])) == 1 and len(np.unique(piece[n:])) == 1 and piece[0] != piece[n]
    assert touches == {(0, 1)}


def test_specks_join_the_piece_they_touch(hammer_and_bottle):
    merged, rgb = painted([(hammer_and_bottle[0], RED), (hammer_and_bottle[1], BLUE)])
    speck = np.flatnonzero(np.linalg.norm(merged.points - merged.points[0], axis=1) < 0.004)[:5]
    rgb[merged.pixels[speck, 0], merged.pixels[speck, 1]] = GREEN
    piece, _ = colour_pieces(merged, rgb, ColourSplit(min_piece=10))
    assert len(np.unique(piece)) == 2 and len(np.unique(piece[speck])) == 1 and piece[speck[0]] == piece[0]


def test_connected_unions_grow_along_the_touching_pairs():
    chain = {(0, 1), (1, 2), (2, 3)}
    unions = connected_unions(4, chain, 3)
    assert frozenset({0, 1, 2}) in unions and frozenset({1, 3}) not in unions
    assert len(unions) == 4 + 3 + 2  # singles, touching pairs, runs of three; never all four
    assert connected_unions(1, set(), 3) == []


def test_a_hammer_merged_with_a_bottle_is_cut_out_for_grounding(hammer_and_bottle):
    hammer, bottle = hammer_and_bottle
    merged, rgb = painted([(hammer, RED), (bottle, BLUE)])
    assert ground_by_geometry([merged], "hammer", table_z=0.0, max_distance=3.0).index is None
    segments = split_for_grounding([merged], rgb, "hammer", table_z=0.0)
    assert sorted(len(s.points) for s in segments) == sorted([len(hammer.points), len(bottle.points)])
    chosen = ground_by_geometry(segments, "hammer", table_z=0.0, max_distance=3.0)
    assert chosen.index is not None
    np.testing.assert_array_equal(np.sort(segments[chosen.index].points, axis=0), np.sort(hammer.points, axis=0))


def test_an_object_of_two_colours_that_looks_like_its_class_stays_whole():
    """A spatula whose blade end is blue: a part is a worse spatula than the whole, so nothing is split."""
    spatula = seen_from_above("spatula", 9, (0.5, 0.0), DENSE)
    xy = spatula.points[:, :2] - spatula.points[:, :2].mean(axis=0)
    along = xy @ np.linalg.svd(xy, full_matrices=False)[2][0]
    end = along < np.percentile(along, 30)
    parts = [Segment(0, spatula.points[m], spatula.normals[m], spatula.pixels[m]) for m in (end, ~end)]
    merged, rgb = painted([(parts[0], BLUE), (parts[1], RED)])
    assert len(np.unique(colour_pieces(merged, rgb)[0])) == 2
    assert split_for_grounding([merged], rgb, "spatula", table_z=0.0) == [merged]
