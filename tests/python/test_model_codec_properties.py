"""Property tests (hypothesis) of the model-table codec (subgoal.core.model_format, docs/
model-format.md), both format versions: random trees (any shape, any finite coefficients and
thresholds, with or without a clamp box, names up to the 32-byte limit, resolutions) written and
read back give the same tree and the same bytes; the C runtime reads every table and predicts
what numpy's evaluation of the decoded tree predicts; version 1 is version 2 without the
resolution field."""

from __future__ import annotations

import struct

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from hypothesis_settings import PROPERTY
from subgoal.core.model_format import (HEADER_BYTES, HEADER_BYTES_V1, LEAF, ModelTree, Node,
                                       table_version)
from subgoal.core.tables import ModelTable

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
moderate = st.floats(-1e6, 1e6, allow_nan=False)


@st.composite
def trees(draw: st.DrawFn, resolution: bool = True) -> ModelTree:
    nf = draw(st.integers(1, 6))
    nodes: list[Node] = []
    n_leaves = [0]

    def grow(depth: int) -> int:
        i = len(nodes)
        if depth >= 5 or draw(st.integers(0, 2)) == 0:
            nodes.append(Node(LEAF, 0.0, n_leaves[0]))
            n_leaves[0] += 1
            return i
        node = Node(draw(st.integers(0, nf - 1)), draw(moderate))
        nodes.append(node)
        node.left = grow(depth + 1)
        node.right = grow(depth + 1)
        return i

    grow(0)
    coef = np.array(draw(st.lists(st.lists(finite, min_size=nf + 1, max_size=nf + 1),
                                  min_size=n_leaves[0], max_size=n_leaves[0])))
    clamp = None
    if draw(st.booleans()):
        lo = np.array(draw(st.lists(st.floats(-100, 0), min_size=nf, max_size=nf)))
        clamp = np.column_stack([lo, lo + np.array(draw(st.lists(st.floats(0, 100), min_size=nf,
                                                                 max_size=nf)))])
    name = draw(st.text(st.characters(min_codepoint=33, max_codepoint=126), max_size=32))
    res = draw(st.one_of(st.just(0.0), st.floats(0, 10))) if resolution else 0.0
    return ModelTree(nf, nodes, coef.reshape(n_leaves[0], nf + 1), clamp, name, resolution=res)


def same_tree(a: ModelTree, b: ModelTree) -> None:
    assert (a.n_features, a.name, a.resolution) == (b.n_features, b.name, b.resolution)
    assert a.nodes == b.nodes
    assert np.array_equal(a.coefficients, b.coefficients)
    assert (a.clamp is None) == (b.clamp is None)
    if a.clamp is not None:
        assert np.array_equal(a.clamp, b.clamp)


@PROPERTY
@given(tree=trees())
def test_version_2_round_trip(tree: ModelTree) -> None:
    data = tree.to_bytes()
    assert table_version(data) == 2 and data[:4] == b"SGMT"
    assert struct.unpack_from("<I", data, 8)[0] == len(data)
    again = ModelTree.from_bytes(data)
    same_tree(again, tree)
    assert again.to_bytes() == data
    assert len(data) == HEADER_BYTES + (16 * tree.n_features if tree.clamp is not None else 0) \
        + 24 * len(tree.nodes) + 8 * tree.coefficients.size


@PROPERTY
@given(tree=trees(resolution=False))
def test_version_1_round_trip_is_version_2_without_the_resolution(tree: ModelTree) -> None:
    v1, v2 = tree.to_bytes(version=1), tree.to_bytes()
    assert table_version(v1) == 1 and len(v2) == len(v1) + 8
    assert v1[16:HEADER_BYTES_V1] == v2[16:HEADER_BYTES_V1] and v1[64:] == v2[72:]
    again = ModelTree.from_bytes(v1)
    same_tree(again, tree)
    assert again.to_bytes(version=1) == v1 and again.to_bytes() == v2


@PROPERTY
@given(tree=trees(), version=st.sampled_from([1, 2]),
       X=st.lists(st.lists(st.floats(-200, 200), min_size=6, max_size=6), min_size=1,
                  max_size=6))
def test_the_c_runtime_reads_every_table_and_predicts_as_numpy(tree: ModelTree, version: int,
                                                                X: list) -> None:
    if version == 1:
        tree.resolution = 0.0
    data = tree.to_bytes(version=version)
    table = ModelTable(data)
    assert (table.n_features, table.n_leaves, table.name) == (tree.n_features, tree.n_leaves,
                                                              tree.name)
    assert table.resolution == tree.resolution and table.has_clamp == (tree.clamp is not None)
    x = np.array(X)[:, :tree.n_features]
    decoded = ModelTree.from_bytes(data)
    with np.errstate(all="ignore"):
        want = decoded.predict(x)
    got = table.predict(x)
    both = np.isfinite(want)
    np.testing.assert_allclose(got[both], want[both], rtol=1e-12, atol=0)
    assert [table.leaf_of(r) for r in x] == list(decoded.leaves_of(x))
