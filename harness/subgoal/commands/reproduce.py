"""`subgoal reproduce NAME`: the paper's tables and figures (modules in subgoal.reports).

The reports register their subcommands only when `reproduce` is the command being parsed (or
its help is asked for): importing them (numpy, matplotlib, the learner) is then paid by that
command alone, not by `subgoal --help`."""

from __future__ import annotations

import argparse
import importlib
import pkgutil
from typing import Any


class _ReportsParser(argparse.ArgumentParser):
    """The `reproduce` parser: adds a subcommand per module of subgoal.reports that has
    `register(subparsers)` the first time it parses or formats its help."""

    def _load_reports(self) -> None:
        if getattr(self, "_reports_loaded", False):
            return
        self._reports_loaded = True
        import subgoal.reports as reports

        names = self.add_subparsers(dest="report", metavar="REPORT",
                                    parser_class=argparse.ArgumentParser)
        for info in sorted(pkgutil.iter_modules(reports.__path__), key=lambda m: m.name):
            module = importlib.import_module(f"{reports.__name__}.{info.name}")
            if hasattr(module, "register"):  # a report; the others are the reports' helpers
                module.register(names)

    def parse_known_args(self, args: Any = None, namespace: Any = None) -> Any:
        self._load_reports()
        return super().parse_known_args(args, namespace)

    def format_help(self) -> str:
        self._load_reports()
        return super().format_help()


def register(sub: argparse._SubParsersAction) -> None:
    default_class = sub._parser_class
    sub._parser_class = _ReportsParser  # this one parser only
    try:
        p = sub.add_parser("reproduce", help="reproduce the paper's tables and figures into "
                                             "build/reports/",
                           description="Reproduce the paper's tables and figures; each writes "
                                       "into build/reports/ and says where. `subgoal reproduce "
                                       "REPORT --help` explains one.")
    finally:
        sub._parser_class = default_class
    p.set_defaults(run=lambda args: (p.print_help(), 2)[1])
