"""Resting poses of an object on a table, so that scenarios place objects as they would lie after a drop."""

from __future__ import annotations

import hashlib
import os
import zipfile

import numpy as np
import trimesh

from fg_drake.objects.model import AnnotatedObject
from fg_drake.paths import user_cache_dir

PROBABILITY_TIE = 1e-6  # drop probabilities this close are one tie (mirror poses differ by under 1e-9)
DOWN_DECIMALS = 3  # rounding of the down direction that orders tied poses (theirs differ by >= 0.016 in the catalog)


def stable_poses(obj: AnnotatedObject, n_max: int = 5, seed: int = 0) -> list[tuple[np.ndarray, float]]:
    """Up to ``n_max`` poses X_TO (4x4) that rest the object on the table plane z_T = 0, most probable first.

    T is a frame on the table top (+z_T up); the object's lowest point touches z_T = 0 and its centre of mass
    lies above the origin of T, so a scenario only adds its own placement (x, y, yaw). Probabilities are
    trimesh's quasi-static drop probabilities, renormalised over the poses returned.
    """
    if n_max < 1:
        raise ValueError(f"n_max must be positive, got {n_max}")
    mesh = obj.combined_mesh()
    transforms, probabilities = _drop_poses(mesh, seed)
    order = canonical_order(transforms, probabilities)[:n_max]
    if len(order) == 0:  # degenerate hull (no facet to rest on): keep the canonical pose
        return [(_resting(mesh, np.eye(4)), 1.0)]
    total = float(np.sum(np.asarray(probabilities)[order]))
    return [(_resting(mesh, transforms[i]), float(probabilities[i]) / total) for i in order]


def canonical_order(transforms: np.ndarray, probabilities: np.ndarray) -> list[int]:
    """Pose indices, most probable first, in an order that does not depend on the machine.

    A symmetric object's mirror poses have the same drop probability up to the last bits (about half the catalog
    instances have such ties, most of them differing by under 1e-9), and which bits those are depends on the
    machine's floating point. Sorting on them made the poses' order, and with it the trials' draws and
    ``n_max``'s cut, machine-dependent. Probabilities within ``PROBABILITY_TIE`` of the tie's largest count as
    equal, and tied poses are ordered by the direction that points down in the object's frame, rounded.
    """
    probabilities = np.asarray(probabilities, dtype=float)
    by_probability = np.argsort(-probabilities, kind="stable")
    groups, rank, leader = np.empty(len(probabilities), dtype=int), -1, np.inf
    for i in by_probability:
        if leader - probabilities[i] > PROBABILITY_TIE:
            rank, leader = rank + 1, probabilities[i]
        groups[i] = rank
    down = np.round(-np.asarray(transforms, dtype=float).reshape(-1, 4, 4)[:, 2, :3], DOWN_DECIMALS)
    return sorted(range(len(probabilities)), key=lambda i: (groups[i], *down[i]))


def _resting(mesh: trimesh.Trimesh, X_TO: np.ndarray) -> np.ndarray:
    """X_TO shifted so the posed mesh's lowest vertex is on z_T = 0 and its centre of mass above T's origin."""
    X = np.array(X_TO, dtype=float)
    p_TScm = trimesh.transform_points([mesh.center_mass], X)[0]
    X[:2, 3] -= p_TScm[:2]
    X[2, 3] -= float(trimesh.transform_points(mesh.vertices, X)[:, 2].min())
    return X


def _drop_poses(mesh: trimesh.Trimesh, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """trimesh's stable poses and probabilities, kept on disk by the mesh's content: they take seconds per
    mesh, and every trial's scene and every grounding prototype needs them."""
    digest = hashlib.sha256()
    for part in (mesh.vertices, mesh.faces, mesh.center_mass):
        digest.update(np.ascontiguousarray(part).tobytes())
    digest.update(f"{seed} {trimesh.__version__}".encode())
    path = user_cache_dir() / "stable_poses" / f"{digest.hexdigest()}.npz"
    try:
        with np.load(path) as stored:
            return stored["transforms"], stored["probabilities"]
    except (OSError, KeyError, ValueError, zipfile.BadZipFile):  # not cached yet, or a torn file: compute again
        pass
    transforms, probabilities = trimesh.poses.compute_stable_poses(mesh, center_mass=mesh.center_mass, seed=seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.stem}.{os.getpid()}.tmp.npz")
    np.savez(tmp, transforms=np.asarray(transforms, dtype=float).reshape(-1, 4, 4),
             probabilities=np.asarray(probabilities, dtype=float))
    tmp.replace(path)
    return transforms, probabilities
