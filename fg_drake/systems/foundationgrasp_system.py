"""FoundationGraspSystem: wrist RGB-D + an instruction in, task-oriented grasps ranked by score out.

One evaluation runs, in order and timed per stage: knowledge (parse the instruction into class and task),
segmentation (table plane + clustering, or the label image in oracle mode), grounding (which segment is the
named object; :mod:`fg_drake.perception.grounding`), sampling (the task-agnostic antipodal sampler on that
segment, collision-checked against the whole view) and evaluation (the FoundationGrasp / GraspGPT scorer, or
TAG's own sampler score). The grasps are ranked by ``config.ranking``: by default the task score times the
sampler's stability score, which the evaluator does not predict well (a ``stability_prior`` evaluator reads
that score too, and the product still ranks better in the held-out-class trials: docs/results.md); ``task``
ranks by the task score alone, as the paper does. The commonsense rejection ("use the hammer to pour") follows
``config.rejection``: ``knowledge`` rejects a (class, task) pair whose affordance score (the class's and the
task's LLM answers compared, fg_drake.knowledge.affordance) is below its check's threshold, unless the task is
one nearly every object affords (pick up, lift, handover); ``score`` is the
paper's rule, every task score below ``config.reject_threshold`` (the trial fills that in from the checkpoint's
calibration, fg_drake.learning.calibration).

All of that lives in one Drake cache entry that depends on the input ports, so the three outputs (ranked
grasps, best X_WG, reject flag) share one computation, and it reruns only when an input changes.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem, ValueProducer
from pydrake.systems.sensors import CameraConfig, ImageDepth32F, ImageLabel16I, ImageRgba8U

from fg_drake.errors import FgDrakeError
from fg_drake.grasping.candidates import GraspCandidate, stack_poses
from fg_drake.grasping.sampler import AntipodalSampler
from fg_drake.knowledge.affordance import AffordanceCheck
from fg_drake.knowledge.templates import parse_instruction
from fg_drake.perception.cloud import Cloud, Intrinsics, crop, depth_to_cloud
from fg_drake.perception.colour_split import split_for_grounding
from fg_drake.perception.grounding import (
    Grounding,
    ImageTextModel,
    ground_by_clip,
    ground_by_geometry,
    ground_by_labels,
)
from fg_drake.perception.segmentation import Segment, oracle_segments, segment_objects
from fg_drake.perception.self_filter import outside_hand
from fg_drake.scenario import WorkspaceConfig
from fg_drake.station.cameras import image_array, intrinsics
from fg_drake.trials.tog_config import TogConfig, ranking_scores
from fg_drake.vocabulary import CLASSES, TASKS

STAGES = ("knowledge", "segmentation", "grounding", "sampling", "evaluation")
MIN_CLOUD_POINTS = 100
THIN_LOOK_EPS = 0.02  # m, clustering radius of the second look: a 3 mm wire seen 3 mm up breaks into pieces
# up to ~2 cm apart (at the first look's 1 cm, a held-out class hanger stayed six pieces, none like a hanger)


class GraspScorer(Protocol):
    """fg_drake.learning.scoring.TaskGraspScorer: task scores in [0, 1] of grasps X_OG on a cloud in O (a
    ``stability_prior`` model also reads the candidates' sampler scores, a ``point_colour`` one the points'
    colours)."""

    def score(self, points_O: np.ndarray, rgb: np.ndarray, X_OG: np.ndarray, class_name: str, task: str,
              instruction: str, sampler_scores: np.ndarray | None = None,
              colours: np.ndarray | None = None) -> np.ndarray: ...


@dataclass
class SceneTruth:
    """What the renderer knows: render label -> object name, object name -> class (oracle modes only)."""

    label_to_object: dict[int, str]
    object_classes: dict[str, str]

    def object_label_image(self, label_image: np.ndarray) -> np.ndarray:
        """The label image with every part label of object k replaced by k (others by -1)."""
        names = list(self.object_classes)
        lookup = {label: names.index(name) for label, name in self.label_to_object.items()}
        image = np.asarray(label_image).astype(np.int64)
        out = np.full(image.shape, -1, dtype=np.int64)
        for label, index in lookup.items():
            out[image == label] = index
        return out


@dataclass
class RankedGrasps:
    """The system's main output. ``candidates`` are sorted by ``scores`` (best first); when there are none,
    or when ``reject`` is set, ``reason`` says why. ``task_scores`` (same order) are the scorer's alone: the
    score rejection and the Planner's lowest acceptable score read them, whatever ``scores`` ranks by.
    ``affordance`` is the (class, task) pair's affordance score when the system has a check (None otherwise),
    ``generic_task`` whether the check passes the task whatever the score, ``known_pair`` whether it passes the
    pair so because the checkpoint trained on it as compatible."""

    candidates: list[GraspCandidate] = field(default_factory=list)
    scores: np.ndarray = field(default_factory=lambda: np.zeros(0))
    task_scores: np.ndarray = field(default_factory=lambda: np.zeros(0))
    reject: bool = False
    reason: str = ""
    affordance: float | None = None
    generic_task: bool = False
    known_pair: bool = False
    class_name: str = ""
    task: str = ""
    segments: list[Segment] = field(default_factory=list)
    grounding: Grounding | None = None
    thin_look: bool = False  # the target was found only at ``thin_clearance`` (TogConfig)
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def target(self) -> Segment | None:
        """The grounded segment."""
        if self.grounding is None or self.grounding.index is None:
            return None
        return self.segments[self.grounding.index]


def square_crop(image: np.ndarray, segment: Segment, size: int, margin: float = 0.15) -> np.ndarray:
    """A square [size, size, 3] colour crop centred on the segment's pixels (nearest-neighbour resampling)."""
    rows, cols = segment.pixels[:, 0], segment.pixels[:, 1]
    centre = np.array([rows.min() + rows.max(), cols.min() + cols.max()]) / 2
    half = max(rows.max() - rows.min(), cols.max() - cols.min(), 8) * (0.5 + margin)
    steps = centre[:, None] + np.linspace(-half, half, size)[None, :]
    r = np.clip(np.round(steps[0]).astype(int), 0, image.shape[0] - 1)
    c = np.clip(np.round(steps[1]).astype(int), 0, image.shape[1] - 1)
    return np.ascontiguousarray(np.asarray(image)[r][:, c, :3])


