"""One task-oriented grasping (TOG) trial in physics: hear an instruction, find the object, grasp it for the task.

The seed (random_seed, trial index) draws the target (class, instance), the task, the instruction template,
the distractors and the placement; the trial then runs one simulation in which the FoundationGraspSystem feeds a
Planner state machine (fg_drake.systems.planner) that commands the station, while a referee (a Simulator
monitor) scores four stages against ground truth as the Planner reaches them and stops at the first failure:

- grounding: the segment the system chose is an object of the named class (the label image says so);
- perception: the top-ranked grasp is task-compatible by ground truth (fg_drake.grasping.ground_truth: its pads
  touch only the parts the task lets the hand hold); for an object-task pair the class is not used for, a
  rejection is the correct answer ("rejected"). Whether the grasp holds is the action stage's to say, in
  physics, as in the paper's real-robot stages; the geometric close's verdict is recorded (``top_stable``);
- planning: a plan reaches one of the candidates, tried best first (by ``tog.ranking``), at most
  ``planning.max_grasp_attempts``; with ``tog.rejection: score`` only those the evaluator finds compatible (task
  score >= the reject threshold: the scenario's, or the checkpoint's calibrated one);
- action: the object is lifted, held for ``trials.hold_seconds``, and the pads are still on the parts the
  task lets the hand hold.

With ``tog.end_after: perception`` a trial ends once perception passes (no planning, no physics after it) and
counts as a success there: a ranking is compared on about four times the draws per hour.

For a pair the class is used for, the referee also records whether any task-compatible grasp exists for the
target as it lies (``feasible``, fg_drake.grasping.feasibility): the tally's bound on what any method could do.
Failed trials leave a PNG of the wrist view with the chosen grasp in ``<run>/snapshots``.
"""

from __future__ import annotations

import dataclasses as dc
import time
from functools import lru_cache
from pathlib import Path

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import SimulatorStatus
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.primitives import ConstantValueSource

from fg_drake.errors import FgDrakeError, ScenarioError
from fg_drake.grasping.feasibility import find_compatible_grasp
from fg_drake.grasping.ground_truth import GraspLabel, TablePlane, label_grasp, labeler_for
from fg_drake.knowledge.affordance import AffordanceCheck, AffordanceScorer, calibrated_check
from fg_drake.knowledge.templates import TEMPLATES, instruction
from fg_drake.learning.baselines import KnownConcepts
from fg_drake.objects.annotations import compatible_tasks, task_rule
from fg_drake.objects.catalog import instances_per_class, list_classes
from fg_drake.paths import user_cache_dir
from fg_drake.perception.grounding import ClipFeatures, class_prototypes, other_prototypes, segment_owner
from fg_drake.scenario import ObjectConfig, PlacementConfig
from fg_drake.station.build import Station
from fg_drake.station.cameras import image_array
from fg_drake.station.scene_objects import SceneObject, scene_object
from fg_drake.systems.foundationgrasp_system import (
    FoundationGraspSystem,
    GraspScorer,
    RankedGrasps,
    SceneTruth,
)
from fg_drake.systems.planner import TERMINAL, Mode, Planner, PlannerState
from fg_drake.trials.pick import (
    CommandMaker,
    Sim,
    TrialSetup,
    approach_disturbance,
    build_sim,
    finish_record,
    hold_outcome,
)
from fg_drake.trials.records import ENDED_AFTER, REJECTED, TrialRecord, divergence_recorded
from fg_drake.trials.tog_config import HELD_OUT_PARTS, TogConfig, run_checkpoint
from fg_drake.vocabulary import TASKS, slug

SNAPSHOT_DIR = "snapshots"  # beside the run's cache folder
# Clutter: how far bounding circles may overlap (fraction of the sum of radii); overlapping objects are
# dropped onto the ones below, so they touch, lean and occlude as they settle.
OVERLAP = {"light": 0.0, "medium": 0.15, "heavy": 0.45}
PLACEMENT_GAP = 0.01  # m between footprints in light clutter
PLACEMENT_TRIES = 200
DROP_GAP = 0.005  # m above the top of the objects an overlapping one is dropped from
MAX_TRIAL_SECONDS = 120.0  # s of simulated time after the settle a trial may take before it counts as stuck


