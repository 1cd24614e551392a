"""One task-oriented grasping (TOG) trial in physics: hear an instruction, find the object, grasp it for the task.

The seed (random_seed, trial index) draws the target (class, instance), the task, the instruction template,
the distractors and the placement; the trial then settles the scene, runs the FoundationGraspSystem on the
wrist view and records four stages:

- grounding: the segment the system chose is an object of the named class (the label image says so);
- perception: the top-ranked grasp is task-compatible by ground truth (fg_drake.grasping.ground_truth); for an
  object-task pair the class is not used for, a rejection is the correct answer ("rejected");
- planning: a plan reaches one of the candidates the evaluator finds compatible (score >= the reject
  threshold), tried best first, at most ``planning.max_grasp_attempts``;
- action: the object is lifted, held for ``trials.hold_seconds``, and the pads are still on the parts the
  task lets the hand hold.

Failed trials leave a PNG of the wrist view with the chosen grasp in ``<run>/snapshots``.
"""

from __future__ import annotations

import dataclasses as dc
import time
from functools import lru_cache
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from fg_drake.errors import FgDrakeError, ScenarioError
from fg_drake.grasping.ground_truth import label_grasp, labeler_for
from fg_drake.knowledge.templates import TEMPLATES, instruction
from fg_drake.learning.baselines import KnownConcepts
from fg_drake.objects.annotations import compatible_tasks, task_rule
from fg_drake.objects.catalog import instances_per_class, list_classes
from fg_drake.perception.grounding import ClipFeatures, segment_owner
from fg_drake.planning.motion import plan_transfer
from fg_drake.planning.observe import solve_observe_pose
from fg_drake.scenario import ObjectConfig, PlacementConfig
from fg_drake.station.cameras import image_array
from fg_drake.station.scene_objects import SceneObject, scene_object
from fg_drake.systems.foundationgrasp_system import (
    FoundationGraspSystem,
    GraspScorer,
    RankedGrasps,
    SceneTruth,
)
from fg_drake.trials.pick import Sim, TrialSetup, build_sim, execute, finish_record, move_arm, plan_grasp
from fg_drake.trials.records import REJECTED, TrialRecord
from fg_drake.trials.tog_config import TogConfig, checkpoint_path
from fg_drake.vocabulary import TASKS, slug

SNAPSHOT_DIR = "snapshots"  # beside the run's cache folder
# Clutter: how far bounding circles may overlap (fraction of the sum of radii); overlapping objects are
# dropped onto the ones below, so they touch, lean and occlude as they settle.
OVERLAP = {"light": 0.0, "medium": 0.15, "heavy": 0.45}
PLACEMENT_GAP = 0.01  # m between footprints in light clutter
PLACEMENT_TRIES = 200
DROP_GAP = 0.005  # m above the top of the objects an overlapping one is dropped from


@dc.dataclass
class TogResources:
    """Per-process state of a TOG run: the scorer (None for TAG), what its checkpoint was trained on, CLIP."""

    scorer: GraspScorer | None
    known: KnownConcepts | None
    clip: ClipFeatures | None = None


@dc.dataclass(frozen=True)
class TrialDraw:
    """What one trial asks for."""

    class_name: str
    instance: int
    task: str
    instruction: str
    compatible: bool
    distractors: tuple[tuple[str, int], ...]


def tog_config(setup: TrialSetup) -> TogConfig:
    config = getattr(setup.scenario, "tog", None)
    if config is None:
        raise ScenarioError(f"{setup.scenario.source_path}: a TOG trial needs the scenario's tog section")
    return config


@lru_cache(maxsize=4)
def _checkpoint_meta(path: Path) -> dict:
    from fg_drake.learning.checkpoint import load_checkpoint

    return load_checkpoint(path)["meta"]


@lru_cache(maxsize=4)
def _resources(method: str, checkpoint: Path | None, text_cache: Path, clip_path: str, clip_model: str
               ) -> TogResources:
    from fg_drake.knowledge.base import KnowledgeBase
    from fg_drake.knowledge.encoders import ClipEncoder, EncodingCache, MiniLMEncoder
    from fg_drake.learning.scoring import TaskGraspScorer
    from fg_drake.learning.text_features import TextFeatures

    known = KnownConcepts.from_dict(_checkpoint_meta(checkpoint)["known"]) if checkpoint else None
    scorer = None
    if method != "tag":
        trained = _checkpoint_meta(checkpoint).get("method")
        if trained != method:
            raise FgDrakeError(f"tog.checkpoint: {checkpoint} is a {trained} checkpoint, tog.method is {method}")
        scorer = TaskGraspScorer(checkpoint, TextFeatures(MiniLMEncoder(), EncodingCache(text_cache)), KnowledgeBase())
    clip = ClipFeatures(ClipEncoder(clip_path, model_name=clip_model or None)) if clip_path else None
    return TogResources(scorer, known, clip)


