"""Knowledge base: schema validation, paragraphs, novel elements (LLM, fallback), rebuilding, the CLI."""

from __future__ import annotations

import json
import logging
import shutil
from pathlib import Path

import numpy as np
import pytest
from chat_server import ChatServer, Reply

from fg_drake.errors import FgDrakeError
from fg_drake.knowledge import cli as knowledge_cli
from fg_drake.knowledge.base import KnowledgeBase, build_knowledge_base, shipped_base_dir
from fg_drake.knowledge.llm import ChatClient, LLMConfig
from fg_drake.knowledge.prompts import PROMPT_SETS, render_prompt, split_sentences
from fg_drake.vocabulary import CLASSES, TASKS, slug

FIXTURE = Path(__file__).parent / "fixtures" / "knowledge"


def letter_similarity(texts: list[str]) -> np.ndarray:
    """A deterministic stand-in for MiniLM: unit vectors of letter counts."""
    vectors = np.array([[t.count(c) for c in "abcdefghijklmnopqrstuvwxyz"] for t in texts], dtype=float) + 1e-9
    return vectors / np.linalg.norm(vectors, axis=1, keepdims=True)


@pytest.fixture
def base() -> KnowledgeBase:
    return KnowledgeBase(FIXTURE, similarity=letter_similarity)


@pytest.fixture
def user_base(tmp_path) -> Path:
    folder = tmp_path / "base"
    shutil.copytree(FIXTURE, folder)
    return folder


def test_loads_fixture(base):
    assert base.names("class") == ("knife", "mug") and base.names("task") == ("cut", "pour")
    assert base.has("Mug", "class") and base.has("  pour ", "task") and not base.has("mug", "task")
    description = base.describe("mug", "class")
    assert description.source == "base" and set(description.answers) == {"O2O", "O2T", "O2P"}
    assert all(len(p) == 2 and all(len(s) == 3 for s in p) for p in description.answers.values())


def test_paragraphs_reproducible_and_sized(base):
    first = base.paragraphs("mug", "class", "semantic", n=30, seed=5)
    assert first == base.paragraphs("mug", "class", "semantic", n=30, seed=5)
    assert first != base.paragraphs("mug", "class", "semantic", n=30, seed=6)
    counts = [len(split_sentences(p)) for p in first]
    assert min(counts) >= 2 and max(counts) <= 6 and len(set(counts)) >= 3
    answers = base.describe("mug", "class").answers
    for set_name in ("O2O", "O2T"):  # every paragraph draws on both semantic sets
        sentences = [s for prompt in answers[set_name] for a in prompt for s in split_sentences(a)]
        assert all(any(s in p for s in sentences) for p in first)
    geometric = base.paragraphs("cut", "task", "geometric", n=20, seed=1)
    assert all(2 <= len(p.splitlines()) <= 6 and all(line.startswith("- ") for line in p.splitlines())
               for p in geometric)


MUTATIONS = {
    "top level": (lambda d: [d], "top level"),
    "unknown key": (lambda d: d | {"answer": 1}, "unknown key 'answer'"),
    "missing answers": (lambda d: {k: v for k, v in d.items() if k != "answers"}, "missing key 'answers'"),
    "kind": (lambda d: d | {"kind": "task"}, "key 'kind'"),
    "missing set": (lambda d: d | {"answers": {k: v for k, v in d["answers"].items() if k != "O2T"}}, "'answers'"),
    "prompt count": (lambda d: d | {"answers": d["answers"] | {"O2O": d["answers"]["O2O"][:1]}}, "answers.O2O"),
    "empty answer": (lambda d: d | {"answers": d["answers"] | {"O2T": [["a", "", "c"], ["a", "b", "c"]]}},
                     r"answers.O2T\[0\]\[1\]"),
    "answer count": (lambda d: d | {"answers": d["answers"] | {"O2T": [["a", "b"], ["a", "b", "c"]]}},
                     "answers_per_prompt = 3"),
    "geometric": (lambda d: d | {"answers": d["answers"] | {"O2P": [["prose"] * 3, ["- a: b"] * 3]}},
                  r"answers.O2P\[0\]\[0\]"),
    "name": (lambda d: d | {"name": "cup"}, "should then be 'cup.json'"),
}


@pytest.mark.parametrize("mutation", MUTATIONS)
def test_malformed_file_names_file_and_key(user_base, mutation):
    path = user_base / "classes" / "mug.json"
    change, match = MUTATIONS[mutation]
    path.write_text(json.dumps(change(json.loads(path.read_text()))))
    with pytest.raises(FgDrakeError, match=match) as error:
        KnowledgeBase(user_base)
    assert str(path) in str(error.value)


def test_invalid_json_and_provenance(user_base):
    (user_base / "tasks" / "cut.json").write_text("{not json")
    with pytest.raises(FgDrakeError, match="cut.json: not valid UTF-8 JSON"):
        KnowledgeBase(user_base)
    (user_base / "tasks" / "cut.json").unlink()
    (user_base / "provenance.json").write_text(json.dumps({"prompt_set_version": "v0"}))
    with pytest.raises(FgDrakeError, match="provenance.json: key 'prompt_set_version'"):
        KnowledgeBase(user_base)
    with pytest.raises(FgDrakeError, match="does not exist"):
        KnowledgeBase(user_base / "nope")


def test_empty_name_and_bad_kind(base):
    with pytest.raises(FgDrakeError, match="empty class or task name"):
        base.describe("  ", "class")
    with pytest.raises(FgDrakeError, match="unknown kind 'object'"):
        base.describe("mug", "object")


