"""Evaluator shapes, ablation switches, shared fast/faithful interface, score range, gradients, and that
scoring many grasps against one object encoding equals scoring them one at a time."""

from dataclasses import replace

import pytest
import torch
from learning_doubles import random_grasps, random_inputs, tiny_config

from fg_drake.errors import FgDrakeError
from fg_drake.learning.baselines import LEARNED, KnownConcepts, build_model
from fg_drake.learning.evaluator import (
    ABLATIONS,
    PRESETS,
    GraspPatch,
    InCloudGeometry,
    config_from_dict,
    config_to_dict,
    count_parameters,
    foundationgrasp,
    preset,
)
from fg_drake.learning.pointnet2 import ball_query, farthest_point_indices

KNOWN = KnownConcepts(("mug", "knife"), ("pour", "cut"), (("mug", "pour"), ("knife", "cut")))


@pytest.mark.parametrize("name", ["fast", "faithful"])
def test_shapes_and_score_range(name):
    torch.manual_seed(0)
    config = tiny_config(name)
    model = foundationgrasp(config).eval()
    objects, X_OG = random_inputs(config, 3), random_grasps(3, 5)
    with torch.no_grad():
        logits = model.score_grasps(model.encode_object(objects), X_OG)
        single = model(objects, X_OG[:, 0])
    assert logits.shape == (3, 5) and single.shape == (3,)
    scores = torch.sigmoid(logits)
    assert ((scores >= 0) & (scores <= 1)).all() and torch.isfinite(logits).all()


@pytest.mark.parametrize("name", ["fast", "faithful"])
def test_object_encoding_reuse_equals_one_by_one(name):
    torch.manual_seed(1)
    config = tiny_config(name)
    model = foundationgrasp(config).eval()
    objects, X_OG = random_inputs(config, 2, seed=3), random_grasps(2, 6, seed=4)
    with torch.no_grad():
        together = model.score_grasps(model.encode_object(objects), X_OG)
        apart = torch.stack([model(objects, X_OG[:, g]) for g in range(X_OG.shape[1])], dim=1)
    torch.testing.assert_close(together, apart, rtol=1e-4, atol=1e-5)


def test_faithful_scores_in_chunks_of_clouds_as_in_one_pass(monkeypatch):
    torch.manual_seed(2)
    config = tiny_config("faithful")
    model = foundationgrasp(config).eval()
    objects, X_OG = random_inputs(config, 2, seed=5), random_grasps(2, 7, seed=6)
    with torch.no_grad():
        whole = model.score_grasps(model.encode_object(objects), X_OG)
        monkeypatch.setattr(InCloudGeometry, "clouds_per_pass", 3)  # 14 clouds in 5 passes
        chunked = model.score_grasps(model.encode_object(objects), X_OG)
    torch.testing.assert_close(chunked, whole, rtol=1e-5, atol=1e-6)


def test_faithful_training_recomputes_its_chunks_with_the_same_gradients(monkeypatch):
    torch.manual_seed(3)
    config = tiny_config("faithful")
    model = foundationgrasp(config).eval()  # no dropout: both passes see the same network
    objects, X_OG = random_inputs(config, 2, seed=7), random_grasps(2, 5, seed=8)

    def gradients() -> list[torch.Tensor]:
        model.zero_grad()
        model.score_grasps(model.encode_object(objects), X_OG).sum().backward()
        return [p.grad.clone() for p in model.parameters() if p.grad is not None]

    whole = gradients()
    monkeypatch.setattr(InCloudGeometry, "clouds_per_pass", 4)  # 10 clouds: three recomputed chunks
    chunked = gradients()
    assert len(chunked) == len(whole) > 0
    for a, b in zip(chunked, whole):
        torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-6)


