"""The task-part annotation table: coverage of the vocabulary, consistency with the catalog, clear load errors."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from fg_drake.errors import FgDrakeError
from fg_drake.objects import annotations, catalog
from fg_drake.objects.annotations import TaskRule, load_annotations
from fg_drake.vocabulary import TASKS

DOCS = Path(__file__).resolve().parents[1] / "docs" / "annotations.md"
# Tasks the catalog's classes support with a single class, and tasks none supports; docs/annotations.md says why.
SINGLE_CLASS_TASKS = {"curl", "funnel", "grate", "hammer", "juice", "plug in", "straighten"}
UNCOVERED_TASKS = {"lock"}


def test_every_catalog_class_is_annotated_with_its_generator_parts() -> None:
    table = annotations.default_table()
    assert set(table.rules) == set(catalog.list_classes())
    raw = yaml.safe_load(annotations.default_path().read_text())["classes"]
    for name in catalog.list_classes():
        assert tuple(raw[name]["parts"]) == catalog.class_info(name).parts, name


def test_coverage_reaches_45_tasks_and_40_classes() -> None:
    cover = annotations.coverage()
    assert set(cover) == set(TASKS)
    covered = {task for task, classes in cover.items() if classes}
    assert len(covered) >= 45
    assert len({c for classes in cover.values() for c in classes}) >= 40
    assert set(TASKS) - covered == UNCOVERED_TASKS


def test_covered_tasks_have_two_classes_except_documented_ones() -> None:
    cover = annotations.coverage()
    single = {task for task, classes in cover.items() if len(classes) == 1}
    assert single == SINGLE_CLASS_TASKS
    text = DOCS.read_text()
    for task in SINGLE_CLASS_TASKS | UNCOVERED_TASKS:
        assert f"`{task}`" in text, task


def test_every_class_can_be_picked_up_lifted_and_handed_over() -> None:
    for name in catalog.list_classes():
        assert {"pick up", "lift", "handover"} <= set(annotations.compatible_tasks(name)), name


def test_rules_read_as_documented() -> None:
    assert annotations.task_rule("knife", "cut") == TaskRule(
        ("handle",), ("blade_spine", "blade_edge"), "the whole blade must be free to cut"
    )
    handover = annotations.task_rule("knife", "handover")
    assert handover is not None and handover.grasp == ("blade_spine",) and "handle" in handover.free
    mug_drink = annotations.task_rule("mug", "drink")
    assert mug_drink is not None and mug_drink.grasp == ("handle",)
    assert annotations.task_rule("hammer", "pound").grasp == ("handle_end",)
    assert annotations.task_rule("hammer", "handover").grasp == ("head",)
    assert annotations.task_rule("mug", "cut") is None
    assert annotations.compatible_tasks("mug") == [t for t in TASKS if annotations.task_rule("mug", t)]


def test_unknown_task_or_class_in_queries() -> None:
    with pytest.raises(FgDrakeError, match="'fly'"):
        annotations.task_rule("mug", "fly")
    with pytest.raises(FgDrakeError, match="'keg'"):
        annotations.compatible_tasks("keg")


def _table_with(tmp_path: Path, edit) -> Path:
    data = yaml.safe_load(annotations.default_path().read_text())
    edit(data["classes"])
    path = tmp_path / "table.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _set_mug_task(task: str, rule: object):
    def edit(classes: dict) -> None:
        classes["mug"]["tasks"][task] = rule

    return edit


@pytest.mark.parametrize(
    ("edit", "pattern"),
    [
        (_set_mug_task("levitate", {"grasp": ["handle"], "free": [], "why": "x"}), r"'mug'.*'levitate'"),
        (
            _set_mug_task("drink", {"grasp": ["spout"], "free": [], "why": "x"}),
            r"'mug', task 'drink'.*'spout'",
        ),
        (_set_mug_task("drink", {"grasp": ["handle"], "free": ["rim"], "why": "x"}), r"'drink'.*'rim'"),
        (_set_mug_task("drink", {"grasp": ["handle"], "free": []}), r"'drink'.*grasp, free, why"),
        (_set_mug_task("drink", {"grasp": ["handle"], "free": [], "why": " "}), r"'drink'.*reason"),
        (_set_mug_task("drink", {"grasp": [], "free": [], "why": "x"}), r"'drink'.*at least one part"),
        (
            _set_mug_task("drink", {"grasp": ["handle"], "free": ["handle"], "why": "x"}),
            r"'drink'.*both grasped",
        ),
        (_set_mug_task("drink", {"grasp": "handle", "free": [], "why": "x"}), r"'drink'.*list of part names"),
        (
            lambda c: c.__setitem__("keg", {"parts": ["body"], "tasks": {}}),
            r"'keg' is not in the object catalog",
        ),
        (lambda c: c["mug"].__setitem__("parts", ["body"]), r"'mug': parts \['body'\] differ"),
        (lambda c: c.pop("knife"), r"without an entry: knife"),
    ],
)
def test_malformed_tables_raise_clear_errors(tmp_path: Path, edit, pattern: str) -> None:
    path = _table_with(tmp_path, edit)
    with pytest.raises(FgDrakeError, match=pattern) as error:
        load_annotations(path)
    assert str(path) in str(error.value)


def test_unreadable_files_raise_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(FgDrakeError, match="cannot read"):
        load_annotations(tmp_path / "missing.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("classes: [unclosed\n")
    with pytest.raises(FgDrakeError, match="not valid YAML"):
        load_annotations(broken)
    wrong_version = tmp_path / "v2.yaml"
    wrong_version.write_text("version: 2\nclasses: {}\n")
    with pytest.raises(FgDrakeError, match="version 2"):
        load_annotations(wrong_version)
