"""The SimTaskGrasp builder: render, fuse, sample and label every catalog instance into the on-disk format.

Per instance (frame O, metres, the object resting on a table plane z_O = 0): with ``pose: canonical`` O is
the object's own frame (upright as modelled); with ``pose: resting`` the object is first turned into one of its
resting poses, drawn by their drop probabilities as a trial draws them (a mug on its side, a bowl upside down),
and O is that pose's table frame.
1. ``views`` RGB-D views from :func:`fg_drake.objects.render.render_views`; each depth image gets the D435
   stereo noise (:func:`fg_drake.perception.cloud.add_depth_noise`) and is back-projected into O. A view's
   cloud is its single-view ``partial`` cloud; its normals (local PCA) face that view's camera, so the union
   of the views is a fused cloud with outward normals, voxel-averaged (TaskGrasp's fused representation).
2. ``grasp_cloud: fused`` (TaskGrasp's way): the antipodal sampler runs on the fused cloud with the table at
   z = 0; 25 grasps are a farthest-point subset of its candidates. ``grasp_cloud: views`` (the trials' way):
   it runs, as in a trial, on each single view from the wrist camera's elevation (``grasp_min_elevation_deg``
   and up), keeps each view's farthest-point subset, and 25 grasps are a farthest-point subset of their
   union; an evaluator trained on them ranks the kind of candidates a robot sees (the fused cloud's include
   grasps no single view offers). Too few table grasps (flat objects: forks, books) are topped up from the
   fused cloud, then from a pass with no table (the object as held clear of it), labelled without it.
3. Each grasp is closed once on the true meshes (:class:`fg_drake.grasping.ground_truth.GraspLabeler`) and
   labelled for every task; an incompatible class-task pair has only negatives. Whether the close is stable is
   kept per grasp too (TaskGrasp labels only stable grasps; evaluation and training can keep to those).
4. RGB views are stored as square crops around the object's silhouette, resized to ``crop`` pixels.
5. Every stored cloud point keeps the part it was rendered on (the label image at its pixel; a fused point, a
   voxel average, takes its nearest view point's), with the parts each task's rule holds: the per-point form of
   the labels (dataset_format.PointParts). It keeps its rendered colour the same way (the colour image at its
   pixel; a fused point its nearest view point's): TaskGrasp's clouds are XYZRGB.

Instances are independent, so the build runs as Ray tasks (or serially with ``workers=0``). Shards are
written atomically and the build configuration is kept in ``build.json``: a rerun skips every instance whose
shard reads back valid, reports and rebuilds corrupt ones, and refuses to mix in a different configuration.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from fg_drake.errors import FgDrakeError
from fg_drake.learning.dataset_format import (
    SHARD_DIR,
    SPLITS_FILE,
    InstanceRecord,
    InstanceShard,
    PointParts,
    read_index,
    read_shard,
    write_index,
    write_shard,
)
from fg_drake.ray_cluster import check_reachable, init_ray
from fg_drake.vocabulary import TASKS, slug

if TYPE_CHECKING:
    from fg_drake.objects.annotations import AnnotationTable
    from fg_drake.objects.model import AnnotatedObject

BUILD_FILE = "build.json"
TABLE_Z = 0.0  # the table plane in O: the object rests on it (upright or in its drawn resting pose)
GRASP_CLOUDS = ("fused", "views")  # where the dataset's grasps are sampled (BuildConfig.grasp_cloud)
POSES = ("canonical", "resting")  # how each instance lies on the table (BuildConfig.pose)


@dataclass(frozen=True)
class BuildConfig:
    """What every shard of one dataset is built with (recorded in build.json; a resume must match it)."""

    views: int = 24  # rendered views: RGB crops and single-view clouds share the cameras
    width: int = 160  # render size of every view (pixels)
    height: int = 120
    crop: int = 128  # side of the stored square RGB crops (pixels)
    voxel: float = 0.003  # m, voxel of the fused cloud
    max_fused_points: int = 4096
    max_partial_points: int = 1024  # per view
    grasps: int = 25
    grasp_cloud: str = "fused"  # fused: sample on the fused cloud | views: on single views, as a trial does
    grasp_min_elevation_deg: float = 60.0  # views mode: the views sampled (the trials' wrist camera: ~67 deg)
    pose: str = "canonical"  # canonical: upright as modelled | resting: a resting pose drawn as a trial does
    seed: int = 0  # noise, sampler and subsampling draws (the catalog's own seed stays 0)

    def __post_init__(self) -> None:
        for name in ("views", "width", "height", "crop", "max_fused_points", "max_partial_points", "grasps"):
            if getattr(self, name) < 1:
                raise FgDrakeError(f"dataset build: '{name}' must be >= 1, got {getattr(self, name)}")
        if self.voxel <= 0:
            raise FgDrakeError(f"dataset build: 'voxel' must be > 0 m, got {self.voxel}")
        for name, allowed in (("grasp_cloud", GRASP_CLOUDS), ("pose", POSES)):
            if getattr(self, name) not in allowed:
                raise FgDrakeError(f"dataset build: '{name}' must be one of {', '.join(allowed)}, "
                                   f"got {getattr(self, name)!r}")


@dataclass(frozen=True)
class Job:
    """One instance to build: catalog class and instance number."""

    class_name: str
    instance: int

    @property
    def record(self) -> InstanceRecord:
        instance_id = f"{slug(self.class_name)}_{self.instance:03d}"  # the catalog's id scheme
        return InstanceRecord(self.class_name, instance_id, f"{SHARD_DIR}/{instance_id}.npz")


@dataclass
class BuildReport:
    """What a build did: seconds per newly built instance, skipped (valid already) and rebuilt ones."""

    root: Path
    built: dict[str, float] = field(default_factory=dict)
    skipped: list[str] = field(default_factory=list)
    corrupt: dict[str, str] = field(default_factory=dict)  # instance id -> why its old shard was refused
    wall_seconds: float = 0.0
    splits_note: str | None = None  # why splits.json was not written (too few units), else None


# --------------------------------------------------------------------------------------------- one instance


def _rng(config: BuildConfig, job: Job, stream: int) -> np.random.Generator:
    from zlib import crc32

    return np.random.default_rng([config.seed, crc32(job.class_name.encode()), job.instance, stream])


def _posed(obj: AnnotatedObject, config: BuildConfig, job: Job) -> AnnotatedObject:
    """The instance as it lies on the table: upright, or in a resting pose drawn by drop probability."""
    from fg_drake.objects.stable_poses import stable_poses

    if config.pose == "canonical":
        return obj
    poses = stable_poses(obj)
    weights = np.array([probability for _, probability in poses])
    X_TO = poses[_rng(config, job, 2).choice(len(poses), p=weights / weights.sum())][0]
    return replace(obj, parts={name: mesh.copy().apply_transform(X_TO) for name, mesh in obj.parts.items()})


def _square_crop(rgb: np.ndarray, mask: np.ndarray, K: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """A square window around the silhouette (10 % margin, kept inside the image), resized to ``size``;
    returns the crop and its camera matrix."""
    from PIL import Image

    height, width = mask.shape
    rows, cols = np.nonzero(mask)
    if len(rows) == 0:
        rows, cols = np.array([0, height - 1]), np.array([0, width - 1])
    side = int(min(max(np.ptp(rows), np.ptp(cols)) * 1.1 + 2, height, width))
    top = int(np.clip((rows.min() + rows.max() - side) // 2, 0, height - side))
    left = int(np.clip((cols.min() + cols.max() - side) // 2, 0, width - side))
    window = Image.fromarray(rgb[top : top + side, left : left + side])
    crop = np.asarray(window.resize((size, size), Image.Resampling.BILINEAR), dtype=np.uint8)
    s = size / side  # pixel centres: u' = (u - left + 0.5) s - 0.5
    K_crop = np.array(K, dtype=float)
    K_crop[0, 0] *= s
    K_crop[1, 1] *= s
    K_crop[0, 2] = (K[0, 2] - left + 0.5) * s - 0.5
    K_crop[1, 2] = (K[1, 2] - top + 0.5) * s - 0.5
    return crop, K_crop


def _subset(count_of: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """Indices of a random subset of ``count`` of ``count_of`` points, in order (all when there are fewer)."""
    return np.arange(count_of) if count_of <= count else np.sort(rng.choice(count_of, count, replace=False))


def _fused(points: list[np.ndarray], normals: list[np.ndarray], voxel: float) -> tuple[np.ndarray, np.ndarray]:
    """Voxel-averaged union of the views' points and (camera-facing, hence outward) normals."""
    import open3d as o3d

    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.concatenate(points)))
    cloud.normals = o3d.utility.Vector3dVector(np.concatenate(normals))
    coarse = cloud.voxel_down_sample(voxel)
    fused_normals = np.asarray(coarse.normals)
    keep = np.linalg.norm(fused_normals, axis=1) > 1e-6
    return np.asarray(coarse.points)[keep], fused_normals[keep] / np.linalg.norm(fused_normals[keep], axis=1)[:, None]


