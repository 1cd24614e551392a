"""Custom object folders: the shipped example, single meshes, units, and clear errors for broken input."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml

from fg_drake.errors import FgDrakeError
from fg_drake.objects.custom import WHOLE, load_custom_object
from fg_drake.paths import models_dir

EXAMPLE = models_dir() / "custom_objects" / "example_cup"


def _folder(tmp_path: Path, spec: dict, meshes: dict[str, trimesh.Trimesh]) -> Path:
    for name, mesh in meshes.items():
        mesh.export(tmp_path / name)
    (tmp_path / "object.yaml").write_text(yaml.safe_dump(spec))
    return tmp_path


def test_example_cup_loads_in_metres_with_parts_and_colours():
    obj = load_custom_object(EXAMPLE)
    assert obj.class_name == "mug" and obj.instance_id == "example_cup" and obj.annotated
    assert list(obj.parts) == ["body", "handle"]
    assert all(mesh.is_watertight and mesh.volume > 0 for mesh in obj.parts.values())
    extents = obj.bounds()[1] - obj.bounds()[0]
    np.testing.assert_allclose(extents, [0.118, 0.080, 0.095], atol=1e-3)  # the OBJ files are in mm
    assert obj.total_mass() == pytest.approx(0.3)
    assert obj.color_rgba["handle"] == pytest.approx((0.20, 0.45, 0.75, 1.0))


def test_single_mesh_is_one_unannotated_part_with_density(tmp_path):
    box = trimesh.creation.box([4.0, 5.0, 6.0])  # cm
    folder = _folder(
        tmp_path, {"class": "Brick", "mesh": "brick.stl", "units": "cm", "density": 2000}, {"brick.stl": box}
    )
    obj = load_custom_object(folder)
    assert obj.class_name == "brick" and list(obj.parts) == [WHOLE] and not obj.annotated
    assert obj.instance_id == folder.name
    assert obj.total_mass() == pytest.approx(2000 * 0.04 * 0.05 * 0.06)


def test_scale_and_ply(tmp_path):
    folder = _folder(
        tmp_path,
        {"class": "ball", "mesh": "ball.ply", "scale": 0.5},
        {"ball.ply": trimesh.creation.icosphere(radius=0.1)},
    )
    assert load_custom_object(folder).bounds()[1][0] == pytest.approx(0.05, rel=1e-3)


def test_open_mesh_is_replaced_by_its_convex_hull_with_a_warning(tmp_path):
    tube = trimesh.creation.cylinder(radius=0.03, height=0.1, sections=24)
    tube.update_faces(np.abs(tube.face_normals[:, 2]) < 0.5)  # drop both caps: an open tube
    tube.remove_unreferenced_vertices()
    assert not tube.is_watertight
    folder = _folder(tmp_path, {"class": "tube", "parts": {"wall": "tube.obj"}}, {"tube.obj": tube})
    with pytest.warns(UserWarning, match="parts.wall.*convex hull"):
        obj = load_custom_object(folder)
    assert obj.parts["wall"].is_watertight and obj.parts["wall"].volume == pytest.approx(
        np.pi * 0.03**2 * 0.1, rel=0.05
    )


def test_inside_out_mesh_is_flipped(tmp_path):
    box = trimesh.creation.box([0.05, 0.05, 0.05])
    box.invert()
    folder = _folder(tmp_path, {"class": "cube", "mesh": "cube.obj"}, {"cube.obj": box})
    with pytest.warns(UserWarning, match="inward"):
        obj = load_custom_object(folder)
    assert obj.parts[WHOLE].volume == pytest.approx(0.05**3)


BOX = trimesh.creation.box([0.05, 0.05, 0.05])


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        (
            {"class": "x", "parts": {"body": "missing.obj"}},
            r"key 'parts.body': mesh file .*missing.obj not found",
        ),
        ({"class": "x", "mesh": "box.obj", "units": "inch"}, r"key 'units': must be one of m, cm, mm"),
        ({"class": "x", "mesh": "box.obj", "units": "mm"}, r"key 'units': object is 5e-05 m across"),
        ({"class": "x", "mesh": "box.obj", "colour": {}}, r"key 'colour': unknown key"),
        ({"class": "x", "mesh": "box.obj", "colors": {"lid": [1, 0, 0]}}, r"key 'colors.lid': unknown part"),
        ({"class": "x", "mesh": "box.obj", "colors": {"whole": [2, 0, 0]}}, r"key 'colors.whole': must be"),
        ({"class": "x", "mesh": "box.obj", "mass": 1, "density": 2}, r"key 'mass': give either"),
        ({"class": "x", "mesh": "box.obj", "mass": -1}, r"key 'mass': must be a positive number"),
        ({"class": "x", "mesh": "box.obj", "units": "m", "scale": 2}, r"key 'scale': give either"),
        ({"mesh": "box.obj"}, r"key 'class': required"),
        ({"class": "x", "mesh": "box.obj", "parts": {"a": "box.obj"}}, r"key 'parts': give either"),
        ({"class": "x", "mesh": "box.step"}, r"key 'mesh': box.step: unsupported mesh format"),
        ({"class": "x", "mesh": "flat.obj"}, r"key 'mesh': mesh flat.obj encloses no volume"),
    ],
)
def test_broken_input_names_file_and_key(tmp_path, spec, match):
    flat = trimesh.Trimesh([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0.1, 0.1, 0]], [[0, 1, 2], [1, 3, 2]])
    folder = _folder(tmp_path, spec, {"box.obj": BOX, "flat.obj": flat})
    (folder / "box.step").write_text("not a mesh")
    with warnings.catch_warnings(), pytest.raises(FgDrakeError, match=match) as error:
        warnings.simplefilter("ignore")  # the flat mesh is first repaired (with a warning), then rejected
        load_custom_object(folder)
    assert str(folder / "object.yaml") in str(error.value)


def test_missing_or_malformed_yaml(tmp_path):
    with pytest.raises(FgDrakeError, match="object.yaml: not found"):
        load_custom_object(tmp_path)
    (tmp_path / "object.yaml").write_text("class: [unclosed")
    with pytest.raises(FgDrakeError, match="not valid YAML"):
        load_custom_object(tmp_path)
    (tmp_path / "object.yaml").write_text("- just\n- a list\n")
    with pytest.raises(FgDrakeError, match="expected a mapping"):
        load_custom_object(tmp_path)


def test_cli_shows_exports_and_views_a_custom_folder(tmp_path, capsys):
    from fg_drake.cli import main

    assert main(["objects", "show", str(EXAMPLE)]) == 0
    assert "part handle" in capsys.readouterr().out
    assert main(["objects", "export", str(EXAMPLE), "--out", str(tmp_path)]) == 0
    assert (tmp_path / "mug_example_cup" / "mug_example_cup.sdf").is_file()
    assert main(["objects", "view", str(EXAMPLE), "--seconds", "0.1"]) == 0
    assert "localhost" in capsys.readouterr().out
    assert main(["objects", "show", str(tmp_path / "nothing_here")]) == 2  # not a folder, not a class
