"""Grasp candidates: a pose of the grasp frame G (fg_drake/grasping/gripper.py) plus an opening width.

G's origin is midway between the pads, +z_G the approach axis and +-x_G the closing axis. A candidate is
stored in the frame its pose is expressed in (W from the sampler); ``expressed_in`` moves it to another
frame, e.g. an object frame O with X_OW = inverse(X_WO).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from fg_drake.perception.cloud import as_matrix


@dataclass(frozen=True)
class GraspCandidate:
    """A sampled grasp. ``X_WG`` (4 x 4) is the pose of G in the frame the candidate lives in (W unless it
    was moved with ``expressed_in``); ``width`` the pre-grasp opening (m); ``score`` the sampler's stability
    score in [0, 1]; ``contacts`` (2 x 3) the expected pad contacts, row 0 the seed point on the seen surface,
    row 1 the opposite one; ``inferred`` says that row 1 was inferred, not seen. ``edge`` marks an edge pinch
    (a top-down grasp of a low object's two side walls near the table): both rows are then inferred walls.
    """

    X_WG: np.ndarray
    width: float
    score: float
    contacts: np.ndarray
    inferred: bool = False
    edge: bool = False

    @property
    def position(self) -> np.ndarray:
        """Origin of G (midway between the pads)."""
        return self.X_WG[:3, 3]

    @property
    def approach(self) -> np.ndarray:
        """+z_G, the direction the hand moves in to reach the grasp."""
        return self.X_WG[:3, 2]

    @property
    def closing_axis(self) -> np.ndarray:
        """+x_G, the line the pads close along."""
        return self.X_WG[:3, 0]

    def expressed_in(self, X_FW: Any) -> GraspCandidate:
        """The same grasp with its pose and contacts in frame F, given X_FW (4 x 4 or RigidTransform)."""
        matrix = as_matrix(X_FW)
        contacts = self.contacts @ matrix[:3, :3].T + matrix[:3, 3]
        return replace(self, X_WG=matrix @ self.X_WG, contacts=contacts)


def stack_poses(candidates: Sequence[GraspCandidate]) -> np.ndarray:
    """All poses as one (K, 4, 4) array (for batched evaluation and drawing)."""
    return np.array([c.X_WG for c in candidates]).reshape(-1, 4, 4)


def expressed_in(candidates: Sequence[GraspCandidate], X_FW: Any) -> list[GraspCandidate]:
    """Every candidate moved to frame F (see ``GraspCandidate.expressed_in``)."""
    return [c.expressed_in(X_FW) for c in candidates]
