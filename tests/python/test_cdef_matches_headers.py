"""The cffi declarations must agree with the public C headers. They are generated from the
headers of libsubgoal, the simulator and the shim (subgoal/_native/generate.py: a test fails
when the checked-in file is stale); this also checks the generator itself: every function has the header's prototype, every struct cffi lays out has the C
compiler's size and field offsets, every enumerator the header's value, every typedef its size.
A generated C file of static assertions and typed function-pointer initialisations is compiled
against the real headers with -Werror, so any drift fails here instead of corrupting memory at
run time through cffi's ABI mode."""

from __future__ import annotations

import copy
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import cffi
import pytest
from pycparser import c_ast, c_generator, c_parser

from subgoal.paths import REPO

# Stand-ins so that pycparser can parse the cdef strings (only the names matter here).
_PRELUDE = "".join(f"typedef int {t};\n" for t in (
    "size_t", "int8_t", "int16_t", "int32_t", "int64_t", "uint8_t", "uint16_t", "uint32_t",
    "uint64_t", "bool"))


def _cdefs() -> list[tuple[str, str, str, list[str]]]:
    """(label, CDEF text, headers to include (space-separated), include dirs) of the bindings."""
    from subgoal.core._native import cdef

    includes = [str(REPO / d) for d in ("libsubgoal/include", "sim_ode/include",
                                        "libsubgoal/shim/include")]
    return [("native", cdef.CDEF, "subgoal/subgoal.h subgoal/messages.h subgoal/link.h "
             "sim_ode/sim.h subgoal_shim.h", includes)]


def _strip_comments(text: str) -> str:
    """Comments and the integer #define lines (cffi reads those, pycparser does not)."""
    text = re.sub(r"/\*.*?\*/|//[^\n]*", " ", text, flags=re.S)
    return re.sub(r"^#define [^\n]*$", " ", text, flags=re.M)


def _check_source(cdef: str, header: str) -> tuple[str, dict[str, int]]:
    """The C file of checks for one cdef, and how many checks of each kind it holds."""
    ffi = cffi.FFI()
    ffi.cdef(cdef)
    ast = c_parser.CParser().parse(_PRELUDE + _strip_comments(cdef))
    gen = c_generator.CGenerator()
    asserts: list[str] = []
    body: list[str] = []
    counts = {"functions": 0, "struct fields": 0, "enumerators": 0, "typedefs": 0}

    def struct_checks(ctype: str, struct: c_ast.Struct) -> None:
        if struct.decls is None:  # opaque: nothing to lay out
            return
        asserts.append(f'_Static_assert(sizeof({ctype}) == {ffi.sizeof(ctype)}, '
                       f'"sizeof({ctype}) differs from the cdef");')
        for field in struct.decls:
            off = ffi.offsetof(ctype, field.name)
            asserts.append(f'_Static_assert(offsetof({ctype}, {field.name}) == {off}, '
                           f'"{ctype}.{field.name}: offset differs from the cdef");')
            counts["struct fields"] += 1

    def enum_checks(enum: c_ast.Enum, ctype: str | None) -> None:
        if enum.values is None:
            return
        values = ffi.typeof(ctype or f"enum {enum.name}").relements
        for e in enum.values.enumerators:
            value = values[e.name]
            asserts.append(f'_Static_assert({e.name} == {value}, "{e.name} differs from the '
                           f'cdef ({value})");')
            counts["enumerators"] += 1

    def visit_type(t: Any, ctype: str | None) -> None:
        if isinstance(t, c_ast.TypeDecl):
            t = t.type
        if isinstance(t, c_ast.Struct):
            struct_checks(ctype or f"struct {t.name}", t)
        elif isinstance(t, c_ast.Enum):
            enum_checks(t, ctype)

    for k, node in enumerate(ast.ext[_PRELUDE.count("\n"):]):
        if isinstance(node, c_ast.Typedef):
            inner = getattr(node.type, "type", None)
            if isinstance(inner, (c_ast.Struct, c_ast.Enum)):
                visit_type(node.type, node.name)  # opaque structs have nothing to check
            else:
                asserts.append(f'_Static_assert(sizeof({node.name}) == {ffi.sizeof(node.name)}, '
                               f'"sizeof({node.name}) differs from the cdef");')
                counts["typedefs"] += 1
            if isinstance(node.type, c_ast.PtrDecl) and isinstance(node.type.type, c_ast.FuncDecl):
                decl = copy.deepcopy(node.type)
                _rename(decl, f"chk_t{k}")
                body.append(f"    {gen.visit(c_ast.Decl(None, [], [], [], [], decl, None, None))};"
                            f" {node.name} *p{k} = &chk_t{k}; (void)p{k};")
        elif isinstance(node, c_ast.Decl) and isinstance(node.type, c_ast.FuncDecl):
            decl = c_ast.PtrDecl([], copy.deepcopy(node.type))
            _rename(decl, f"chk_f{k}")
            body.append(f"    {gen.visit(c_ast.Decl(None, [], [], [], [], decl, None, None))}"
                        f" = &{node.name}; (void)chk_f{k};")
            counts["functions"] += 1
        elif isinstance(node, c_ast.Decl):  # struct / enum declared without a typedef
            visit_type(node.type, None)
    src = ("#include <stddef.h>\n#include <stdint.h>\n"
           + "".join(f"#include <{h}>\n" for h in header.split()) + "\n".join(asserts)
           + "\nvoid cdef_check(void);\nvoid cdef_check(void) {\n" + "\n".join(body) + "\n}\n")
    return src, counts


