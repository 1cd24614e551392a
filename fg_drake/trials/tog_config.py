"""What a task-oriented grasping (TOG) trial draws and how it perceives: the scenario's ``tog:`` section.

:class:`TogConfig` holds plain typed fields so that pydrake's yaml loads it (no ``from __future__ import
annotations`` here: pydrake reads the field types at run time). Class and task pools either come from the list
in the file or from the checkpoint's own record of what it was trained on (``known`` in its meta): "held_out"
is what training never saw, "seen" what it did; "test" and "validation" are the two parts of what it held out
(``held_out`` in its meta), so that trials on the test part never meet what chose the checkpoint's epoch and
threshold. :func:`check_tog_config` turns a wrong value into one
FgDrakeError at load time.
"""

import dataclasses as dc
from pathlib import Path

import numpy as np

from fg_drake.errors import FgDrakeError

METHODS = ("foundationgrasp", "graspgpt", "tag")
HELD_OUT_PARTS = ("test", "validation")  # the parts of what a checkpoint held out (its ``held_out`` meta)
POOL_SOURCES = ("list", "held_out", "seen", *HELD_OUT_PARTS)
SEGMENTATIONS = ("geometric", "oracle")
GROUNDINGS = ("geometry", "clip", "oracle")
CLUTTER_LEVELS = ("light", "medium", "heavy")
RANKINGS = ("task", "task_x_stability")
REJECTIONS = ("knowledge", "score")
END_AFTER = ("action", "perception")
CHECKPOINT_DIR = "checkpoints"  # under models/: where a bare checkpoint file name is looked up


def ranking_scores(ranking: str, task_scores: np.ndarray, stability: np.ndarray) -> np.ndarray:
    """The scores candidates are ranked by (``tog.ranking``): the task score, or it times the sampler's score."""
    return task_scores * stability if ranking == "task_x_stability" else task_scores


