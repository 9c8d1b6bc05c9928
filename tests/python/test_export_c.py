"""A table exported as C source compiles into a firmware-style program that predicts as Python."""

from __future__ import annotations

import subprocess

import numpy as np

from subgoal.cli import main as cli_main
from random_trees import random_tree
from subgoal.paths import REPO, build_dir

MAIN_C = r"""
#include <stdio.h>
#include <subgoal/subgoal.h>
extern const unsigned char demo_model[];
extern const size_t demo_model_size;
int main(void) {
    sg_model m;
    sg_real x[3] = {0.25, 0.5, 0.75}, y;
    sg_status st = sg_model_view(demo_model, demo_model_size, &m);
    if (st != SG_OK) { printf("error %s\n", sg_strerror(st)); return 1; }
    st = sg_model_predict(&m, x, 3, &y);
    printf("%.17g\n", y);
    return st == SG_OK ? 0 : 1;
}
"""


def test_exported_c_compiles_and_predicts(tmp_path, rng):
    tree = random_tree(rng, 3, 7, clamp=True, name="demo")
    tree.write(tmp_path / "demo.sgmt")
    assert cli_main(["export-c", str(tmp_path / "demo.sgmt"), "--out", str(tmp_path / "model.c"),
                     "--symbol", "demo_model"]) == 0
    (tmp_path / "main.c").write_text(MAIN_C)
    exe = tmp_path / "fw"
    subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
                    f"-I{REPO / 'libsubgoal/include'}", str(tmp_path / "main.c"),
                    str(tmp_path / "model.c"), str(build_dir() / "lib/libsubgoal.a"), "-lm",
                    "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    assert abs(float(out) - tree.predict(np.array([[0.25, 0.5, 0.75]]))[0]) <= 1e-12


def test_export_c_rejects_a_bad_table(tmp_path, capsys):
    (tmp_path / "bad.sgmt").write_bytes(b"SGMX" + bytes(60))
    assert cli_main(["export-c", str(tmp_path / "bad.sgmt"), "--out", str(tmp_path / "x.c")]) == 1
    assert "SG_E_MODEL_MAGIC" in capsys.readouterr().err
    assert not (tmp_path / "x.c").exists()