def tog_resources(setup: TrialSetup) -> TogResources:
    """The run's scorer, training vocabulary and CLIP model, loaded once per process."""
    config = tog_config(setup)
    needs_checkpoint = config.method != "tag" or config.classes_from != "list" or config.tasks_from != "list"
    checkpoint = checkpoint_path(config) if needs_checkpoint else None
    text_cache = Path(config.text_cache).expanduser() if config.text_cache else setup.cache_dir / "text_cache"
    clip = config.clip_path if config.grounding == "clip" else ""
    return _resources(config.method, checkpoint, text_cache, clip, config.clip_model)


def class_pool(config: TogConfig, known: KnownConcepts | None) -> list[str]:
    """Target classes: the listed ones, or the catalog classes training did (seen) or did not (held_out) see."""
    if config.classes_from == "list":
        return list(config.classes)
    seen = set(known.classes)
    return [c for c in list_classes() if (c in seen) == (config.classes_from == "seen")]


def task_pool(config: TogConfig, known: KnownConcepts | None) -> list[str]:
    """Tasks: the listed ones, or the TaskGrasp tasks training did (seen) or did not (held_out) see."""
    if config.tasks_from == "list":
        return list(config.tasks)
    seen = set(known.tasks)
    return [t for t in TASKS if (t in seen) == (config.tasks_from == "seen")]


def draw_trial(config: TogConfig, known: KnownConcepts | None, rng: np.random.Generator) -> TrialDraw:
    """Class, instance, task, instruction template and distractors for one trial."""
    tasks = task_pool(config, known)
    reject = bool(rng.random() < config.reject_fraction)
    options = {}
    for name in class_pool(config, known):
        usable = set(compatible_tasks(name))
        chosen = [t for t in tasks if (t not in usable) == reject]
        if chosen:
            options[name] = chosen
    if not options:
        kind = "incompatible" if reject else "compatible"
        raise FgDrakeError(f"tog ({config.setting}): no class in the pool has a {kind} task in the task pool "
                           f"(classes_from {config.classes_from}, tasks_from {config.tasks_from})")
    names = sorted(options)
    class_name = names[int(rng.integers(len(names)))]
    task = options[class_name][int(rng.integers(len(options[class_name])))]
    instance = int(rng.integers(config.instance_ids[0], config.instance_ids[1] + 1))
    text = instruction(class_name, task, int(rng.integers(len(TEMPLATES))))
    pool = config.distractor_classes or [c for c in list_classes() if c not in options]
    pool = [c for c in pool if c != class_name]
    count = min(int(rng.integers(config.distractors[0], config.distractors[1] + 1)), len(pool))
    chosen = rng.choice(len(pool), size=count, replace=False) if count else []
    distractors = tuple((pool[int(i)], int(rng.integers(instances_per_class()))) for i in chosen)
    return TrialDraw(class_name, instance, task, text, not reject, distractors)


def _object_configs(draw: TrialDraw, config: TogConfig) -> list[ObjectConfig]:
    placement = PlacementConfig(x=list(config.area_x), y=list(config.area_y))
    entries = [(draw.class_name, draw.instance), *draw.distractors]
    return [ObjectConfig(name=f"{slug(c)}_{k}", source="catalog", class_name=c, instance=i, placement=placement)
            for k, (c, i) in enumerate(entries)]


def clutter_poses(objects: list[SceneObject], configs: list[ObjectConfig], level: str, rng: np.random.Generator,
                  table_z: float) -> list[RigidTransform | None]:
    """Initial poses X_WO, the target (first) first. light: footprints apart by PLACEMENT_GAP; medium / heavy:
    footprints may overlap by OVERLAP of their radii, and an object over others is dropped from just above them.
    An object with no room left after PLACEMENT_TRIES draws gets None (the trial leaves it out)."""
    poses, placed = [], []  # placed: (xy, radius, top z)
    for scene_obj, config in zip(objects, configs):
        weights = np.asarray(scene_obj.resting_weights, dtype=float)
        X_TO = RigidTransform(scene_obj.resting_poses[rng.choice(len(weights), p=weights / weights.sum())])
        height = float(np.max(scene_obj.annotated.combined_mesh().vertices @ X_TO.rotation().matrix()[2]
                              + X_TO.translation()[2]))
        for _ in range(PLACEMENT_TRIES):
            xy = np.array([rng.uniform(*config.placement.x), rng.uniform(*config.placement.y)])
            if all(np.linalg.norm(xy - p) > (1 - OVERLAP[level]) * (scene_obj.radius + r) + PLACEMENT_GAP * (
                    level == "light") for p, r, _ in placed):
                break
        else:
            poses.append(None)
            continue
        under = [top for p, r, top in placed if np.linalg.norm(xy - p) < scene_obj.radius + r]
        base = max(under, default=table_z) + (DROP_GAP if under else 0.002)
        X_WT = RigidTransform(RotationMatrix(RollPitchYaw(0, 0, rng.uniform(-np.pi, np.pi))), [xy[0], xy[1], base])
        poses.append(X_WT @ X_TO)
        placed.append((xy, scene_obj.radius, base + height))
    return poses


