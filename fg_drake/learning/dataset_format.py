"""The SimTaskGrasp on-disk format: one JSON index, one ``.npz`` shard per object instance, a splits file.

The dataset builder writes it, training and evaluation read it; both go through this module so that a
missing or corrupt file is reported once, by name, instead of surfacing as a numpy error deep in a loader.
The layout is documented in docs/dataset.md.
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from fg_drake.errors import FgDrakeError

FORMAT_NAME = "simtaskgrasp"
FORMAT_VERSION = 1
INDEX_FILE = "index.json"
SPLITS_FILE = "splits.json"
SHARD_DIR = "shards"
UNLABELLED = -1  # label value of a grasp-task pair nobody labelled


@dataclass(frozen=True)
class InstanceRecord:
    """One line of the index: which object instance, of which class, in which shard (relative path)."""

    class_name: str
    instance_id: str
    shard: str


@dataclass(frozen=True)
class DatasetIndex:
    """The dataset's table of contents: its folder, the task columns every shard uses, and the instances."""

    root: Path
    tasks: tuple[str, ...]
    instances: tuple[InstanceRecord, ...]

    @property
    def classes(self) -> tuple[str, ...]:
        """Object classes present, sorted."""
        return tuple(sorted({record.class_name for record in self.instances}))

    def record(self, instance_id: str) -> InstanceRecord:
        for record in self.instances:
            if record.instance_id == instance_id:
                return record
        raise FgDrakeError(f"instance '{instance_id}' is not in {self.root / INDEX_FILE}")


@dataclass(frozen=True)
class PointParts:
    """Which part every stored cloud point lies on, and which parts each task holds: the dense form of the
    grasp labels (a task's affordance map over the cloud), TaskGrasp's part segmentation for our objects.

    names: [K] the instance's part names; fused: [N] int8 and partial: [P] int8 index into ``names`` per
    point of fused_cloud and partial_points (-1: no part); grasp: [K, T] bool, part k is one the task's rule
    holds (all False for an incompatible task).
    """

    names: tuple[str, ...]
    fused: np.ndarray
    partial: np.ndarray
    grasp: np.ndarray


POINT_PART_ARRAYS = ("part_names", "fused_parts", "partial_parts", "grasp_parts")  # in shards since 2026-12-23
POINT_COLOUR_ARRAYS = ("fused_colours", "partial_colours")  # in shards since 2026-12-24


@dataclass
class InstanceShard:
    """Everything stored for one object instance, in its object frame O (metres).

    fused_cloud: [N, 3] float32, the multi-view fused cloud. partial_points: [P, 3] float32, the single-view
    clouds concatenated; partial_offsets: [V + 1] int64, view v is partial_points[offsets[v]:offsets[v+1]].
    rgb: [K, H, W, 3] uint8 square object crops; intrinsics: [K, 3, 3] of the crops; X_OC: [K, 4, 4] camera
    poses. X_OG: [G, 4, 4] grasps; widths: [G] opening (m); sampler_scores: [G] the sampler's own score.
    labels: [G, T] int8 (1 positive: stable by the labeller's close and on the task's parts, 0 not, -1
    unlabelled) with T = len(tasks); compatible: [T] bool, whether the object-task pair is compatible at all
    (incompatible pairs have only negative grasps). part_labels: [G, T] int8, 1 where the grasp's pads touch only
    the task's parts however stable the close (what a TOG trial's perception stage asks); None in shards built
    before 2026-12-22. point_parts: the part of every cloud point (:class:`PointParts`); None in shards built
    before 2026-12-23 and for classes the annotation table does not cover. fused_colours: [N, 3] and
    partial_colours: [P, 3] uint8, the rendered colour of every cloud point (TaskGrasp's clouds are XYZRGB);
    None in shards built before 2026-12-24. stable: [G] bool, whether the labeller's close of each grasp is stable,
    whatever it touches (TaskGrasp labels only stable grasps: ``ShardStore(grasps="stable")``); None in shards
    built before 2026-12-24, midday.
    """

    class_name: str
    instance_id: str
    tasks: tuple[str, ...]
    fused_cloud: np.ndarray
    partial_points: np.ndarray
    partial_offsets: np.ndarray
    rgb: np.ndarray
    intrinsics: np.ndarray
    X_OC: np.ndarray
    X_OG: np.ndarray
    widths: np.ndarray
    sampler_scores: np.ndarray
    labels: np.ndarray
    compatible: np.ndarray
    part_labels: np.ndarray | None = None
    point_parts: PointParts | None = None
    fused_colours: np.ndarray | None = None
    partial_colours: np.ndarray | None = None
    stable: np.ndarray | None = None

    def partial_cloud(self, view: int) -> np.ndarray:
        """The single-view cloud of one camera view."""
        return self.partial_points[self.partial_offsets[view] : self.partial_offsets[view + 1]]

    def partial_cloud_colours(self, view: int) -> np.ndarray | None:
        """The colours of :meth:`partial_cloud`'s points (None when the shard has none)."""
        if self.partial_colours is None:
            return None
        return self.partial_colours[self.partial_offsets[view] : self.partial_offsets[view + 1]]

    @property
    def num_views(self) -> int:
        return len(self.partial_offsets) - 1

    def with_tasks(self, tasks: Sequence[str]) -> InstanceShard:
        """The shard cut down to ``tasks`` (some of its own, in that order); every per-task array follows."""
        missing = [task for task in tasks if task not in self.tasks]
        if missing:
            raise FgDrakeError(f"shard of {self.instance_id} has no task columns {missing}")
        columns = [self.tasks.index(task) for task in tasks]
        parts = None if self.part_labels is None else self.part_labels[:, columns]
        points = None if self.point_parts is None else replace(self.point_parts,
                                                               grasp=self.point_parts.grasp[:, columns])
        return replace(self, tasks=tuple(tasks), labels=self.labels[:, columns], compatible=self.compatible[columns],
                       part_labels=parts, point_parts=points)


