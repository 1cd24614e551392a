"""FoundationGraspSystem on ray-cast RGB-D views of catalog objects: ports, ranking, rejection, one computation
for all outputs, oracle modes, the hand cut out of the view, bad instructions, and a real (tiny) trained
checkpoint."""

from pathlib import Path

import numpy as np
import pytest
import trimesh
from learning_doubles import FixedKnowledge, HashingEncoder, instruction, tiny_config, write_synthetic_dataset
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.sensors import ImageDepth32F, ImageLabel16I, ImageRgba8U
from synthetic_scenes import render, table, wrist_camera

from fg_drake.errors import FgDrakeError
from fg_drake.grasping.gripper import MAX_OPENING, collision_boxes
from fg_drake.grasping.sampler import AntipodalSampler, SamplerConfig
from fg_drake.knowledge.affordance import AffordanceCheck, AffordanceScorer
from fg_drake.knowledge.base import KnowledgeBase
from fg_drake.objects.catalog import generate
from fg_drake.objects.stable_poses import stable_poses
from fg_drake.scenario import Scenario
from fg_drake.systems.foundationgrasp_system import STAGES, FoundationGraspSystem, SceneTruth
from fg_drake.trials.tog_config import TogConfig

SCENE = (("mug", (0.50, -0.10)), ("bottle", (0.62, 0.10)))
AWAY = RigidTransform([0.0, 0.0, 2.0])  # a gripper pose far out of view
# The hand pointing down 25 cm above the table, between the objects and the camera: in view, like the
# fingers a wrist camera sees.
IN_VIEW = RigidTransform(RotationMatrix.MakeXRotation(np.pi), [0.56, 0.0, 0.25])


def tiny_resources(folder: Path):
    """TogResources around a FoundationGrasp checkpoint trained for a few steps on the synthetic dataset."""
    from fg_drake.learning.baselines import KnownConcepts
    from fg_drake.learning.checkpoint import load_checkpoint
    from fg_drake.learning.evaluate import run_dir
    from fg_drake.learning.scoring import TaskGraspScorer
    from fg_drake.learning.text_features import TextFeatures
    from fg_drake.learning.train import TrainConfig, Trainer
    from fg_drake.trials.tog import TogResources

    features = TextFeatures(HashingEncoder())
    trainer = Trainer("foundationgrasp", "foundationgrasp", "instance", 0, write_synthetic_dataset(folder / "data"),
                      run_dir(folder / "runs", "foundationgrasp", "instance", 0), tiny_config(),
                      TrainConfig(epochs=1, batch_size=8, max_samples_per_epoch=16, max_val_pairs=2), features,
                      FixedKnowledge(), instruction)
    best = trainer.run(progress=False).best
    known = KnownConcepts.from_dict(load_checkpoint(best)["meta"]["known"])
    affordance = AffordanceScorer(KnowledgeBase(), HashingEncoder())
    return TogResources(TaskGraspScorer(best, features, FixedKnowledge()), known, affordance=affordance), best


class HeightScorer:
    """Scores grasps by the height of G in O (higher is better), squashed into [0, 1]; counts its calls."""

    def __init__(self, offset: float = 0.0) -> None:
        self.calls, self.offset = 0, offset

    def score(self, points_O, rgb, X_OG, class_name, task, instruction, sampler_scores=None, colours=None):
        self.calls += 1
        side = TogConfig().crop_pixels
        assert rgb.shape == (side, side, 3) and points_O.shape[1] == 3
        assert colours.shape == points_O.shape and colours.dtype == np.uint8  # each point's pixel colour
        assert abs(points_O.mean(axis=0)).max() < 1e-9  # O is at the segment's centroid
        return 1 / (1 + np.exp(-50 * X_OG[:, 2, 3])) - self.offset


class TableAffordance:
    """An affordance scorer double: the given (class, task) scores, 1 for every other pair."""

    def __init__(self, scores: dict[tuple[str, str], float] | None = None) -> None:
        self.scores = scores or {}

    def score(self, class_name: str, task: str) -> float:
        return self.scores.get((class_name, task), 1.0)


