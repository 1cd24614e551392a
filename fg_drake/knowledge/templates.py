"""Instruction templates (FoundationGrasp §IV-B): the "Use the [obj] to [task]" family and rewritten forms.

Slots: {obj} class name, {a_obj} class name with its article, {task} base verb ("hand over"), {task_ing}
gerund ("handing over"), {task_noun} nominal form ("handover", "cutting"), {task_adj} hyphenated form for
compounds ("pick-up-friendly"), {a_task_adj} the same with its article ("an open-friendly"). Filling handles phrasal verbs, consonant doubling and a/an; parsing inverts
it so grounding can recover (class, task) from an instruction, and reports novel words instead of guessing.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cache, lru_cache

import numpy as np

from fg_drake.errors import FgDrakeError

TEMPLATES: tuple[str, ...] = (
    # The initial family.
    "Use the {obj} to {task}.",
    "Use {a_obj} to {task}.",
    "Use the {obj} for {task_ing}.",
    "Grasp the {obj} to {task}.",
    "Grab the {obj} so you can {task}.",
    "Pick the {obj} up in order to {task}.",
    "Hold the {obj} to {task}.",
    "Take the {obj} and {task}.",
    "Take hold of the {obj} for {task_ing}.",
    # Questions.
    "Can you use the {obj} to {task}?",
    "Could you grasp the {obj} so that I can {task}?",
    "How would you hold the {obj} to {task}?",
    "Where should I grip the {obj} to {task}?",
    "Which part of the {obj} should the robot grasp to {task}?",
    "Would you pick up the {obj} for {task_ing}?",
    "Is it possible to {task} with the {obj}?",
    "What is the best way to grasp the {obj} for {task_ing}?",
    "Can the {obj} be used to {task}?",
    "How do I grasp {a_obj} if I want to {task}?",
    # Indirect requests.
    "I want to {task} with the {obj}.",
    "I need to {task}; please hand me the {obj}.",
    "I would like to use the {obj} to {task}.",
    "Please grasp the {obj} so I can {task}.",
    "I'd like you to pick up the {obj} for {task_ing}.",
    "It would help if you grabbed the {obj} to {task}.",
    "We need the {obj} for {task_ing}.",
    "Let's {task} using the {obj}.",
    "Help me {task} with the {obj}.",
    "I'm planning to {task}, so grasp the {obj} accordingly.",
    "My goal is to {task} with the {obj}.",
    "The task is {task_noun} with the {obj}.",
    # Imperatives.
    "{task} with the {obj}.",
    "{task} using the {obj}.",
    "Grip the {obj} for {task_ing}.",
    "Grasp the {obj} in a way that lets you {task}.",
    "Hold the {obj} properly to {task}.",
    "Pick up the {obj} and get ready to {task}.",
    "Prepare the {obj} for {task_noun}.",
    "Position your grip on the {obj} to {task}.",
    "Seize the {obj} for {task_ing}.",
    "Get the {obj} ready to {task}.",
    "Apply a grasp to the {obj} suitable for {task_ing}.",
    # Task first, passive and other word orders.
    "To {task}, use the {obj}.",
    "To {task}, grasp the {obj}.",
    "For {task_ing}, take the {obj}.",
    "In order to {task}, pick up the {obj}.",
    "The {obj} should be grasped to {task}.",
    "The {obj} is needed to {task}.",
    "{a_obj} is what I need to {task}.",
    "{task_ing} requires the {obj}; grasp it.",
    "With the {obj}, {task}.",
    "Go ahead and {task} with the {obj}.",
    # Unconventional rewrites kept for robustness (the paper keeps them too).
    "Ensure you have {a_task_adj}-friendly grip on the {obj}.",
    "Make sure your hold on the {obj} is suited to {task_noun}.",
    "Grasp the {obj} the way a person would to {task}.",
    "Secure the {obj} in {a_task_adj}-ready grasp.",
    "Find {a_task_adj}-compatible grasp on the {obj}.",
    "Get a grip on the {obj} that is good for {task_ing}.",
)

# Task names whose verb differs from the name, and nominal forms that are not the gerund.
_VERB_OF = {"handover": "hand over"}
_NOUN_OF = {"handover": "handover"}
_ADJ_OF = {"handover": "handover"}
_PLURAL_ONLY = {"scissors", "tongs", "pliers", "tweezers", "shears", "glasses"}
_AN_EXCEPTIONS = ("uni", "use", "usu", "uten", "ure", "euro", "eu", "one", "once")
_AN_SILENT_H = ("hour", "honest", "honor", "honour", "heir")
_VOWELS = "aeiou"


def normalise(name: str) -> str:
    """Lower-case, single-spaced form used to compare names ("Beer  Mug" -> "beer mug")."""
    return " ".join(name.lower().replace("-", " ").split())


def with_article(noun: str) -> str:
    """ "an atomizer", "a utensil", "a pair of scissors"."""
    first = noun.split()[-1] if noun.split() else noun
    if first in _PLURAL_ONLY:
        return f"a pair of {noun}"
    low = noun.lower()
    vowel_sound = (low[:1] in _VOWELS and not low.startswith(_AN_EXCEPTIONS)) or low.startswith(_AN_SILENT_H)
    return f"{'an' if vowel_sound else 'a'} {noun}"


def base_verb(task: str) -> str:
    """The verb form of a task name ("handover" -> "hand over", "pick up" -> "pick up")."""
    task = normalise(task)
    return _VERB_OF.get(task, task)


_ENDS_CVC = re.compile(r"(?:^|[^aeiou]|qu)[aeiou][^aeiouwxy]$")


def _syllables(word: str) -> int:
    return len(re.findall(r"[aeiouy]+", word.rstrip("e") or word))


def _gerund_word(verb: str) -> str:
    if verb.endswith("ie"):
        return verb[:-2] + "ying"
    if verb.endswith("e") and not verb.endswith(("ee", "ye", "oe")) and verb != "saute":
        return verb[:-1] + "ing"
    if _syllables(verb) == 1 and _ENDS_CVC.search(verb):
        return verb + verb[-1] + "ing"  # one-syllable consonant-vowel-consonant doubles: cut -> cutting
    return verb + "ing"


def gerund(task: str) -> str:
    """ "cut" -> "cutting", "pick up" -> "picking up", "handover" -> "handing over", "saute" -> "sauteing"."""
    head, *rest = base_verb(task).split()
    return " ".join([_gerund_word(head), *rest])


def nominal(task: str) -> str:
    """Noun form used where a template needs one: the gerund, except names that are nouns already."""
    return _NOUN_OF.get(normalise(task), gerund(task))


def adjectival(task: str) -> str:
    """Form before "-friendly": words joined by hyphens ("pick up" -> "pick-up")."""
    task = normalise(task)
    return _ADJ_OF.get(task, base_verb(task).replace(" ", "-"))


def _slots(obj: str, task: str) -> dict[str, str]:
    obj = normalise(obj)
    if not obj or not normalise(task):
        raise FgDrakeError(f"an instruction needs a class and a task (got class '{obj}', task '{task}')")
    return {"obj": obj, "a_obj": with_article(obj), "task": base_verb(task), "task_ing": gerund(task),
            "task_noun": nominal(task), "task_adj": adjectival(task), "a_task_adj": with_article(adjectival(task))}


def fill(template: str, obj: str, task: str) -> str:
    """A template with its slots filled, first letter capitalised."""
    text = template.format(**_slots(obj, task))
    return text[0].upper() + text[1:]


def instruction(obj: str, task: str, template_index: int) -> str:
    """Instruction `template_index` (0 ≤ i < len(TEMPLATES)) for class `obj` and task `task`."""
    if not 0 <= template_index < len(TEMPLATES):
        raise FgDrakeError(f"template index {template_index} out of range 0..{len(TEMPLATES) - 1}")
    return fill(TEMPLATES[template_index], obj, task)


def random_instruction(obj: str, task: str, rng: np.random.Generator | int) -> str:
    """An instruction from a template drawn uniformly at random (training draws one per item)."""
    return instruction(obj, task, int(np.random.default_rng(rng).integers(len(TEMPLATES))))


@dataclass(frozen=True)
class ParsedInstruction:
    """What parsing found: known class/task (None when novel or absent), the raw words, and why."""

    obj: str | None
    task: str | None
    obj_text: str | None
    task_text: str | None
    template_index: int | None
    reason: str

    @property
    def ok(self) -> bool:
        return self.obj is not None and self.task is not None


_SLOT = re.compile(r"\{(\w+)\}")
_PUNCTUATION = re.compile(r"[^\w\s'-]")


@cache
def _pattern(template: str) -> re.Pattern[str]:
    parts, last = [], 0
    for m in _SLOT.finditer(template):
        parts.append(r"\s+".join(map(re.escape, template[last:m.start()].split(" "))))
        slot = m.group(1)
        if slot == "a_obj":
            parts.append(r"(?:a\s+pair\s+of|an|a)\s+(?P<obj>.+?)")
        elif slot == "a_task_adj":
            parts.append(r"(?:an|a)\s+(?P<task_adj>.+?)")
        elif slot == "obj":
            parts.append(r"(?P<obj>.+?)")
        else:
            parts.append(rf"(?P<{slot}>.+?)")
        last = m.end()
    tail = template[last:].rstrip(".?!")
    parts.append(r"\s+".join(map(re.escape, tail.split(" "))))
    return re.compile(r"^\s*" + "".join(parts) + r"\s*[.?!]*\s*$", re.IGNORECASE)


@lru_cache(maxsize=8)
def _task_forms(tasks: tuple[str, ...]) -> dict[str, str]:
    """Every written form of every task (base, gerund, noun, adjective) -> the task name."""
    forms: dict[str, str] = {}
    for task in tasks:
        for form in (task, base_verb(task), gerund(task), nominal(task), adjectival(task)):
            forms.setdefault(normalise(form), task)
    return forms


def _deinflect(text: str, slot: str) -> str:
    """Best-effort base verb of a novel task word, so a fallback can look it up ("wiping" -> "wipe")."""
    head, *rest = normalise(text).split() or [""]
    if slot in ("task_ing", "task_noun") and head.endswith("ing") and len(head) > 4:
        stem = head[:-3]
        if len(stem) > 2 and stem[-1] == stem[-2] and stem[-1] not in "lsz":
            stem = stem[:-1]
        elif _syllables(stem) == 1 and _ENDS_CVC.search(stem):
            stem += "e"
        head = stem
    return " ".join([head, *rest])


def parse_instruction(text: str, known_classes: Iterable[str], known_tasks: Iterable[str]) -> ParsedInstruction:
    """Recover (class, task) from an instruction: template match first, then a keyword scan.

    Of all templates that match, the one resolving most slots to known names wins (ties: the most literal
    template). Words in a slot that name no known class/task come back as obj_text/task_text with obj/task
    None and a reason, so the caller can treat them as novel elements.
    """
    classes = {normalise(c): c for c in known_classes}
    forms = _task_forms(tuple(known_tasks))
    best: tuple[tuple[int, int], ParsedInstruction] | None = None
    for index, template in enumerate(TEMPLATES):
        m = _pattern(template).match(text)
        if m is None:
            continue
        slot, raw_task = next((k, v) for k, v in m.groupdict().items() if k != "obj")
        raw_obj = m.group("obj")
        obj, task = classes.get(normalise(raw_obj)), forms.get(normalise(raw_task))
        score = (int(obj is not None) + int(task is not None), -len(raw_obj) - len(raw_task))
        if best is not None and score <= best[0]:
            continue
        missing = [f"{what} '{normalise(raw)}' is not a known {kind}" for what, raw, kind, found in (
            ("object", raw_obj, "class", obj), ("task", raw_task, "task", task)) if found is None]
        task_text = task if task is not None else _deinflect(raw_task, slot)
        best = (score, ParsedInstruction(obj, task, normalise(raw_obj), task_text, index,
                                         "; ".join(missing) or f"matched template {index}"))
    if best is not None:
        return best[1]
    return _keyword_scan(text, classes, forms)


def _keyword_scan(text: str, classes: dict[str, str], forms: dict[str, str]) -> ParsedInstruction:
    """Free-form instruction: longest known class name, then a known task form outside that span."""
    low = " " + normalise(_PUNCTUATION.sub(" ", text)) + " "
    obj = next((classes[c] for c in sorted(classes, key=len, reverse=True) if f" {c} " in low), None)
    if obj is not None:
        low = low.replace(f" {normalise(obj)} ", " | ", 1)
    task = next((forms[f] for f in sorted(forms, key=len, reverse=True) if f" {f} " in low), None)
    missing = [w for w, v in (("no known class", obj), ("no known task", task)) if v is None]
    reason = "matched no template; " + ("; ".join(missing) + " found" if missing else "found by keyword")
    return ParsedInstruction(obj, task, normalise(obj) if obj else None, task, None, reason)
