"""Where the repository, its build tree and its shared objects are; checks of output paths."""

from __future__ import annotations

import os
from pathlib import Path

from subgoal.errors import UsageError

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


# Checks of the files a command will write, made before its work starts: a missing folder or a
# directory given as a file is reported at once, naming the option and the path the user gave
# (not a temporary file written on the way).
def check_output_file(path: str | Path | None, option: str) -> None:
    """`path` can be created or replaced: its folder exists and is writable, and it is not a
    folder itself. None or "" (the option was not given) passes."""
    if path is None or str(path) == "":
        return
    p = Path(path)
    folder = p.parent
    if p.is_dir():
        raise UsageError(f"{option} {path}: is a directory (expected a file name)")
    if not folder.exists():
        raise UsageError(f"{option} {path}: the folder {folder} does not exist")
    if not folder.is_dir():
        raise UsageError(f"{option} {path}: {folder} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {path}: the folder {folder} is not writable")


def check_output_dir(path: str | Path | None, option: str, create: bool = True) -> None:
    """`path` is (or, with `create`, can become) a writable folder."""
    if path is None or str(path) == "":
        return
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise UsageError(f"{option} {path}: not a folder")
    if not p.exists():
        if not create:
            raise UsageError(f"{option} {path}: no such folder")
        parent = next((a for a in p.parents if a.exists()), Path("."))
        if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
            raise UsageError(f"{option} {path}: cannot create it in {parent}")
    elif not os.access(p, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {path}: the folder is not writable")
