"""The knowledge base: LLM answers to prompt set v1 for every known class and task, and novel-element lookup.

The shipped base (fg_drake/knowledge/data/base) makes everything work offline. A class or task that is not
in it is a novel element: with an LLM configured it is described on the fly (answers cached on disk by the
client); without one, or when the LLM fails, the nearest known elements by MiniLM similarity stand in, with
a warning that names them. Files are validated against the schema in docs/knowledge.md.
"""

from __future__ import annotations

import datetime
import json
import logging
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from fg_drake.errors import FgDrakeError
from fg_drake.knowledge.llm import ChatClient
from fg_drake.knowledge.prompts import (
    ELEMENT_KINDS,
    PROMPT_SET_VERSION,
    PROMPT_SETS,
    assemble_paragraphs,
    clean_answer,
    render_prompt,
    sets_for,
)
from fg_drake.paths import package_data
from fg_drake.vocabulary import slug

log = logging.getLogger(__name__)

Answers = dict[str, list[list[str]]]
_FOLDER_OF = {"class": "classes", "task": "tasks"}


def shipped_base_dir() -> Path:
    """Folder of the knowledge base that ships with fg_drake."""
    return package_data("knowledge", "data", "base")


@dataclass(frozen=True)
class Description:
    """What is known about one class or task, and where it came from.

    source: "base" (in the knowledge base), "llm" (asked the configured LLM now or from its cache), or
    "fallback" (novel and no LLM answer: `stand_ins` are the known elements whose answers are used,
    with their cosine similarity to `name`).
    """

    name: str
    kind: str
    answers: Answers
    source: str
    stand_ins: tuple[tuple[str, float], ...] = ()


def _check_kind(kind: str) -> None:
    if kind not in ELEMENT_KINDS:
        raise FgDrakeError(f"unknown kind '{kind}' (expected class or task)")


def _clean_name(name: str) -> str:
    cleaned = " ".join(name.strip().lower().split())
    if not cleaned:
        raise FgDrakeError("empty class or task name")
    return cleaned


def validate_element(data: object, kind: str, where: str, answers_per_prompt: int | None = None) -> Answers:
    """The answers of one element file, or FgDrakeError naming `where` (the file) and the bad key."""
    if not isinstance(data, dict):
        raise FgDrakeError(f"{where}: top level must be an object with keys name, kind, answers")
    unknown = set(data) - {"name", "kind", "answers"}
    if unknown:
        raise FgDrakeError(f"{where}: unknown key '{min(unknown)}' (allowed: name, kind, answers)")
    for key in ("name", "kind", "answers"):
        if key not in data:
            raise FgDrakeError(f"{where}: missing key '{key}'")
    if not isinstance(data["name"], str) or not data["name"].strip():
        raise FgDrakeError(f"{where}: key 'name' must be a non-empty string")
    if data["kind"] != kind:
        raise FgDrakeError(f"{where}: key 'kind' is {data['kind']!r}, expected '{kind}' in this folder")
    answers = data["answers"]
    expected = sets_for(kind)
    if not isinstance(answers, dict) or set(answers) != set(expected):
        got = sorted(answers) if isinstance(answers, dict) else type(answers).__name__
        raise FgDrakeError(f"{where}: key 'answers' must have exactly the sets {', '.join(expected)} (got {got})")
    for set_name in expected:
        prompts = answers[set_name]
        n_prompts = len(PROMPT_SETS[set_name].prompts)
        if not isinstance(prompts, list) or len(prompts) != n_prompts:
            raise FgDrakeError(f"{where}: key 'answers.{set_name}' must be a list of {n_prompts} prompt lists")
        for i, samples in enumerate(prompts):
            key = f"answers.{set_name}[{i}]"
            if not isinstance(samples, list) or not samples:
                raise FgDrakeError(f"{where}: key '{key}' must be a non-empty list of answer strings")
            if answers_per_prompt is not None and len(samples) != answers_per_prompt:
                raise FgDrakeError(f"{where}: key '{key}' has {len(samples)} answers, provenance.json says "
                                   f"answers_per_prompt = {answers_per_prompt}")
            for j, answer in enumerate(samples):
                if not isinstance(answer, str) or not answer.strip():
                    raise FgDrakeError(f"{where}: key '{key}[{j}]' must be a non-empty string")
                if PROMPT_SETS[set_name].knowledge == "geometric" and not any(
                        line.startswith("- ") for line in answer.splitlines()):
                    raise FgDrakeError(f"{where}: key '{key}[{j}]' is geometric and needs '- part: ...' lines")
    return answers


