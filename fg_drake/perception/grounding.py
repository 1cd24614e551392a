"""Grounding: which of the scene's segments is the object the instruction names.

Three methods, all offline:

- ``geometry`` (the default): the named class's catalog instances, in each of their resting poses, give
  shape prototypes (length and width of the footprint along its principal axes, height above the table, and
  how much of the footprint's bounding rectangle the footprint fills). A segment gets the same four numbers
  from its points, and its distance to the class is the smallest distance to a prototype, in log size
  ratios (a size smaller than the prototype's costs less than a larger one: occlusion and a single view
  only ever shrink what is seen). None closer than ``max_distance`` means the object is not seen. Among the
  others the segment with the lowest **contrast** wins: its distance to the named class less its distance
  to the nearest *other* catalog class. A cup is close to a hair spray's prototypes when the hair spray is
  half hidden, but closer still to a cup's; the contrast asks, as a classifier over the catalog's classes
  would, whether the named class explains the segment better than any other (``score="distance"`` ranks
  by the distance alone, as before 2026-12-24). Chosen because it needs no training and no weights, uses the
  very catalog the objects come from (a held-out instance still has its class's proportions), and fails the
  way a detector does in clutter (merged or occluded segments stop looking like their class).
- ``clip``: with local CLIP weights, the colour crop of each segment against "a photo of a <class>"; the
  most similar crop wins (the paper's GroundingDINO+SAM role, as zero-shot classification).
- ``oracle``: the renderer's label image says which object each segment is (an upper bound).

:func:`segment_owner` reads the label image to say which object a segment really is, so that grounding
success is recorded against ground truth whatever the method.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from functools import lru_cache
from typing import Protocol

import numpy as np
import torch
import trimesh

from fg_drake.errors import FgDrakeError
from fg_drake.perception.segmentation import Segment

FOOTPRINT_CELL = 0.005  # m, grid cell of the fill measure
MIN_EXTENT = 0.005  # m, floor under every size (a log ratio of zero is undefined)
SIZE_SIGMA = 0.25  # log size ratio that costs one unit of distance when the segment is larger
SMALLER_WEIGHT = 0.35  # relative cost of a segment smaller than the prototype (occlusion, one view)
FILL_SIGMA = 0.2
PROTOTYPE_SAMPLES = 3000
GEOMETRY_SCORES = ("contrast", "distance")


@dataclass(frozen=True)
class Grounding:
    """The chosen segment (index into the segments given, None when none fits) and every segment's score.

    ``scores`` are the ranking scores for ``geometry`` (contrasts or distances: lower is better) and similarities
    for ``clip`` / ``oracle``.
    """

    index: int | None
    scores: np.ndarray
    method: str
    reason: str = ""


def shape_features(points_W: np.ndarray, table_z: float) -> np.ndarray:
    """[long side, short side, height above the table, footprint fill] of a cloud resting on the table."""
    points = np.asarray(points_W, dtype=float)
    xy = points[:, :2] - points[:, :2].mean(axis=0)
    _, _, axes = np.linalg.svd(xy, full_matrices=False)
    uv = xy @ axes.T
    low, high = np.percentile(uv, [1.0, 99.0], axis=0)
    sides = np.maximum(high - low, MIN_EXTENT)
    cells = np.floor((np.clip(uv, low, high) - low) / FOOTPRINT_CELL).astype(np.int64)
    shape = np.maximum(np.ceil(sides / FOOTPRINT_CELL).astype(np.int64), 1)
    occupied = len(np.unique(np.minimum(cells, shape - 1) @ np.array([shape[1], 1])))
    height = max(float(np.percentile(points[:, 2], 99.0)) - table_z, MIN_EXTENT)
    return np.array([sides[0], sides[1], height, occupied / float(shape[0] * shape[1])])


@lru_cache(maxsize=128)
def class_prototypes(class_name: str) -> np.ndarray:
    """Shape features [P, 4] of every catalog instance of the class in each of its resting poses."""
    from fg_drake.objects.catalog import class_info, generate, instances_per_class
    from fg_drake.objects.stable_poses import stable_poses

    class_info(class_name)  # an unknown class is an FgDrakeError naming it
    prototypes = []
    for instance in range(instances_per_class()):
        obj = generate(class_name, instance)
        mesh = obj.combined_mesh()
        surface = np.asarray(trimesh.sample.sample_surface(mesh, PROTOTYPE_SAMPLES, seed=instance)[0])
        for X_TO, _ in stable_poses(obj):
            prototypes.append(shape_features(surface @ X_TO[:3, :3].T + X_TO[:3, 3], 0.0))
    return np.array(prototypes)


@lru_cache(maxsize=128)
def other_prototypes(class_name: str) -> np.ndarray:
    """Shape features [P, 4] of every other catalog class's prototypes, stacked (the contrast's alternatives)."""
    from fg_drake.objects.catalog import list_classes

    return np.concatenate([class_prototypes(name) for name in list_classes() if name != class_name])


def shape_distance(features: np.ndarray, prototypes: np.ndarray) -> float:
    """Smallest distance of one segment's features to any prototype (see the module docstring)."""
    ratio = np.log(features[None, :3] / prototypes[:, :3]) / SIZE_SIGMA
    ratio = np.where(ratio < 0, ratio * SMALLER_WEIGHT, ratio)
    fill = (features[None, 3] - prototypes[:, 3]) / FILL_SIGMA
    return float(np.sqrt(np.min(np.sum(ratio**2, axis=1) + fill**2)))