def _compile(path: Path, src: str, includes: list[str]) -> subprocess.CompletedProcess[str]:
    """Write src to path and compile it (syntax and types only) against the include dirs."""
    cc = shutil.which("cc") or shutil.which("gcc")
    assert cc, "a C compiler is needed (mk/setup.sh installs gcc)"
    path.write_text(src)
    return subprocess.run([cc, "-std=c11", "-fsyntax-only", "-Wall", "-Wextra", "-Werror",
                           *[f"-I{d}" for d in includes], str(path)],
                          capture_output=True, text=True)


def _rename(node: Any, name: str) -> None:
    """Set the declared name of a (pointer to) function declarator."""
    while not isinstance(node, c_ast.TypeDecl):
        node = node.type
    node.declname = name


@pytest.mark.parametrize("label,cdef,header,includes", _cdefs(), ids=lambda v: v
                         if isinstance(v, str) and "/" not in v and "\n" not in v else "")
def test_cdef_agrees_with_header(tmp_path: Path, label: str, cdef: str, header: str,
                                 includes: list[str]) -> None:
    src, counts = _check_source(cdef, header)
    assert counts["functions"] >= 5 and counts["struct fields"] + counts["enumerators"] >= 5
    run = _compile(tmp_path / f"check_{label}.c", src, includes)
    assert run.returncode == 0, f"{label}: the cdef disagrees with <{header}>:\n{run.stderr}"


def test_generated_cdef_is_up_to_date() -> None:
    """cdef.py is what the generator makes from today's headers."""
    from subgoal.core._native import generate

    assert generate.main(["--check"]) == 0, "run `make cdef-gen`"


def test_check_catches_a_wrong_prototype(tmp_path: Path) -> None:
    """The check is not vacuous: a cdef with one parameter type changed does not compile."""
    from subgoal.core._native import cdef as generated

    cdef = generated.CDEF
    right = "uint32_t sg_crc32(const void *bytes, size_t size);"
    assert right in cdef
    wrong = cdef.replace(right, "uint32_t sg_crc32(const void *bytes, uint32_t size);")
    src, _ = _check_source(wrong, "subgoal/subgoal.h")
    run = _compile(tmp_path / "wrong.c", src, [str(REPO / "libsubgoal" / "include")])
    assert run.returncode != 0 and "sg_crc32" in run.stderr
