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
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np
import trimesh

from fg_drake.errors import FgDrakeError
from fg_drake.objects.model import AnnotatedObject
from fg_drake.vocabulary import slug

FRICTION = 0.5  # object-surface Coulomb friction; the ground-truth friction cone uses the same value
HYDROELASTIC_MODULUS = 1.0e7  # Pa: stiff rubber-like; keeps penetration sub-millimetre at grip forces
HUNT_CROSSLEY_DISSIPATION = 5.0  # s/m
HULL_THRESHOLD = 0.06  # CoACD concavity threshold: coarse enough to keep the hull count small
MAX_HULLS_PER_PART = 16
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
    root = os.environ.get("FG_DRAKE_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "fg_drake"
    )
    return Path(root) / "coacd"


def _import_coacd():
    """CoACD's library carries its own copy of the C++ runtime; loaded before Drake's, it breaks Drake's SDF
    parsing ("SDFormat Error [Param.cc"), so it is imported only here, after pydrake."""
    import pydrake.geometry  # noqa: F401

    import coacd

    return coacd


def convex_hulls(
    mesh: trimesh.Trimesh, threshold: float = HULL_THRESHOLD, max_hulls: int = MAX_HULLS_PER_PART
) -> list[trimesh.Trimesh]:
    """Convex decomposition of one part, cached on disk by mesh content and parameters (re-export is instant)."""
    digest = hashlib.sha256()
    digest.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    digest.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    digest.update(f"{threshold}:{max_hulls}".encode())
    path = _cache_dir() / f"{digest.hexdigest()[:32]}.npz"
    if path.is_file():
        with np.load(path) as data:
            count = int(data["count"])
            return [trimesh.Trimesh(data[f"v{i}"], data[f"f{i}"], process=False) for i in range(count)]
    coacd = _import_coacd()
    coacd.set_log_level("error")
    pieces = coacd.run_coacd(
        coacd.Mesh(mesh.vertices, mesh.faces),
        threshold=threshold,
        max_convex_hull=max_hulls,
        preprocess_resolution=30,
        resolution=1000,
        mcts_nodes=15,
        mcts_iterations=60,
        seed=0,
    )
    hulls = [trimesh.Trimesh(v, f).convex_hull for v, f in pieces]
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {"count": np.array(len(hulls))}
    for i, hull in enumerate(hulls):
        arrays[f"v{i}"], arrays[f"f{i}"] = hull.vertices, hull.faces
    tmp = path.with_suffix(f".{os.getpid()}.tmp.npz")
    np.savez(tmp, **arrays)
    tmp.replace(path)
    return hulls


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
