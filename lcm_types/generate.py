#!/usr/bin/env python3
"""Generates the C and Python code of the LCM types (lcm_types/*.lcm) and checks it for staleness.

    python lcm_types/generate.py           # regenerate the checked-in code (`make lcm-gen`)
    python lcm_types/generate.py --check   # exit 1 if the checked-in code differs (a test runs this)

C: Debian's lcm-gen 1.3.1 (`liblcm-bin`, the version whose lcm/lcm_coretypes.h firmware builds
use), `-c --c-no-pubsub`: headers into libsubgoal/include/subgoal/lcm/ (public, installed), sources
into libsubgoal/src/lcm/ (built into libsubgoal through libsubgoal/src/lcm_types.c). lcm-gen also
emits <type>_copy() and <type>_destroy(), which call malloc and free; libsubgoal must not reference
the heap at all, so this script removes exactly those two functions (definitions and
prototypes) and says so in each file. Nothing else is changed.

Python: the lcm-gen 1.5.3 of the PyPI `lcm` wheel (pinned in harness/pyproject.toml, the same
release as the Python runtime that decodes the messages) into harness/subgoal/core/lcm_msgs/. It is
chosen over Debian's 1.3.1 because 1.3.1's Python output is Python 2 era: byte arrays default to
the str "" (which bytearray() refuses in Python 3, so a fresh message cannot even be encoded), and
it lacks the __typenames__/__dimensions__ metadata that the tests use to fill every field. The
wire format and the type fingerprints do not depend on the lcm-gen version; the byte-identity
tests (tests/python/test_lcm_messages.py) prove it for these types. One line of the Python is
rewritten: `import subgoal` (the LCM package, which a type needs for the types it nests) becomes
an import of subgoal.core.lcm_msgs under that name, since the harness package owns `subgoal`.
"""

from __future__ import annotations

import argparse
import filecmp
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

TOP = Path(__file__).resolve().parent.parent
LCM_DIR = TOP / "lcm_types"
C_SRC_DIR = TOP / "libsubgoal" / "src" / "lcm"
C_INC_DIR = TOP / "libsubgoal" / "include" / "subgoal" / "lcm"
PY_DIR = TOP / "harness" / "subgoal" / "core" / "lcm_msgs"

C_LCM_GEN = "/usr/bin/lcm-gen"
C_LCM_GEN_VERSION = "lcm-gen 1.3.1"
PY_LCM_GEN = Path(sys.executable).parent / "lcm-gen"
PY_LCM_GEN_VERSION = "lcm-gen 1.5.3"

NOTE = ("// subgoal: {fn}_copy() and {fn}_destroy() (malloc/free) removed by lcm_types/generate.py;\n"
        "// libsubgoal never uses the heap. Copy these fixed-size structs by assignment.\n")


def run_lcm_gen(tool: str | Path, version: str, args: list[str]) -> None:
    try:
        out = subprocess.run([str(tool), "--version"], capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError) as exc:
        sys.exit(f"generate: cannot run {tool}: {exc} (run `make setup`)")
    if out.stdout.strip() != version:
        sys.exit(f"generate: {tool} is {out.stdout.strip()!r}, expected {version!r}")
    lcm_files = sorted(str(p) for p in LCM_DIR.glob("*.lcm"))
    subprocess.run([str(tool), *args, *lcm_files], check=True)


def strip_heap_c(text: str, fn: str) -> str:
    """Remove the definitions of <fn>_copy and <fn>_destroy from a generated .c file."""
    n_before = len(text)
    for name in (f"{fn}_copy", f"{fn}_destroy"):
        pattern = re.compile(r"^[^\n]*\b" + name + r"\(.*?^\}\n\n?", re.S | re.M)
        text, count = pattern.subn("", text)
        if count != 1:
            sys.exit(f"generate: expected one definition of {name}() in the generated C, found {count}")
    assert len(text) < n_before
    return text.replace('#include <string.h>\n', '#include <string.h>\n' + NOTE.format(fn=fn), 1)