@dc.dataclass(frozen=True)
class HeldOut:
    """What a checkpoint held out of training, by part: the units that chose its epoch and reject threshold
    (``validation``) and those it was tested on (``test``): class names in the class setting, task names in the
    task setting. Checkpoints trained before it was recorded have none."""

    setting: str
    validation: tuple[str, ...]
    test: tuple[str, ...]

    @staticmethod
    def from_meta(meta: dict) -> HeldOut | None:
        held_out = meta.get("held_out")
        if held_out is None:
            return None
        return HeldOut(meta["setting"], tuple(held_out["val"]), tuple(held_out["test"]))

    def part(self, source: str, setting: str, key: str) -> tuple[str, ...]:
        """The units of part ``source`` ("test" or "validation"), which must be of ``setting``'s kind."""
        if self.setting != setting:
            raise FgDrakeError(f"tog.{key}_from: '{source}' needs a checkpoint trained for the held-out {setting} "
                               f"setting; this one was trained for the held-out {self.setting} setting")
        return self.test if source == "test" else self.validation


@dc.dataclass
class TogResources:
    """Per-process state of a TOG run: the scorer (None for TAG), what its checkpoint was trained on and held
    out, CLIP, and the affordance scorer of the knowledge rejection (with the scorer)."""

    scorer: GraspScorer | None
    known: KnownConcepts | None
    clip: ClipFeatures | None = None
    checkpoint: Path | None = None
    held_out: HeldOut | None = None
    affordance: AffordanceScorer | None = None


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
    from fg_drake.learning.image_features import ImageFeatures
    from fg_drake.learning.scoring import TaskGraspScorer
    from fg_drake.learning.text_features import TextFeatures

    known = KnownConcepts.from_dict(_checkpoint_meta(checkpoint)["known"]) if checkpoint else None
    held_out = HeldOut.from_meta(_checkpoint_meta(checkpoint)) if checkpoint else None
    clip_encoder = ClipEncoder(clip_path, model_name=clip_model or None) if clip_path else None
    scorer = affordance = None
    if method != "tag":
        trained = _checkpoint_meta(checkpoint).get("method")
        if trained != method:
            raise FgDrakeError(f"tog.checkpoint: {checkpoint} is a {trained} checkpoint, tog.method is {method}")
        encoder, cache, knowledge = MiniLMEncoder(), EncodingCache(text_cache), KnowledgeBase()
        images = ImageFeatures(clip_encoder, cache) if clip_encoder is not None else None
        scorer = TaskGraspScorer(checkpoint, TextFeatures(encoder, cache), knowledge, images=images)
        affordance = AffordanceScorer(knowledge, encoder, cache)
    clip = ClipFeatures(clip_encoder) if clip_encoder is not None else None
    return TogResources(scorer, known, clip, checkpoint, held_out, affordance)


def reject_threshold(config: TogConfig, resources: TogResources) -> float:
    """The scenario's threshold, or (when it is 0) the one calibrated for the checkpoint; -inf for TAG."""
    if resources.scorer is None:
        return -np.inf
    if config.reject_threshold > 0.0 or resources.checkpoint is None:
        return config.reject_threshold
    from fg_drake.learning.calibration import calibrated_threshold

    return calibrated_threshold(resources.checkpoint)


def affordance_check(config: TogConfig, resources: TogResources) -> AffordanceCheck | None:
    """The knowledge rejection's check, its threshold set on the checkpoint's compatible training pairs; None
    for the score rule and for TAG."""
    if resources.scorer is None or config.rejection != "knowledge":
        return None
    if resources.known is None:
        raise FgDrakeError(f"tog.rejection: 'knowledge' needs the checkpoint's record of its training pairs, "
                           f"which {resources.checkpoint} lacks (use rejection: score)")
    return _calibrated_check(resources.affordance, resources.known.pairs, config.knowledge_keep)


@lru_cache(maxsize=4)
def _calibrated_check(scorer: AffordanceScorer, pairs: tuple[tuple[str, str], ...], keep: float) -> AffordanceCheck:
    return calibrated_check(scorer, pairs, keep)


