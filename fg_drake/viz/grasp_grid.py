"""A picture of the best grasps: one row per object, its cloud and its top-k grasps as 2F-85 outlines coloured
by score (the same outline and viridis colours the meshcat view uses, fg_drake/viz/grasps.py).

Each panel holds one grasp, drawn over the object's cloud in 3-D, best first, so that grasps on the same part
do not hide each other. ``plot_dataset_grasps`` draws SimTaskGrasp instances straight from their shards (the
sampler's scores, or one task's ground-truth labels), for docs and notebooks.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fg_drake.errors import FgDrakeError
from fg_drake.grasping.candidates import GraspCandidate
from fg_drake.viz.grasps import SCORE_COLORMAP, grasp_segments, score_colors

MAX_CLOUD_POINTS = 1500  # per panel: enough to read the shape, few enough to keep the figure light


@dataclass(frozen=True)
class ObjectGrasps:
    """One row of the grid: a title, the object's cloud (N x 3) and its grasps, all in one frame.

    ``scores`` (in [0, 1], one per grasp) rank and colour the grasps; None uses each candidate's own score.
    """

    name: str
    points: np.ndarray
    grasps: Sequence[GraspCandidate]
    scores: Sequence[float] | np.ndarray | None = None

    def ranked(self, k: int) -> tuple[list[GraspCandidate], np.ndarray]:
        """The ``k`` best grasps and their scores, best first."""
        scores = np.asarray([g.score for g in self.grasps] if self.scores is None else self.scores, float)
        if len(scores) != len(self.grasps):
            raise FgDrakeError(f"{self.name}: {len(scores)} scores for {len(self.grasps)} grasps")
        order = np.argsort(-scores, kind="stable")[:k]
        return [self.grasps[i] for i in order], scores[order]


def _check_points(row: ObjectGrasps) -> np.ndarray:
    points = np.asarray(row.points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
        raise FgDrakeError(f"{row.name}: the cloud must be a non-empty N x 3 array, got shape {points.shape}")
    return points


def _set_equal_box(ax, points: np.ndarray) -> None:
    low, high = points.min(axis=0), points.max(axis=0)
    center, half = (low + high) / 2, max(float((high - low).max()) / 2, 1e-3)
    for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), center):
        set_lim(c - half, c + half)
    ax.set_box_aspect((1.0, 1.0, 1.0))


def plot_top_grasps(objects_and_grasps: Sequence[ObjectGrasps], out_png: Path | str, k: int = 5,
                    elevation_deg: float = 25.0, azimuth_deg: float = -60.0, seed: int = 0) -> Path:
    """Write the grid to ``out_png``: a row per object, a column per rank (1 = best), a colour bar of the score.

    The axes of every panel span the cloud and the drawn grasps equally, so shapes are not distorted.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    if k < 1:
        raise FgDrakeError(f"plot_top_grasps: k must be at least 1, got {k}")
    rows = list(objects_and_grasps)
    if not rows:
        raise FgDrakeError("plot_top_grasps: no objects to draw")
    rng = np.random.default_rng(seed)
    figure = plt.figure(figsize=(2.3 * k + 0.8, 2.4 * len(rows)))
    for r, row in enumerate(rows):
        points = _check_points(row)
        if len(points) > MAX_CLOUD_POINTS:
            points = points[rng.choice(len(points), MAX_CLOUD_POINTS, replace=False)]
        grasps, scores = row.ranked(k)
        colors = score_colors(scores) if len(grasps) else np.zeros((0, 4))
        for c in range(k):
            ax = figure.add_subplot(len(rows), k, r * k + c + 1, projection="3d")
            ax.scatter(*points.T, s=1.0, c="0.45", alpha=0.5, depthshade=False, linewidths=0)
            extent = [points]
            if c < len(grasps):
                start, end = grasp_segments(grasps[c])
                for a, b in zip(start, end):
                    ax.plot(*np.stack([a, b]).T, color=colors[c], linewidth=2.2)
                extent += [start, end]
                ax.set_title(f"#{c + 1}  score {scores[c]:.2f}", fontsize=8)
            else:
                ax.set_title(f"#{c + 1}  (no grasp)", fontsize=8, color="0.5")
            _set_equal_box(ax, np.concatenate(extent))
            ax.view_init(elev=elevation_deg, azim=azimuth_deg)
            ax.set_xticks([]), ax.set_yticks([]), ax.set_zticks([])
            if c == 0:
                ax.text2D(-0.05, 0.5, row.name, transform=ax.transAxes, rotation=90, va="center", ha="center",
                          multialignment="center", fontsize=8)
    figure.subplots_adjust(left=0.06, right=0.9, bottom=0.02, top=0.95, wspace=0.02, hspace=0.12)
    bar_axes = figure.add_axes((0.92, 0.15, 0.015, 0.7))
    figure.colorbar(ScalarMappable(Normalize(0.0, 1.0), SCORE_COLORMAP), cax=bar_axes, label="score")
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out_png, dpi=100)
    plt.close(figure)
    return out_png


def shard_grasps(shard, task: str | None = None, scores: Sequence[float] | np.ndarray | None = None
                 ) -> ObjectGrasps:
    """A SimTaskGrasp shard (fg_drake.learning.dataset_format.InstanceShard) as a grid row, in the object frame.

    Scores: ``scores`` when given (e.g. an evaluator's), else with ``task`` the ground-truth label of that task
    (1 compatible, 0 not; unlabelled grasps left out), else the task-agnostic sampler's scores.
    """
    name = f"{shard.class_name} ({shard.instance_id})"
    if scores is not None:
        values = np.asarray(scores, dtype=float)
        if len(values) != len(shard.X_OG):
            raise FgDrakeError(f"{shard.instance_id}: {len(values)} scores for {len(shard.X_OG)} grasps")
    elif task is not None:
        if task not in shard.tasks:
            raise FgDrakeError(f"{shard.instance_id}: task '{task}' is not a column of the dataset "
                               f"({', '.join(shard.tasks)})")
        labels = shard.labels[:, list(shard.tasks).index(task)].astype(float)
        values, name = np.where(labels >= 0, labels, np.nan), f"{name}: {task}"
    else:
        values = np.asarray(shard.sampler_scores, dtype=float)
    grasps = [GraspCandidate(np.asarray(shard.X_OG[i], float), float(shard.widths[i]), float(values[i]),
                             np.zeros((2, 3))) for i in np.flatnonzero(np.isfinite(values))]
    return ObjectGrasps(name, shard.fused_cloud, grasps)


def plot_dataset_grasps(dataset: Path | str, instance_ids: Sequence[str], out_png: Path | str, k: int = 5,
                        task: str | None = None) -> Path:
    """The top-k grasps of some SimTaskGrasp instances, read from their shards (see ``shard_grasps``)."""
    from fg_drake.learning.dataset_format import read_index, read_shard

    index = read_index(Path(dataset))
    records = {record.instance_id: record for record in index.instances}
    unknown = [i for i in instance_ids if i not in records]
    if unknown:
        raise FgDrakeError(f"{dataset}: no instance '{unknown[0]}' in index.json")
    shards = [read_shard(Path(dataset), records[i], index.tasks) for i in instance_ids]
    return plot_top_grasps([shard_grasps(s, task) for s in shards], out_png, k)
