"""Export an AnnotatedObject as a Drake SDF model, and recover its parts in rendered label images.

The model is one link whose body frame is the object frame O. Each part becomes one visual (an OBJ file in the
part's colour) and a few convex collision hulls from CoACD, marked compliant hydroelastic so that SAP grasps
them with a pressure field rather than a few point contacts. Inertia comes from the meshes themselves.

Drake labels a rendered pixel by its geometry's ``("label", "id")`` perception property, which the parser
sets to the body index for every visual. SDF has no tag for it, so after parsing :func:`assign_part_labels`
gives each part's visual its own label, using the part table written next to the SDF
(``<model>.parts.json``). Labels are ``first_label + part index``.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np
import trimesh

from fg_drake.errors import FgDrakeError
from fg_drake.objects.model import AnnotatedObject
from fg_drake.paths import user_cache_dir
from fg_drake.vocabulary import slug

FRICTION = 0.5  # object-surface Coulomb friction; the ground-truth friction cone uses the same value
HYDROELASTIC_MODULUS = 1.0e7  # Pa: stiff rubber; the SAP squeeze test holds a 0.3 kg cup at 20 N per pad
HUNT_CROSSLEY_DISSIPATION = 5.0  # s/m
HULL_THRESHOLD = 0.06  # CoACD concavity threshold: coarse enough to keep the hull count small
MAX_HULLS_PER_PART = 16
CONVEX_ENOUGH = 0.97  # a piece filling this much of its convex hull is kept as that one hull
COACD_TIMEOUT_S = 120.0  # CoACD searches for minutes on a few meshes; past this the next fallback is tried
# A lighter search than CoACD's defaults (about 2x faster on a catalog mug, same hull count): collision hulls
# for grasping need not be tight to the millimetre.
_COACD_SEARCH = {
    "preprocess_resolution": 30,
    "resolution": 500,
    "mcts_nodes": 10,
    "mcts_iterations": 30,
    "mcts_max_depth": 2,
}
PART_LABEL_BASE = 1000  # default first label: above the body-index labels Drake gives other visuals
DEFAULT_PALETTE: tuple[tuple[float, float, float, float], ...] = (
    (0.84, 0.37, 0.30, 1.0),
    (0.30, 0.56, 0.80, 1.0),
    (0.40, 0.70, 0.35, 1.0),
    (0.92, 0.70, 0.25, 1.0),
    (0.60, 0.45, 0.75, 1.0),
    (0.45, 0.75, 0.75, 1.0),
)


@dataclass(frozen=True)
class PartEntry:
    """One row of the part table: the part's name, its visual's SDF name and its label offset."""

    name: str
    visual: str
    label_offset: int


def model_name(obj: AnnotatedObject) -> str:
    """The SDF model (and file) name of an instance: ``<class slug>_<instance slug>``."""
    return f"{slug(obj.class_name)}_{slug(str(obj.instance_id))}"


def part_color(obj: AnnotatedObject, index: int, part: str) -> tuple[float, float, float, float]:
    """The part's own colour, else a palette colour by part index so parts stay distinguishable."""
    return tuple(obj.color_rgba.get(part, DEFAULT_PALETTE[index % len(DEFAULT_PALETTE)]))


def part_table(obj: AnnotatedObject) -> list[PartEntry]:
    """The part order that fixes visual names and label offsets (the order of ``obj.parts``)."""
    return [PartEntry(name, f"visual_{i}_{slug(name)}", i) for i, name in enumerate(obj.parts)]


def _cache_dir() -> Path:
    return user_cache_dir() / "coacd"


def _save_hulls(path: Path, pieces: list[tuple[np.ndarray, np.ndarray]]) -> None:
    arrays = {"count": np.array(len(pieces))}
    for i, (vertices, faces) in enumerate(pieces):
        arrays[f"v{i}"], arrays[f"f{i}"] = vertices, faces
    tmp = path.with_name(f"{path.stem}.{os.getpid()}.tmp.npz")
    np.savez(tmp, **arrays)
    tmp.replace(path)