def test_novel_without_llm_falls_back_with_warning(base, caplog):
    with caplog.at_level(logging.WARNING), pytest.warns(UserWarning, match="nearest known class: 'mug'"):
        description = base.describe("muggy cup", "class")
    assert description.source == "fallback" and description.stand_ins[0][0] == "mug"
    assert description.answers == base.describe("mug", "class").answers
    assert "no LLM is configured" in caplog.text
    assert base.paragraphs("muggy cup", "class", "semantic", n=2, seed=0)  # never an empty description


def test_fallback_with_minilm_picks_a_related_element():
    base = KnowledgeBase(FIXTURE)
    with pytest.warns(UserWarning):
        assert base.describe("dagger", "class").stand_ins[0][0] == "knife"
    with pytest.warns(UserWarning):
        assert base.describe("pouring", "task").stand_ins[0][0] == "pour"


def test_fallback_merges_k_elements(tmp_path):
    base = KnowledgeBase(FIXTURE, similarity=letter_similarity, fallback_k=2)
    with pytest.warns(UserWarning, match="nearest known classes"):
        description = base.describe("spork", "class")
    assert sorted(n for n, _ in description.stand_ins) == ["knife", "mug"]
    assert all(len(s) == 6 for p in description.answers.values() for s in p)


def test_novel_with_llm_asks_prompt_set_v1(tmp_path):
    with ChatServer() as server:
        client = ChatClient(LLMConfig(base_url=server.url, model="m", cache_dir=tmp_path / "llm",
                                      requests_per_second=1000))
        base = KnowledgeBase(FIXTURE, client=client, similarity=letter_similarity)
        description = base.describe("spork", "class")
        assert description.source == "llm" and len(server.requests) == 3 * 2 * 3
        prompts = {r["body"]["messages"][-1]["content"] for r in server.requests}
        assert prompts == {render_prompt(s, i, "spork") for s in ("O2O", "O2T", "O2P") for i in range(2)}
        assert description.answers["O2P"][0][0].splitlines()[0].startswith("- part one: a cylinder")
        assert "Use 1-2 sentences" in render_prompt("O2T", 0, "spork")
        again = KnowledgeBase(FIXTURE, client=client).describe("spork", "class")
        assert again.answers == description.answers and len(server.requests) == 18  # from the disk cache


def test_llm_failure_falls_back(tmp_path):
    with ChatServer() as server:
        server.script = [Reply(500, b"down")] * 2
        config = LLMConfig(base_url=server.url, model="m", cache_dir=tmp_path / "llm", max_retries=1, backoff_s=0)
        base = KnowledgeBase(FIXTURE, client=ChatClient(config), similarity=letter_similarity)
        with pytest.warns(UserWarning, match=r"the LLM failed \(LLM request to .* HTTP 500"):
            assert base.describe("cutting", "task").source == "fallback"


def test_build_knowledge_base_round_trip(tmp_path):
    with ChatServer() as server:
        client = ChatClient(LLMConfig(base_url=server.url, model="tiny-llm", cache_dir=tmp_path / "llm",
                                      requests_per_second=1000))
        out = build_knowledge_base(client, ["spork", "beer mug"], ["wipe down"], tmp_path / "kb", 2)
    base = KnowledgeBase(out)
    assert base.names("class") == ("beer mug", "spork") and base.names("task") == ("wipe down",)
    assert (out / "classes" / "beer_mug.json").is_file() and (out / "tasks" / "wipe_down.json").is_file()
    provenance = json.loads((out / "provenance.json").read_text())
    assert provenance["prompt_set_version"] == "v1" and provenance["answers_per_prompt"] == 2
    assert provenance["generator"]["model"] == "tiny-llm"
    assert all(len(s) == 2 for p in base.describe("wipe down", "task").answers.values() for s in p)


def test_cli_show_known_and_novel(capsys, monkeypatch):
    import argparse

    parser = argparse.ArgumentParser()
    knowledge_cli.register(parser.add_subparsers(dest="command"))
    monkeypatch.setattr("fg_drake.knowledge.base._minilm_similarity", lambda: letter_similarity)
    args = parser.parse_args(["knowledge", "show", "pour", "--base", str(FIXTURE)])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "task 'pour': base" in out and "T2P (geometric)" in out and "sample semantic paragraph" in out
    args = parser.parse_args(["knowledge", "show", "muggy cup", "--base", str(FIXTURE)])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "novel class" in out and "standing in: mug" in out


def test_prompt_sets_match_contract():
    assert {s: len(p.prompts) for s, p in PROMPT_SETS.items()} == dict.fromkeys(
        ("O2O", "O2T", "O2P", "T2T", "T2O", "T2P"), 2)
    assert render_prompt("T2T", 0, "pick up") == ("Name verbs that are semantically close to 'pick up' and say how "
                                                  "they differ. Use 1-2 sentences in a detailed and scientific "
                                                  "response.")
    assert render_prompt("O2P", 1, "mug").endswith("approximate sizes.")


def test_shipped_base_is_valid_and_complete():
    assert any(shipped_base_dir().glob("*/*.json"))
    base = KnowledgeBase()  # validates every file
    missing = [c for c in CLASSES if not base.has(c, "class")] + [t for t in TASKS if not base.has(t, "task")]
    assert not missing, f"shipped base lacks: {', '.join(slug(m) for m in missing)}"
