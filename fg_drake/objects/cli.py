"""`fg-drake objects list | show | export | sheet | view`: inspect, export and look at catalog and custom objects.

Wherever a CLASS is asked for, a folder holding an ``object.yaml`` (a custom object) works too.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from fg_drake.objects.model import AnnotatedObject


def load_object(name: str, instance: int = 0, seed: int = 0) -> AnnotatedObject:
    """A catalog instance by class name, or the custom object in folder ``name``."""
    if Path(name, "object.yaml").is_file():
        from fg_drake.objects.custom import load_custom_object

        return load_custom_object(name)
    from fg_drake.objects.catalog import generate

    return generate(name, instance, seed)


def _list(args: argparse.Namespace) -> int:
    from fg_drake.objects.catalog import class_info, list_classes

    classes = list_classes()
    for name in classes:
        info = class_info(name)
        print(f"{name:20s} {info.family:14s} parts: {', '.join(info.parts)}")
    print(f"{len(classes)} classes")
    return 0


def _show(args: argparse.Namespace) -> int:
    from fg_drake.objects.sdf_export import mass_properties
    from fg_drake.objects.stable_poses import stable_poses

    obj = load_object(args.cls, args.instance, args.seed)
    mass, p_OScm, _ = mass_properties(obj)
    extents = obj.bounds()[1] - obj.bounds()[0]
    print(f"{obj.class_name} / {obj.instance_id}  (part-annotated: {'yes' if obj.annotated else 'no'})")
    print(
        f"  size {extents[0] * 1000:.0f} x {extents[1] * 1000:.0f} x {extents[2] * 1000:.0f} mm, "
        f"mass {mass * 1000:.0f} g, centre of mass {np.round(p_OScm * 1000, 1).tolist()} mm"
    )
    for name, mesh in obj.parts.items():
        print(
            f"  part {name:12s} {len(mesh.faces):6d} faces, volume {mesh.volume * 1e6:8.1f} cm^3, "
            f"watertight {mesh.is_watertight}"
        )
    for X_TO, probability in stable_poses(obj):
        up = X_TO[2, :3]  # +z_T in O: which way of the object faces up
        print(f"  rests with O-axis {np.round(up, 2).tolist()} up, p = {probability:.2f}")
    return 0


def _export(args: argparse.Namespace) -> int:
    from fg_drake.objects.sdf_export import export_sdf, read_part_table

    obj = load_object(args.cls, args.instance, args.seed)
    start = time.perf_counter()
    path = export_sdf(obj, args.out)
    parts = ", ".join(e.name for e in read_part_table(path))
    print(f"{path}  (parts: {parts}; {time.perf_counter() - start:.1f} s)")
    return 0


def _sheet(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fg_drake.objects.catalog import generate, list_classes
    from fg_drake.objects.render import render_views

    classes = list_classes()
    columns = args.columns
    rows = math.ceil(len(classes) / columns)
    figure, axes = plt.subplots(rows, columns, figsize=(columns * 2.0, rows * 1.75), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, name in zip(axes.flat, classes):
        # A single view sits on the 40-degree ring at 45 degrees azimuth: the three-quarter view.
        view = render_views(generate(name, args.instance), n_views=1, width=args.pixels, height=args.pixels)[
            0
        ]
        ax.imshow(view.rgb)
        ax.set_title(name, fontsize=8)
    figure.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.out, dpi=90)
    print(f"{args.out}: {len(classes)} classes")
    return 0


def _view(args: argparse.Namespace) -> int:
    from pydrake.geometry import Meshcat, MeshcatParams, Rgba

    from fg_drake.objects.sdf_export import part_color

    obj = load_object(args.cls, args.instance, args.seed)
    params = MeshcatParams()
    params.host = "localhost"
    meshcat = Meshcat(params)
    for index, (name, mesh) in enumerate(obj.parts.items()):
        meshcat.SetTriangleMesh(
            f"/objects/{obj.instance_id}/{name}",
            np.asfortranarray(mesh.vertices.T, dtype=float),
            np.asfortranarray(mesh.faces.T, dtype=np.int32),
            Rgba(*part_color(obj, index, name)),
        )
    print(f"{obj.instance_id}: parts {', '.join(obj.parts)} at {meshcat.web_url()}  (Ctrl-C to stop)")
    deadline = time.monotonic() + args.seconds if args.seconds is not None else math.inf
    while time.monotonic() < deadline:
        time.sleep(min(0.2, max(deadline - time.monotonic(), 0.0)))
    return 0


def _object_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("cls", metavar="CLASS", help="catalog class name, or a custom object folder")
    parser.add_argument("--instance", type=int, default=0, help="catalog instance number (default 0)")
    parser.add_argument("--seed", type=int, default=0, help="catalog seed (default 0)")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add `fg-drake objects ...`."""
    parser = subparsers.add_parser("objects", help="list, show, export and view objects")
    commands = parser.add_subparsers(dest="objects_command", required=True)

    commands.add_parser("list", help="catalog classes and their parts").set_defaults(func=_list)

    show = commands.add_parser("show", help="an instance's parts, size, mass and resting poses")
    _object_arguments(show)
    show.set_defaults(func=_show)

    export = commands.add_parser("export", help="write an instance as a Drake SDF model")
    _object_arguments(export)
    export.add_argument("--out", required=True, help="output folder (the model goes in a sub-folder)")
    export.set_defaults(func=_export)

    sheet = commands.add_parser("sheet", help="render one instance per catalog class into one image")
    sheet.add_argument("--out", default="docs/contact_sheet.png")
    sheet.add_argument("--instance", type=int, default=0)
    sheet.add_argument("--columns", type=int, default=8)
    sheet.add_argument("--pixels", type=int, default=160, help="side of each rendered view")
    sheet.set_defaults(func=_sheet)

    view = commands.add_parser("view", help="show an instance in meshcat (localhost), parts coloured")
    _object_arguments(view)
    view.add_argument("--seconds", type=float, default=None, help="stop after this long (default: Ctrl-C)")
    view.set_defaults(func=_view)