def tog_resources(setup: TrialSetup) -> TogResources:
    """The run's scorer, training vocabulary and CLIP model, loaded once per process; with geometric grounding,
    the shape prototypes of every class the run may name are built now, so that a trial's perception time is
    perception (as the knowledge is cached, so is what the robot knows about its classes' shapes)."""
    config = tog_config(setup)
    checkpoint = run_checkpoint(config)
    text_cache = Path(config.text_cache).expanduser() if config.text_cache else user_cache_dir() / "text"
    resources = _resources(config.method, checkpoint, text_cache, config.clip_path, config.clip_model)
    if config.rejection == "score":
        reject_threshold(config, resources)  # a missing or stale calibration fails the run before any trial
    else:
        affordance_check(config, resources)  # the threshold is set once, before the first trial's timings
    classes = class_pool(config, resources.known, resources.held_out)  # so does a pool the checkpoint cannot give
    task_pool(config, resources.known, resources.held_out)
    if config.grounding == "geometry":
        catalog = set(list_classes())
        for name in classes:
            if name in catalog:  # a class without catalog geometry is a recorded grounding failure
                class_prototypes(name)
                if config.geometry_score == "contrast":
                    other_prototypes(name)
    return resources


def _pool(source: str, listed: list[str], universe: list[str], trained: tuple[str, ...] | None,
          held_out: HeldOut | None, setting: str, key: str) -> list[str]:
    """The ``listed`` names, or those of ``universe`` training did (seen) or did not (held_out) see, or the test
    or validation part of what a checkpoint of ``setting`` held out; in ``universe`` order."""
    if source == "list":
        return list(listed)
    if source in HELD_OUT_PARTS:
        if held_out is None:
            raise FgDrakeError(f"tog.{key}_from: '{source}' needs the checkpoint's record of what it held out, and "
                               "this checkpoint has none (trained before it was recorded): use held_out, or retrain")
        part = set(held_out.part(source, setting, key))
        return [name for name in universe if name in part]
    seen = set(trained)
    return [name for name in universe if (name in seen) == (source == "seen")]


def class_pool(config: TogConfig, known: KnownConcepts | None, held_out: HeldOut | None = None) -> list[str]:
    """Target classes: the listed ones, the catalog classes training did (seen) or did not (held_out) see, or
    the test or validation part of what a class-setting checkpoint held out."""
    return _pool(config.classes_from, config.classes, list_classes(), known.classes if known else None, held_out,
                 "class", "classes")


def task_pool(config: TogConfig, known: KnownConcepts | None, held_out: HeldOut | None = None) -> list[str]:
    """Tasks: the listed ones, the TaskGrasp tasks training did (seen) or did not (held_out) see, or the test or
    validation part of what a task-setting checkpoint held out."""
    return _pool(config.tasks_from, config.tasks, list(TASKS), known.tasks if known else None, held_out, "task",
                 "tasks")


def draw_trial(config: TogConfig, known: KnownConcepts | None, rng: np.random.Generator,
               held_out: HeldOut | None = None) -> TrialDraw:
    """Class, instance, task, instruction template and distractors for one trial."""
    tasks = task_pool(config, known, held_out)
    reject = bool(rng.random() < config.reject_fraction)
    options = {}
    for name in class_pool(config, known, held_out):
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
    """What the wrist camera showed when the system first perceived (for the failure snapshot)."""

    rgb: np.ndarray
    X_WB: RigidTransform
    ranked: RankedGrasps


