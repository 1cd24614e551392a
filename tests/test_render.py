"""Multi-view rendering: view layout, intrinsics, and RGB / depth / part labels that agree with the meshes."""

from __future__ import annotations

import numpy as np
import open3d as o3d
import pytest

from fg_drake.objects.custom import load_custom_object
from fg_drake.objects.render import ELEVATIONS_DEG, render_views, view_poses
from fg_drake.paths import models_dir


@pytest.fixture(scope="module")
def cup():
    return load_custom_object(models_dir() / "custom_objects" / "example_cup")


@pytest.fixture(scope="module")
def views(cup):
    return render_views(cup, n_views=24, width=80, height=60)


def test_views_ring_the_object_and_look_at_it(cup):
    poses = view_poses(cup, 24)
    center = cup.bounds().mean(axis=0)
    assert len(poses) == 24
    elevations = set()
    for X_OC in poses:
        to_center = center - X_OC[:3, 3]
        np.testing.assert_allclose(X_OC[:3, 2], to_center / np.linalg.norm(to_center), atol=1e-9)
        np.testing.assert_allclose(X_OC[:3, :3].T @ X_OC[:3, :3], np.eye(3), atol=1e-9)
        assert np.linalg.det(X_OC[:3, :3]) == pytest.approx(1.0)
        elevations.add(round(float(np.degrees(np.arcsin(-X_OC[2, 2])))))
    assert elevations == {round(e) for e in ELEVATIONS_DEG}
    assert len({tuple(np.round(X[:3, 3], 6)) for X in poses}) == 24


def test_images_have_the_requested_shape_and_intrinsics(views):
    view = views[0]
    assert view.rgb.shape == (60, 80, 3) and view.rgb.dtype == np.uint8
    assert view.depth.shape == (60, 80) and view.part_ids.shape == (60, 80)
    assert view.part_names == ["body", "handle"]
    assert view.K[0, 2] == pytest.approx(39.5) and view.K[1, 2] == pytest.approx(29.5)


def test_labels_depth_and_colour_agree(views, cup):
    seen = np.zeros(2, dtype=bool)
    for view in views:
        on_object = view.part_ids >= 0
        assert 0.05 < on_object.mean() < 0.9  # the object fills a good part of every frame
        assert np.mean(on_object == np.isfinite(view.depth)) > 0.99
        seen |= [np.any(view.part_ids == k) for k in range(2)]
        handle = view.part_ids == 1
        if handle.sum() > 5:  # the handle is blue, the body off-white
            assert view.rgb[handle][:, 2].mean() > view.rgb[handle][:, 0].mean() + 40
    assert seen.all()


def test_depth_back_projects_onto_the_labelled_part(views, cup):
    scenes = []
    for name in views[0].part_names:
        scene = o3d.t.geometry.RaycastingScene()
        mesh = cup.parts[name]
        scene.add_triangles(
            o3d.core.Tensor(mesh.vertices.astype(np.float32)), o3d.core.Tensor(mesh.faces.astype(np.uint32))
        )
        scenes.append(scene)
    for view in views[::6]:
        v, u = np.nonzero(view.part_ids >= 0)
        z = view.depth[v, u]
        p_C = np.linalg.solve(view.K, np.vstack([u, v, np.ones_like(u)]) * z).T
        p_O = p_C @ view.X_OC[:3, :3].T + view.X_OC[:3, 3]
        for k, scene in enumerate(scenes):
            mine = view.part_ids[v, u] == k
            if mine.sum() < 30:  # slivers are all edge pixels
                continue
            distance = scene.compute_distance(o3d.core.Tensor(p_O[mine].astype(np.float32))).numpy()
            pixel = float(np.median(z[mine])) / view.K[0, 0]  # one pixel's footprint on the object (m)
            assert np.median(distance) < 0.5 * pixel and np.percentile(distance, 90) < 1.5 * pixel


def test_a_catalog_class_renders():
    catalog = pytest.importorskip("fg_drake.objects.catalog")
    obj = catalog.generate("mug", 0)
    (view,) = render_views(obj, n_views=1, width=48, height=48)
    assert set(np.unique(view.part_ids)) == {-1, 0, 1}