@pytest.mark.parametrize("ablation", sorted(ABLATIONS))
def test_ablation_switches_change_the_model(ablation):
    torch.manual_seed(0)
    base_config = tiny_config("fast")
    config = replace(base_config, **ABLATIONS[ablation])
    model = foundationgrasp(config).eval()
    objects = random_inputs(config, 2)
    with torch.no_grad():
        logits = model.score_grasps(model.encode_object(objects), random_grasps(2, 3))
    assert logits.shape == (2, 3)
    if ablation == "no_semantic":
        assert model.context is None
    if ablation == "no_geometric":
        assert model.geometry.branch is None
    if ablation.startswith("fusion_"):
        kinds = {m.kind for m in model.modules() if hasattr(m, "kind")}
        assert config.fusion in kinds
    if ablation == "no_image":  # no image parameters, and the crop no longer influences the score
        assert not list(model.geometry.branch.image.parameters())
        changed = random_inputs(config, 2)
        changed.image = random_inputs(config, 2, seed=9).image
        X = random_grasps(2, 3)
        with torch.no_grad():
            torch.testing.assert_close(model.score_grasps(model.encode_object(objects), X),
                                       model.score_grasps(model.encode_object(changed), X))
    if ablation in ("no_object_knowledge", "no_task_knowledge"):
        # the switched-off knowledge no longer influences the score
        other = random_inputs(config, 2, seed=9)
        changed = random_inputs(config, 2)
        field = "object_semantic" if ablation == "no_object_knowledge" else "task_semantic"
        geo = "object_geometric" if ablation == "no_object_knowledge" else "task_geometric"
        setattr(changed, field, getattr(other, field))
        setattr(changed, geo, getattr(other, geo))
        X = random_grasps(2, 3)
        with torch.no_grad():
            a = model.score_grasps(model.encode_object(objects), X)
            b = model.score_grasps(model.encode_object(changed), X)
        torch.testing.assert_close(a, b)


def test_knowledge_influences_the_full_model():
    torch.manual_seed(0)
    config = tiny_config("fast")
    model = foundationgrasp(config).eval()
    objects, changed = random_inputs(config, 2), random_inputs(config, 2)
    changed.task_semantic = random_inputs(config, 2, seed=5).task_semantic
    changed.points, changed.image = objects.points, objects.image
    for name in ("instruction", "object_semantic", "object_geometric", "task_geometric"):
        setattr(changed, name, getattr(objects, name))
    X = random_grasps(2, 3)
    with torch.no_grad():
        assert not torch.allclose(model.score_grasps(model.encode_object(objects), X),
                                  model.score_grasps(model.encode_object(changed), X))


@pytest.mark.parametrize("name", ["fast", "faithful"])
@pytest.mark.parametrize("method", LEARNED)
def test_gradients_flow_for_every_method(name, method):
    torch.manual_seed(0)
    config = tiny_config(name)
    model = build_model(method, config, KNOWN, (torch.randn(2, config.text_dim), torch.randn(2, config.text_dim)))
    model.train()
    objects = random_inputs(config, 4)
    loss = torch.nn.functional.binary_cross_entropy_with_logits(
        model(objects, random_grasps(4, 1)[:, 0]), torch.tensor([1.0, 0.0, 1.0, 0.0]))
    loss.backward()
    grads = [p.grad for p in model.parameters() if p.requires_grad]
    assert all(g is not None and torch.isfinite(g).all() for g in grads)
    assert sum(float(g.abs().sum()) for g in grads) > 0
    # the head and the point encoder both learn
    assert float(model.head[0].weight.grad.abs().sum()) > 0
    first_conv = model.geometry.backbone.sa1.mlps[0].layers[0].weight
    assert float(first_conv.grad.abs().sum()) > 0


def test_gcn_links_novel_nodes():
    torch.manual_seed(0)
    config = tiny_config("fast")
    vectors = (torch.randn(2, config.text_dim), torch.randn(2, config.text_dim))
    model = build_model("gcngrasp_ow", config, KNOWN, vectors).eval()
    objects = random_inputs(config, 3)
    objects.class_ids = torch.tensor([1, 0, 0])  # two novel classes, identical names -> one node
    objects.class_words = torch.stack([vectors[0][0], vectors[0][1] + 0.01, vectors[0][1] + 0.01])
    objects.task_ids = torch.tensor([1, 2, 2])
    objects.task_words = torch.stack([vectors[1][0], vectors[1][1], vectors[1][1]])
    context = model.context(objects)
    assert context.shape == (3, model.context.out_dim)
    torch.testing.assert_close(context[1], context[2])


def test_presets_and_config_round_trip():
    for name in PRESETS:
        config = preset(name, ("fusion_film",))
        assert config_from_dict(config_to_dict(config)) == config
    assert preset("faithful").num_points == 4096 and preset("fast").num_points == 1024
    faithful = foundationgrasp(preset("faithful"))
    assert 2_000_000 < count_parameters(faithful) < 5_000_000
    with pytest.raises(FgDrakeError):
        preset("huge")
    with pytest.raises(FgDrakeError):
        preset("fast", ("no_such_ablation",))
    with pytest.raises(FgDrakeError):
        preset("fast", fusion="sum")


