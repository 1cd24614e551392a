"""Instruction templates: verb forms, articles, distinct grammatical-looking strings, parse round trips."""

from __future__ import annotations

import re

import pytest

from fg_drake.errors import FgDrakeError
from fg_drake.knowledge.templates import (
    TEMPLATES,
    adjectival,
    base_verb,
    gerund,
    instruction,
    nominal,
    parse_instruction,
    random_instruction,
    with_article,
)
from fg_drake.vocabulary import CLASSES, TASKS

SAMPLE_CLASSES = ("mug", "ice cream scoop", "scissors", "atomizer", "beer mug", "cup", "scrub brush",
                  "game controller", "tongs", "hammer", "egg beater", "umbrella")
SAMPLE_TASKS = ("pick up", "turn on", "plug in", "handover", "cut", "stir", "scrub", "saute", "squeegee",
                "brush", "hammer", "open", "pour", "skim", "dispense", "scoop")


@pytest.mark.parametrize("task, expected", [
    ("cut", "cutting"), ("stir", "stirring"), ("scrub", "scrubbing"), ("skim", "skimming"), ("stab", "stabbing"),
    ("dig", "digging"), ("pick up", "picking up"), ("turn on", "turning on"), ("plug in", "plugging in"),
    ("handover", "handing over"), ("pour", "pouring"), ("open", "opening"), ("hammer", "hammering"),
    ("mix", "mixing"), ("peel", "peeling"), ("poke", "poking"), ("dispense", "dispensing"),
    ("saute", "sauteing"), ("squeegee", "squeegeeing"), ("squeeze", "squeezing"), ("spray", "spraying"),
    ("screw", "screwing"), ("lock", "locking"), ("till", "tilling"), ("tenderize", "tenderizing"),
])
def test_gerunds(task, expected):
    assert gerund(task) == expected


def test_handover_and_phrasal_forms():
    assert base_verb("handover") == "hand over" and nominal("handover") == "handover"
    assert adjectival("pick up") == "pick-up" and adjectival("handover") == "handover"
    assert instruction("cup", "handover", 0) == "Use the cup to hand over."
    assert instruction("cup", "handover", 2) == "Use the cup for handing over."


@pytest.mark.parametrize("noun, expected", [
    ("atomizer", "an atomizer"), ("ice cream scoop", "an ice cream scoop"), ("mug", "a mug"),
    ("umbrella", "an umbrella"), ("utensil", "a utensil"), ("scissors", "a pair of scissors"),
    ("tongs", "a pair of tongs"), ("hourglass", "an hourglass"), ("egg beater", "an egg beater"),
])
def test_articles(noun, expected):
    assert with_article(noun) == expected


def test_template_count_and_family():
    assert len(TEMPLATES) >= 53 and len(set(TEMPLATES)) == len(TEMPLATES)
    assert TEMPLATES[0] == "Use the {obj} to {task}."
    assert any("friendly grip" in t for t in TEMPLATES)
    assert sum(t.endswith("?") for t in TEMPLATES) >= 8


# Unfilled slots, doubled spaces, a/an mismatches, an infinitive "to" before a gerund ("to cutting").
_BAD = re.compile(r"\{|\}|  |\ba [aeiou]|\ban [^aeiouh]| ,|(?<!suited )\bto \w+ing\b", re.IGNORECASE)


def _looks_grammatical(text: str) -> bool:
    return (text[0].isupper() and text[-1] in ".?" and not _BAD.search(text.replace("a pair of ", "")))


@pytest.mark.parametrize("obj", SAMPLE_CLASSES)
def test_every_template_fills_distinct_and_round_trips(obj):
    for task in SAMPLE_TASKS:
        texts = [instruction(obj, task, i) for i in range(len(TEMPLATES))]
        assert len(set(texts)) == len(texts)
        for i, text in enumerate(texts):
            assert _looks_grammatical(text), text
            parsed = parse_instruction(text, CLASSES, TASKS)
            if obj in CLASSES:
                assert (parsed.obj, parsed.task) == (obj, task), (text, parsed)
            else:  # a novel class: the words come back, flagged
                assert parsed.obj is None and parsed.obj_text == obj and parsed.task == task, (text, parsed)
                assert f"'{obj}' is not a known class" in parsed.reason


@pytest.mark.slow
def test_full_vocabulary_round_trips():
    for obj in CLASSES:
        for task in TASKS:
            for i in range(len(TEMPLATES)):
                parsed = parse_instruction(instruction(obj, task, i), CLASSES, TASKS)
                assert (parsed.obj, parsed.task) == (obj, task)


def test_novel_task_is_reported_with_base_form():
    parsed = parse_instruction("Use the knife for wiping.", CLASSES, TASKS)
    assert parsed.obj == "knife" and parsed.task is None and parsed.task_text == "wipe"
    assert "task 'wiping' is not a known task" in parsed.reason and not parsed.ok
    assert parse_instruction("Grip the mug for stirring.", ["mug"], ["cut"]).task_text == "stir"


def test_free_form_instruction_by_keywords():
    parsed = parse_instruction("pour some water from the beer mug please", CLASSES, TASKS)
    assert (parsed.obj, parsed.task) == ("beer mug", "pour") and parsed.template_index is None
    parsed = parse_instruction("grab that scrub brush, I am scrubbing the pan", CLASSES, TASKS)
    assert (parsed.obj, parsed.task) == ("scrub brush", "scrub")


def test_unparseable_instruction_gives_reason():
    parsed = parse_instruction("hello there", CLASSES, TASKS)
    assert parsed.obj is None and parsed.task is None
    assert "no known class" in parsed.reason and "no known task" in parsed.reason


def test_random_instruction_reproducible_and_varied():
    first = [random_instruction("mug", "pour", seed) for seed in range(30)]
    assert first == [random_instruction("mug", "pour", seed) for seed in range(30)]
    assert len(set(first)) > 10


def test_bad_arguments():
    with pytest.raises(FgDrakeError, match="template index"):
        instruction("mug", "pour", len(TEMPLATES))
    with pytest.raises(FgDrakeError, match="needs a class and a task"):
        instruction(" ", "pour", 0)