def _pose_key(X: np.ndarray) -> bytes:
    return np.round(X[:3], 6).tobytes()


def _grasps(points: np.ndarray, normals: np.ndarray, count: int, rng: np.random.Generator,
            taken: set[bytes] | None = None) -> list[tuple]:
    """(candidate, table_z or None) for ``count`` grasps not in ``taken``: FPS over the table pass, topped
    up without the table."""
    from fg_drake.grasping.sampler import AntipodalSampler, SamplerConfig, farthest_subset

    sampler = AntipodalSampler(SamplerConfig(num_grasps=count))
    scale = sampler.config.fps_approach_scale
    taken = set() if taken is None else set(taken)
    fresh = [c for c in sampler.sample_all(points, normals, points, TABLE_Z, rng) if _pose_key(c.X_WG) not in taken]
    on_table = farthest_subset(fresh, count, scale)
    chosen = [(candidate, TABLE_Z) for candidate in on_table]
    if len(chosen) < count:
        below = TABLE_Z - 1.0  # a plane a metre down: no table in reach of the hand
        taken |= {_pose_key(candidate.X_WG) for candidate in on_table}  # table grasps stay valid without it
        lifted = [c for c in sampler.sample_all(points, normals, points, below, rng) if _pose_key(c.X_WG) not in taken]
        chosen += [(candidate, None) for candidate in farthest_subset(lifted, count - len(chosen), scale)]
    return chosen


