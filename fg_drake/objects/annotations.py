"""The task-part annotation table (fg_drake/objects/data/task_parts.yaml): which part a task-oriented grasp holds.

For a (class, task) pair the table gives a :class:`TaskRule` — the parts the gripper's contacts must lie on and the
parts it must not touch — or nothing, meaning the class is incompatible with the task. The ground-truth grasp
labels and the dataset builder read it through :func:`task_rule`. docs/annotations.md is the guide.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import yaml

from fg_drake.errors import FgDrakeError
from fg_drake.objects import catalog
from fg_drake.paths import package_data
from fg_drake.vocabulary import TASKS

_RULE_KEYS = {"grasp", "free", "why"}


@dataclass(frozen=True)
class TaskRule:
    """``grasp``: parts the pad contacts must lie on (any of them); ``free``: parts no gripper geometry may
    touch; ``why``: the annotator's reason."""

    grasp: tuple[str, ...]
    free: tuple[str, ...]
    why: str


@dataclass(frozen=True)
class AnnotationTable:
    """A validated table: class -> task -> rule (absent task = incompatible)."""

    path: Path
    rules: Mapping[str, Mapping[str, TaskRule]]

    def task_rule(self, class_name: str, task: str) -> TaskRule | None:
        """The rule for (class, task), or None when the class is incompatible with the task."""
        if task not in TASKS:
            raise FgDrakeError(f"unknown task '{task}' (not one of the {len(TASKS)} TaskGrasp tasks)")
        return self._class_rules(class_name).get(task)

    def compatible_tasks(self, class_name: str) -> list[str]:
        """Tasks the class is compatible with, in vocabulary order."""
        rules = self._class_rules(class_name)
        return [task for task in TASKS if task in rules]

    def coverage(self) -> dict[str, list[str]]:
        """Every task of the vocabulary -> the classes compatible with it (empty list when none)."""
        return {task: sorted(name for name, rules in self.rules.items() if task in rules) for task in TASKS}

    def _class_rules(self, class_name: str) -> Mapping[str, TaskRule]:
        rules = self.rules.get(class_name)
        if rules is None:
            raise FgDrakeError(f"class '{class_name}' has no entry in the annotation table {self.path}")
        return rules


def default_path() -> Path:
    return package_data("objects", "data", "task_parts.yaml")


def load_annotations(path: str | Path | None = None) -> AnnotationTable:
    """Load and validate a table (default: the shipped one). Any problem raises FgDrakeError naming the file,
    the class, the task and the offending value."""
    file = Path(path) if path is not None else default_path()
    try:
        data = yaml.safe_load(file.read_text())
    except OSError as error:
        raise FgDrakeError(f"cannot read annotation table {file}: {error.strerror}") from error
    except yaml.YAMLError as error:
        raise FgDrakeError(f"annotation table {file} is not valid YAML: {error}") from error
    if not isinstance(data, dict) or set(data) != {"version", "classes"}:
        keys = sorted(data) if isinstance(data, dict) else type(data).__name__
        raise FgDrakeError(f"{file}: expected exactly the keys 'version' and 'classes', got {keys}")
    if data["version"] != 1:
        raise FgDrakeError(f"{file}: unsupported version {data['version']!r} (expected 1)")
    classes = data["classes"]
    if not isinstance(classes, dict):
        raise FgDrakeError(f"{file}: 'classes' must be a mapping of class name to entry")
    rules = {name: _class_entry(file, name, entry) for name, entry in classes.items()}
    missing = sorted(set(catalog.list_classes()) - set(rules))
    if missing:
        raise FgDrakeError(f"{file}: catalog classes without an entry: {', '.join(missing)}")
    return AnnotationTable(file, rules)


def _class_entry(file: Path, name: object, entry: object) -> dict[str, TaskRule]:
    where = f"{file}: class '{name}'"
    if name not in catalog.list_classes():
        raise FgDrakeError(f"{where} is not in the object catalog")
    if not isinstance(entry, dict) or set(entry) != {"parts", "tasks"}:
        raise FgDrakeError(f"{where}: expected exactly the keys 'parts' and 'tasks'")
    parts = entry["parts"]
    expected = catalog.class_info(str(name)).parts
    if not isinstance(parts, list) or sorted(map(str, parts)) != sorted(expected):
        raise FgDrakeError(f"{where}: parts {parts!r} differ from the generator's parts {list(expected)}")
    tasks = entry["tasks"]
    if not isinstance(tasks, dict) or not tasks:
        raise FgDrakeError(f"{where}: 'tasks' must be a non-empty mapping of task to rule")
    return {str(task): _rule(f"{where}, task '{task}'", task, rule, expected) for task, rule in tasks.items()}


def _rule(where: str, task: object, rule: object, parts: tuple[str, ...]) -> TaskRule:
    if task not in TASKS:
        raise FgDrakeError(f"{where}: unknown task '{task}' (not one of the {len(TASKS)} TaskGrasp tasks)")
    if not isinstance(rule, dict) or set(rule) != _RULE_KEYS:
        got = sorted(rule) if isinstance(rule, dict) else rule
        raise FgDrakeError(f"{where}: expected exactly the keys grasp, free, why; got {got!r}")
    lists = {}
    for key in ("grasp", "free"):
        value = rule[key]
        if not isinstance(value, list):
            raise FgDrakeError(f"{where}: '{key}' must be a list of part names, got {value!r}")
        for part in value:
            if part not in parts:
                raise FgDrakeError(f"{where}: unknown part '{part}' in '{key}' (parts: {', '.join(parts)})")
        lists[key] = tuple(value)
    if not lists["grasp"]:
        raise FgDrakeError(f"{where}: 'grasp' must name at least one part")
    overlap = sorted(set(lists["grasp"]) & set(lists["free"]))
    if overlap:
        raise FgDrakeError(f"{where}: part(s) {', '.join(overlap)} are both grasped and free")
    why = rule["why"]
    if not isinstance(why, str) or not why.strip():
        raise FgDrakeError(f"{where}: 'why' must be a non-empty reason, got {why!r}")
    return TaskRule(lists["grasp"], lists["free"], why.strip())


@cache
def default_table() -> AnnotationTable:
    """The shipped table, loaded once."""
    return load_annotations()


def task_rule(class_name: str, task: str) -> TaskRule | None:
    """Rule for (class, task) in the shipped table; None = incompatible."""
    return default_table().task_rule(class_name, task)


def compatible_tasks(class_name: str) -> list[str]:
    return default_table().compatible_tasks(class_name)


def coverage() -> dict[str, list[str]]:
    """Task -> compatible classes in the shipped table, for all 56 tasks."""
    return default_table().coverage()
