"""cffi (ABI mode) bindings to libsubgoal.so.

The declarations are generated from the public headers (cdef_libsubgoal.py, written by
subgoal/_native/generate.py; a test fails when they are stale), so nothing of the C API is
typed twice. Integer constants and enumerators of the headers are attributes of lib();
non-integer numeric macros are in FLOAT_CONSTANTS.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import cffi

from subgoal.errors import SubgoalError
from subgoal.paths import shared_object

from subgoal._native.cdef_libsubgoal import CDEF, FLOAT_CONSTANTS

ffi = cffi.FFI()
ffi.cdef(CDEF)

__all__ = ["ffi", "lib", "check", "status_text", "FLOAT_CONSTANTS"]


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