class ShapeScore:
    """How well segments fit the named class: the distance to its prototypes, and the score that ranks them
    (``contrast``: that distance less the nearest other catalog class's; ``distance``: the distance itself)."""

    def __init__(self, class_name: str, table_z: float, score: str = "contrast") -> None:
        if score not in GEOMETRY_SCORES:
            raise FgDrakeError(f"geometry score '{score}' is not one of {', '.join(GEOMETRY_SCORES)}")
        self.prototypes = class_prototypes(class_name)  # an unknown class is an FgDrakeError naming it
        self.others = other_prototypes(class_name) if score == "contrast" else None
        self.table_z = table_z

    def __call__(self, segment: Segment) -> tuple[float, float]:
        """(distance, ranking score) of one segment; lower is better for both."""
        features = shape_features(segment.points, self.table_z)
        distance = shape_distance(features, self.prototypes)
        return distance, distance if self.others is None else distance - shape_distance(features, self.others)


def ground_by_geometry(segments: list[Segment], class_name: str, table_z: float, max_distance: float,
                       score: str = "contrast") -> Grounding:
    """Among the segments within ``max_distance`` of the class's catalog prototypes, the one ``score`` ranks
    best (module doc)."""
    shape = ShapeScore(class_name, table_z, score)
    fits = np.array([shape(s) for s in segments]).reshape(-1, 2)
    if not len(fits):
        return Grounding(None, fits[:, 1], "geometry", "no object segment to ground")
    close = fits[:, 0] <= max_distance
    if not close.any():
        nearest = fits[:, 0].min()
        reason = f"no segment looks like a {class_name} (closest shape distance {nearest:.2f} > {max_distance})"
        return Grounding(None, fits[:, 1], "geometry", reason)
    return Grounding(int(np.argmin(np.where(close, fits[:, 1], np.inf))), fits[:, 1], "geometry")


class ImageTextModel(Protocol):
    """Joint image-text embeddings: what CLIP grounding needs."""

    def image_features(self, images: torch.Tensor) -> torch.Tensor: ...

    def text_features(self, texts: list[str]) -> torch.Tensor: ...


class ClipFeatures:
    """Projected CLIP image and text embeddings from a :class:`fg_drake.knowledge.encoders.ClipEncoder`."""

    def __init__(self, encoder) -> None:
        self.encoder = encoder

    def image_features(self, images: torch.Tensor) -> torch.Tensor:
        return self.encoder.encode_images(images)

    @torch.inference_mode()
    def text_features(self, texts: list[str]) -> torch.Tensor:
        model, tokenizer = self.encoder.model, self.encoder.tokenizer
        if hasattr(model, "get_text_features"):  # a transformers CLIPModel
            batch = tokenizer(texts, padding=True, truncation=True, return_tensors="pt")
            features = model.get_text_features(**batch)
            if not isinstance(features, torch.Tensor):  # transformers 5 may return an output object
                features = features.pooler_output
        else:  # open_clip
            features = model.encode_text(tokenizer(texts))
        return features.float().cpu()


def segment_crop(image: np.ndarray, segment: Segment, margin: int = 4) -> np.ndarray:
    """The image rows and columns of the segment's pixels' bounding box, grown by ``margin``, as [h, w, 3]."""
    rows, cols = segment.pixels[:, 0], segment.pixels[:, 1]
    r0, r1 = max(int(rows.min()) - margin, 0), min(int(rows.max()) + margin + 1, image.shape[0])
    c0, c1 = max(int(cols.min()) - margin, 0), min(int(cols.max()) + margin + 1, image.shape[1])
    return np.asarray(image)[r0:r1, c0:c1, :3]


def ground_by_clip(segments: list[Segment], rgb: np.ndarray, class_name: str, model: ImageTextModel) -> Grounding:
    """The segment whose colour crop is most similar to "a photo of a <class>"."""
    from fg_drake.knowledge.templates import with_article

    if not segments:
        return Grounding(None, np.zeros(0), "clip", "no object segment to ground")
    text = torch.nn.functional.normalize(model.text_features([f"a photo of {with_article(class_name)}"]), dim=-1)
    images = []
    for segment in segments:
        crop = torch.from_numpy(np.ascontiguousarray(segment_crop(rgb, segment))).permute(2, 0, 1).float() / 255
        images.append(torch.nn.functional.normalize(model.image_features(crop[None]), dim=-1))
    scores = (torch.cat(images) @ text[0]).numpy()
    return Grounding(int(np.argmax(scores)), scores, "clip")


def segment_owner(segment: Segment, label_image: np.ndarray, label_to_object: dict[int, str]) -> str | None:
    """The object most of the segment's pixels show in the label image (None: mostly not an object)."""
    image = np.asarray(label_image)
    image = image[..., 0] if image.ndim == 3 else image
    owners = Counter(label_to_object.get(int(v)) for v in image[segment.pixels[:, 0], segment.pixels[:, 1]])
    owner, count = owners.most_common(1)[0]
    return owner if count * 2 > len(segment.pixels) else None


def ground_by_labels(segments: list[Segment], label_image: np.ndarray, label_to_object: dict[int, str],
                     object_classes: dict[str, str], class_name: str) -> Grounding:
    """Oracle: the largest segment that the label image says is an object of the class."""
    matches = np.array([
        len(s.pixels) if object_classes.get(segment_owner(s, label_image, label_to_object) or "") == class_name
        else 0.0 for s in segments
    ], dtype=float)
    if not matches.any():
        return Grounding(None, matches, "oracle", f"no segment is a {class_name}")
    return Grounding(int(np.argmax(matches)), matches, "oracle")