def scene_meshes() -> list[trimesh.Trimesh]:
    meshes = [table()]
    for name, (x, y) in SCENE:
        obj = generate(name, 9)
        mesh = obj.combined_mesh().copy()
        mesh.apply_transform(stable_poses(obj)[0][0])
        mesh.apply_translation([x, y, 0.0])
        meshes.append(mesh)
    return meshes


def hand_meshes(X_WG: RigidTransform, width: float) -> list[trimesh.Trimesh]:
    """The hand's boxes at X_WG, a little inside the geometry the filter cuts out."""
    boxes = []
    for box in collision_boxes(width):
        mesh = trimesh.creation.box(box.size * 0.9)
        mesh.apply_translation(box.center)
        mesh.apply_transform(X_WG.GetAsMatrix4())
        boxes.append(mesh)
    return boxes


CAMERA = wrist_camera(target=(0.56, 0.0, 0.0), height=0.5, pitch_deg=60.0)


@pytest.fixture(scope="module")
def scene():
    """A mug and a bottle on a table, seen from a wrist-camera pose; labels 1 and 2 are the objects."""
    return render(scene_meshes(), CAMERA)


@pytest.fixture(scope="module")
def scene_with_hand():
    """The same view with the open hand in it (labels 3 and up)."""
    return render(scene_meshes() + hand_meshes(IN_VIEW, MAX_OPENING), CAMERA)


def make_system(scene, config: TogConfig, scorer, sampler=None, gripper_pose: RigidTransform = AWAY,
                affordance: AffordanceCheck | None = None, truth: SceneTruth | None = None):
    camera = Scenario().cameras["wrist"]
    truth = truth or SceneTruth({1: "mug_0", 2: "bottle_1"}, {"mug_0": "mug", "bottle_1": "bottle"})
    system = FoundationGraspSystem(camera, Scenario().workspace, sampler or AntipodalSampler(), scorer, config, truth,
                                   affordance=affordance or AffordanceCheck(TableAffordance(), 0.0))
    context = system.CreateDefaultContext()
    color, depth, label = ImageRgba8U(640, 480), ImageDepth32F(640, 480), ImageLabel16I(640, 480)
    color.mutable_data[:] = 128
    color.mutable_data[scene.labels == 1] = (200, 30, 30, 255)
    depth.mutable_data[:] = scene.depth[..., None]
    label.mutable_data[:] = np.where(scene.labels < 0, 0, scene.labels).astype(np.int16)[..., None]
    for port, value in (("color", color), ("depth", depth), ("label", label),
                        ("camera_pose", RigidTransform(scene.X_WC)), ("gripper_pose", gripper_pose)):
        system.GetInputPort(port).FixValue(context, value)
    system.GetInputPort("gripper_width").FixValue(context, [MAX_OPENING])
    return system, context


def evaluate(system, context, text: str):
    system.GetInputPort("instruction").FixValue(context, text)
    return system.GetOutputPort("ranked_grasps").Eval(context)


@pytest.mark.parametrize("segmentation,grounding", [("geometric", "geometry"), ("oracle", "oracle")])
def test_ranks_grasps_on_the_named_object(scene, segmentation, grounding):
    scorer = HeightScorer()
    system, context = make_system(scene, TogConfig(segmentation=segmentation, grounding=grounding), scorer)
    ranked = evaluate(system, context, "Use the mug to pour.")
    assert (ranked.class_name, ranked.task) == ("mug", "pour")
    assert ranked.candidates and not ranked.reject and ranked.reason == ""
    assert np.all(np.diff(ranked.scores) <= 0)  # best first
    assert np.linalg.norm(ranked.target.centroid[:2] - SCENE[0][1]) < 0.05  # the mug, not the bottle
    X_WG = system.GetOutputPort("X_WG").Eval(context)
    np.testing.assert_allclose(X_WG.GetAsMatrix4(), ranked.candidates[0].X_WG)
    assert system.GetOutputPort("reject").Eval(context) is False
    assert set(ranked.timings) == set(STAGES) and all(t >= 0 for t in ranked.timings.values())
    assert not ranked.thin_look  # found at the table clearance
    assert scorer.calls == 1  # three outputs, one computation
    bottle = evaluate(system, context, "Grasp the bottle to pour.")
    assert scorer.calls == 2, bottle.reason  # a new instruction recomputes
    assert np.linalg.norm(bottle.target.centroid[:2] - SCENE[1][1]) < 0.05