def _read_json(path: Path) -> object:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise FgDrakeError(f"{path}: not valid UTF-8 JSON ({error})") from None


class KnowledgeBase:
    """Answers per known class and task, loaded and validated from a folder (the shipped base by default).

    `client`: an LLM for novel elements (None: offline, use the similarity fallback). `similarity`: a function
    mapping texts to unit vectors for the fallback (default: MiniLM sentence embeddings, loaded on first use).
    """

    def __init__(self, folder: Path | str | None = None, *, client: ChatClient | None = None,
                 answers_per_prompt: int = 3, fallback_k: int = 1,
                 similarity: Callable[[list[str]], np.ndarray] | None = None) -> None:
        self.folder = Path(folder).expanduser() if folder is not None else shipped_base_dir()
        if not self.folder.is_dir():
            raise FgDrakeError(f"knowledge base folder '{self.folder}' does not exist")
        self.client = client
        self.answers_per_prompt = answers_per_prompt
        self.fallback_k = fallback_k
        self._similarity = similarity
        self.provenance = self._load_provenance()
        expected_n = self.provenance.get("answers_per_prompt") if self.provenance else None
        self._elements: dict[tuple[str, str], tuple[str, Answers]] = {}
        for kind in ELEMENT_KINDS:
            for path in sorted((self.folder / _FOLDER_OF[kind]).glob("*.json")):
                data = _read_json(path)
                answers = validate_element(data, kind, str(path), expected_n)
                name = _clean_name(data["name"])  # type: ignore[index]
                if slug(name) != path.stem:
                    raise FgDrakeError(f"{path}: key 'name' is '{name}' but the file should then be "
                                       f"'{slug(name)}.json'")
                self._elements[(kind, slug(name))] = (name, answers)
        self._novel: dict[tuple[str, str], Description] = {}
        self._name_vectors: dict[str, np.ndarray] = {}

    def _load_provenance(self) -> dict:
        path = self.folder / "provenance.json"
        if not path.is_file():
            return {}
        data = _read_json(path)
        if not isinstance(data, dict):
            raise FgDrakeError(f"{path}: top level must be an object")
        if data.get("prompt_set_version") != PROMPT_SET_VERSION:
            raise FgDrakeError(f"{path}: key 'prompt_set_version' is {data.get('prompt_set_version')!r}; this "
                               f"fg_drake reads prompt set '{PROMPT_SET_VERSION}'")
        n = data.get("answers_per_prompt")
        if n is not None and (not isinstance(n, int) or n < 1):
            raise FgDrakeError(f"{path}: key 'answers_per_prompt' must be a positive integer (got {n!r})")
        return data

    def names(self, kind: str) -> tuple[str, ...]:
        """Known class or task names, sorted."""
        _check_kind(kind)
        return tuple(sorted(name for (k, _), (name, _) in self._elements.items() if k == kind))

    def has(self, name: str, kind: str) -> bool:
        """True when `name` is in the base (not counting novel elements described at run time)."""
        _check_kind(kind)
        return (kind, slug(_clean_name(name))) in self._elements

    def describe(self, name: str, kind: str) -> Description:
        """The answers for a class or task: from the base, else the LLM, else the nearest known elements."""
        _check_kind(kind)
        name = _clean_name(name)
        key = (kind, slug(name))
        if key in self._elements:
            return Description(self._elements[key][0], kind, self._elements[key][1], "base")
        if key not in self._novel:
            self._novel[key] = self._describe_novel(name, kind)
        return self._novel[key]

    def paragraphs(self, name: str, kind: str, kind_of_knowledge: str = "semantic", n: int = 1,
                   seed: int = 0) -> list[str]:
        """`n` description paragraphs (2–6 sentences or bullet lines) of one element, reproducible by seed."""
        return assemble_paragraphs(self.describe(name, kind).answers, n, seed, kind_of_knowledge)

    def _describe_novel(self, name: str, kind: str) -> Description:
        if self.client is not None:
            try:
                answers = ask_element(self.client, name, kind, self.answers_per_prompt)
                log.info("described novel %s '%s' with %r", kind, name, self.client)
                return Description(name, kind, answers, "llm")
            except FgDrakeError as error:
                reason = f"the LLM failed ({error})"
        else:
            reason = "no LLM is configured"
        return self._fallback(name, kind, reason)

    def _fallback(self, name: str, kind: str, reason: str) -> Description:
        known = self.names(kind)
        if not known:
            raise FgDrakeError(f"{kind} '{name}' is novel, {reason}, and the knowledge base "
                               f"'{self.folder}' has no {kind} to stand in for it")
        scores = self._similarities(name, kind, known)
        order = np.argsort(-scores)[: max(1, self.fallback_k)]
        stand_ins = tuple((known[i], float(scores[i])) for i in order)
        answers: Answers = {}
        for other, _ in stand_ins:
            for set_name, prompts in self.describe(other, kind).answers.items():
                merged = answers.setdefault(set_name, [[] for _ in prompts])
                for bucket, samples in zip(merged, prompts):
                    bucket.extend(samples)
        message = (f"{kind} '{name}' is not in the knowledge base and {reason}; using the knowledge of the "
                   f"nearest known {kind if len(stand_ins) == 1 else _FOLDER_OF[kind]}: " + ", ".join(f"'{n}' (similarity {s:.2f})" for n, s in stand_ins))
        warnings.warn(message, stacklevel=4)
        log.warning(message)
        return Description(name, kind, answers, "fallback", stand_ins)

    def _similarities(self, name: str, kind: str, known: tuple[str, ...]) -> np.ndarray:
        embed = self._similarity or _minilm_similarity()
        self._similarity = embed
        if kind not in self._name_vectors or len(self._name_vectors[kind]) != len(known):
            self._name_vectors[kind] = embed(list(known))
        return self._name_vectors[kind] @ embed([name])[0]


