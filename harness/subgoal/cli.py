"""The `subgoal` command line. Every public module in subgoal.commands adds its subcommands
through a `register(subparsers)` function, so each part of the harness brings its own commands.

Starting fast: registering imports only argparse-level modules; a command imports what it
needs (numpy, the cffi library, the learner) inside its run function, so `subgoal --help` and
`subgoal --version` cost little more than the interpreter's start.

Errors: whatever a user can cause ends as one line `subgoal CMD: error: ...` on stderr and
exit status 1, never a traceback (SUBGOAL_TRACEBACK=1 re-raises, for debugging). An output pipe
closed early (`subgoal actions | head -1`) ends the command quietly with status 141, what the
shell reports for a program stopped by SIGPIPE, so `set -o pipefail` scripts see the same as
for a C tool."""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

import subgoal.commands as commands

DESCRIPTION = """\
subgoal: make robots execute action sequences fast and smoothly.

A planner picks abstract actions; learned action models (model trees) predict how long each action
takes; subgoal refinement chooses the free parameters so that the whole sequence finishes soonest.
This CLI is the host side: it inspects model tables, builds and refines action chains, drives the
ODE simulator, learns models, plans and reproduces the paper's experiments.

`subgoal COMMAND --help` explains a command. Errors are one line and exit status 1.
"""

#: exit status after the reader of stdout went away (128 + SIGPIPE, as the shell reports it)
EXIT_BROKEN_PIPE = 141


class _VersionAction(argparse.Action):
    """--version: the installed package's version (harness/pyproject.toml is its one place)."""

    def __init__(self, option_strings: list[str], dest: str = argparse.SUPPRESS,
                 default: str = argparse.SUPPRESS, help: str | None = None) -> None:
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):  # type: ignore[no-untyped-def]
        import subgoal

        print(f"subgoal {subgoal.__version__}")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="subgoal", description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--version", action=_VersionAction, help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):  # helpers of the commands, not commands
            continue
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(sub)
    return parser


def _command_name(args: argparse.Namespace) -> str:
    report = getattr(args, "report", None)
    return f"{args.command} {report}" if report else str(args.command)


def _os_error_text(exc: OSError) -> str:
    """`<path>: <reason>` for an OSError that names a file, else its own text."""
    reason = exc.strerror or str(exc)
    if exc.filename is not None:
        where = os.fsdecode(exc.filename)
        if exc.filename2 is not None:
            where += f" -> {os.fsdecode(exc.filename2)}"
        return f"{where}: {reason}"
    return str(exc) or type(exc).__name__


def _quiet_broken_pipe() -> int:
    # Python's own recipe (docs of the signal module): point stdout at devnull so that the
    # interpreter's final flush does not raise again.
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return EXIT_BROKEN_PIPE


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except BrokenPipeError:  # `subgoal --help | head -1`
        return _quiet_broken_pipe()
    if not getattr(args, "run", None):
        parser.print_help()
        return 2
    name = _command_name(args)
    from subgoal.errors import SubgoalError

    try:
        code = int(args.run(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, inside the handlers below
        return code
    except BrokenPipeError:
        return _quiet_broken_pipe()
    except KeyboardInterrupt:
        print(f"subgoal {name}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # every failure becomes one line (SUBGOAL_TRACEBACK=1: re-raise)
        if os.environ.get("SUBGOAL_TRACEBACK"):
            raise
        if isinstance(exc, OSError):
            text = _os_error_text(exc)
        elif isinstance(exc, (SubgoalError, ValueError)) or _is_user_error(exc):
            text = str(exc) or type(exc).__name__
        else:  # a bug of ours: still one line, with what to do
            text = (f"internal error {type(exc).__name__}: {exc} (please report it; "
                    f"SUBGOAL_TRACEBACK=1 shows where)")
        print(f"subgoal {name}: error: {text}", file=sys.stderr)
        return 1


#: failures of the parts a user's input reaches that are not ValueErrors: the planner's (no
#: plan, timeout), the simulator's and the learner's shim. Looked up in sys.modules: an
#: exception of one of them exists only once its module was imported.
USER_ERRORS = (("subgoal.planning.planner", "PlannerError"), ("subgoal.sim.world", "SimError"),
               ("subgoal.learn._shim", "ShimError"))


def _is_user_error(exc: Exception) -> bool:
    if isinstance(exc, TimeoutError):
        return True
    for module, name in USER_ERRORS:
        loaded = sys.modules.get(module)
        if loaded is not None and isinstance(exc, getattr(loaded, name)):
            return True
    return False


if __name__ == "__main__":
    sys.exit(main())