@dc.dataclass
class TogConfig:
    """The scenario's ``tog:`` section. Lengths in m; ``instance_ids`` and ``distractors`` are [low, high]."""

    setting: str = "held_out_class"  # the tally row (records' ``setting``; the method is appended)
    method: str = "foundationgrasp"  # foundationgrasp | graspgpt (a checkpoint of that method) | tag
    checkpoint: str = "foundationgrasp_fast_class_fold0.pt"  # a file in models/checkpoints, or a path
    classes_from: str = "held_out"  # list | held_out | seen (classes of the checkpoint's training) | test |
    # validation (the parts of what a class-setting checkpoint held out: what it was tested on, what picked its epoch)
    classes: list[str] = dc.field(default_factory=list)  # target classes when classes_from is "list"
    tasks_from: str = "seen"  # list | held_out | seen | test | validation (of a task-setting checkpoint)
    tasks: list[str] = dc.field(default_factory=list)
    instance_ids: list[int] = dc.field(default_factory=lambda: [0, 7])  # target catalog ids, inclusive;
    # the dataset uses ids 0-7, so [8, 15] gives instances no training ever saw
    reject_fraction: float = 0.0  # share of trials that pair the object with a task it is not used for
    rejection: str = "knowledge"  # the commonsense rejection: knowledge (the class's and the task's LLM answers
    # disagree: fg_drake.knowledge.affordance) | score (every task score below reject_threshold: the paper's)
    knowledge_keep: float = 0.9  # rejection knowledge: its threshold keeps this share of the checkpoint's
    # compatible training pairs
    reject_threshold: float = 0.0  # rejection score: every task score below it rejects; 0: the threshold
    # `fg-drake calibrate` chose for the checkpoint (its <name>.calibration.json)
    ranking: str = "task_x_stability"  # the task score times the sampler's stability score | task: the task
    # score alone (the paper); the score rejection reads the task score either way (TAG ranks by the sampler's)
    segmentation: str = "geometric"  # geometric (table plane + clustering) | oracle (label image)
    thin_clearance: float = 0.003  # geometric: when no segment 5 mm above the table is the named object, look
    # again keeping the points this far above it (a 3-5 mm wire hanger lying flat); 0: no second look
    colour_split: bool = False  # geometric segmentation with geometry grounding: a cluster that holds the named
    # object among others is cut along its colours when a part of it looks more like the class than any whole
    # segment does (fg_drake.perception.colour_split; for clutter, where objects touch)
    grounding: str = "geometry"  # geometry (catalog shape prototypes) | clip | oracle (label image)
    clip_path: str = ""  # local CLIP weights (folder or open_clip file): grounding clip; a checkpoint's image tokens
    clip_model: str = ""  # open_clip model name, e.g. ViT-B-32
    max_grounding_distance: float = 3.0  # geometry grounding: no segment closer than this is "not seen"
    geometry_score: str = "contrast"  # geometry grounding and the colour split rank segments by the contrast
    # (distance to the named class less the nearest other catalog class's) | distance (to the named class alone)
    distractors: list[int] = dc.field(default_factory=lambda: [0, 0])  # how many, inclusive range
    distractor_classes: list[str] = dc.field(default_factory=list)  # empty: catalog classes outside the pool
    clutter: str = "light"  # light: apart | medium: touching, light occlusion | heavy: piled, occluded
    area_x: list[float] = dc.field(default_factory=lambda: [0.40, 0.68])  # placement box on the table, W
    area_y: list[float] = dc.field(default_factory=lambda: [-0.22, 0.22])
    second_view: bool = False  # look again from ``second_eye`` when the first view finds no target grasp
    second_eye: list[float] = dc.field(default_factory=lambda: [0.32, 0.22, 0.52])
    crop_pixels: int = 64  # side of the square colour crop the evaluator sees: the size its checkpoint trained on
    end_after: str = "action"  # action: the whole trial | perception: end it once perception is scored (no
    # planning or physics after it: a quarter of the trial time, to compare rankings on more trials)
    text_cache: str = ""  # encoded knowledge on disk; empty: $FG_DRAKE_CACHE_DIR/text, shared by runs


def _pool_check(where: str, source: str, names: list[str], key: str) -> None:
    if source not in POOL_SOURCES:
        raise FgDrakeError(f"{where}.{key}_from: '{source}' is not one of {', '.join(POOL_SOURCES)}")
    if source == "list" and not names:
        raise FgDrakeError(f"{where}.{key}: {key}_from is 'list' but the list is empty")


def _range_check(where: str, key: str, values: list, low: float, high: float) -> None:
    if len(values) != 2 or not low <= values[0] <= values[1] <= high:
        raise FgDrakeError(f"{where}.{key}: needs [low, high] with {low} <= low <= high <= {high}, got {values}")