def strip_heap_h(text: str, fn: str) -> str:
    """Remove the prototypes (and their doc comments) of <fn>_copy and <fn>_destroy."""
    for name in (f"{fn}_copy", f"{fn}_destroy"):
        pattern = re.compile(r"/\*\*\n(?: \*[^\n]*\n)*? \*/\n[^\n]*\b" + name + r"\([^\n]*\n\n", re.M)
        text, count = pattern.subn("", text)
        if count != 1:
            sys.exit(f"generate: expected one prototype of {name}() in the generated header, found {count}")
    return text.replace("#ifdef __cplusplus\nextern", NOTE.format(fn=fn) + "\n#ifdef __cplusplus\nextern", 1)


def rename_py_package(text: str) -> str:
    """A type that nests another refers to it as `subgoal.<type>` after `import subgoal`, the LCM
    package; here that package is subgoal.core.lcm_msgs (the harness owns the name subgoal), so the
    import line alone is rewritten to bind the name `subgoal` to it."""
    return re.sub(r"^import subgoal$", "from subgoal.core import lcm_msgs as subgoal  # the LCM package",
                  text, count=1, flags=re.M)


def generate(out: Path) -> dict[Path, Path]:
    """Generate everything under out; returns {generated file: checked-in path}."""
    raw_c, raw_py = out / "raw-c", out / "raw-py"
    raw_c.mkdir(parents=True)
    raw_py.mkdir(parents=True)
    run_lcm_gen(C_LCM_GEN, C_LCM_GEN_VERSION, ["-c", "--c-no-pubsub", "--c-cpath", str(raw_c),
                                               "--c-hpath", str(raw_c), "--cinclude", "subgoal/lcm"])
    run_lcm_gen(PY_LCM_GEN, PY_LCM_GEN_VERSION, ["-p", "--ppath", str(raw_py)])
    files: dict[Path, Path] = {}
    final = out / "final"
    final.mkdir()
    for c in sorted(raw_c.glob("*.c")):
        fn = c.stem
        h = raw_c / f"{fn}.h"
        (final / c.name).write_text(strip_heap_c(c.read_text(), fn))
        (final / h.name).write_text(strip_heap_h(h.read_text(), fn))
        files[final / c.name] = C_SRC_DIR / c.name
        files[final / h.name] = C_INC_DIR / h.name
    pkg = raw_py / "subgoal"
    for p in sorted(pkg.glob("*.py")):
        dest = final / f"py-{p.name}"
        dest.write_text(rename_py_package(p.read_text()))
        files[dest] = PY_DIR / p.name
    return files


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true",
                    help="compare with the checked-in code instead of writing it; exit 1 if stale")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="sg-lcm-gen-") as tmp:
        files = generate(Path(tmp))
        targets = set(files.values())
        existing = {p for d, pat in ((C_SRC_DIR, "*.c"), (C_INC_DIR, "*.h"), (PY_DIR, "*.py"))
                    for p in d.glob(pat)} if all(d.is_dir() for d in (C_SRC_DIR, C_INC_DIR, PY_DIR)) else set()
        if args.check:
            stale = [f"{dst.relative_to(TOP)} differs from what lcm_types/*.lcm generate"
                     for src, dst in files.items()
                     if not dst.exists() or not filecmp.cmp(src, dst, shallow=False)]
            extra = [str(p.relative_to(TOP)) for p in sorted(existing - targets)]
            wrapper = (TOP / "libsubgoal" / "src" / "lcm_types.c").read_text()
            stale += [f"libsubgoal/src/lcm_types.c (does not #include \"lcm/{dst.name}\")"
                      for dst in files.values()
                      if dst.suffix == ".c" and not re.search(rf'^#include "lcm/{dst.name}"', wrapper, re.M)]
            if stale or extra:
                for s in stale:
                    print(f"stale: {s}")
                for e in extra:
                    print(f"stale: {e} is not generated by any lcm_types/*.lcm")
                print("run `make lcm-gen` and commit the result")
                return 1
            print(f"lcm-gen: {len(files)} generated files are up to date")
            return 0
        for d in (C_SRC_DIR, C_INC_DIR, PY_DIR):
            d.mkdir(parents=True, exist_ok=True)
        for p in existing - targets:
            p.unlink()
        for src, dst in files.items():
            shutil.copyfile(src, dst)
        print(f"lcm-gen: wrote {len(files)} files")
    return 0


if __name__ == "__main__":
    sys.exit(main())