def _elevation_deg(X_OC: np.ndarray, center: np.ndarray) -> float:
    offset = X_OC[:3, 3] - center
    return float(np.rad2deg(np.arcsin(offset[2] / np.linalg.norm(offset))))


def _view_grasps(views: list[tuple[np.ndarray, np.ndarray]], count: int, rng: np.random.Generator) -> list[tuple]:
    """(candidate, TABLE_Z) for up to ``count`` grasps: each view's candidates as a trial's sampler returns
    them (its FPS subset, the view as the whole scene), then FPS over their union, best first."""
    from fg_drake.grasping.sampler import AntipodalSampler, SamplerConfig, farthest_subset

    sampler = AntipodalSampler(SamplerConfig())  # the trials' default sampler
    union = [c for points, normals in views if len(points) for c in sampler.sample(points, normals, points, TABLE_Z, rng)]
    union.sort(key=lambda c: -c.score)
    return [(candidate, TABLE_Z) for candidate in farthest_subset(union, count, sampler.config.fps_approach_scale)]


def _point_parts(obj: AnnotatedObject, table: AnnotationTable, tasks: tuple[str, ...], partial: list[np.ndarray],
                 parts: list[np.ndarray], kept: list[np.ndarray], fused: np.ndarray) -> PointParts | None:
    """The part of every stored point (view points: their pixel's; fused points: their nearest view point's)
    and the parts each task's rule holds; None for a class the table does not cover."""
    if obj.class_name not in table.rules:
        return None
    names = list(obj.parts)
    rules = [table.task_rule(obj.class_name, task) for task in tasks]
    seen, on_part = np.concatenate(partial).reshape(-1, 3), np.concatenate(parts)
    labelled = on_part >= 0
    fused_parts = (_nearest_view_values(seen[labelled], on_part[labelled], fused) if labelled.any()
                   else np.full(len(fused), -1))
    return PointParts(
        names=tuple(names),
        fused=fused_parts.astype(np.int8),
        partial=np.concatenate([p[k] for p, k in zip(parts, kept)]).astype(np.int8),
        grasp=np.array([[rule is not None and name in rule.grasp for rule in rules] for name in names]),
    )


