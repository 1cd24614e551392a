"""Write the scenario reference (docs/scenario.md): every key with its type and default, from the schema itself.

Run ``python -m fg_drake.scenario_reference > docs/scenario.md``; a test checks the file is current.
"""

from __future__ import annotations

import dataclasses as dc
import typing

import numpy as np

from fg_drake.scenario import Scenario, schema_fields

PYDRAKE_SECTIONS = {
    "plant_config": "pydrake MultibodyPlantConfig (see Drake's docs); the station needs a discrete plant (SAP)",
    "directives": "Drake model directives (add_model, add_weld, add_frame, ...); package://fg_drake/ is models/",
    "cameras": "name -> pydrake CameraConfig; `wrist` is required (eye-in-hand on gen3::bracelet_link)",
    "visualization": "pydrake VisualizationConfig, used when --meshcat is given",
}


def _type_name(kind: object) -> str:
    origin = typing.get_origin(kind)
    args = typing.get_args(kind)
    if len(args) == 2 and type(None) in args:  # X | None: a section that may be left out
        return f"{_type_name(next(a for a in args if a is not type(None)))} or null"
    if origin is list:
        return f"list[{_type_name(typing.get_args(kind)[0])}]"
    if origin is dict:
        key, value = typing.get_args(kind)
        return f"dict[{_type_name(key)}, {_type_name(value)}]"
    return getattr(kind, "__name__", str(kind))


def _default_text(value: object) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_default_text(v) for v in value) + "]"
    if isinstance(value, np.ndarray):
        return _default_text(value.tolist())
    if isinstance(value, str):
        return f'"{value}"' if value else '""'
    return str(value)


def _rows(obj: object, prefix: str) -> list[tuple[str, str, str]]:
    rows = []
    fields = schema_fields(type(obj)) or {}
    for name, kind in fields.items():
        value = getattr(obj, name)
        key = f"{prefix}{name}"
        if dc.is_dataclass(value):
            rows.extend(_rows(value, key + "."))
        elif typing.get_origin(kind) is list and value and dc.is_dataclass(value[0]):
            rows.extend(_rows(value[0], key + "[]."))
        else:
            rows.append((key, _type_name(kind), _default_text(value)))
    return rows


def _example(value: object, kind: object) -> object:
    """An instance to document: optional sections and empty lists of sections show their item's defaults."""
    args = [a for a in typing.get_args(kind) if a is not type(None)]
    if value is None and len(args) == 1 and dc.is_dataclass(args[0]):
        return args[0]()
    if isinstance(value, list) and not value and args and dc.is_dataclass(args[0]):
        return [args[0]()]
    return value


def reference() -> str:
    """The markdown text of docs/scenario.md."""
    scenario = Scenario()
    lines = [
        "# Scenario reference",
        "",
        "A scenario is one YAML file. Every key is optional; an unknown key or a wrong type is an error that",
        "names the file, the line and the key. `fg-drake run` overrides `trials.count` (`--trials`),",
        "`random_seed` (`--seed`) and any other key by its dotted name (`--set sampler.rim_pinch=true`, the value",
        "read as YAML and of the key's type). This page is generated: `python -m fg_drake.scenario_reference >",
        "docs/scenario.md`.",
        "",
        "## Sections written in Drake's own schema",
        "",
        "| key | what |",
        "|---|---|",
    ]
    lines += [f"| `{key}` | {text} |" for key, text in PYDRAKE_SECTIONS.items()]
    lines += ["", "## fg_drake's keys", ""]
    fields = schema_fields(Scenario) or {}
    for name in fields:
        if name in PYDRAKE_SECTIONS or name == "source_path":
            continue
        value = _example(getattr(scenario, name), fields[name])
        if dc.is_dataclass(value) or (isinstance(value, list) and value and dc.is_dataclass(value[0])):
            example = value[0] if isinstance(value, list) else value
            doc = " ".join((type(example).__doc__ or "").split())
            lines += [f"### `{name}`", "", doc, "", "| key | type | default |", "|---|---|---|"]
            prefix = f"{name}[]." if isinstance(value, list) else f"{name}."
            lines += [f"| `{k}` | {t} | `{d}` |" for k, t, d in _rows(example, prefix)]
            lines.append("")
        else:
            lines += [f"### `{name}`", "", f"{_type_name(fields[name])}, default `{_default_text(value)}`", ""]
    return "\n".join(lines).rstrip() + "\n"


if __name__ == "__main__":
    print(reference(), end="")