def _perceive(sim: Sim, system: FoundationGraspSystem, context, text: str) -> RankedGrasps:
    """Feed the station's current wrist images into the system and evaluate it (once: the cache holds it)."""
    context.SetTime(sim.context.get_time())
    for port in ("color", "depth", "label", "pose"):
        target = "camera_pose" if port == "pose" else port
        system.GetInputPort(target).FixValue(context, sim.output(f"wrist.{port}"))
    system.GetInputPort("instruction").FixValue(context, text)
    return system.GetOutputPort("ranked_grasps").Eval(context)


def _look_again(sim: Sim, setup: TrialSetup, system, context, text: str, config: TogConfig) -> RankedGrasps | None:
    """Move to the second viewpoint, perceive, come back; None when the arm cannot get there."""
    scenario = dc.replace(setup.scenario, robot=dc.replace(setup.scenario.robot, observe_eye=list(config.second_eye)))
    try:
        q_second = solve_observe_pose(setup.planning, scenario, scenario.cameras["wrist"])
    except FgDrakeError:
        return None
    there = plan_transfer(setup.planning, setup.q_observe, q_second, setup.scenario.planning.min_distance)
    if there is None:
        return None
    move_arm(sim, setup, there, 1.0)
    result = _perceive(sim, system, context, text)
    move_arm(sim, setup, there[::-1], 1.0)
    return result


def _still_on_parts(sim: Sim, setup: TrialSetup, obj: SceneObject, width: float, task: str) -> tuple[bool, str]:
    """After the hold: the pads, re-closed on the object where the hand now is, touch only parts to hold."""
    plant = sim.station.plant
    q = plant.GetPositions(plant.GetMyContextFromRoot(sim.context), sim.station.arm)
    X_OG = (sim.body_pose(obj.name).inverse() @ setup.planning.X_WG(q)).GetAsMatrix4()
    touched = labeler_for(obj.annotated).contact(X_OG, width).touched_parts
    rule = task_rule(obj.class_name, task)
    if not touched:
        return False, "the pads no longer rest on the object where the hand is"
    wrong = (touched & set(rule.free)) | (touched - set(rule.grasp))
    if wrong:
        return False, f"the hand ended on {', '.join(sorted(wrong))}, not a part to hold for {task}"
    return True, ""


@dc.dataclass
class _View:
    """What the wrist camera showed when the system perceived (for the failure snapshot)."""

    rgb: np.ndarray
    X_WB: RigidTransform
    ranked: RankedGrasps


def _view(sim: Sim, ranked: RankedGrasps) -> _View:
    return _View(image_array(sim.output("wrist.color")), sim.output("wrist.pose"), ranked)


