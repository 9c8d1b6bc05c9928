"""`subgoal reproduce NAME`: the paper's tables and figures (modules in subgoal.reports)."""

from __future__ import annotations

import argparse
import importlib
import pkgutil

import subgoal.reports as reports


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reproduce", help="reproduce the paper's tables and figures into build/reports/",
                       description="Reproduce the paper's tables and figures; each writes into "
                                   "build/reports/ and says where.")
    names = p.add_subparsers(dest="report", metavar="REPORT")
    for info in sorted(pkgutil.iter_modules(reports.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{reports.__name__}.{info.name}")
        if hasattr(module, "register"):  # a report; the others are the reports' helpers
            module.register(names)
    p.set_defaults(run=lambda args: (p.print_help(), 2)[1])
