"""Where the repository, its build tree and its shared objects are."""

from __future__ import annotations

import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def build_dir() -> Path:
    """The build tree: $SUBGOAL_BUILD, or build/ at the top of the repository."""
    return Path(os.environ.get("SUBGOAL_BUILD", REPO / "build")).resolve()


def shared_object(name: str) -> Path:
    """Path of a shared object made by `make build`, e.g. shared_object("libsubgoal")."""
    path = build_dir() / "lib" / f"{name}.so"
    if not path.exists():
        raise FileNotFoundError(f"{path} does not exist: run `make build` first")
    return path


def reports_dir() -> Path:
    path = build_dir() / "reports"
    path.mkdir(parents=True, exist_ok=True)
    return path


def models_dir() -> Path:
    return REPO / "models"