@cache
def _minilm_similarity() -> Callable[[list[str]], np.ndarray]:
    """MiniLM sentence embeddings as numpy unit vectors (loaded once, on first use: it takes a second)."""
    from fg_drake.knowledge.encoders import MiniLMEncoder

    encoder = MiniLMEncoder()
    return lambda texts: encoder.sentence_embedding(texts).numpy()


def ask_element(client: ChatClient, name: str, kind: str, answers_per_prompt: int = 3) -> Answers:
    """Prompt set v1 for one class or task: every prompt answered `answers_per_prompt` times, cleaned."""
    answers: Answers = {}
    for set_name in sets_for(kind):
        knowledge = PROMPT_SETS[set_name].knowledge
        answers[set_name] = [
            [clean_answer(a, knowledge) for a in client.sample(render_prompt(set_name, i, name), answers_per_prompt)]
            for i in range(len(PROMPT_SETS[set_name].prompts))
        ]
    for set_name, prompts in answers.items():  # an LLM can return only markup; never store empty answers
        for i, samples in enumerate(prompts):
            if not all(samples):
                raise FgDrakeError(f"LLM gave an empty answer to {set_name} prompt {i} about '{name}'")
    return answers


def build_knowledge_base(client: ChatClient, names_classes: Iterable[str], names_tasks: Iterable[str],
                         out_dir: Path | str, answers_per_prompt: int = 3,
                         progress: Callable[[str], None] | None = None) -> Path:
    """Regenerate a knowledge base with a real LLM: one JSON file per element plus provenance.json.

    Every raw answer is cached by the client, so an interrupted build resumes without asking again.
    """
    out = Path(out_dir).expanduser()
    todo = [("class", _clean_name(n)) for n in names_classes] + [("task", _clean_name(n)) for n in names_tasks]
    for kind, name in todo:
        answers = ask_element(client, name, kind, answers_per_prompt)
        record = {"name": name, "kind": kind, "answers": answers}
        validate_element(record, kind, f"generated {kind} '{name}'", answers_per_prompt)
        folder = out / _FOLDER_OF[kind]
        folder.mkdir(parents=True, exist_ok=True)
        (folder / f"{slug(name)}.json").write_text(json.dumps(record, ensure_ascii=False, indent=2) + "\n",
                                                  encoding="utf-8")
        if progress is not None:
            progress(f"{kind} {name}")
    provenance = {
        "prompt_set_version": PROMPT_SET_VERSION,
        "generator": {"model": client.config.model, "temperature": client.config.temperature,
                      "max_tokens": client.config.max_tokens, "seed": client.config.seed,
                      "system_prompt": client.config.system_prompt},
        "date": datetime.date.today().isoformat(),
        "answers_per_prompt": answers_per_prompt,
        "classes": sum(k == "class" for k, _ in todo),
        "tasks": sum(k == "task" for k, _ in todo),
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "provenance.json").write_text(json.dumps(provenance, indent=2) + "\n", encoding="utf-8")
    return out
