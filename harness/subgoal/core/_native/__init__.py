"""cffi (ABI mode) bindings to the three shared objects: libsubgoal (lib()), the simulator
libsim_ode (sim_lib()) and the Eigen shim of the learner (shim_lib()).

The declarations are generated from the public headers (cdef.py, written by
subgoal/_native/generate.py; a test fails when they are stale), so nothing of the C API is
typed twice. One ffi holds them all; each library is loaded on first use, so importing never
needs a build. Integer constants and enumerators of the headers are attributes of the library
objects; non-integer numeric macros are in FLOAT_CONSTANTS.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import cffi

from subgoal.errors import SubgoalError
from subgoal.paths import shared_object

from subgoal.core._native.cdef import CDEF, FLOAT_CONSTANTS

ffi = cffi.FFI()
ffi.cdef(CDEF)

__all__ = ["ffi", "lib", "sim_lib", "shim_lib", "check", "status_text", "FLOAT_CONSTANTS"]


@lru_cache(maxsize=None)
def lib() -> Any:
    """The loaded libsubgoal."""
    return ffi.dlopen(str(shared_object("libsubgoal")))


@lru_cache(maxsize=None)
def sim_lib() -> Any:
    """The loaded libsim_ode (the ODE simulator, sim_ode/include/sim_ode/sim.h)."""
    return ffi.dlopen(str(shared_object("libsim_ode")))


@lru_cache(maxsize=None)
def shim_lib() -> Any:
    """The loaded Eigen shim of the learner (libsubgoal/shim/include/subgoal_shim.h)."""
    return ffi.dlopen(str(shared_object("libsubgoal_shim")))


def status_text(code: int) -> tuple[str, str]:
    """(symbolic name, message) of an sg_status code."""
    L = lib()
    return ffi.string(L.sg_status_name(code)).decode(), ffi.string(L.sg_strerror(code)).decode()


def check(code: int, context: str = "") -> None:
    """Raise SubgoalError for a non-zero sg_status."""
    if code != 0:
        name, message = status_text(code)
        raise SubgoalError(code, name, message, context)
