"""`fg-drake` command line. Each area registers its own sub-commands from its `cli` module.

User errors (:class:`fg_drake.errors.FgDrakeError`) print one line and exit with code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from fg_drake.errors import FgDrakeError

# Each module defines register(subparsers) that adds its commands and sets `func` on the parser.
COMMAND_MODULES: tuple[str, ...] = (
    "fg_drake.learning.cli",
    "fg_drake.trials.cli",
    "fg_drake.trials.report_cli",
    "fg_drake.knowledge.cli",
    "fg_drake.objects.cli",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fg-drake", description=__doc__.splitlines()[0])
    subparsers = parser.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except FgDrakeError as error:
        print(f"fg-drake: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("fg-drake: interrupted; finished trials are kept and a rerun resumes", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
