"""Grounding: shape features, catalog-prototype matching among distractors, CLIP crops, label-image truth."""

import numpy as np
import pytest
import torch
import trimesh
from tiny_clip import write_tiny_clip

from fg_drake.errors import FgDrakeError
from fg_drake.objects.catalog import generate
from fg_drake.objects.stable_poses import stable_poses
from fg_drake.perception.grounding import (
    ClipFeatures,
    ShapeScore,
    ground_by_clip,
    ground_by_geometry,
    ground_by_labels,
    segment_owner,
    shape_features,
)
from fg_drake.perception.segmentation import Segment


def seen_from_above(class_name: str, instance: int, xy: tuple[float, float], samples: int = 4000) -> Segment:
    """The upward-facing surface of a catalog instance resting at ``xy``: what a camera above sees."""
    obj = generate(class_name, instance)
    mesh = obj.combined_mesh().copy()
    mesh.apply_transform(stable_poses(obj)[0][0])
    points, faces = trimesh.sample.sample_surface(mesh, samples, seed=instance)
    up = mesh.face_normals[faces][:, 2] > 0.2
    points = points[up] + np.array([xy[0], xy[1], 0.0])
    pixels = np.column_stack([np.full(len(points), 10), np.arange(len(points)) % 50]).astype(np.int64)
    return Segment(0, points, np.tile([0.0, 0.0, 1.0], (len(points), 1)), pixels)


def test_shape_features_of_a_box_top():
    rng = np.random.default_rng(0)
    top = np.column_stack([rng.uniform(-0.1, 0.1, 5000), rng.uniform(-0.03, 0.03, 5000), np.full(5000, 0.05)])
    angle = 0.7
    R = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    long, short, height, fill = shape_features(top @ R.T + [0.5, 0.1, 0.0], table_z=0.0)
    assert long == pytest.approx(0.2, abs=0.01) and short == pytest.approx(0.06, abs=0.005)
    assert height == pytest.approx(0.05, abs=1e-6) and fill > 0.9


@pytest.mark.parametrize("target", ["mug", "spatula", "frying pan"])
def test_geometry_picks_the_named_class_among_distractors(target):
    names = ["mug", "spatula", "frying pan", "bottle"]
    segments = [seen_from_above(name, 9, (0.4 + 0.1 * k, 0.0)) for k, name in enumerate(names)]
    result = ground_by_geometry(segments, target, table_z=0.0, max_distance=2.0)
    assert result.index == names.index(target) and result.method == "geometry"
    assert result.scores.shape == (4,) and result.scores[result.index] == result.scores.min()


def test_contrast_finds_a_half_hidden_object_that_another_class_explains_less_well():
    """Most of a hair spray lying down is hidden: what is left is about as far from a hair spray's prototypes as a
    saltshaker is, but a saltshaker is far closer to its own class's. The distance alone takes the saltshaker.

    The hidden part is cut along the spray's own long axis: its five resting poses are equally likely, and the
    test should not hang on which of them the tie order puts where (fg_drake.objects.stable_poses)."""
    spray = seen_from_above("hair spray", 9, (0.5, 0.0))
    xy = spray.points[:, :2] - spray.points[:, :2].mean(axis=0)
    along = xy @ np.linalg.svd(xy, full_matrices=False)[2][0]
    seen = along < np.quantile(along, 0.2)
    segments = [Segment(0, spray.points[seen], spray.normals[seen], spray.pixels[seen]),
                seen_from_above("saltshaker", 9, (0.7, 0.0))]
    assert ground_by_geometry(segments, "hair spray", 0.0, 3.0, score="distance").index == 1
    contrast = ground_by_geometry(segments, "hair spray", 0.0, 3.0)
    assert contrast.index == 0
    distance, rank = ShapeScore("hair spray", 0.0)(segments[1])
    assert rank == pytest.approx(contrast.scores[1]) and rank < distance  # a saltshaker fits another class better


def test_an_unknown_geometry_score_is_named():
    with pytest.raises(FgDrakeError, match="geometry score 'iou' is not one of contrast, distance"):
        ShapeScore("mug", 0.0, "iou")


def test_geometry_reports_an_object_that_is_not_there():
    segments = [seen_from_above("bottle", 9, (0.5, 0.0))]
    result = ground_by_geometry(segments, "frying pan", table_z=0.0, max_distance=0.5)
    assert result.index is None and "no segment looks like a frying pan" in result.reason
    assert ground_by_geometry([], "mug", 0.0, 2.0).reason == "no object segment to ground"


class ColourModel:
    """A stand-in image-text model: images embed as their mean colour, the text 'red' as pure red."""

    def image_features(self, images: torch.Tensor) -> torch.Tensor:
        return images.mean(dim=(2, 3))

    def text_features(self, texts: list[str]) -> torch.Tensor:
        return torch.tensor([[1.0, 0.0, 0.0] if "red" in t else [0.0, 0.0, 1.0] for t in texts])


def block_segment(label: int, rows: slice, cols: slice) -> Segment:
    r, c = np.mgrid[rows, cols]
    pixels = np.column_stack([r.ravel(), c.ravel()]).astype(np.int64)
    return Segment(label, np.zeros((len(pixels), 3)), np.zeros((len(pixels), 3)), pixels)


def test_clip_grounding_compares_crops_with_the_class_text():
    image = np.zeros((60, 90, 3), dtype=np.uint8)
    image[5:25, 5:25] = (20, 20, 230)
    image[30:55, 50:80] = (230, 20, 20)
    segments = [block_segment(0, slice(5, 25), slice(5, 25)), block_segment(1, slice(30, 55), slice(50, 80))]
    assert ground_by_clip(segments, image, "red pepper", ColourModel()).index == 1
    assert ground_by_clip(segments, image, "blue cup", ColourModel()).index == 0


def test_clip_features_from_a_tiny_local_clip(tmp_path):


    from fg_drake.knowledge.encoders import ClipEncoder

    write_tiny_clip(tmp_path, layers=1)
    model = ClipFeatures(ClipEncoder(tmp_path))
    assert model.text_features(["a photo of a mug", "a photo of a knife"]).shape == (2, 16)
    image = np.random.default_rng(0).integers(0, 255, (60, 90, 3), dtype=np.uint8)
    segments = [block_segment(0, slice(5, 25), slice(5, 25)), block_segment(1, slice(30, 55), slice(50, 80))]
    result = ground_by_clip(segments, image, "mug", model)
    assert result.index in (0, 1) and np.all(np.abs(result.scores) <= 1.0 + 1e-6)


def test_label_truth_owner_and_oracle_grounding():
    labels = np.zeros((60, 90), dtype=np.int16)
    labels[5:25, 5:25] = 1001  # a part of the mug
    labels[5:25, 15:25] = 1002  # its other part
    labels[30:55, 50:80] = 7
    label_to_object = {1001: "mug_0", 1002: "mug_0", 7: "knife_1"}
    segments = [block_segment(0, slice(30, 55), slice(50, 80)), block_segment(1, slice(5, 25), slice(5, 25)),
                block_segment(2, slice(0, 4), slice(0, 90))]
    assert [segment_owner(s, labels, label_to_object) for s in segments] == ["knife_1", "mug_0", None]
    classes = {"mug_0": "mug", "knife_1": "knife"}
    assert ground_by_labels(segments, labels, label_to_object, classes, "mug").index == 1
    missing = ground_by_labels(segments, labels, label_to_object, classes, "ladle")
    assert missing.index is None and missing.reason == "no segment is a ladle"