def _nearest_view_values(seen: np.ndarray, values: np.ndarray, fused: np.ndarray) -> np.ndarray:
    """Each fused point's value (part, colour) taken from its nearest view point ``seen`` [M, 3]."""
    from scipy.spatial import cKDTree

    return values[cKDTree(seen).query(fused)[1]]


def build_instance(job: Job, config: BuildConfig, tasks: tuple[str, ...] = TASKS) -> InstanceShard:
    """Everything stored for one instance (see the module docstring); deterministic in (job, config)."""
    from fg_drake.grasping.ground_truth import TablePlane, labeler_for
    from fg_drake.objects.annotations import default_table
    from fg_drake.objects.catalog import generate
    from fg_drake.objects.render import render_views
    from fg_drake.perception.cloud import Intrinsics, add_depth_noise, depth_to_cloud
    from fg_drake.perception.segmentation import estimate_normals

    obj = _posed(generate(job.class_name, job.instance), config, job)
    noise, draws = _rng(config, job, 0), _rng(config, job, 1)
    partial, point_parts, colours, normals, crops, crop_K, poses = [], [], [], [], [], [], []
    for view in render_views(obj, config.views, config.width, config.height):
        K = view.K
        intrinsics = Intrinsics(K[0, 0], K[1, 1], K[0, 2], K[1, 2], config.width, config.height)
        cloud = depth_to_cloud(add_depth_noise(view.depth, K[0, 0], noise), intrinsics, view.X_OC)
        partial.append(cloud.points)
        point_parts.append(cloud.lookup(view.part_ids).astype(np.int8))  # view.part_names is list(obj.parts)
        colours.append(cloud.lookup(view.rgb)[:, :3].astype(np.uint8).reshape(-1, 3))
        normals.append(estimate_normals(cloud.points, view.X_OC[:3, 3]) if len(cloud) else np.zeros((0, 3)))
        crop, K_crop = _square_crop(view.rgb, view.part_ids >= 0, K, config.crop)
        crops.append(crop)
        crop_K.append(K_crop)
        poses.append(view.X_OC)
    fused, fused_normals = _fused(partial, normals, config.voxel)
    if len(fused) == 0:
        raise FgDrakeError(f"{job.record.instance_id}: no view of the object returned depth")
    if config.grasp_cloud == "views":
        center = obj.bounds().mean(axis=0)
        sampled = [(points, view_normals) for points, view_normals, X_OC in zip(partial, normals, poses)
                   if _elevation_deg(X_OC, center) >= config.grasp_min_elevation_deg]
        chosen = _view_grasps(sampled, config.grasps, draws)
    else:
        chosen = []
    if len(chosen) < config.grasps:
        taken = {_pose_key(candidate.X_WG) for candidate, _ in chosen}
        chosen += _grasps(fused, fused_normals, config.grasps - len(chosen), draws, taken)
    labeler = labeler_for(obj)
    labels = np.zeros((len(chosen), len(tasks)), dtype=np.int8)
    part_labels = np.zeros_like(labels)
    stable = np.zeros(len(chosen), dtype=bool)
    for g, (candidate, table_z) in enumerate(chosen):
        table_plane = None if table_z is None else TablePlane.level(table_z)  # topped-up grasps: no table
        contact = labeler.contact(candidate.X_WG, candidate.width, table_plane)
        stable[g] = contact.stable
        verdicts = [labeler.label(contact, task) for task in tasks]
        labels[g] = [verdict.positive for verdict in verdicts]
        part_labels[g] = [verdict.compatible for verdict in verdicts]
    table = default_table()
    compatible = np.array(
        [obj.class_name in table.rules and table.task_rule(obj.class_name, task) is not None for task in tasks]
    )
    kept = [_subset(len(points), config.max_partial_points, draws) for points in partial]
    offsets = np.concatenate([[0], np.cumsum([len(k) for k in kept])]).astype(np.int64)
    fused_kept = _subset(len(fused), config.max_fused_points, draws)
    return InstanceShard(
        class_name=obj.class_name,
        instance_id=obj.instance_id,
        tasks=tuple(tasks),
        fused_cloud=fused[fused_kept].astype(np.float32),
        partial_points=np.concatenate([points[k] for points, k in zip(partial, kept)]).astype(np.float32).reshape(-1, 3),
        partial_offsets=offsets,
        rgb=np.stack(crops),
        intrinsics=np.stack(crop_K),
        X_OC=np.stack(poses),
        X_OG=np.array([c.X_WG for c, _ in chosen], dtype=np.float64).reshape(-1, 4, 4),
        widths=np.array([c.width for c, _ in chosen], dtype=np.float32),
        sampler_scores=np.array([c.score for c, _ in chosen], dtype=np.float32),
        labels=labels,
        part_labels=part_labels,
        stable=stable,
        compatible=compatible,
        point_parts=_point_parts(obj, table, tuple(tasks), partial, point_parts, kept, fused[fused_kept]),
        fused_colours=_nearest_view_values(np.concatenate(partial).reshape(-1, 3), np.concatenate(colours),
                                           fused[fused_kept]),
        partial_colours=np.concatenate([c[k] for c, k in zip(colours, kept)]).reshape(-1, 3),
    )