def test_a_wire_hanger_lying_flat_is_found_by_the_second_look():
    """A 3.9 mm wire hanger alone on the table: nothing rises 5 mm above it, so only the look at
    ``thin_clearance`` finds it, and the sampler's low fallback pinches it."""
    obj = generate("coat hanger", 9)
    mesh = obj.combined_mesh().copy()
    mesh.apply_transform(stable_poses(obj)[0][0])
    mesh.apply_translation([0.56, 0.0, 0.0])
    view = render([table(), mesh], CAMERA)
    truth = SceneTruth({1: "coat_hanger_0"}, {"coat_hanger_0": "coat hanger"})

    def look(thin_clearance: float):
        system, context = make_system(view, TogConfig(grounding="oracle", thin_clearance=thin_clearance),
                                      HeightScorer(), AntipodalSampler(SamplerConfig(fallback=True)), truth=truth)
        return evaluate(system, context, "Use the coat hanger to hang.")

    blind = look(0.0)
    assert blind.reason == "no object segment above the table" and blind.target is None and not blind.thin_look
    seen = look(TogConfig().thin_clearance)
    assert seen.thin_look and seen.reason == "" and seen.candidates
    assert np.all(view.labels[seen.target.pixels[:, 0], seen.target.pixels[:, 1]] == 1)  # the hanger's points
    assert seen.target.points[:, 2].max() < 0.005  # all of it below the table clearance


def test_the_hand_in_view_is_cut_out_before_segmentation(scene, scene_with_hand):
    def centroids(view, gripper_pose):
        system, context = make_system(view, TogConfig(), HeightScorer(), gripper_pose=gripper_pose)
        return sorted(tuple(s.centroid.round(2)) for s in evaluate(system, context, "Use the mug to pour.").segments)

    assert (scene_with_hand.labels >= 3).sum() > 5000  # the fingers fill part of the image
    without_hand = centroids(scene, AWAY)
    assert centroids(scene_with_hand, IN_VIEW) == without_hand  # told where the hand is: as if it were not there
    untold = centroids(scene_with_hand, AWAY)  # the same image, the hand's pose not given
    assert len(untold) > len(without_hand) and max(c[2] for c in untold) > 0.2  # the fingers became segments


def test_every_score_below_threshold_rejects(scene):
    system, context = make_system(scene, TogConfig(rejection="score", reject_threshold=0.5), HeightScorer(offset=0.9))
    ranked = evaluate(system, context, "Use the mug to pound.")
    assert ranked.reject and ranked.reason.startswith("rejected: every score is below 0.5")
    assert system.GetOutputPort("reject").Eval(context) is True


def test_the_knowledge_rule_rejects_the_pairs_whose_affordance_is_below_its_threshold(scene):
    """High task scores do not save "use the mug to pound" when the knowledge says a mug is not for pounding; the
    candidates are still ranked (the referee labels them), and the score rule would have kept the pair."""
    check = AffordanceCheck(TableAffordance({("mug", "pound"): -1.5}), threshold=-0.4)
    system, context = make_system(scene, TogConfig(), HeightScorer(), affordance=check)
    ranked = evaluate(system, context, "Use the mug to pound.")
    assert ranked.reject and ranked.candidates and ranked.affordance == -1.5
    assert ranked.reason == "rejected: the knowledge does not use a mug to pound (affordance -1.50 below -0.40)"
    assert system.GetOutputPort("reject").Eval(context) is True
    kept = evaluate(system, context, "Use the mug to pour.")
    assert not kept.reject and kept.affordance == 1.0 and kept.reason == ""
    by_score = evaluate(*make_system(scene, TogConfig(rejection="score", reject_threshold=0.4), HeightScorer(),
                                     affordance=check), "Use the mug to pound.")
    assert not by_score.reject and by_score.affordance == -1.5  # recorded for the sweep, not acted on
    generic = AffordanceCheck(TableAffordance({("mug", "handover"): -1.5}), threshold=-0.4, generic=frozenset({"handover"}))
    handover = evaluate(*make_system(scene, TogConfig(), HeightScorer(), affordance=generic),
                        "Use the mug to hand over.")
    assert handover.task == "handover" and handover.candidates and not handover.reject
    assert handover.generic_task and not handover.known_pair
    known = AffordanceCheck(TableAffordance({("mug", "pound"): -1.5}), threshold=-0.4,
                            known=frozenset({("mug", "pound")}))
    trained_on = evaluate(*make_system(scene, TogConfig(), HeightScorer(), affordance=known), "Use the mug to pound.")
    assert trained_on.known_pair and not trained_on.generic_task and not trained_on.reject