_ARRAY_SPECS: dict[str, tuple[np.dtype, tuple[int | None, ...]]] = {
    "fused_cloud": (np.dtype(np.float32), (None, 3)),
    "partial_points": (np.dtype(np.float32), (None, 3)),
    "partial_offsets": (np.dtype(np.int64), (None,)),
    "rgb": (np.dtype(np.uint8), (None, None, None, 3)),
    "intrinsics": (np.dtype(np.float64), (None, 3, 3)),
    "X_OC": (np.dtype(np.float64), (None, 4, 4)),
    "X_OG": (np.dtype(np.float64), (None, 4, 4)),
    "widths": (np.dtype(np.float32), (None,)),
    "sampler_scores": (np.dtype(np.float32), (None,)),
    "labels": (np.dtype(np.int8), (None, None)),
    "compatible": (np.dtype(np.bool_), (None,)),
}


LABEL_KINDS = ("positive", "parts")  # which grasp labels training and evaluation read: labels or part_labels
# Which of a shard's grasps training and evaluation read: all of them, or the ones whose close is stable (TaskGrasp's
# 25 are a farthest-point subset of stable grasps, so its labels judge the task's parts alone).
GRASP_SETS = ("all", "stable")


def _shape_ok(shape: tuple[int, ...], expected: tuple[int | None, ...]) -> bool:
    return len(shape) == len(expected) and all(e is None or s == e for s, e in zip(shape, expected))


def validate_shard(shard: InstanceShard, where: str) -> None:
    """Check shapes, dtypes and cross-array consistency; ``where`` names the file in the error."""
    for name, (dtype, shape) in _ARRAY_SPECS.items():
        array = getattr(shard, name)
        if not isinstance(array, np.ndarray) or array.dtype != dtype or not _shape_ok(array.shape, shape):
            got = f"{array.dtype} {array.shape}" if isinstance(array, np.ndarray) else type(array).__name__
            raise FgDrakeError(f"{where}: array '{name}' must be {dtype} with shape {shape}, got {got}")
    num_grasps, num_tasks = shard.labels.shape
    checks = [
        (len(shard.tasks) == num_tasks, f"labels has {num_tasks} task columns but tasks lists {len(shard.tasks)}"),
        (len(shard.compatible) == num_tasks, "compatible must have one entry per task"),
        (len(shard.X_OG) == num_grasps, "X_OG and labels disagree on the number of grasps"),
        (len(shard.widths) == num_grasps, "widths and labels disagree on the number of grasps"),
        (len(shard.sampler_scores) == num_grasps, "sampler_scores and labels disagree on the number of grasps"),
        (len(shard.rgb) == len(shard.intrinsics) == len(shard.X_OC), "rgb, intrinsics and X_OC differ in views"),
        (len(shard.fused_cloud) > 0, "fused_cloud is empty"),
        (np.isin(shard.labels, (UNLABELLED, 0, 1)).all(), "labels may only hold -1, 0 or 1"),
        (shard.part_labels is None or _part_labels_ok(shard),
         "part_labels must be int8 like labels, unlabelled where labels are, and 1 wherever labels are"),
        (shard.point_parts is None or _point_parts_ok(shard),
         ("part_names, fused_parts, partial_parts and grasp_parts must give an int8 part index (-1 or below "
         "len(part_names)) per fused and partial point and a bool [parts, tasks] grasp_parts")),
        (_point_colours_ok(shard),
         "fused_colours and partial_colours must both be uint8 [points, 3], one row per fused and partial point"),
        (shard.stable is None or _stable_ok(shard),
         "stable must be bool with one entry per grasp, and true wherever a grasp's labels are positive"),
        (
            len(shard.partial_offsets) >= 1
            and shard.partial_offsets[0] == 0
            and shard.partial_offsets[-1] == len(shard.partial_points)
            and (np.diff(shard.partial_offsets) >= 0).all(),
            "partial_offsets must rise from 0 to len(partial_points)",
        ),
        (np.isfinite(shard.fused_cloud).all() and np.isfinite(shard.X_OG).all(), "non-finite points or grasps"),
    ]
    for ok, message in checks:
        if not ok:
            raise FgDrakeError(f"{where}: {message}")


