"""The procedural catalog: every class builds distinct, watertight, realistically sized and weighted instances."""

from __future__ import annotations

from functools import cache
from itertools import combinations

import numpy as np
import pytest

from fg_drake.errors import FgDrakeError
from fg_drake.objects import annotations, catalog
from fg_drake.objects.model import AnnotatedObject
from fg_drake.vocabulary import CLASSES, slug

CLASS_NAMES = catalog.list_classes()
AXES = {"length": 0, "width": 1, "height": 2}
MAX_TRIANGLES_PER_PART = 8000


@cache
def instances(class_name: str) -> tuple[AnnotatedObject, ...]:
    """Each class is generated once per test session (the whole catalog takes ~15 s)."""
    return tuple(catalog.generate(class_name, i) for i in range(catalog.instances_per_class()))


def extents(obj: AnnotatedObject) -> np.ndarray:
    bounds = obj.bounds()
    return bounds[1] - bounds[0]


def test_catalog_has_40_vocabulary_classes_with_6_instances() -> None:
    assert len(CLASS_NAMES) >= 40
    assert set(CLASS_NAMES) <= set(CLASSES)
    assert catalog.instances_per_class() >= 6


@pytest.mark.parametrize("class_name", CLASS_NAMES)
def test_instances_are_valid(class_name: str) -> None:
    info = catalog.class_info(class_name)
    for index, obj in enumerate(instances(class_name)):
        assert obj.class_name == class_name and obj.instance_id == f"{slug(class_name)}_{index:03d}"
        assert tuple(obj.parts) == info.parts and obj.annotated
        for name, mesh in obj.parts.items():
            assert mesh.is_watertight, (obj.instance_id, name)
            assert mesh.volume > 0.0, (obj.instance_id, name)
            assert len(mesh.faces) <= MAX_TRIANGLES_PER_PART, (obj.instance_id, name, len(mesh.faces))
            rgba = obj.color_rgba[name]
            assert len(rgba) == 4 and all(0.0 <= c <= 1.0 for c in rgba)
        bounds = obj.bounds()
        assert bounds[0, 2] == pytest.approx(0.0, abs=1e-9)
        assert np.allclose((bounds[0, :2] + bounds[1, :2]) / 2.0, 0.0, atol=1e-9)
        for key, (low, high) in info.dimensions.items():
            assert low - 1e-6 <= extents(obj)[AXES[key]] <= high + 1e-6, (obj.instance_id, key)
        assert 0.005 <= obj.total_mass() <= 1.5, (obj.instance_id, obj.total_mass())
        assert obj.total_mass() == pytest.approx(obj.density * sum(m.volume for m in obj.parts.values()))


@pytest.mark.parametrize("class_name", CLASS_NAMES)
def test_instances_really_differ(class_name: str) -> None:
    """Instances are pairwise different and span a good part of each dimension range."""
    objs = instances(class_name)
    sizes = [tuple(np.round(extents(obj), 4)) for obj in objs]
    for a, b in combinations(range(len(objs)), 2):
        assert sizes[a] != sizes[b], (objs[a].instance_id, objs[b].instance_id)
    for key, (low, high) in catalog.class_info(class_name).dimensions.items():
        values = [extents(obj)[AXES[key]] for obj in objs]
        assert max(values) - min(values) >= 0.25 * (high - low), (class_name, key)


def graspable_width(mesh) -> float:
    """The narrowest width the pads could close on: the thinnest side of the part's oriented box, or for a
    thin-walled body (bowl, pot) its wall, which the gripper pinches at the rim (wall ~ 2 V / A)."""
    return min(min(mesh.bounding_box_oriented.primitive.extents), 2.0 * mesh.volume / mesh.area)


@pytest.mark.parametrize("class_name", CLASS_NAMES)
def test_pick_up_part_fits_the_gripper(class_name: str) -> None:
    """A 2F-85 (85 mm stroke) can close on the part a person picks the object up by."""
    rule = annotations.task_rule(class_name, "pick up")
    assert rule is not None
    for obj in instances(class_name):
        width = min(graspable_width(obj.parts[part]) for part in rule.grasp)
        assert width < 0.08, (obj.instance_id, width)


def test_generation_is_deterministic_and_seeded() -> None:
    first, again = catalog.generate("mug", 3), catalog.generate("mug", 3)
    assert first.instance_id == "mug_003"
    for name in first.parts:
        assert np.array_equal(first.parts[name].vertices, again.parts[name].vertices)
    other_seed = catalog.generate("mug", 3, seed=1)
    assert not np.allclose(extents(first), extents(other_seed))


def test_unknown_class_names_close_matches() -> None:
    with pytest.raises(FgDrakeError, match=r"'mugg'.*'mug'"):
        catalog.class_info("mugg")
    with pytest.raises(FgDrakeError, match="'hammerr'"):
        catalog.generate("hammerr", 0)


def test_negative_instance_is_rejected() -> None:
    with pytest.raises(FgDrakeError, match="instance"):
        catalog.generate("mug", -1)
