"""`fg-drake knowledge build | show`: regenerate the knowledge base with an LLM, or print what is known."""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

from fg_drake.knowledge.base import KnowledgeBase, build_knowledge_base, shipped_base_dir
from fg_drake.knowledge.llm import DEFAULT_API_KEY_ENV, ChatClient, LLMConfig
from fg_drake.knowledge.prompts import PROMPT_SETS, sets_for
from fg_drake.vocabulary import CLASSES, TASKS


def _add_llm_arguments(parser: argparse.ArgumentParser, required: bool) -> None:
    parser.add_argument("--llm-url", required=required, help="OpenAI-compatible base URL, e.g. "
                        "http://127.0.0.1:8000/v1 (vLLM), :8080 (llama.cpp), :11434 (Ollama)")
    parser.add_argument("--model", required=required, help="model name as the server knows it")
    parser.add_argument("--api-key-env", default=DEFAULT_API_KEY_ENV,
                        help=f"NAME of the environment variable holding the API key (default {DEFAULT_API_KEY_ENV})")
    parser.add_argument("--temperature", type=float, default=1.0)
    parser.add_argument("--rps", type=float, default=2.0, help="requests per second at most")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per request")


def _client(args: argparse.Namespace) -> ChatClient | None:
    if not args.llm_url:
        return None
    return ChatClient(LLMConfig(base_url=args.llm_url, model=args.model or "", api_key_env=args.api_key_env,
                                temperature=args.temperature, requests_per_second=args.rps,
                                timeout_s=args.timeout))


def register(subparsers: argparse._SubParsersAction) -> None:
    knowledge = subparsers.add_parser("knowledge", help="knowledge base: build with an LLM, show an element")
    commands = knowledge.add_subparsers(dest="knowledge_command", required=True)

    build = commands.add_parser("build", help="regenerate the knowledge base with an LLM (prompt set v1)")
    _add_llm_arguments(build, required=True)
    build.add_argument("--out", type=Path, default=shipped_base_dir(), help="output folder (default: shipped base)")
    build.add_argument("--classes", nargs="*", default=list(CLASSES), help="class names (default: all 75)")
    build.add_argument("--tasks", nargs="*", default=list(TASKS), help="task names (default: all 56)")
    build.add_argument("--answers-per-prompt", type=int, default=3, help="N_a independent answers per prompt")
    build.set_defaults(func=_build)

    show = commands.add_parser("show", help="print what is known about a class or task (or its fallback)")
    show.add_argument("name", help="class or task name, e.g. 'beer mug' or 'pick up'")
    show.add_argument("--kind", choices=("class", "task"), default=None,
                      help="class or task (default: whichever the base knows; class when novel)")
    show.add_argument("--base", type=Path, default=None, help="knowledge base folder (default: shipped base)")
    show.add_argument("--seed", type=int, default=0, help="seed of the sample paragraphs")
    _add_llm_arguments(show, required=False)
    show.set_defaults(func=_show)


def _build(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    client = _client(args)
    assert client is not None  # --llm-url is required for build
    total = len(args.classes) + len(args.tasks)
    with tqdm(total=total, desc="knowledge", unit="element") as bar:
        def step(label: str) -> None:
            bar.set_postfix_str(label)
            bar.update(1)

        out = build_knowledge_base(client, args.classes, args.tasks, args.out, args.answers_per_prompt, step)
    print(f"wrote {total} elements and provenance.json to {out}")
    return 0


def _show(args: argparse.Namespace) -> int:
    base = KnowledgeBase(args.base, client=_client(args))
    kind = args.kind or ("task" if base.has(args.name, "task") and not base.has(args.name, "class") else "class")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the fallback is reported below, in full
        description = base.describe(args.name, kind)
    print(f"{kind} '{description.name}': {description.source}")
    if description.source == "fallback":
        print(f"  novel {kind}, no LLM answer; standing in: "
              + ", ".join(f"{n} (similarity {s:.2f})" for n, s in description.stand_ins))
    elif description.source == "llm":
        print(f"  novel {kind}, described by the LLM")
    for set_name in sets_for(kind):
        print(f"\n{set_name} ({PROMPT_SETS[set_name].knowledge}):")
        for i, samples in enumerate(description.answers[set_name]):
            print(f"  prompt {i}:")
            for j, answer in enumerate(samples, 1):
                first, *rest = answer.splitlines()
                print(f"    {j}. {first}" + "".join(f"\n       {line}" for line in rest))
    for knowledge in ("semantic", "geometric"):
        paragraph = base.paragraphs(description.name, kind, knowledge, 1, args.seed)[0]
        print(f"\nsample {knowledge} paragraph (seed {args.seed}):\n  " + paragraph.replace("\n", "\n  "))
    return 0
