"""Generates the cffi declarations of the C libraries from their public headers, and checks them.

    python harness/subgoal/core/_native/generate.py           # rewrite cdef.py (`make cdef-gen`)
    python harness/subgoal/core/_native/generate.py --check   # exit 1 if stale (a pytest test runs this)

Three shared objects: libsubgoal (subgoal/subgoal.h, messages.h, link.h), libsim_ode
(sim_ode/sim.h) and the Eigen shim (subgoal_shim.h). Their public headers are the one source of
the C declarations: they are preprocessed with the C compiler (`cc -E`, the libraries' own
include paths, the lcm-gen headers included), parsed with pycparser, and written back as
declarations only: typedefs, structs, enums, prototypes and extern variables. Function bodies (the static inline helpers of lcm/lcm_coretypes.h) and static
declarations are dropped, because cffi's ABI mode only needs what the shared object exports.
The standard headers are replaced by stubs that name the fixed-width types, which cffi knows
natively. Integer macros of the library (SG_*, SUBGOAL_*) become `#define` lines that cffi
exposes on the library object; numeric macros that are not integers (the kitchen arm's
geometry) become the FLOAT_CONSTANTS dict, so Python never copies a number from a header.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from pycparser import c_ast, c_generator, c_parser

TOP = Path(__file__).resolve().parents[4]
INCLUDES = (TOP / "libsubgoal" / "include", TOP / "sim_ode" / "include",
            TOP / "libsubgoal" / "shim" / "include")
HEADERS = ("subgoal/subgoal.h", "subgoal/messages.h", "subgoal/link.h", "sim_ode/sim.h",
           "subgoal_shim.h")
OUT = Path(__file__).resolve().parent / "cdef.py"

# Standard headers the public headers (and lcm_coretypes.h) include: empty stand-ins.
STUBS = ("stddef.h", "stdint.h", "stdlib.h", "string.h", "stdio.h", "stdbool.h", "assert.h",
         "inttypes.h")
FIXED_TYPES = ("size_t", "int8_t", "int16_t", "int32_t", "int64_t", "uint8_t", "uint16_t",
               "uint32_t", "uint64_t", "uintptr_t")
MACRO_PREFIXES = ("SG_", "SUBGOAL_", "SIM_", "SGS_")
INT_RE = re.compile(r"^\(?\s*(-?(?:0x[0-9a-fA-F]+|\d+))[uUlL]*\s*\)?$")
FLOAT_RE = re.compile(r"^\(?\s*(-?\d+\.\d*(?:[eE][-+]?\d+)?|-?\d+[eE][-+]?\d+)\s*\)?$")

HEAD = '''"""cffi declarations of libsubgoal, libsim_ode and the shim, GENERATED from their public
headers by subgoal/_native/generate.py (`make cdef-gen`). Do not edit: change the headers and
regenerate; a test fails when this file is stale."""

'''


def _compiler() -> str:
    return os.environ.get("CC", "cc")


def _preprocess(args: list[str], stub_dir: Path) -> str:
    src = "".join(f'#include "{h}"\n' for h in HEADERS)
    cmd = [_compiler(), "-E", "-P", "-nostdinc", f"-I{stub_dir}",
           *[f"-I{d}" for d in INCLUDES], "-idirafter", "/usr/include", *args, "-"]
    try:
        out = subprocess.run(cmd, input=src, capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError) as exc:
        err = getattr(exc, "stderr", "") or str(exc)
        sys.exit(f"generate: `{' '.join(cmd)}` failed: {err.strip()}")
    return out.stdout


def _declarations(text: str) -> str:
    prelude = "".join(f"typedef int {t};\n" for t in FIXED_TYPES)
    ast = c_parser.CParser().parse(prelude + text)
    gen = c_generator.CGenerator()
    keep: list[str] = []
    for node in ast.ext:
        if isinstance(node, c_ast.FuncDef):
            continue
        if isinstance(node, c_ast.Typedef) and node.name in FIXED_TYPES:
            continue
        if isinstance(node, c_ast.Decl) and "static" in (node.storage or []):
            continue
        keep.append(gen.visit(node) + ";")
    return "\n".join(keep) + "\n"


def _macros(stub_dir: Path) -> tuple[dict[str, int], dict[str, float]]:
    ints: dict[str, int] = {}
    floats: dict[str, float] = {}
    for line in _preprocess(["-dM"], stub_dir).splitlines():
        m = re.match(r"#define (\w+) (.+)$", line)
        if not m or not m.group(1).startswith(MACRO_PREFIXES) or m.group(1).endswith("_H"):
            continue
        name, value = m.group(1), m.group(2).strip()
        if (mi := INT_RE.match(value)):
            ints[name] = int(mi.group(1), 0)
        elif (mf := FLOAT_RE.match(value)):
            floats[name] = float(mf.group(1))
    return dict(sorted(ints.items())), dict(sorted(floats.items()))


def render() -> str:
    with tempfile.TemporaryDirectory() as tmp:
        stub_dir = Path(tmp)
        for name in STUBS:
            (stub_dir / name).write_text("")
        decls = _declarations(_preprocess([], stub_dir))
        ints, floats = _macros(stub_dir)
    defines = "".join(f"#define {k} {v}\n" for k, v in ints.items())
    body = defines + decls
    floats_text = "".join(f"    {k!r}: {v!r},\n" for k, v in floats.items())
    return (HEAD + f"CDEF = r'''\n{body}'''\n\nFLOAT_CONSTANTS: dict[str, float] = {{\n"
            f"{floats_text}}}\n")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="exit 1 if the checked-in file is stale")
    args = ap.parse_args(argv)
    text = render()
    if args.check:
        if not OUT.exists() or OUT.read_text() != text:
            print(f"generate: {OUT.relative_to(TOP)} is stale: run `make cdef-gen`",
                  file=sys.stderr)
            return 1
        print(f"generate: {OUT.relative_to(TOP)} is up to date")
        return 0
    OUT.write_text(text)
    print(f"generate: wrote {OUT.relative_to(TOP)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
