"""Model tables: the C runtime against the independent numpy evaluation, every loader fault, and
format versions 1 and 2 (the resolution)."""

from __future__ import annotations

import struct
import zlib

import numpy as np
import pytest

from subgoal.errors import SubgoalError
from random_trees import random_tree

from subgoal.core.model_format import (FORMAT_VERSION, HEADER_BYTES, LEAF, ModelTree, Node,
                                       to_c_source)
from subgoal.core.tables import ModelTable


@pytest.mark.parametrize("n_features,n_leaves,clamp", [(1, 1, False), (6, 32, True), (5, 17, False),
                                                       (10, 64, True)])
def test_c_matches_numpy(rng, n_features, n_leaves, clamp):
    tree = random_tree(rng, n_features, n_leaves, clamp=clamp, name="t")
    table = ModelTable(tree.to_bytes())
    X = rng.uniform(-0.5, 1.5, (2000, n_features))
    np.testing.assert_allclose(table.predict(X), tree.predict(X), rtol=0, atol=1e-12)
    assert table.n_leaves == n_leaves and table.n_features == n_features
    assert table.name == "t" and table.has_clamp == clamp
    assert table.predict(X[0]) == pytest.approx(tree.predict(X[:1])[0], abs=1e-12)
    assert [table.leaf_of(x) for x in X[:50]] == list(tree.leaves_of(X[:50]))


def test_roundtrip_bytes(rng):
    tree = random_tree(rng, 4, 9, clamp=True, name="goto_pose", resolution=0.0625)
    data = tree.to_bytes()
    again = ModelTree.from_bytes(data)
    assert again.to_bytes() == data and again.resolution == 0.0625


def test_version_2_carries_the_resolution_and_version_1_still_reads(rng):
    tree = random_tree(rng, 3, 6, clamp=True, name="grip", resolution=0.2285257697)
    v2 = tree.to_bytes()
    assert FORMAT_VERSION == 2 and struct.unpack_from("<H", v2, 4)[0] == 2
    assert struct.unpack_from("<d", v2, 64)[0] == 0.2285257697
    tree.resolution = 0.0
    v1 = tree.to_bytes(version=1)
    assert len(v2) == len(v1) + 8 and v2[HEADER_BYTES:] == v1[64:]  # the same payload
    t1, t2 = ModelTable(v1), ModelTable(v2)
    assert t1.resolution == 0.0 and t2.resolution == 0.2285257697
    X = rng.uniform(-0.5, 1.5, (500, 3))
    assert np.array_equal(t1.predict(X), t2.predict(X))
    assert ModelTree.from_bytes(v1).resolution == 0.0
    assert ModelTree.from_bytes(v1).to_bytes(version=1) == v1
    assert "resolution=0.228526" in repr(t2)
    with pytest.raises(ValueError, match="version 1 has no resolution"):
        random_tree(rng, 2, 2, resolution=0.5).to_bytes(version=1)
    for bad in (-0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="resolution"):
            random_tree(rng, 2, 2, resolution=bad).to_bytes()


def _retable(data: bytearray) -> bytes:
    struct.pack_into("<I", data, 12, zlib.crc32(bytes(data[16:])) & 0xFFFFFFFF)
    return bytes(data)


def _base() -> bytearray:
    tree = ModelTree(2, [Node(0, 0.5, 1, 2), Node(LEAF, 0, 0), Node(LEAF, 0, 1)],
                     np.array([[1.0, 2.0, 0.0], [3.0, 0.0, 1.0]]), np.array([[0, 1], [0, 1.0]]))
    return bytearray(tree.to_bytes())


NODE0, COEF0 = HEADER_BYTES + 32, HEADER_BYTES + 32 + 3 * 24  # version 2: a 72-byte header


def _edit(offset: int, fmt: str, value: object, crc: bool = True):
    def f() -> bytes:
        d = _base()
        struct.pack_into(fmt, d, offset, value)
        return _retable(d) if crc else bytes(d)
    return f


FAULTS = {
    "SG_E_MODEL_MAGIC": _edit(0, "<4s", b"SGMX"),
    "SG_E_MODEL_VERSION": _edit(4, "<H", 9),
    "SG_E_MODEL_RESOLUTION": _edit(64, "<d", -0.5),
    "SG_E_MODEL_FLAGS": _edit(6, "<H", 0x8001),
    "SG_E_MODEL_TRUNCATED": lambda: bytes(_base()[:-1]),
    "SG_E_MODEL_SIZE": lambda: bytes(_base()) + b"\0",
    "SG_E_MODEL_CRC": _edit(COEF0, "<d", 1.5, crc=False),
    "SG_E_MODEL_CHILD": _edit(NODE0 + 8, "<I", 0),
    "SG_E_MODEL_FEATURE": _edit(NODE0, "<i", 5),
    "SG_E_MODEL_NONFINITE": _edit(NODE0 + 16, "<d", float("nan")),
    "SG_E_MODEL_LEAF": _edit(NODE0 + 24 + 4, "<I", 7),
    "SG_E_MODEL_CLAMP": _edit(HEADER_BYTES, "<d", 2.0),
}


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -1e-300])
def test_a_resolution_that_is_not_a_number_ge_0_is_rejected(value):
    with pytest.raises(SubgoalError) as info:
        ModelTable(_edit(64, "<d", value)())
    assert info.value.name == "SG_E_MODEL_RESOLUTION"
    ModelTable(_edit(64, "<d", 0.0)())  # 0 is a valid resolution


@pytest.mark.parametrize("name", sorted(FAULTS))
def test_every_fault_has_its_code(name):
    with pytest.raises(SubgoalError) as info:
        ModelTable(FAULTS[name]())
    assert info.value.name == name
    assert info.value.message  # sg_strerror text travels with the exception


def test_empty_table_rejected():
    d = bytearray(64)
    d[0:4] = b"SGMT"
    struct.pack_into("<HHI", d, 4, 1, 0, 64)
    with pytest.raises(SubgoalError) as info:
        ModelTable(_retable(d))
    assert info.value.name == "SG_E_MODEL_EMPTY"


def test_predict_rejects_bad_rows(rng):
    table = ModelTable(random_tree(rng, 3, 4).to_bytes())
    with pytest.raises(ValueError):
        table.predict(np.zeros((2, 4)))
    with pytest.raises(SubgoalError) as info:
        table.predict(np.array([[0.0, np.nan, 0.0]]))
    assert info.value.name == "SG_E_NONFINITE_INPUT"


def test_c_source_holds_the_same_bytes(rng, tmp_path):
    data = random_tree(rng, 3, 5, name="reach", resolution=0.1).to_bytes()
    src = to_c_source(data, "reach_model")
    body = src.split("= {", 1)[1].split("}", 1)[0]
    assert bytes(int(tok, 16) for tok in body.replace(",", " ").split()) == data
    assert f"reach_model_size = {len(data)};" in src
    # the generated code refuses runtimes that do not read the table's version
    assert "#if SG_MODEL_FORMAT_VERSION < 2u || (defined(SG_MODEL_FORMAT_VERSION_MIN) && " \
           "SG_MODEL_FORMAT_VERSION_MIN > 2u)" in src
    v1 = to_c_source(random_tree(rng, 3, 5).to_bytes(version=1), "old_model")
    assert "SG_MODEL_FORMAT_VERSION < 1u" in v1 and "SGMT v1" in v1