def _load_hulls(path: Path) -> list[trimesh.Trimesh]:
    with np.load(path) as data:
        return [
            trimesh.Trimesh(data[f"v{i}"], data[f"f{i}"], process=False) for i in range(int(data["count"]))
        ]


def _decompose_isolated(mesh: trimesh.Trimesh, threshold: float, max_hulls: int, mode: str) -> list | None:
    """CoACD run in a child interpreter; None when it dies or takes longer than COACD_TIMEOUT_S.

    Reasons for the child: on some meshes CoACD aborts the whole interpreter with a failed C++ assertion or
    searches for minutes, and its library carries its own C++ runtime, which breaks Drake's SDF parser
    ("SDFormat Error [Param.cc") when loaded into a process before Drake.
    """
    with tempfile.TemporaryDirectory(prefix="fg_drake_coacd_") as folder:
        source, result = Path(folder) / "mesh.npz", Path(folder) / "hulls.npz"
        _save_hulls(source, [(np.asarray(mesh.vertices), np.asarray(mesh.faces))])
        command = [
            sys.executable,
            "-m",
            __name__,
            str(source),
            str(result),
            f"{threshold}",
            f"{max_hulls}",
            mode,
        ]
        # The child must import this same fg_drake, installed or not.
        root = str(Path(__file__).resolve().parents[2])
        env = {
            **os.environ,
            "PYTHONPATH": os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")])),
        }
        try:
            done = subprocess.run(
                command, capture_output=True, text=True, check=False, env=env, timeout=COACD_TIMEOUT_S
            )
        except subprocess.TimeoutExpired:
            return None
        if done.returncode != 0 or not result.is_file():
            return None
        return _load_hulls(result)


def _decompose_piece(piece: trimesh.Trimesh, threshold: float, max_hulls: int) -> list[trimesh.Trimesh]:
    """Convex pieces of one connected component: itself when already convex, else CoACD's decomposition with
    automatic, then manifold preprocessing, else (with a warning) its convex hull."""
    hull = piece.convex_hull
    if piece.volume >= CONVEX_ENOUGH * hull.volume:
        return [hull]
    for mode in ("auto", "on"):
        pieces = _decompose_isolated(piece, threshold, max_hulls, mode)
        if pieces:
            return [p.convex_hull for p in pieces]
    warnings.warn(f"CoACD failed on a {len(piece.faces)}-face piece; using its convex hull", stacklevel=3)
    return [hull]