def test_grasp_patch_encodes_the_points_between_the_pads_in_the_grasp_frame():
    """The patch depends on the k points nearest the pads' centre, not on the rest of the cloud, and not on
    where cloud and grasp sit together (it is expressed in G)."""
    torch.manual_seed(0)
    patch = GraspPatch(4, (8, 64)).eval()
    points = torch.tensor([[[0.001, 0.001, -0.001], [0.005, 0, 0], [0, 0.005, 0], [0, 0, 0.005], [0.3, 0.3, 0.3], [0.01, 0.01, 0]]],
                          requires_grad=True)
    X_OG = torch.eye(4).expand(1, 1, 4, 4)
    no_colour = torch.zeros(1, 6, 0)
    patch(points, no_colour, X_OG).sum().backward()
    moved = points.grad.abs().sum(dim=-1)[0]
    assert (moved[:4] > 0).all() and (moved[4:] == 0).all()
    R = torch.linalg.qr(torch.randn(3, 3))[0]
    R = R * torch.sign(torch.linalg.det(R))
    t = torch.tensor([0.4, -0.2, 0.1])
    X_moved = torch.eye(4)
    X_moved[:3, :3], X_moved[:3, 3] = R, t
    with torch.no_grad():
        torch.testing.assert_close(patch(points @ R.T + t, no_colour, X_moved.expand(1, 1, 4, 4)),
                                   patch(points, no_colour, X_OG), rtol=1e-4, atol=1e-5)
    with pytest.raises(FgDrakeError, match="grasp_patch"):
        preset("faithful", grasp_patch=16)


def test_the_grasp_patch_reads_the_colours_of_the_points_between_the_pads_only():
    torch.manual_seed(0)
    patch = GraspPatch(2, (8, 16), colour_channels=3).eval()
    points = torch.tensor([[[0.001, 0.0, 0.0], [0.0, 0.002, 0.0], [0.3, 0.3, 0.3]]])
    colours = torch.tensor([[[0.1, 0.1, 0.1], [0.1, 0.1, 0.1], [0.5, 0.5, 0.5]]], requires_grad=True)
    patch(points, colours, torch.eye(4).expand(1, 1, 4, 4)).sum().backward()
    moved = colours.grad.abs().sum(dim=-1)[0]
    assert (moved[:2] > 0).all() and moved[2] == 0


@pytest.mark.parametrize("name", ["faithful", "fast"])
def test_a_point_colour_model_scores_by_the_points_colours(name):
    """With ``point_colour`` the same cloud scores differently in other colours; without it colours are not
    an input at all (a zero-width tensor)."""
    torch.manual_seed(0)
    model = foundationgrasp(tiny_config(name, point_colour=True)).eval()
    objects = random_inputs(model.config, 2)
    assert objects.colours.shape == (*objects.points.shape[:2], 3)
    X_OG = random_grasps(2, 3)
    with torch.no_grad():
        before = model.score_grasps(model.encode_object(objects), X_OG)
        objects.colours = 1.0 - objects.colours
        after = model.score_grasps(model.encode_object(objects), X_OG)
    assert not torch.allclose(before, after)
    assert random_inputs(tiny_config(name), 2).colours.shape[-1] == 0


def test_a_stability_prior_model_reads_the_sampler_score():
    torch.manual_seed(0)
    config = tiny_config("fast", stability_prior=True)
    model = foundationgrasp(config).eval()
    objects, X_OG = random_inputs(config, 2), random_grasps(2, 4)
    with torch.no_grad():
        encoding = model.encode_object(objects)
        low = model.score_grasps(encoding, X_OG, torch.zeros(2, 4))
        high = model.score_grasps(encoding, X_OG, torch.ones(2, 4))
    assert not torch.allclose(low, high)
    with pytest.raises(FgDrakeError, match="sampler_scores"):
        model.score_grasps(encoding, X_OG)


def test_pointnet_primitives():
    torch.manual_seed(0)
    xyz = torch.rand(2, 50, 3)
    index = farthest_point_indices(xyz, 10)
    assert index.shape == (2, 10) and len(set(index[0].tolist())) == 10
    centres = xyz[:, :4]
    group = ball_query(xyz, centres, 0.3, 8)
    assert group.shape == (2, 4, 8)
    dist = torch.cdist(centres, xyz)
    picked = torch.gather(dist, 2, group)
    assert (picked <= 0.3 + 1e-6).all()