class _Referee:
    """The trial's judge, a Simulator monitor: it watches the Planner's state and scores each stage against
    ground truth as the Planner reaches it (label image, body poses, annotations: what the Planner never sees),
    and ends the simulation at the first failed stage or when the Planner is done."""

    def __init__(self, sim: Sim, setup: TrialSetup, planner: Planner, draw: TrialDraw, objects: list[SceneObject],
                 truth: SceneTruth, record: TrialRecord) -> None:
        self._sim, self._setup, self._planner, self._draw = sim, setup, planner, draw
        self._objects, self._truth, self._record = objects, truth, record
        self._by_name = {o.name: o for o in objects}
        self._last: PlannerState | None = None
        self._labels: list[np.ndarray] = []  # the label image of each view, rendered when the view was taken
        self.view: _View | None = None
        self._owner: str | None = None
        self._X_WO_start: RigidTransform | None = None
        self._approach_checked = False

    def __call__(self, context) -> EventStatus:
        s = self._planner.state(context)
        if s is self._last:
            return EventStatus.Succeeded()
        self._last = s
        if self.judge(s):
            return EventStatus.Succeeded()
        return EventStatus.ReachedTermination(self._planner, "the trial is decided")

    def judge(self, s: PlannerState) -> bool:
        """Score what the Planner has newly done; False when the trial is decided."""
        sim, record = self._sim, self._record
        for view in s.views[len(self._labels):]:
            self._labels.append(np.array(sim.output("wrist.label").data, copy=True))
            if self.view is None:
                self.view = _View(image_array(sim.output("wrist.color")), sim.output("wrist.pose"), view.ranked)
        if s.outcome("perception") is None:
            return True
        if "perception" not in record.stages:
            if not self._perception(s):
                return False
            if tog_config(self._setup).end_after == "perception":
                record.details[ENDED_AFTER] = "perception"
                return False
        if s.outcome("planning") is None:
            return True
        if "planning" not in record.stages and not self._planning(s):
            return False
        if self._X_WO_start is None:  # the transfer starts in the update that found the plan
            self._X_WO_start = sim.body_pose(self._owner)
        if s.mode in (Mode.TRANSFER, Mode.APPROACH):
            return True
        candidate = s.plan.candidate
        if not self._approach_checked:
            self._approach_checked = True
            pushed, details = approach_disturbance(self._X_WO_start, sim.body_pose(self._owner))
            if pushed:
                return self._acted(s, False, pushed, details)
        if s.mode not in TERMINAL:
            return True
        acted = s.outcome("action")
        if s.held_width is None:  # the grip closed on nothing
            return self._acted(s, False, acted.reason, {"closed_width": s.closed_width})
        rise = sim.body_pose(self._owner).translation()[2] - self._X_WO_start.translation()[2]
        ok, why, details = hold_outcome(self._setup, s.closed_width, s.held_width, rise)
        if ok:
            ok, why = _still_on_parts(sim, self._setup, self._by_name[self._owner], candidate.width, self._draw.task)
        return self._acted(s, ok, why, details)

    def _perception(self, s: PlannerState) -> bool:
        """Grounding and perception, scored on the Planner's last view; True when both passed."""
        record, draw, truth = self._record, self._draw, self._truth
        ranked = s.views[-1].ranked
        self.view = dc.replace(self.view, ranked=ranked)
        record.details.update(views=len(s.views), timings=dict(ranked.timings), candidates=len(ranked.candidates),
                              affordance=ranked.affordance, generic_task=ranked.generic_task,
                              known_pair=ranked.known_pair, thin_look=ranked.thin_look)
        seconds = sum(ranked.timings.values())
        target = ranked.target
        owner = segment_owner(target, self._labels[-1], truth.label_to_object) if target else None
        grounded = owner is not None and self._by_name[owner].class_name == draw.class_name
        reason = ranked.reason if target is None else f"chose {owner or 'no object'} for a {draw.class_name}"
        if draw.compatible:
            self._feasibility()
        if not record.record("grounding", grounded, "" if grounded else reason, ranked.timings.get("grounding", 0.0)):
            return False
        self._owner = owner
        label = self._census(ranked, owner) if ranked.candidates else None
        if not draw.compatible:
            why = REJECTED if ranked.reject else (
                f"did not reject: a {draw.class_name} is not used to {draw.task}"
                + (f" (best score {ranked.scores[0]:.2f})" if len(ranked.scores) else f" ({ranked.reason})"))
            record.record("perception", ranked.reject, why, seconds)
            return False
        if ranked.reject or label is None:
            return record.record("perception", False, ranked.reason, seconds)
        record.details.update(top_stable=label.stable, top_close=label.reason if not label.stable else "stable")
        return record.record("perception", label.compatible, "" if label.compatible else label.part_reason, seconds)

    def _feasibility(self) -> None:
        """Record whether any task-compatible grasp exists for the target as it now lies (ground truth, whatever
        the system perceived), so that a run tells the poses no method could grasp from its own misses."""
        target = self._objects[0]  # the drawn target is placed first, so it is never left out
        X_WO = self._sim.body_pose(target.name).GetAsMatrix4()
        found = find_compatible_grasp(target.annotated, self._draw.task,
                                      TablePlane.under(X_WO, self._setup.scenario.workspace.table_z),
                                      np.random.default_rng([self._record.seed, self._record.trial]))
        self._record.details.update(feasible=found.found, feasible_tries=found.tries,
                                    target_pose=np.round(X_WO[:3], 5).tolist())  # X_WO's top rows, to search again

    def _census(self, ranked: RankedGrasps, owner: str) -> GraspLabel:
        """Label every ranked candidate by ground truth and record them with the best task score (the one the
        reject threshold reads), rejected and incompatible trials included, so `fg-drake rejection` can tell
        offline what another threshold would have kept; returns the top candidate's label. Each row of
        ``ranked_candidates`` is [task score, stability, compatible, stable by the geometric close]."""
        X_BW = self._sim.body_pose(owner).inverse()
        labels = [label_grasp(self._by_name[owner].annotated, (X_BW @ RigidTransform(c.X_WG)).GetAsMatrix4(), c.width,
                              self._draw.task) for c in ranked.candidates]
        compatible = [rank for rank, candidate_label in enumerate(labels, start=1) if candidate_label.compatible]
        self._record.details.update(
            top_score=round(float(ranked.scores[0]), 4), best_task_score=round(float(ranked.task_scores.max()), 4),
            top_parts=sorted(labels[0].touched_parts), compatible_candidates=len(compatible),
            first_compatible_rank=compatible[0] if compatible else None,
            ranked_candidates=[[round(float(t), 4), round(float(c.score), 4), int(lab.compatible), int(lab.stable)]
                               for t, c, lab in zip(ranked.task_scores, ranked.candidates, labels)])
        return labels[0]

    def _planning(self, s: PlannerState) -> bool:
        """The Planner's planning outcome as it is (no ground truth needed); True when a plan was found."""
        planned, record = s.outcome("planning"), self._record
        record.details["planning_attempts"] = s.attempts
        if not record.record("planning", planned.passed, planned.reason, planned.seconds):
            return False
        candidate = s.plan.candidate
        record.choose_grasp(candidate.X_WG, candidate.width, s.views[-1].ranked.scores[s.chosen_rank],
                            rank=s.chosen_rank)
        return True

    def _acted(self, s: PlannerState, ok: bool, why: str, details: dict) -> bool:
        if s.grip_force is not None:
            details = {**details, "grip_force": s.grip_force, "grip_torque": s.grip_torque}
        self._record.details.update({k: round(float(v), 5) for k, v in details.items()})
        self._record.record("action", ok, why, time.perf_counter() - s.action_wall_start)
        return False

    def unfinished(self) -> None:
        """The simulation ran out before the Planner finished: the stage it was in fails, saying so."""
        s, record = self._last, self._record
        stage = next(name for name in ("grounding", "perception", "planning", "action") if name not in record.stages)
        mode = s.mode.value if s is not None else "not started"
        record.record(stage, False, f"the planner was still in mode '{mode}' after {MAX_TRIAL_SECONDS:.0f} s")