def run_tog_trial(setup: TrialSetup, index: int, meshcat: Meshcat | None = None,
                  resources: TogResources | None = None) -> TrialRecord:
    """Run TOG trial ``index`` of the scenario (its ``tog`` section says what to draw and how to perceive)."""
    scenario, config = setup.scenario, tog_config(setup)
    resources = resources or tog_resources(setup)
    wall_start = time.perf_counter()
    rng = np.random.default_rng([scenario.random_seed, index])
    record = TrialRecord(scenario=Path(scenario.source_path).name, seed=scenario.random_seed, trial=index,
                         setting=f"{config.setting}/{config.method}")
    draw = draw_trial(config, resources.known, rng)
    record.object_class, record.task, record.instruction = draw.class_name, draw.task, draw.instruction
    record.details.update(compatible=draw.compatible, distractors=[c for c, _ in draw.distractors])
    configs = _object_configs(draw, config)
    objects = [scene_object(c, scenario, rng, setup.cache_dir) for c in configs]
    record.object_instance = objects[0].annotated.instance_id
    poses = clutter_poses(objects, configs, config.clutter, rng, scenario.workspace.table_z)
    record.details["left_out"] = [o.class_name for o, X in zip(objects, poses) if X is None]
    objects, poses = [o for o, X in zip(objects, poses) if X is not None], [X for X in poses if X is not None]
    sim = build_sim(setup, objects, poses, meshcat)
    sim.advance(scenario.trials.settle_seconds)

    by_name = {o.name: o for o in objects}
    truth = SceneTruth({label: name for name, labels in sim.station.object_labels.items() for label in labels},
                       {o.name: o.class_name for o in objects})
    system = FoundationGraspSystem(scenario.cameras["wrist"], scenario.workspace, setup.sampler, resources.scorer,
                                   config, truth, resources.clip, seed=int(rng.integers(1 << 31)))
    context = system.CreateDefaultContext()
    ranked = _perceive(sim, system, context, draw.instruction)
    views, view = 1, _view(sim, ranked)
    if config.second_view and not ranked.reject and not ranked.candidates:
        again = _look_again(sim, setup, system, context, draw.instruction, config)
        if again is not None:
            ranked, views, view = again, 2, _View(view.rgb, view.X_WB, again)
    record.details.update(views=views, timings=dict(ranked.timings), candidates=len(ranked.candidates))
    seconds = sum(ranked.timings.values())

    target = ranked.target
    owner = segment_owner(target, sim.output("wrist.label").data, truth.label_to_object) if target else None
    grounded = owner is not None and by_name[owner].class_name == draw.class_name
    reason = ranked.reason if target is None else f"chose {owner or 'no object'} for a {draw.class_name}"
    if not record.record("grounding", grounded, "" if grounded else reason, ranked.timings.get("grounding", 0.0)):
        return _done(record, sim, wall_start, setup, view)
    obj = by_name[owner]

    if not draw.compatible:
        why = REJECTED if ranked.reject else (
            f"did not reject: a {draw.class_name} is not used to {draw.task}"
            + (f" (best score {ranked.scores[0]:.2f})" if len(ranked.scores) else f" ({ranked.reason})"))
        record.record("perception", ranked.reject, why, seconds)
        return _done(record, sim, wall_start, setup, view)
    if ranked.reject or not ranked.candidates:
        record.record("perception", False, ranked.reason, seconds)
        return _done(record, sim, wall_start, setup, view)
    best = ranked.candidates[0]
    X_OG = (sim.body_pose(owner).inverse() @ RigidTransform(best.X_WG)).GetAsMatrix4()
    label = label_grasp(obj.annotated, X_OG, best.width, draw.task)
    record.details.update(top_score=round(float(ranked.scores[0]), 4), top_parts=sorted(label.touched_parts))
    if not record.record("perception", label.positive, "" if label.positive else label.reason, seconds):
        return _done(record, sim, wall_start, setup, view)

    t0 = time.perf_counter()
    threshold = config.reject_threshold if resources.scorer is not None else -np.inf
    options = [c for c, s in zip(ranked.candidates, ranked.scores) if s >= threshold]
    plan, reasons = None, []
    for candidate in options[: scenario.planning.max_grasp_attempts]:
        plan, why = plan_grasp(setup, candidate)
        if plan is not None:
            break
        reasons.append(why)
    record.details["planning_attempts"] = len(reasons) + int(plan is not None)
    if not record.record("planning", plan is not None, "; ".join(dict.fromkeys(reasons)), time.perf_counter() - t0):
        return _done(record, sim, wall_start, setup, view)
    rank = next(i for i, c in enumerate(ranked.candidates) if c is plan.candidate)
    record.chosen_grasp = {"X_WG": np.round(plan.candidate.X_WG, 5).tolist(), "width": round(plan.candidate.width, 5),
                           "score": round(float(ranked.scores[rank]), 4), "rank": rank}

    t0 = time.perf_counter()
    ok, why, details = execute(sim, setup, plan, owner)
    record.details.update({k: round(float(v), 5) for k, v in details.items()})
    if ok:
        ok, why = _still_on_parts(sim, setup, obj, plan.candidate.width, draw.task)
    record.record("action", ok, why, time.perf_counter() - t0)
    return _done(record, sim, wall_start, setup, view)


def _done(record: TrialRecord, sim: Sim, wall_start: float, setup: TrialSetup, view: _View) -> TrialRecord:
    """Finish the record; a failed trial leaves the wrist view with its top grasp for the report."""
    if record.failed_stage is not None:
        from fg_drake.trials.report import save_wrist_snapshot

        path = setup.cache_dir.parent / SNAPSHOT_DIR / f"trial_{record.trial:04d}.png"
        title = f"{record.instruction}  [{record.failed_stage}: {record.stages[record.failed_stage].reason}]"
        record.details["snapshot"] = str(save_wrist_snapshot(path, view.rgb, view.ranked, view.X_WB,
                                                             setup.scenario.cameras["wrist"], title))
    return finish_record(record, sim, wall_start)
