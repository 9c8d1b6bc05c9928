"""cffi (ABI mode) bindings to libsubgoal.so.

Each part of the library declares its C API in a module `cdef_<part>.py` beside this one (a
string CDEF copied from its public header); all of them are loaded in name order, so parts add
bindings without editing this file.
"""

from __future__ import annotations

import importlib
import pkgutil
from functools import lru_cache
from typing import Any

import cffi

from subgoal.errors import SubgoalError
from subgoal.paths import shared_object

ffi = cffi.FFI()
for _mod in sorted(m.name for m in pkgutil.iter_modules(__path__) if m.name.startswith("cdef_")):
    ffi.cdef(importlib.import_module(f"{__name__}.{_mod}").CDEF)


@lru_cache(maxsize=None)
def lib() -> Any:
    """The loaded libsubgoal (loaded on first use, so importing never needs a build)."""
    return ffi.dlopen(str(shared_object("libsubgoal")))


def status_text(code: int) -> tuple[str, str]:
    """(symbolic name, message) of an sg_status code."""
    L = lib()
    return ffi.string(L.sg_status_name(code)).decode(), ffi.string(L.sg_strerror(code)).decode()


def check(code: int, context: str = "") -> None:
    """Raise SubgoalError for a non-zero sg_status."""
    if code != 0:
        name, message = status_text(code)
        raise SubgoalError(code, name, message, context)