def check_tog_config(config: TogConfig, where: str = "tog") -> None:
    """Load-time checks the types cannot express (names, ranges, choices); the pools are resolved later."""
    from fg_drake.objects.catalog import class_info
    from fg_drake.perception.grounding import GEOMETRY_SCORES  # imports torch: not at scenario load
    from fg_drake.perception.segmentation import TABLE_CLEARANCE
    from fg_drake.vocabulary import TASKS

    for key, value, choices in (
        ("method", config.method, METHODS),
        ("segmentation", config.segmentation, SEGMENTATIONS),
        ("grounding", config.grounding, GROUNDINGS),
        ("geometry_score", config.geometry_score, GEOMETRY_SCORES),
        ("clutter", config.clutter, CLUTTER_LEVELS),
    ):
        if value not in choices:
            raise FgDrakeError(f"{where}.{key}: '{value}' is not one of {', '.join(choices)}")
    _pool_check(where, config.classes_from, config.classes, "classes")
    _pool_check(where, config.tasks_from, config.tasks, "tasks")
    for key in ("classes", "distractor_classes"):
        for name in getattr(config, key):
            try:
                class_info(name)
            except FgDrakeError as error:
                raise FgDrakeError(f"{where}.{key}: {error}") from None
    for task in config.tasks:
        if task not in TASKS:
            raise FgDrakeError(f"{where}.tasks: '{task}' is not one of the {len(TASKS)} TaskGrasp tasks")
    _range_check(where, "instance_ids", config.instance_ids, 0, 10_000)
    _range_check(where, "distractors", config.distractors, 0, 9)
    if not 0.0 <= config.reject_fraction <= 1.0:
        raise FgDrakeError(f"{where}.reject_fraction: must be in [0, 1], got {config.reject_fraction}")
    if config.ranking not in RANKINGS:
        raise FgDrakeError(f"{where}.ranking: '{config.ranking}' is not one of {', '.join(RANKINGS)}")
    if config.rejection not in REJECTIONS:
        raise FgDrakeError(f"{where}.rejection: '{config.rejection}' is not one of {', '.join(REJECTIONS)}")
    if config.end_after not in END_AFTER:
        raise FgDrakeError(f"{where}.end_after: '{config.end_after}' is not one of {', '.join(END_AFTER)}")
    if not 0.0 < config.knowledge_keep <= 1.0:
        raise FgDrakeError(f"{where}.knowledge_keep: must be in (0, 1], got {config.knowledge_keep}")
    if not 0.0 <= config.reject_threshold < 1.0:
        raise FgDrakeError(f"{where}.reject_threshold: must be in [0, 1), got {config.reject_threshold}")
    if config.grounding == "clip" and not config.clip_path:
        raise FgDrakeError(f"{where}.clip_path: grounding 'clip' needs local CLIP weights (nothing is downloaded)")
    if config.colour_split and (config.segmentation, config.grounding) != ("geometric", "geometry"):
        raise FgDrakeError(f"{where}.colour_split: cuts geometric segments for geometry grounding; here segmentation "
                           f"is '{config.segmentation}' and grounding '{config.grounding}'")
    if config.method == "tag" and config.reject_fraction > 0:
        raise FgDrakeError(f"{where}.reject_fraction: TAG is task-agnostic and cannot reject; use 0")
    for key in ("area_x", "area_y"):
        values = getattr(config, key)
        if len(values) != 2 or values[0] >= values[1]:
            raise FgDrakeError(f"{where}.{key}: needs [low, high] with low < high, got {values}")
    if len(config.second_eye) != 3:
        raise FgDrakeError(f"{where}.second_eye: needs 3 numbers (x, y, z), got {config.second_eye}")
    if not 0.0 <= config.thin_clearance < TABLE_CLEARANCE:
        raise FgDrakeError(f"{where}.thin_clearance: must be in [0, {TABLE_CLEARANCE}) m (the table clearance), got "
                           f"{config.thin_clearance}")
    if config.crop_pixels < 16:
        raise FgDrakeError(f"{where}.crop_pixels: must be at least 16, got {config.crop_pixels}")


def run_checkpoint(config: TogConfig) -> Path | None:
    """The checkpoint a run reads: the scorer's, or (TAG drawing its pools from held-out parts) the one whose
    splits say what was held out; None for TAG on listed classes and tasks."""
    needs_checkpoint = config.method != "tag" or config.classes_from != "list" or config.tasks_from != "list"
    return checkpoint_path(config) if needs_checkpoint else None


def checkpoint_path(config: TogConfig) -> Path:
    """The checkpoint file: a bare name is looked up in models/checkpoints, a path is taken as it is."""
    from fg_drake.paths import models_dir

    path = Path(config.checkpoint).expanduser()
    if len(path.parts) == 1:
        path = models_dir() / CHECKPOINT_DIR / path
    if not path.is_file():
        raise FgDrakeError(f"tog.checkpoint: no checkpoint file {path}")
    return path