def build_and_write(root: Path, job: Job, config: BuildConfig) -> tuple[InstanceRecord, float]:
    """Build one shard and write it; returns its index record and the seconds it took."""
    start = time.perf_counter()
    record = write_shard(root, build_instance(job, config))
    return record, time.perf_counter() - start


# ------------------------------------------------------------------------------------------------ the build


def catalog_jobs(classes: Iterable[str] | None = None, instances: int | None = None) -> list[Job]:
    """Jobs for ``instances`` instances (default: the catalog's) of each class (default: all classes)."""
    from fg_drake.objects.catalog import class_info, instances_per_class, list_classes

    names = list_classes() if classes is None else list(classes)
    for name in names:
        class_info(name)  # an unknown class is an FgDrakeError naming it before anything is built
    count = instances_per_class() if instances is None else instances
    if count < 1:
        raise FgDrakeError(f"dataset build: instances per class must be >= 1, got {count}")
    return [Job(name, i) for name in names for i in range(count)]


def _check_config(root: Path, config: BuildConfig) -> None:
    """Record the configuration, or refuse one that differs from the folder's earlier build."""
    path = root / BUILD_FILE
    wanted = asdict(config)
    if path.is_file():
        try:
            recorded = json.loads(path.read_text())["config"]
            defaults = asdict(BuildConfig())  # a setting added since that build was at its default then
            recorded = {k: recorded.get(k, defaults[k]) for k in wanted} | recorded
        except (json.JSONDecodeError, KeyError, TypeError, AttributeError) as error:
            raise FgDrakeError(f"{path} is not a build record ({error}); remove it to start over") from error
        if recorded != wanted:
            changed = sorted(k for k in wanted if recorded.get(k) != wanted[k])
            raise FgDrakeError(f"{root} was built with other settings ({', '.join(changed)} differ, see {path}); "
                               "build into a new folder or pass the recorded settings")
    root.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"config": wanted}, indent=1))