def _part_labels_ok(shard: InstanceShard) -> bool:
    parts, labels = shard.part_labels, shard.labels
    if not isinstance(parts, np.ndarray) or parts.dtype != np.int8 or parts.shape != labels.shape:
        return False
    return bool(((parts == UNLABELLED) == (labels == UNLABELLED)).all() and (parts[labels == 1] == 1).all())


def _stable_ok(shard: InstanceShard) -> bool:
    stable = shard.stable
    return (isinstance(stable, np.ndarray) and stable.dtype == np.bool_ and stable.shape == (len(shard.labels),)
            and bool(stable[(shard.labels == 1).any(axis=1)].all()))


def _point_parts_ok(shard: InstanceShard) -> bool:
    parts = shard.point_parts
    indices = (parts.fused, parts.partial)
    return (all(isinstance(a, np.ndarray) and a.dtype == np.int8 and a.ndim == 1 for a in indices)
            and len(parts.fused) == len(shard.fused_cloud) and len(parts.partial) == len(shard.partial_points)
            and all(((a >= -1) & (a < len(parts.names))).all() for a in indices)
            and isinstance(parts.grasp, np.ndarray) and parts.grasp.dtype == np.bool_
            and parts.grasp.shape == (len(parts.names), len(shard.tasks)))


def _point_colours_ok(shard: InstanceShard) -> bool:
    colours = (shard.fused_colours, shard.partial_colours)
    if all(c is None for c in colours):
        return True
    return all(isinstance(c, np.ndarray) and c.dtype == np.uint8 and c.ndim == 2 and c.shape[1] == 3
               for c in colours) and (len(shard.fused_colours), len(shard.partial_colours)) == (
        len(shard.fused_cloud), len(shard.partial_points))


def shard_path(root: Path, record: InstanceRecord) -> Path:
    return Path(root) / record.shard