def convex_hulls(
    mesh: trimesh.Trimesh, threshold: float = HULL_THRESHOLD, max_hulls: int = MAX_HULLS_PER_PART
) -> list[trimesh.Trimesh]:
    """Convex decomposition of one part, cached on disk by mesh content and parameters (re-export is instant).

    Each connected component is decomposed on its own (convex ones are kept whole), the non-convex ones
    sharing the part's budget of ``max_hulls``.
    """
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    digest.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    digest.update(f"{threshold}:{max_hulls}:{CONVEX_ENOUGH}:{sorted(_COACD_SEARCH.items())}".encode())
    path = _cache_dir() / f"{digest.hexdigest()[:32]}.npz"
    if path.is_file():
        return _load_hulls(path)
    components = mesh.split(only_watertight=False) if mesh.body_count > 1 else [mesh]
    concave = sum(c.volume < CONVEX_ENOUGH * c.convex_hull.volume for c in components)
    budget = max(2, max_hulls // max(concave, 1))
    hulls = [hull for c in components for hull in _decompose_piece(c, threshold, budget)]
    path.parent.mkdir(parents=True, exist_ok=True)
    _save_hulls(path, [(hull.vertices, hull.faces) for hull in hulls])
    return hulls


def _coacd_worker(source: str, result: str, threshold: str, max_hulls: str, mode: str) -> None:
    """Child side of :func:`_decompose_isolated`: read a mesh, write its CoACD pieces."""
    import coacd

    coacd.set_log_level("error")
    (mesh,) = _load_hulls(Path(source))
    pieces = coacd.run_coacd(
        coacd.Mesh(mesh.vertices, mesh.faces),
        threshold=float(threshold),
        max_convex_hull=int(max_hulls),
        preprocess_mode=mode,
        seed=0,
        **_COACD_SEARCH,
    )
    _save_hulls(Path(result), [(np.asarray(v), np.asarray(f)) for v, f in pieces])


def mass_properties(obj: AnnotatedObject) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass (kg), centre of mass p_OScm and inertia about it I_Scm_O (3x3) of the object's meshes."""
    mesh = obj.combined_mesh()
    volume = float(mesh.volume)
    if not np.isfinite(volume) or volume <= 0:
        raise FgDrakeError(f"object {model_name(obj)}: meshes enclose no volume ({volume:.3g} m^3)")
    mass = obj.total_mass()
    mesh.density = mass / volume
    return mass, np.asarray(mesh.center_mass), np.asarray(mesh.moment_inertia)


def _proximity_xml() -> str:
    return (
        "<drake:proximity_properties>"
        "<drake:compliant_hydroelastic/>"
        f"<drake:hydroelastic_modulus>{HYDROELASTIC_MODULUS:g}</drake:hydroelastic_modulus>"
        f"<drake:hunt_crossley_dissipation>{HUNT_CROSSLEY_DISSIPATION:g}</drake:hunt_crossley_dissipation>"
        f"<drake:mu_dynamic>{FRICTION:g}</drake:mu_dynamic>"
        f"<drake:mu_static>{FRICTION:g}</drake:mu_static>"
        "</drake:proximity_properties>"
    )


_INERTIA_ENTRIES = (("xx", 0, 0), ("xy", 0, 1), ("xz", 0, 2), ("yy", 1, 1), ("yz", 1, 2), ("zz", 2, 2))


def export_sdf(obj: AnnotatedObject, out_dir: str | Path) -> Path:
    """Write ``out_dir/<model>/<model>.sdf`` with its meshes and part table; returns the SDF path."""
    name = model_name(obj)
    folder = Path(out_dir) / name
    (folder / "hulls").mkdir(parents=True, exist_ok=True)
    mass, p_OScm, inertia = mass_properties(obj)
    elements: list[str] = []
    table = part_table(obj)
    hull_counts: dict[str, int] = {}
    for entry in table:
        mesh = obj.parts[entry.name]
        part_slug = entry.visual.removeprefix("visual_")
        mesh.export(folder / f"{part_slug}.obj", include_normals=True)
        rgba = " ".join(f"{c:g}" for c in part_color(obj, entry.label_offset, entry.name))
        elements.append(
            f'<visual name="{escape(entry.visual)}"><geometry><mesh><uri>{part_slug}.obj</uri></mesh>'
            f"</geometry><material><diffuse>{rgba}</diffuse></material></visual>"
        )
        hulls = convex_hulls(mesh)
        hull_counts[entry.name] = len(hulls)
        for k, hull in enumerate(hulls):
            hull.export(folder / "hulls" / f"{part_slug}_{k}.obj")
            elements.append(
                f'<collision name="collision_{part_slug}_{k}"><geometry><mesh>'
                f"<uri>hulls/{part_slug}_{k}.obj</uri><drake:declare_convex/></mesh></geometry>"
                f"{_proximity_xml()}</collision>"
            )
    inertial = (
        f"<inertial><pose>{p_OScm[0]:.9g} {p_OScm[1]:.9g} {p_OScm[2]:.9g} 0 0 0</pose><mass>{mass:.9g}</mass>"
        + "<inertia>"
        + "".join(f"<i{k}>{inertia[i, j]:.9g}</i{k}>" for k, i, j in _INERTIA_ENTRIES)
        + "</inertia></inertial>"
    )
    body = "\n      ".join([inertial, *elements])
    sdf = (
        '<?xml version="1.0"?>\n<sdf version="1.9" xmlns:drake="http://drake.mit.edu">\n'
        f'  <model name="{name}">\n    <link name="{name}">\n      {body}\n    </link>\n  </model>\n</sdf>\n'
    )
    sdf_path = folder / f"{name}.sdf"
    sdf_path.write_text(sdf)
    sidecar = {
        "class_name": obj.class_name,
        "instance_id": str(obj.instance_id),
        "annotated": obj.annotated,
        "body": name,
        "mass": mass,
        "p_OScm": p_OScm.tolist(),
        "parts": [
            {"name": e.name, "visual": e.visual, "label_offset": e.label_offset, "hulls": hull_counts[e.name]}
            for e in table
        ],
    }
    sidecar_path(sdf_path).write_text(json.dumps(sidecar, indent=2))
    return sdf_path


def sidecar_path(sdf_path: str | Path) -> Path:
    """The part table written next to an exported SDF."""
    sdf_path = Path(sdf_path)
    return sdf_path.with_name(sdf_path.stem + ".parts.json")


def read_part_table(sdf_path: str | Path) -> list[PartEntry]:
    """The part table of an exported SDF; a clear error when the sidecar is missing or malformed."""
    path = sidecar_path(sdf_path)
    try:
        rows = json.loads(path.read_text())["parts"]
        return [PartEntry(str(r["name"]), str(r["visual"]), int(r["label_offset"])) for r in rows]
    except FileNotFoundError:
        raise FgDrakeError(f"{path}: part table missing; re-export the object with export_sdf") from None
    except (KeyError, TypeError, ValueError, json.JSONDecodeError) as error:
        raise FgDrakeError(f"{path}: malformed part table ({error})") from None


def assign_part_labels(
    plant, scene_graph, model_instance, sdf_path: str | Path, first_label: int = PART_LABEL_BASE
) -> dict[int, str]:
    """Give each part's visual the render label ``first_label + offset``; returns label -> part name.

    Call after parsing ``sdf_path`` into ``plant`` (registered with ``scene_graph``) and before creating a
    context. Callers with several objects pass a distinct ``first_label`` per object.
    """
    from pydrake.geometry import PerceptionProperties, RenderLabel, Role

    table = read_part_table(sdf_path)
    if first_label < 0 or first_label + len(table) > RenderLabel.kMaxUnreserved:
        raise FgDrakeError(f"first_label {first_label} leaves no room for {len(table)} part labels")
    inspector = scene_graph.model_inspector()
    by_visual = {e.visual: e for e in table}
    labels: dict[int, str] = {}
    for body_index in plant.GetBodyIndices(model_instance):
        for geometry_id in plant.GetVisualGeometriesForBody(plant.get_body(body_index)):
            entry = by_visual.get(inspector.GetName(geometry_id).split("::")[-1])
            current = inspector.GetPerceptionProperties(geometry_id)
            if entry is None or current is None:
                continue
            props = PerceptionProperties(current)  # a copy: RemoveRole frees the inspector's
            label = first_label + entry.label_offset
            props.UpdateProperty("label", "id", RenderLabel(label))
            # Drake cannot replace perception properties in place: remove the role, then assign it anew.
            scene_graph.RemoveRole(plant.get_source_id(), geometry_id, Role.kPerception)
            scene_graph.AssignRole(plant.get_source_id(), geometry_id, props)
            labels[label] = entry.name
    missing = {e.name for e in table} - set(labels.values())
    if missing:
        raise FgDrakeError(f"{sdf_path}: no visual geometry found for parts {sorted(missing)}")
    return labels


if __name__ == "__main__":
    _coacd_worker(*sys.argv[1:])