def pending_jobs(root: Path, jobs: list[Job], report: BuildReport) -> list[Job]:
    """The jobs whose shard is missing or does not read back valid (those are recorded as corrupt)."""
    todo = []
    for job in jobs:
        record = job.record
        if not (root / record.shard).is_file():
            todo.append(job)
            continue
        try:
            read_shard(root, record, TASKS)
            report.skipped.append(record.instance_id)
        except FgDrakeError as error:
            report.corrupt[record.instance_id] = str(error)
            todo.append(job)
    return todo


def _run_serial(root: Path, jobs: list[Job], config: BuildConfig, done: Callable[[str, float], None]) -> None:
    for job in jobs:
        done(*_finished(build_and_write(root, job, config)))


def _finished(result: tuple[InstanceRecord, float]) -> tuple[str, float]:
    record, seconds = result
    return record.instance_id, seconds


def _run_ray(root: Path, jobs: list[Job], config: BuildConfig, workers: int, address: str | None,
             done: Callable[[str, float], None]) -> None:
    import ray

    started_here = init_ray(workers, address)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(build_and_write)
        root_ref = str(root.resolve())
        waiting = [remote.remote(Path(root_ref), job, config) for job in jobs]
        while waiting:
            finished, waiting = ray.wait(waiting, num_returns=1)
            try:
                done(*_finished(ray.get(finished[0])))
            except ray.exceptions.RayTaskError as error:
                cause = error.as_instanceof_cause()
                raise cause if isinstance(cause, FgDrakeError) else FgDrakeError(str(error)) from error
    finally:
        if started_here:
            ray.shutdown()


def finish_dataset(root: Path, jobs: list[Job], seed: int) -> str | None:
    """Write index.json and splits.json for ``jobs``; returns why splits were not written, if they were not."""
    from fg_drake.learning.splits import make_splits, save_splits

    write_index(root, TASKS, [job.record for job in jobs])
    try:
        save_splits(root, make_splits(read_index(root), seed=seed), seed=seed)
    except FgDrakeError as error:  # a few-class test build cannot hold four class folds
        (root / SPLITS_FILE).unlink(missing_ok=True)
        return str(error)
    return None


def build_dataset(root: Path, jobs: list[Job], config: BuildConfig, workers: int = 0,
                  ray_address: str | None = None, progress: bool = True) -> BuildReport:
    """Build every job's shard under ``root`` (skipping valid ones), then the index and the splits.

    ``workers`` 0 builds in this process; otherwise Ray runs that many at once (or the cluster at
    ``ray_address``, whose head must answer a TCP connect within seconds).
    """
    from tqdm import tqdm

    if not jobs:
        raise FgDrakeError("dataset build: nothing to build (no classes selected)")
    if workers < 0:
        raise FgDrakeError(f"dataset build: --workers must be >= 0, got {workers}")
    if ray_address is not None:
        check_reachable(ray_address)  # before anything is written
    root = Path(root)
    _check_config(root, config)
    start = time.perf_counter()
    report = BuildReport(root)
    todo = pending_jobs(root, jobs, report)
    bar = tqdm(total=len(jobs), initial=len(jobs) - len(todo), desc="SimTaskGrasp", unit="instance",
               disable=not progress)
    for instance_id, why in report.corrupt.items():
        bar.write(f"rebuilding {instance_id}: {why}")

    def done(instance_id: str, seconds: float) -> None:
        report.built[instance_id] = seconds
        bar.set_postfix_str(f"{instance_id} {seconds:.1f} s")
        bar.update()

    try:
        if workers == 0 and ray_address is None:
            _run_serial(root, todo, config, done)
        else:
            _run_ray(root, todo, config, max(workers, 1), ray_address, done)
    finally:
        bar.close()
    report.splits_note = finish_dataset(root, jobs, config.seed)
    report.wall_seconds = time.perf_counter() - start
    return report
