"""The `subgoal` command line. Every module in subgoal.commands adds its subcommands through a
`register(subparsers)` function, so each part of the harness brings its own commands."""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

import subgoal.commands as commands
from subgoal.errors import SubgoalError

DESCRIPTION = """\
subgoal: make robots execute action sequences fast and smoothly.

A planner picks abstract actions; learned action models (model trees) predict how long each action
takes; subgoal refinement chooses the free parameters so that the whole sequence finishes soonest.
This CLI is the host side: it inspects model tables, builds and refines action chains, drives the
ODE simulator, learns models, plans and reproduces the paper's experiments.
"""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="subgoal", description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "run", None):
        parser.print_help()
        return 2
    try:
        return int(args.run(args) or 0)
    except (SubgoalError, FileNotFoundError, ValueError) as exc:
        print(f"subgoal {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"subgoal {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