class FoundationGraspSystem(LeafSystem):
    """Inputs: ``color``, ``depth``, ``label`` (oracle modes), ``camera_pose`` (X_WB of the camera body, the
    station's ``<camera>.pose``), ``gripper_pose`` (X_WG, the station's ``gripper.pose``) and ``gripper_width``
    (the finger gap, ``gripper.measured_width``): the hand is cut out of the cloud before segmentation, since a
    wrist camera sees its own fingers. ``instruction`` (str). Outputs: ``ranked_grasps`` (RankedGrasps), ``X_WG``
    (the best grasp; identity when there is none) and ``reject`` (bool).

    ``scorer`` is None for TAG (the sampler's score ranks the grasps and nothing is rejected). ``affordance``
    is the knowledge rejection's check, which ``config.rejection`` "knowledge" needs.
    """

    def __init__(self, camera: CameraConfig, workspace: WorkspaceConfig, sampler: AntipodalSampler,
                 scorer: GraspScorer | None, config: TogConfig, truth: SceneTruth | None = None,
                 clip: ImageTextModel | None = None, seed: int = 0, affordance: AffordanceCheck | None = None
                 ) -> None:
        super().__init__()
        if "oracle" in (config.segmentation, config.grounding) and truth is None:
            raise FgDrakeError("oracle segmentation or grounding needs the scene's label truth")
        if scorer is not None and config.rejection == "knowledge" and affordance is None:
            raise FgDrakeError("tog.rejection 'knowledge' needs an affordance check (fg_drake.knowledge.affordance)")
        if config.grounding == "clip" and clip is None:
            raise FgDrakeError("grounding 'clip' needs a CLIP model (tog.clip_path)")
        self._camera, self._workspace, self._sampler, self._scorer = camera, workspace, sampler, scorer
        self._config, self._truth, self._clip, self._seed = config, truth, clip, seed
        self._affordance = affordance
        self._intrinsics = Intrinsics.from_camera_info(intrinsics(camera))
        self._X_BC = camera.MakeCameras()[1].core().sensor_pose_in_camera_body()
        self._known_classes = tuple(dict.fromkeys([*CLASSES, *_catalog_classes()]))
        w, h = camera.width, camera.height
        self.DeclareAbstractInputPort("color", AbstractValue.Make(ImageRgba8U(w, h)))
        self.DeclareAbstractInputPort("depth", AbstractValue.Make(ImageDepth32F(w, h)))
        self.DeclareAbstractInputPort("label", AbstractValue.Make(ImageLabel16I(w, h)))
        self.DeclareAbstractInputPort("camera_pose", AbstractValue.Make(RigidTransform()))
        self.DeclareAbstractInputPort("gripper_pose", AbstractValue.Make(RigidTransform()))
        self.DeclareVectorInputPort("gripper_width", 1)
        self.DeclareAbstractInputPort("instruction", AbstractValue.Make(""))
        self._result = self.DeclareCacheEntry(
            description="ranked grasps",
            value_producer=ValueProducer(allocate=AbstractValue.Make(RankedGrasps()).Clone, calc=self._calc),
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )
        after = {self._result.ticket()}
        self.DeclareAbstractOutputPort("ranked_grasps", lambda: AbstractValue.Make(RankedGrasps()),
                                       lambda c, out: out.set_value(self._result.Eval(c)), after)
        self.DeclareAbstractOutputPort("X_WG", lambda: AbstractValue.Make(RigidTransform()), self._calc_best, after)
        self.DeclareAbstractOutputPort("reject", lambda: AbstractValue.Make(False),
                                       lambda c, out: out.set_value(bool(self._result.Eval(c).reject)), after)

    def _calc_best(self, context, output) -> None:
        result = self._result.Eval(context)
        output.set_value(RigidTransform(result.candidates[0].X_WG) if result.candidates else RigidTransform())

    def _calc(self, context, value) -> None:
        value.set_value(self.rank(context))

    def rank(self, context) -> RankedGrasps:
        """The whole pipeline for the context's inputs (what the cache entry holds)."""
        result, clock = RankedGrasps(), time.perf_counter()

        def lap(stage: str) -> None:
            nonlocal clock
            now = time.perf_counter()
            result.timings[stage] = round(result.timings.get(stage, 0.0) + now - clock, 4)
            clock = now

        instruction = self.GetInputPort("instruction").Eval(context)
        parsed = parse_instruction(instruction, self._known_classes, TASKS)
        result.class_name = parsed.obj or parsed.obj_text or ""
        result.task = parsed.task or parsed.task_text or ""
        if not result.class_name or not result.task:
            lap("knowledge")
            result.reason = f"instruction not understood: {parsed.reason}"
            return result
        if self._affordance is not None:
            result.affordance = round(self._affordance.score(result.class_name, result.task), 4)
            result.generic_task = result.task in self._affordance.generic
            result.known_pair = (result.class_name, result.task) in self._affordance.known
        lap("knowledge")

        X_WC = self.GetInputPort("camera_pose").Eval(context) @ self._X_BC
        depth = image_array(self.GetInputPort("depth").Eval(context))
        cloud = crop(depth_to_cloud(depth, self._intrinsics, X_WC), self._workspace.min, self._workspace.max)
        cloud = outside_hand(cloud, self.GetInputPort("gripper_pose").Eval(context),
                             float(self.GetInputPort("gripper_width").Eval(context)[0]))
        if len(cloud) < MIN_CLOUD_POINTS:
            result.reason = "the camera sees almost nothing inside the workspace"
            return result
        rng = np.random.default_rng([self._seed, round(context.get_time() * 1000)])
        label_image = None
        if self._config.segmentation == "oracle" or self._config.grounding == "oracle":
            label_image = image_array(self.GetInputPort("label").Eval(context))
        rgb = image_array(self.GetInputPort("color").Eval(context))
        seed = rng.integers(1 << 31)
        for clearance in self._clearances():
            result.segments = self._segments(cloud, X_WC.translation(), label_image, seed, clearance)
            lap("segmentation")
            result.grounding = None
            if result.segments:
                if self._config.colour_split:
                    result.segments = self._colour_split(result.segments, rgb, result.class_name)
                result.grounding = self._ground(result.segments, rgb, label_image, result.class_name)
                lap("grounding")
            if result.target is not None:
                result.thin_look = clearance is not None
                break
        target = result.target
        if target is None:
            result.reason = result.grounding.reason if result.grounding else "no object segment above the table"
            return result

        candidates = self._sampler.sample(target.points, target.normals, cloud.points, self._workspace.table_z, rng)
        lap("sampling")
        if not candidates:
            result.reason = "the sampler found no collision-free antipodal grasp on the target"
            self._judge(result)
            return result

        stability = np.array([c.score for c in candidates])
        if self._scorer is None:  # TAG: the sampler's score is the task score and the ranking
            task_scores = scores = stability
        else:
            p_WO = target.centroid  # O: the segment's centroid with the axes of W (the evaluator centres anyway)
            X_OG = stack_poses(candidates)
            X_OG[:, :3, 3] -= p_WO
            colours = np.asarray(rgb)[target.pixels[:, 0], target.pixels[:, 1], :3]
            task_scores = np.asarray(self._scorer.score(
                target.points - p_WO, square_crop(rgb, target, self._config.crop_pixels), X_OG, result.class_name,
                result.task, instruction, stability, colours), dtype=float)
            scores = ranking_scores(self._config.ranking, task_scores, stability)
        order = np.argsort(-scores, kind="stable")
        result.candidates = [candidates[i] for i in order]
        result.scores, result.task_scores = scores[order], task_scores[order]
        lap("evaluation")
        self._judge(result)
        return result

    def _judge(self, result: RankedGrasps) -> None:
        """The commonsense rejection by ``config.rejection``, on the grounded target's scored candidates (the
        knowledge rule also when there are none); TAG never rejects."""
        if self._scorer is None:
            return
        if self._config.rejection == "knowledge":
            if self._affordance.rejects(result.class_name, result.task, result.affordance):
                result.reject = True
                result.reason = (f"rejected: the knowledge does not use a {result.class_name} to {result.task} "
                                 f"(affordance {result.affordance:.2f} below {self._affordance.threshold:.2f})")
        elif len(result.task_scores) and (best := float(result.task_scores.max())) < self._config.reject_threshold:
            result.reject = True
            result.reason = f"rejected: every score is below {self._config.reject_threshold} (best {best:.2f})"

    def _clearances(self) -> list[float | None]:
        """Geometric segmentation looks at the table clearance (None), then, if nothing there is the named object,
        at ``config.thin_clearance`` and ``THIN_LOOK_EPS`` (objects lying flat that barely rise above the table:
        a wire hanger)."""
        if self._config.segmentation == "geometric" and self._config.thin_clearance > 0.0:
            return [None, self._config.thin_clearance]
        return [None]

    def _segments(self, cloud: Cloud, eye: np.ndarray, label_image: np.ndarray | None, seed: int,
                  clearance: float | None) -> list[Segment]:
        """The object segments, largest first: from the label image (oracle) or the geometric segmenter, keeping
        the points ``clearance`` above the table plane (None: the plane fit's own inlier distance)."""
        if self._config.segmentation == "oracle":
            objects = self._truth.object_label_image(label_image)
            found = oracle_segments(cloud, objects, eye, labels=range(len(self._truth.object_classes)))
            return sorted(found.values(), key=lambda s: -len(s.points))
        if clearance is None:
            return segment_objects(cloud, eye, seed=seed)[1]
        return segment_objects(cloud, eye, seed=seed, clearance=clearance, eps=THIN_LOOK_EPS)[1]

    def _colour_split(self, segments: list[Segment], rgb: np.ndarray, class_name: str) -> list[Segment]:
        """The segments with the one that hides the named object cut out of its neighbours, if one does; as they
        are when the class has no catalog geometry (grounding then says so)."""
        try:
            return split_for_grounding(segments, rgb, class_name, self._workspace.table_z,
                                       score=self._config.geometry_score)
        except FgDrakeError:
            return segments

    def _ground(self, segments: list[Segment], rgb: np.ndarray, label_image: np.ndarray | None,
                class_name: str) -> Grounding:
        method = self._config.grounding
        if method == "oracle":
            truth = self._truth
            return ground_by_labels(segments, label_image, truth.label_to_object, truth.object_classes, class_name)
        if method == "clip":
            return ground_by_clip(segments, rgb, class_name, self._clip)
        try:
            return ground_by_geometry(segments, class_name, self._workspace.table_z,
                                      self._config.max_grounding_distance, self._config.geometry_score)
        except FgDrakeError:
            reason = f"'{class_name}' has no catalog geometry to ground by (use grounding clip or oracle)"
            return Grounding(None, np.zeros(len(segments)), "geometry", reason)


def _catalog_classes() -> list[str]:
    from fg_drake.objects.catalog import list_classes

    return list_classes()