def _scene_truth(station: Station, objects: list[SceneObject]) -> SceneTruth:
    return SceneTruth({label: name for name, labels in station.object_labels.items() for label in labels},
                      {o.name: o.class_name for o in objects})


def _make_commands(setup: TrialSetup, objects: list[SceneObject], draw: TrialDraw, resources: TogResources,
                   seed: int) -> CommandMaker:
    """Wire FoundationGraspSystem (wrist images + the instruction) into a Planner that commands the station."""
    scenario, config = setup.scenario, tog_config(setup)
    check = affordance_check(config, resources)
    threshold = reject_threshold(config, resources) if check is None else -np.inf
    config = dc.replace(config, reject_threshold=max(threshold, 0.0))

    def make(builder: DiagramBuilder, station: Station) -> Planner:
        truth = _scene_truth(station, objects)
        system = builder.AddNamedSystem("foundationgrasp", FoundationGraspSystem(
            scenario.cameras["wrist"], scenario.workspace, setup.sampler, resources.scorer, config, truth,
            resources.clip, seed=seed, affordance=check))
        for port in ("color", "depth", "label", "pose"):
            builder.Connect(station.diagram.GetOutputPort(f"wrist.{port}"),
                            system.GetInputPort("camera_pose" if port == "pose" else port))
        builder.Connect(station.diagram.GetOutputPort("gripper.pose"), system.GetInputPort("gripper_pose"))
        builder.Connect(station.diagram.GetOutputPort("gripper.measured_width"), system.GetInputPort("gripper_width"))
        text = builder.AddNamedSystem("instruction", ConstantValueSource(AbstractValue.Make(draw.instruction)))
        builder.Connect(text.get_output_port(), system.GetInputPort("instruction"))
        planner = builder.AddNamedSystem("planner", Planner(
            setup, threshold, config.second_eye if config.second_view else None))
        builder.Connect(system.GetOutputPort("ranked_grasps"), planner.GetInputPort("ranked_grasps"))
        builder.Connect(station.diagram.GetOutputPort("arm.state"), planner.GetInputPort("arm_state"))
        builder.Connect(station.diagram.GetOutputPort("wrist.pose"), planner.GetInputPort("camera_pose"))
        builder.Connect(station.diagram.GetOutputPort("gripper.measured_width"), planner.GetInputPort("gripper_width"))
        return planner

    return make


