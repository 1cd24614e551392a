"""SDF export: files, mass properties, convex-hull cache, part labels in rendered images, and a SAP squeeze."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh

from fg_drake.grasping import gripper
from fg_drake.objects import sdf_export
from fg_drake.objects.custom import load_custom_object
from fg_drake.objects.model import AnnotatedObject
from fg_drake.objects.sdf_export import (
    MAX_HULLS_PER_PART,
    PART_LABEL_BASE,
    assign_part_labels,
    export_sdf,
    mass_properties,
    read_part_table,
)
from fg_drake.paths import models_dir


@pytest.fixture(scope="module")
def cup():
    return load_custom_object(models_dir() / "custom_objects" / "example_cup")


@pytest.fixture(scope="module")
def cup_sdf(cup, tmp_path_factory):
    return export_sdf(cup, tmp_path_factory.mktemp("export"))


def _plant(sdf, time_step=0.0):
    from pydrake.all import AddMultibodyPlant, DiagramBuilder, MultibodyPlantConfig, Parser

    builder = DiagramBuilder()
    config = MultibodyPlantConfig(
        time_step=time_step, discrete_contact_approximation="sap", contact_model="hydroelastic_with_fallback"
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)
    (model,) = Parser(plant).AddModels(str(sdf))
    return builder, plant, scene_graph, model


def test_export_writes_sdf_meshes_and_part_table(cup, cup_sdf):
    folder = cup_sdf.parent
    assert cup_sdf.name == "mug_example_cup.sdf"
    table = read_part_table(cup_sdf)
    assert [(e.name, e.label_offset) for e in table] == [("body", 0), ("handle", 1)]
    sidecar = json.loads((folder / "mug_example_cup.parts.json").read_text())
    assert sidecar["class_name"] == "mug" and sidecar["annotated"]
    for row in sidecar["parts"]:
        assert 1 <= row["hulls"] <= MAX_HULLS_PER_PART
    assert len(list((folder / "hulls").glob("*.obj"))) == sum(r["hulls"] for r in sidecar["parts"])


def test_drake_parses_the_model_with_exact_mass_properties(cup, cup_sdf):
    _, plant, _, model = _plant(cup_sdf)
    plant.Finalize()
    (body_index,) = plant.GetBodyIndices(model)
    body = plant.get_body(body_index)
    mass, p_OScm, inertia = mass_properties(cup)
    spatial = body.default_spatial_inertia()
    assert spatial.get_mass() == pytest.approx(0.3) == pytest.approx(mass)
    np.testing.assert_allclose(spatial.get_com(), p_OScm, atol=1e-9)
    I_Bcm = spatial.Shift(spatial.get_com()).CalcRotationalInertia().CopyToFullMatrix3()
    np.testing.assert_allclose(I_Bcm, inertia, rtol=1e-6, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(inertia) > 0)
    sidecar = json.loads(sdf_export.sidecar_path(cup_sdf).read_text())
    assert len(plant.GetCollisionGeometriesForBody(body)) == sum(r["hulls"] for r in sidecar["parts"])
    assert len(plant.GetVisualGeometriesForBody(body)) == 2


def test_reexport_uses_the_hull_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("FG_DRAKE_CACHE_DIR", str(tmp_path / "cache"))
    box = AnnotatedObject("brick", "0", {"whole": trimesh.creation.box([0.05, 0.03, 0.02])}, annotated=False)
    first = export_sdf(box, tmp_path / "a")
    assert len(list((tmp_path / "cache" / "coacd").glob("*.npz"))) == 1

    def no_decomposition(*args, **kwargs):
        raise AssertionError("convex decomposition ran again despite the cache")

    monkeypatch.setattr(sdf_export, "_decompose_piece", no_decomposition)
    second = export_sdf(box, tmp_path / "b")
    assert sorted(p.name for p in (second.parent / "hulls").iterdir()) == sorted(
        p.name for p in (first.parent / "hulls").iterdir()
    )


def test_a_crashing_decomposition_falls_back_to_the_convex_hull(tmp_path, monkeypatch):
    monkeypatch.setenv("FG_DRAKE_CACHE_DIR", str(tmp_path / "cache"))
    tried = []
    monkeypatch.setattr(sdf_export, "_decompose_isolated", lambda mesh, t, n, mode: tried.append(mode))
    torus = trimesh.creation.torus(major_radius=0.04, minor_radius=0.01)
    with pytest.warns(UserWarning, match="CoACD failed"):  # the torus is not convex: CoACD is tried
        (hull,) = sdf_export.convex_hulls(torus)
    assert tried == ["auto", "on"]
    assert hull.volume == pytest.approx(torus.convex_hull.volume)


def test_part_labels_come_back_from_a_rendered_label_image(cup_sdf):
    from pydrake.all import (
        CameraInfo,
        ClippingRange,
        ColorRenderCamera,
        MakeRenderEngineVtk,
        RenderCameraCore,
        RenderEngineVtkParams,
        RigidTransform,
    )

    from fg_drake.objects.render import look_at

    builder, plant, scene_graph, model = _plant(cup_sdf)
    plant.WeldFrames(plant.world_frame(), plant.GetBodyByName("mug_example_cup").body_frame())
    plant.Finalize()
    labels = assign_part_labels(plant, scene_graph, model, cup_sdf, first_label=2000)
    assert labels == {2000: "body", 2001: "handle"}
    scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams()))
    diagram = builder.Build()
    context = scene_graph.GetMyContextFromRoot(diagram.CreateDefaultContext())
    query = scene_graph.get_query_output_port().Eval(context)
    camera = ColorRenderCamera(
        RenderCameraCore("vtk", CameraInfo(64, 48, np.pi / 3), ClippingRange(0.01, 5.0), RigidTransform()),
        False,
    )
    # Looking at the handle side (+x) from above: both parts are in view.
    X_WC = RigidTransform(look_at(np.array([0.3, -0.1, 0.2]), np.array([0.02, 0.0, 0.05])))
    image = np.array(
        query.RenderLabelImage(camera, scene_graph.model_inspector().world_frame_id(), X_WC).data
    )
    seen = set(np.unique(image)) & set(labels)
    assert seen == {2000, 2001}
    assert PART_LABEL_BASE == 1000  # the default leaves Drake's body-index labels below it untouched


def _squeeze_drop(sdf, force: float, seconds: float = 0.3) -> float:
    """Two 2F-85 pad boxes on world-fixed slides squeeze the free object at mid-height; returns its drop (m)."""
    from pydrake.all import (
        AddCompliantHydroelasticProperties,
        AddContactMaterial,
        Box,
        CoulombFriction,
        PrismaticJoint,
        ProximityProperties,
        RigidTransform,
        Simulator,
        SpatialInertia,
    )

    builder, plant, _, _ = _plant(sdf, time_step=0.002)
    pads = plant.AddModelInstance("pads")
    size = [gripper.PAD_WIDTH, gripper.PAD_THICKNESS, gripper.PAD_LENGTH]  # the pads close along y_W
    for sign in (+1, -1):
        pad = plant.AddRigidBody(f"pad{sign}", pads, SpatialInertia.SolidBoxWithMass(0.05, *size))
        props = ProximityProperties()
        AddContactMaterial(dissipation=5.0, friction=CoulombFriction(1.0, 1.0), properties=props)
        AddCompliantHydroelasticProperties(0.004, 1e7, props)
        plant.RegisterCollisionGeometry(pad, RigidTransform(), Box(*size), "pad", props)
        slide = plant.AddJoint(
            PrismaticJoint(f"slide{sign}", plant.world_frame(), pad.body_frame(), [0, 1, 0])
        )
        slide.set_default_translation(sign * (0.04 + size[1] / 2 + 0.001))
        plant.AddJointActuator(f"squeeze{sign}", slide)
    plant.Finalize()
    simulator = Simulator(builder.Build())
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    body = plant.GetBodyByName("mug_example_cup")
    plant.SetFreeBodyPose(context, body, RigidTransform([0.0, 0.0, -0.05]))  # pads at the cup's mid-height
    plant.get_actuation_input_port().FixValue(context, np.array([-force, force]))
    simulator.AdvanceTo(seconds)
    return -0.05 - plant.EvalBodyPoseInWorld(context, body).translation()[2]


def test_pads_hold_the_exported_hulls_with_sap(cup_sdf):
    assert _squeeze_drop(cup_sdf, force=20.0) < 0.002  # 20 N per pad at mu 0.5 holds 0.3 kg
    assert _squeeze_drop(cup_sdf, force=0.0) > 0.2  # and without squeezing it falls


@pytest.mark.slow  # convex decomposition of a catalog mug takes seconds on a first (uncached) run
def test_catalog_mug_exports_and_parses(tmp_path):
    catalog = pytest.importorskip("fg_drake.objects.catalog")
    obj = catalog.generate("mug", 0)
    sdf = export_sdf(obj, tmp_path)
    _, plant, _, model = _plant(sdf)
    plant.Finalize()
    assert [e.name for e in read_part_table(sdf)] == list(obj.parts)
    (body_index,) = plant.GetBodyIndices(model)
    assert plant.get_body(body_index).default_mass() == pytest.approx(obj.total_mass())


@pytest.mark.parametrize("source", ["example_cup", "catalog mug"])
def test_stable_poses_rest_on_the_table_with_the_centre_of_mass_over_the_support(cup, source):
    from scipy.spatial import Delaunay

    from fg_drake.objects.stable_poses import stable_poses

    obj = (
        cup if source == "example_cup" else pytest.importorskip("fg_drake.objects.catalog").generate("mug", 0)
    )
    mesh = obj.combined_mesh()
    poses = stable_poses(obj, n_max=4)
    assert 1 <= len(poses) <= 4
    probabilities = [p for _, p in poses]
    assert sum(probabilities) == pytest.approx(1.0) and probabilities == sorted(probabilities, reverse=True)
    assert any(X_TO[2, 2] > 0.999 for X_TO, _ in poses)  # standing upright is one of them
    for X_TO, _ in poses:
        np.testing.assert_allclose(X_TO[:3, :3] @ X_TO[:3, :3].T, np.eye(3), atol=1e-9)
        p_TV = trimesh.transform_points(mesh.vertices, X_TO)
        assert p_TV[:, 2].min() == pytest.approx(0.0, abs=1e-9)
        p_TScm = trimesh.transform_points([mesh.center_mass], X_TO)[0]
        np.testing.assert_allclose(p_TScm[:2], 0.0, atol=1e-9)
        support = p_TV[p_TV[:, 2] < 1e-4, :2]
        assert Delaunay(support).find_simplex(p_TScm[:2]) >= 0  # statically stable: CoM over the support


def test_stable_poses_are_computed_once_per_mesh_and_survive_a_torn_cache_file(cup, tmp_path, monkeypatch):
    from fg_drake.objects import stable_poses as module

    monkeypatch.setenv("FG_DRAKE_CACHE_DIR", str(tmp_path))
    first = module.stable_poses(cup)
    (stored,) = (tmp_path / "stable_poses").glob("*.npz")

    def no_more(*args, **kwargs):
        raise AssertionError("recomputed a cached mesh")

    with monkeypatch.context() as patch:
        patch.setattr(module.trimesh.poses, "compute_stable_poses", no_more)
        again = module.stable_poses(cup)
    assert [p for _, p in again] == [p for _, p in first]
    np.testing.assert_allclose(np.array([X for X, _ in again]), np.array([X for X, _ in first]))
    stored.write_bytes(stored.read_bytes()[:40])  # a write cut short
    assert [p for _, p in module.stable_poses(cup)] == [p for _, p in first]


def test_the_order_of_resting_poses_does_not_depend_on_the_last_bits_of_their_probabilities():
    """A symmetric object's mirror poses tie in probability up to the last bits, which differ between machines;
    the trials draw poses by index, so their order must come out the same for any such bits and any input order."""
    from fg_drake.objects import stable_poses as module

    obj = pytest.importorskip("fg_drake.objects.catalog").generate("basting brush", 8)
    transforms, probabilities = module._drop_poses(obj.combined_mesh(), 0)
    transforms, probabilities = np.asarray(transforms).reshape(-1, 4, 4), np.asarray(probabilities)
    top = np.sort(probabilities)[::-1]
    assert abs(top[0] - top[1]) < 1e-9  # its two likeliest poses are mirror images
    order = module.canonical_order(transforms, probabilities)
    assert [probabilities[i] for i in order] == pytest.approx(top, abs=1e-6)
    rng = np.random.default_rng(0)
    for _ in range(5):
        perm = rng.permutation(len(probabilities))
        noisy = probabilities[perm] * (1.0 + rng.uniform(-1e-12, 1e-12, len(perm)))
        assert [perm[i] for i in module.canonical_order(transforms[perm], noisy)] == order
