"""Prompt sets v1 (FoundationGrasp §IV-B) and the assembly of single answers into description paragraphs.

The LLM answers each prompt N_a times; one answer is only a partial view of a class or task, so paragraphs
are random combinations of single answers (2–6 sentences or bullet lines), reproducible from a seed.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from fg_drake.errors import FgDrakeError

PROMPT_SET_VERSION = "v1"
SEMANTIC_SUFFIX = "Use 1-2 sentences in a detailed and scientific response."
KNOWLEDGE_KINDS = ("semantic", "geometric")
ELEMENT_KINDS = ("class", "task")
MIN_SENTENCES, MAX_SENTENCES = 2, 6


@dataclass(frozen=True)
class PromptSet:
    """One prompt set: which element it describes, which kind of knowledge it yields, its prompts."""

    name: str
    element: str  # "class" or "task"
    knowledge: str  # "semantic" or "geometric"
    prompts: tuple[str, ...]
    placeholder: str  # "obj" or "task"


PROMPT_SETS: dict[str, PromptSet] = {
    s.name: s
    for s in (
        PromptSet("O2O", "class", "semantic", (
            "Name objects that are similar to a {obj} in shape or geometry, and say what they share.",
            "Name objects that serve a similar function or use as a {obj}, and say what they share.",
        ), "obj"),
        PromptSet("O2T", "class", "semantic", (
            "What is the common use or function of a {obj}?",
            "Which tasks can a person perform with a {obj}, and with which part?",
        ), "obj"),
        PromptSet("O2P", "class", "geometric", (
            ("What parts is a {obj} composed of? Answer as a bullet list of parts, each with a short "
             "description of its shape."),
            ("Describe the geometry of a {obj}: answer as a bullet list of its parts with their shape "
             "primitives and approximate sizes."),
        ), "obj"),
        PromptSet("T2T", "task", "semantic", (
            "Name verbs that are semantically close to '{task}' and say how they differ.",
            "Which actions achieve a similar effect to '{task}'?",
        ), "task"),
        PromptSet("T2O", "task", "semantic", (
            "Which objects can be used to {task}, and why?",
            "Which household objects support a person who wants to {task}?",
        ), "task"),
        PromptSet("T2P", "task", "geometric", (
            ("What geometric primitives on an object can be used to {task}? Answer as a bullet list of "
             "primitives."),
            ("Which shape features of a tool's part matter when you {task}? Answer as a bullet list of "
             "primitives, each with a short reason."),
        ), "task"),
    )
}


def sets_for(element: str, knowledge: str | None = None) -> tuple[str, ...]:
    """Names of the prompt sets that describe a class or a task, optionally of one kind of knowledge."""
    if element not in ELEMENT_KINDS:
        raise FgDrakeError(f"unknown element kind '{element}' (expected one of {', '.join(ELEMENT_KINDS)})")
    if knowledge is not None and knowledge not in KNOWLEDGE_KINDS:
        raise FgDrakeError(f"unknown kind of knowledge '{knowledge}' (expected semantic or geometric)")
    return tuple(
        s.name for s in PROMPT_SETS.values()
        if s.element == element and (knowledge is None or s.knowledge == knowledge)
    )


def render_prompt(set_name: str, index: int, name: str) -> str:
    """The full text sent to the LLM for prompt `index` of `set_name` about class or task `name`."""
    if set_name not in PROMPT_SETS:
        raise FgDrakeError(f"unknown prompt set '{set_name}' (expected one of {', '.join(PROMPT_SETS)})")
    prompt_set = PROMPT_SETS[set_name]
    if not 0 <= index < len(prompt_set.prompts):
        raise FgDrakeError(f"prompt set {set_name} has no prompt {index} (it has {len(prompt_set.prompts)})")
    if not name.strip():
        raise FgDrakeError("empty class or task name in a prompt")
    text = prompt_set.prompts[index].format(**{prompt_set.placeholder: name.strip()})
    return f"{text} {SEMANTIC_SUFFIX}" if prompt_set.knowledge == "semantic" else text


_THINK = re.compile(r"<think>.*?</think>", re.DOTALL)
_BULLET = re.compile(r"^\s*(?:[-*•]|\d+[.)])\s+")
_SENTENCE_END = re.compile(r"(?<=[.!?])\s+(?=[A-Z0-9\"'(])")


def clean_answer(text: str, knowledge: str) -> str:
    """Normalise one raw LLM answer to the schema: one line of prose, or "- item" bullet lines."""
    text = _THINK.sub("", text).strip()
    if knowledge == "semantic":
        return " ".join(text.replace("*", "").split())
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    bullets = [_BULLET.sub("", line) for line in lines if _BULLET.match(line)]
    items = bullets or lines  # an answer without list markers still lists one item per line
    return "\n".join(f"- {' '.join(item.replace('**', '').split())}" for item in items)


def split_sentences(text: str) -> list[str]:
    """Sentences of a semantic answer (a plain splitter: the answers are short, well-formed prose)."""
    return [s.strip() for s in _SENTENCE_END.split(text.strip()) if s.strip()]


def _part(line: str) -> str:
    """The part or primitive a bullet line names ("- handle: ..." -> "handle"), to avoid repeating it."""
    return line.lstrip("- ").split(":", 1)[0].strip().lower()


def _semantic_paragraph(pools: list[list[str]], sets: list[str], target: int, rng: np.random.Generator) -> str:
    """Whole answers (their sentences belong together): first one from each set, then more until `target`."""
    queues = [list(rng.permutation(len(p))) for p in pools]
    order = [int(q) for q in rng.permutation(len(pools))]
    seen: set[str] = set()
    firsts = [q for q in order if not (sets[q] in seen or seen.add(sets[q]))]
    order = firsts + [q for q in order if q not in firsts]
    sentences: list[str] = []
    for round_index in range(max(len(p) for p in pools)):
        for position, q in enumerate(order):
            required = round_index == 0 and position < len(firsts)
            if queues[q] and (required or len(sentences) < target):
                piece = split_sentences(pools[q][queues[q].pop()])
                if required or len(sentences) + len(piece) <= MAX_SENTENCES:
                    sentences.extend(piece)
    return " ".join(sentences[:MAX_SENTENCES])


def _geometric_paragraph(pools: list[list[str]], sets: list[str], target: int, rng: np.random.Generator) -> str:
    """Bullet lines interleaved from one random answer per prompt, each part named once."""
    picked = [[ln.strip() for ln in p[int(rng.integers(len(p)))].splitlines() if ln.strip()] for p in pools]
    lines, parts = [], set()
    for row in range(max(len(p) for p in picked)):
        for q in rng.permutation(len(picked)):
            if row < len(picked[q]) and len(lines) < target and _part(picked[q][row]) not in parts:
                lines.append(picked[q][row])
                parts.add(_part(picked[q][row]))
    return "\n".join(lines)


def assemble_paragraphs(
    answers: Mapping[str, Sequence[Sequence[str]]],
    n_paragraphs: int,
    rng: np.random.Generator | int,
    knowledge: str = "semantic",
) -> list[str]:
    """`n_paragraphs` paragraphs of 2–6 sentences (or bullet lines) combined at random from single answers.

    `answers` maps prompt-set names to [prompt][sample] answer strings; only the sets of the requested kind
    of knowledge are used (semantic: O2O+O2T or T2T+T2O; geometric: O2P or T2P). A semantic paragraph always
    holds at least one answer of each set; a geometric one interleaves parts from every prompt.
    """
    if knowledge not in KNOWLEDGE_KINDS:
        raise FgDrakeError(f"unknown kind of knowledge '{knowledge}' (expected semantic or geometric)")
    rng = np.random.default_rng(rng)
    pools, sets = [], []
    for name, prompts in answers.items():
        if name in PROMPT_SETS and PROMPT_SETS[name].knowledge == knowledge:
            for samples in prompts:
                if kept := [a for a in samples if a.strip()]:
                    pools.append(kept)
                    sets.append(name)
    if not pools:
        raise FgDrakeError(f"no {knowledge} answers to build paragraphs from (sets: {', '.join(answers)})")
    build = _semantic_paragraph if knowledge == "semantic" else _geometric_paragraph
    return [build(pools, sets, int(rng.integers(MIN_SENTENCES, MAX_SENTENCES + 1)), rng)
            for _ in range(n_paragraphs)]