def run_tog_trial(setup: TrialSetup, index: int, meshcat: Meshcat | None = None,
                  resources: TogResources | None = None) -> TrialRecord:
    """Run TOG trial ``index`` of the scenario (its ``tog`` section says what to draw and how to perceive).

    The whole trial is one simulation: FoundationGraspSystem feeds a Planner that commands the station, and a
    referee scores the stages as the Planner reaches them."""
    scenario, config = setup.scenario, tog_config(setup)
    resources = resources or tog_resources(setup)
    wall_start = time.perf_counter()
    rng = np.random.default_rng([scenario.random_seed, index])
    record = TrialRecord(scenario=Path(scenario.source_path).name, seed=scenario.random_seed, trial=index,
                         setting=f"{config.setting}/{config.method}")
    draw = draw_trial(config, resources.known, rng, resources.held_out)
    record.object_class, record.task, record.instruction = draw.class_name, draw.task, draw.instruction
    record.details.update(compatible=draw.compatible, distractors=[c for c, _ in draw.distractors])
    configs = _object_configs(draw, config)
    objects = [scene_object(c, scenario, rng, setup.cache_dir) for c in configs]
    record.object_instance = objects[0].annotated.instance_id
    poses = clutter_poses(objects, configs, config.clutter, rng, scenario.workspace.table_z)
    record.details["left_out"] = [o.class_name for o, X in zip(objects, poses) if X is None]
    objects, poses = [o for o, X in zip(objects, poses) if X is not None], [X for X in poses if X is not None]
    sim = build_sim(setup, objects, poses, meshcat,
                    _make_commands(setup, objects, draw, resources, int(rng.integers(1 << 31))))
    referee = _Referee(sim, setup, sim.commands, draw, objects, _scene_truth(sim.station, objects), record)
    sim.simulator.set_monitor(referee)
    with divergence_recorded(record, ("grounding", "perception", "planning", "action")):
        status = sim.simulator.AdvanceTo(scenario.trials.settle_seconds + MAX_TRIAL_SECONDS)
        if status.reason() != SimulatorStatus.ReturnReason.kReachedTerminationCondition:
            referee.unfinished()
    return _done(record, sim, wall_start, setup, referee.view)


def _done(record: TrialRecord, sim: Sim, wall_start: float, setup: TrialSetup, view: _View) -> TrialRecord:
    """Finish the record; a failed trial leaves the wrist view with its top grasp for the report."""
    if record.failed_stage is not None:
        from fg_drake.trials.report import save_wrist_snapshot

        path = setup.cache_dir.parent / SNAPSHOT_DIR / f"trial_{record.trial:04d}.png"
        title = f"{record.instruction}  [{record.failed_stage}: {record.stages[record.failed_stage].reason}]"
        record.details["snapshot"] = str(save_wrist_snapshot(path, view.rgb, view.ranked, view.X_WB,
                                                             setup.scenario.cameras["wrist"], title))
    return finish_record(record, sim, wall_start)
