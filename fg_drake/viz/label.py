"""Text labels in meshcat. Meshcat has no text primitive, so the text is drawn into a PNG with matplotlib and
shown on a small card: an embedded glTF (trimesh) passed to meshcat in memory as a pydrake Mesh.

The card's frame T sits at the middle of its bottom edge: the text reads along +x_T with +z_T up. It has a
face toward -y_T and one toward +y_T, each mapped so that the text reads left to right from its side.
"""

from __future__ import annotations

import io

import numpy as np
import trimesh
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image
from pydrake.common import MemoryFile
from pydrake.geometry import InMemoryMesh, Mesh, Meshcat
from pydrake.math import RigidTransform

LINE_HEIGHT = 0.018  # m of card height per text line
# glTF is +y up and Drake turns glTF meshes +pi/2 about x into its +z-up frames; author the card pre-turned.
GLTF_FROM_DRAKE = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
FONT_SIZE = 28  # pt at 100 dpi: sharp enough for a card a few centimetres tall


def label_png(text: str) -> bytes:
    """``text`` (newlines allowed) as dark type on a light card, cropped to the text, as PNG bytes."""
    figure = Figure(dpi=100)
    FigureCanvasAgg(figure)
    style = {"fontsize": FONT_SIZE, "fontweight": "bold", "color": "#1a1a1a", "linespacing": 1.2}
    figure.text(0.5, 0.5, text, ha="center", va="center", **style)
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", facecolor="#f4f4ee", bbox_inches="tight", pad_inches=0.08)
    return buffer.getvalue()


def _card(image: Image.Image, height: float) -> trimesh.Trimesh:
    """Two back-to-back quads of the image's aspect, ``height`` tall, bottom edge centred on T's origin."""
    half = height * image.width / image.height / 2
    corners = np.array([[-half, 0.0, 0.0], [half, 0.0, 0.0], [half, 0.0, height], [-half, 0.0, height]])
    uv_front = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    uv_back = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    faces = np.array([[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6]])  # first pair faces -y_T, second +y_T
    material = trimesh.visual.material.PBRMaterial(
        baseColorTexture=image,
        emissiveTexture=image,  # readable whatever the lighting
        emissiveFactor=[1.0, 1.0, 1.0],
        metallicFactor=0.0,
        roughnessFactor=1.0,
    )
    visual = trimesh.visual.TextureVisuals(uv=np.vstack([uv_front, uv_back]), material=material)
    vertices = np.vstack([corners, corners]) @ GLTF_FROM_DRAKE.T
    return trimesh.Trimesh(vertices, faces, visual=visual, process=False)


def label_mesh(text: str, line_height: float = LINE_HEIGHT) -> Mesh:
    """The card for ``text`` as an in-memory glTF mesh, ``line_height`` metres per line."""
    image = Image.open(io.BytesIO(label_png(text))).convert("RGB")
    card = _card(image, line_height * (text.count("\n") + 1))
    files = trimesh.exchange.gltf.export_gltf(trimesh.Scene(card), embed_buffers=True)
    gltf = files["model.gltf"].decode()
    return Mesh(InMemoryMesh(mesh_file=MemoryFile(gltf, ".gltf", "label.gltf")))


def draw_label(
    meshcat: Meshcat, path: str, text: str, X_WT: RigidTransform, line_height: float = LINE_HEIGHT
) -> None:
    """Show ``text`` on a card whose bottom-centre frame T is at ``X_WT``."""
    meshcat.SetObject(path, label_mesh(text, line_height))
    meshcat.SetTransform(path, X_WT)


def label_pose_above(bounds: np.ndarray, clearance: float = 0.02) -> RigidTransform:
    """X_WT for a card ``clearance`` above the top centre of axis-aligned ``bounds`` (2 x 3, min then max)."""
    bounds = np.asarray(bounds, dtype=float)
    center = bounds.mean(axis=0)
    return RigidTransform([center[0], center[1], bounds[1, 2] + clearance])