def write_shard(root: Path, shard: InstanceShard) -> InstanceRecord:
    """Validate and write one instance shard under ``root/shards``; returns its index record."""
    relative = f"{SHARD_DIR}/{shard.instance_id}.npz"
    path = Path(root) / relative
    validate_shard(shard, str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp.npz")
    arrays = {name: getattr(shard, name) for name in _ARRAY_SPECS}
    if shard.part_labels is not None:
        arrays["part_labels"] = shard.part_labels
    if shard.stable is not None:
        arrays["stable"] = shard.stable
    if shard.point_parts is not None:
        parts = shard.point_parts
        arrays.update(part_names=np.array(parts.names, dtype=np.str_), fused_parts=parts.fused,
                      partial_parts=parts.partial, grasp_parts=parts.grasp)
    if shard.fused_colours is not None:
        arrays.update(fused_colours=shard.fused_colours, partial_colours=shard.partial_colours)
    np.savez_compressed(
        tmp,
        class_name=np.array(shard.class_name),
        instance_id=np.array(shard.instance_id),
        tasks=np.array(shard.tasks, dtype=np.str_),
        **arrays,
    )
    tmp.replace(path)  # a crash mid-write never leaves a half shard under the real name
    return InstanceRecord(shard.class_name, shard.instance_id, relative)


def read_shard(root: Path, record: InstanceRecord, tasks: tuple[str, ...] | None = None) -> InstanceShard:
    """Load and validate one shard; a missing, unreadable or inconsistent file is an FgDrakeError naming it.

    With ``tasks`` (the index's task columns), a shard whose task list differs is refused too.
    """
    path = shard_path(root, record)
    if not path.is_file():
        raise FgDrakeError(f"shard {path} of instance '{record.instance_id}' is missing")
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = [key for key in (*_ARRAY_SPECS, "class_name", "instance_id", "tasks") if key not in data]
            if missing:
                raise FgDrakeError(f"shard {path} lacks arrays {missing}")
            shard = InstanceShard(
                class_name=str(data["class_name"]),
                instance_id=str(data["instance_id"]),
                tasks=tuple(str(t) for t in data["tasks"]),
                **{name: data[name] for name in _ARRAY_SPECS},
                part_labels=data.get("part_labels"),
                stable=data.get("stable"),
                point_parts=_read_point_parts(data, path),
                **_read_point_colours(data, path),
            )
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as error:
        raise FgDrakeError(f"shard {path} is corrupt: {error}") from error
    validate_shard(shard, str(path))
    if (shard.class_name, shard.instance_id) != (record.class_name, record.instance_id):
        raise FgDrakeError(
            f"shard {path} holds {shard.class_name}/{shard.instance_id}, "
            f"the index says {record.class_name}/{record.instance_id}"
        )
    if tasks is not None and shard.tasks != tuple(tasks):
        raise FgDrakeError(f"shard {path} has task columns {list(shard.tasks)}, the index has {list(tasks)}")
    return shard


def _has_all_or_none(data: np.lib.npyio.NpzFile, keys: tuple[str, ...], path: Path) -> bool:
    """Whether the shard holds the arrays ``keys`` (all of them); some but not all is an error naming them."""
    present = [key for key in keys if key in data]
    if present and len(present) < len(keys):
        raise FgDrakeError(f"shard {path} has {present} but lacks {sorted(set(keys) - set(present))}")
    return bool(present)


def _read_point_parts(data: np.lib.npyio.NpzFile, path: Path) -> PointParts | None:
    if not _has_all_or_none(data, POINT_PART_ARRAYS, path):
        return None
    return PointParts(tuple(str(n) for n in data["part_names"]), data["fused_parts"], data["partial_parts"],
                      data["grasp_parts"])


def _read_point_colours(data: np.lib.npyio.NpzFile, path: Path) -> dict[str, np.ndarray]:
    return {key: data[key] for key in POINT_COLOUR_ARRAYS} if _has_all_or_none(data, POINT_COLOUR_ARRAYS, path) else {}


def write_index(root: Path, tasks: tuple[str, ...] | list[str], records: list[InstanceRecord]) -> Path:
    """Write ``root/index.json`` listing the task columns and the instance shards."""
    ids = [record.instance_id for record in records]
    if len(set(ids)) != len(ids):
        raise FgDrakeError(f"duplicate instance ids in the index of {root}")
    payload = {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "tasks": list(tasks),
        "instances": [
            {"class": record.class_name, "instance": record.instance_id, "shard": record.shard}
            for record in records
        ],
    }
    path = Path(root) / INDEX_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(payload, indent=1))
    return path


def read_index(root: Path) -> DatasetIndex:
    """Read ``root/index.json``; errors name the file and the offending key."""
    path = Path(root) / INDEX_FILE
    if not path.is_file():
        raise FgDrakeError(f"dataset index {path} is missing (is {root} a SimTaskGrasp dataset?)")
    try:
        payload = json.loads(path.read_text())
    except json.JSONDecodeError as error:
        raise FgDrakeError(f"dataset index {path} is not valid JSON: {error}") from error
    if not isinstance(payload, dict) or payload.get("format") != FORMAT_NAME:
        raise FgDrakeError(f"{path}: key 'format' must be '{FORMAT_NAME}'")
    if payload.get("version") != FORMAT_VERSION:
        raise FgDrakeError(f"{path}: key 'version' is {payload.get('version')!r}, this reader knows {FORMAT_VERSION}")
    try:
        tasks = tuple(str(task) for task in payload["tasks"])
        records = tuple(
            InstanceRecord(str(item["class"]), str(item["instance"]), str(item["shard"]))
            for item in payload["instances"]
        )
    except (KeyError, TypeError) as error:
        raise FgDrakeError(f"{path}: missing or malformed key {error}") from error
    return DatasetIndex(Path(root), tasks, records)