def test_the_knowledge_rule_needs_an_affordance_check(scene):
    camera = Scenario().cameras["wrist"]
    with pytest.raises(FgDrakeError, match="'knowledge' needs an affordance check"):
        FoundationGraspSystem(camera, Scenario().workspace, AntipodalSampler(), HeightScorer(), TogConfig())
    FoundationGraspSystem(camera, Scenario().workspace, AntipodalSampler(), None, TogConfig(method="tag"))  # TAG


def test_task_x_stability_ranks_by_the_product_and_rejects_on_the_task_score(scene):
    task_only = evaluate(*make_system(scene, TogConfig(ranking="task"), HeightScorer()), "Use the mug to pour.")
    system, context = make_system(scene, TogConfig(ranking="task_x_stability"), HeightScorer())
    ranked = evaluate(system, context, "Use the mug to pour.")
    stability = np.array([c.score for c in ranked.candidates])
    np.testing.assert_allclose(ranked.scores, ranked.task_scores * stability)
    assert np.all(np.diff(ranked.scores) <= 0)
    assert sorted(ranked.task_scores) == sorted(task_only.task_scores)  # the same grasps, scored the same
    assert not np.allclose(ranked.task_scores, task_only.task_scores)  # in another order
    between = (ranked.scores[0] + ranked.task_scores.max()) / 2  # above every product, below the best task score
    config = TogConfig(ranking="task_x_stability", rejection="score", reject_threshold=float(between))
    assert not evaluate(*make_system(scene, config, HeightScorer()), "Use the mug to pour.").reject


def test_tag_ranks_by_the_sampler_score_and_never_rejects(scene):
    system, context = make_system(scene, TogConfig(method="tag", rejection="score", reject_threshold=0.99), None)
    ranked = evaluate(system, context, "Use the bottle to open.")
    assert not ranked.reject and np.allclose(ranked.scores, [c.score for c in ranked.candidates])


@pytest.mark.parametrize("text,reason", [
    ("Hello there, robot.", "instruction not understood"),
    ("Use the toaster to pour.", "'toaster' has no catalog geometry"),
    ("Use the frying pan to pour.", "no segment looks like a frying pan"),
])
def test_bad_instructions_give_reasons(scene, text, reason):
    system, context = make_system(scene, TogConfig(max_grounding_distance=0.8), HeightScorer())
    ranked = evaluate(system, context, text)
    assert not ranked.candidates and reason in ranked.reason


def test_a_camera_that_sees_nothing(scene):
    system, context = make_system(scene, TogConfig(), HeightScorer())
    system.GetInputPort("depth").FixValue(context, ImageDepth32F(640, 480))  # all zeros: no returns
    assert evaluate(system, context, "Use the mug to pour.").reason.startswith("the camera sees almost nothing")


def test_a_trained_checkpoint_scores_in_unit_range(scene, tmp_path):
    resources, _ = tiny_resources(tmp_path)
    system, context = make_system(scene, TogConfig(rejection="score", reject_threshold=0.01), resources.scorer)
    ranked = evaluate(system, context, "Use the mug to pour.")
    assert ranked.candidates and np.all((ranked.scores >= 0) & (ranked.scores <= 1))
