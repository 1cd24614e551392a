"""The picture in docs/frames.md: the 2F-85 hand with its frames E (= B), T and G, and the control points.

Run ``python -m fg_drake.viz.frames_figure docs/frames.png`` to redraw it from fg_drake/grasping/gripper.py.
"""

from __future__ import annotations

import sys
from itertools import product
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from fg_drake.grasping import gripper

AXIS_LENGTH = 0.04
AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")


def _box_edges(center: np.ndarray, size: np.ndarray) -> list[np.ndarray]:
    corners = np.array([center + size / 2 * np.array(s) for s in product((-1, 1), repeat=3)])
    return [np.stack([corners[i], corners[j]]) for i in range(8) for j in range(i + 1, 8)
            if np.sum(np.abs(corners[i] - corners[j]) > 1e-12) == 1]


def plot_gripper_frames(out_png: Path | str, width: float = gripper.MAX_OPENING) -> Path:
    """Draw the hand (collision boxes) in B coordinates with the frames B/E, T, G and the six control points."""
    figure = plt.figure(figsize=(6, 6))
    axes = figure.add_subplot(projection="3d")
    to_B = np.array([0.0, 0.0, gripper.PAD_CENTER_Z])  # G's origin in B
    for box in gripper.collision_boxes(width):
        for edge in _box_edges(box.center + to_B, box.size):
            axes.plot(*edge.T, color="0.45", linewidth=0.8)
    frames = {"B = E (flange)": 0.0, "T (tool, 0.120 m)": gripper.TOOL_FRAME_Z, "G (grasp, 0.130 m)": gripper.PAD_CENTER_Z}
    for k, (name, z) in enumerate(frames.items()):
        origin = np.array([0.0, 0.0, z])
        for axis, color in enumerate(AXIS_COLORS):
            tip = origin + AXIS_LENGTH * np.eye(3)[axis]
            axes.plot(*np.stack([origin, tip]).T, color=color, linewidth=2)
        axes.text(-0.075, 0.0, z, name, fontsize=8, ha="right")
    points = gripper.control_points() + to_B
    axes.scatter(*points.T, color="tab:purple", s=25, depthshade=False, label="control points")
    axes.set_xlabel("x_B (closing) [m]")
    axes.set_ylabel("y_B [m]")
    axes.set_zlabel("z_B (approach) [m]")
    axes.set_box_aspect((1, 1, 1.4))
    axes.set_xlim(-0.09, 0.09)
    axes.set_ylim(-0.09, 0.09)
    axes.set_zlim(-0.01, 0.19)
    axes.view_init(elev=18, azim=-62)
    axes.set_title("Robotiq 2F-85 as modelled: frames (x red, y green, z blue)", fontsize=9)
    axes.legend(loc="upper right", fontsize=8)
    out_png = Path(out_png)
    figure.savefig(out_png, dpi=130, bbox_inches="tight")
    plt.close(figure)
    return out_png


if __name__ == "__main__":
    print(plot_gripper_frames(sys.argv[1] if len(sys.argv) > 1 else "docs/frames.png"))
