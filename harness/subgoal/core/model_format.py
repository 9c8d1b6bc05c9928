"""The .sgmt model-table format (docs/model-format.md) in pure Python: build, write, read, and an
independent numpy evaluation that tests compare the C runtime against.

A `ModelTree` holds nodes in preorder. An internal node splits on `feature` at `threshold`
(x[feature] <= threshold goes to `left`, else `right`); a leaf has feature == -1 and refers to
row `leaf` of `coefficients` (intercept first, then one coefficient per feature). `resolution`
(seconds, >= 0) is the smallest difference of predictions the model can be trusted to resolve
(the learner writes its validation MAE; refinement's acceptance rule uses it).

Writing gives format version 2 (a 72-byte header ending in the resolution); reading accepts
version 1 (64-byte header, resolution 0) and version 2.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

MAGIC = b"SGMT"
FORMAT_VERSION = 2       # written by to_bytes; from_bytes also reads version 1
READ_VERSIONS = (1, 2)
HEADER_BYTES = 72        # version 2; version 1's header is 64 bytes (no resolution)
HEADER_BYTES_V1 = 64
NODE_BYTES = 24
NAME_BYTES = 32
FLAG_CLAMP = 0x0001
LEAF = -1

_HEADER = struct.Struct("<4sHHII IIII 32s")  # magic, version, flags, total, crc, counts, name
_RESOLUTION = struct.Struct("<d")             # version 2: at offset 64
_NODE = struct.Struct("<iIIId")


@dataclass
class Node:
    feature: int  # split feature, or LEAF
    threshold: float = 0.0
    left: int = 0  # child index (split) or leaf row (leaf)
    right: int = 0


@dataclass
class ModelTree:
    n_features: int
    nodes: list[Node]
    coefficients: np.ndarray  # (n_leaves, 1 + n_features)
    clamp: np.ndarray | None = None  # (n_features, 2) of [lo, hi]
    name: str = ""
    feature_names: list[str] = field(default_factory=list)  # informational, not stored
    resolution: float = 0.0  # seconds, >= 0 and finite (version 2's header field)

    @property
    def n_leaves(self) -> int:
        return int(self.coefficients.shape[0])

    # --- writing -----------------------------------------------------------------------------
    def to_bytes(self, version: int = FORMAT_VERSION) -> bytes:
        """The table bytes, format version 2 (or 1, which has no resolution: only for a
        resolution of 0, to test readers of the old format)."""
        resolution = float(self.resolution)
        if not (np.isfinite(resolution) and resolution >= 0.0):
            raise ValueError(f"resolution must be a finite number >= 0, got {self.resolution!r}")
        if version not in READ_VERSIONS:
            raise ValueError(f"cannot write model format version {version}")
        if version == 1 and resolution != 0.0:
            raise ValueError("format version 1 has no resolution field; write version 2")
        coef = np.ascontiguousarray(self.coefficients, dtype="<f8")
        if coef.ndim != 2 or coef.shape[1] != self.n_features + 1:
            raise ValueError(f"coefficients must be (n_leaves, {self.n_features + 1})")
        name = self.name.encode("ascii")
        if len(name) > NAME_BYTES:
            raise ValueError(f"name {self.name!r} longer than {NAME_BYTES} bytes")
        payload = bytearray()
        flags = 0
        if self.clamp is not None:
            clamp = np.ascontiguousarray(self.clamp, dtype="<f8")
            if clamp.shape != (self.n_features, 2):
                raise ValueError(f"clamp must be ({self.n_features}, 2)")
            payload += clamp.tobytes()
            flags |= FLAG_CLAMP
        for node in self.nodes:
            if node.feature == LEAF:
                payload += _NODE.pack(LEAF, node.left, 0, 0, 0.0)
            else:
                payload += _NODE.pack(node.feature, node.left, node.right, 0, float(node.threshold))
        payload += coef.tobytes()
        counted = struct.pack("<IIII32s", self.n_features, len(self.nodes), coef.shape[0],
                              coef.size, name)
        if version >= 2:
            counted += _RESOLUTION.pack(resolution)
        total = 16 + len(counted) + len(payload)
        crc = zlib.crc32(counted + bytes(payload)) & 0xFFFFFFFF
        return (MAGIC + struct.pack("<HHII", version, flags, total, crc) + counted
                + bytes(payload))

    def write(self, path: str | Path) -> None:
        """Write atomically: a reader never sees half a table."""
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_bytes(self.to_bytes())
        tmp.replace(path)

    # --- reading -----------------------------------------------------------------------------
    @classmethod
    def from_bytes(cls, data: bytes) -> "ModelTree":
        """Parse a table (structure only; the C runtime does the full validation)."""
        if len(data) < HEADER_BYTES_V1:
            raise ValueError("model table truncated: shorter than its header")
        magic, version, flags, total, crc, nf, nn, nl, nc, raw_name = _HEADER.unpack_from(data)
        if magic != MAGIC:
            raise ValueError("not a model table (bad magic)")
        if version not in READ_VERSIONS:
            raise ValueError(f"unsupported model format version {version}")
        off = HEADER_BYTES_V1 if version == 1 else HEADER_BYTES
        if len(data) < off:
            raise ValueError("model table truncated: shorter than its header")
        resolution = 0.0 if version == 1 else _RESOLUTION.unpack_from(data, HEADER_BYTES_V1)[0]
        if total != len(data):
            raise ValueError(f"model table size {len(data)} differs from declared {total}")
        if zlib.crc32(data[16:]) & 0xFFFFFFFF != crc:
            raise ValueError("model table CRC mismatch")
        clamp = None
        if flags & FLAG_CLAMP:
            clamp = np.frombuffer(data, "<f8", 2 * nf, off).reshape(nf, 2).copy()
            off += 16 * nf
        nodes = []
        for i in range(nn):
            feature, a, b, _, value = _NODE.unpack_from(data, off + i * NODE_BYTES)
            nodes.append(Node(feature, value, a, b) if feature != LEAF else Node(LEAF, 0.0, a, 0))
        off += NODE_BYTES * nn
        coef = np.frombuffer(data, "<f8", nc, off).reshape(nl, nf + 1).copy()
        return cls(nf, nodes, coef, clamp, raw_name.rstrip(b"\0").decode("ascii"),
                   resolution=resolution)

    @classmethod
    def read(cls, path: str | Path) -> "ModelTree":
        return cls.from_bytes(Path(path).read_bytes())

    # --- reference evaluation ----------------------------------------------------------------
    def predict(self, X: np.ndarray) -> np.ndarray:
        """Vectorised numpy evaluation, independent of the C code."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != self.n_features:
            raise ValueError(f"expected {self.n_features} features, got {X.shape[1]}")
        if self.clamp is not None:
            X = np.clip(X, self.clamp[:, 0], self.clamp[:, 1])
        leaf = self.leaves_of(X, clamped=True)
        coef = self.coefficients[leaf]
        return coef[:, 0] + np.einsum("ij,ij->i", coef[:, 1:], X)

    def leaves_of(self, X: np.ndarray, clamped: bool = False) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if self.clamp is not None and not clamped:
            X = np.clip(X, self.clamp[:, 0], self.clamp[:, 1])
        at = np.zeros(len(X), dtype=np.int64)
        out = np.full(len(X), -1, dtype=np.int64)
        active = np.arange(len(X))
        while active.size:
            nodes = at[active]
            feat = np.array([self.nodes[n].feature for n in nodes])
            is_leaf = feat == LEAF
            for idx, n in zip(active[is_leaf], nodes[is_leaf]):
                out[idx] = self.nodes[n].left
            active = active[~is_leaf]
            nodes = nodes[~is_leaf]
            if not active.size:
                break
            feat = np.array([self.nodes[n].feature for n in nodes])
            thr = np.array([self.nodes[n].threshold for n in nodes])
            go_left = X[active, feat] <= thr
            left = np.array([self.nodes[n].left for n in nodes])
            right = np.array([self.nodes[n].right for n in nodes])
            at[active] = np.where(go_left, left, right)
        return out


def preorder(tree_nodes: list[Node]) -> list[Node]:
    """Check that nodes are a tree in preorder (left child = i + 1); raise ValueError if not."""
    expect = 0
    stack = [0]
    while stack:
        i = stack.pop()
        if i != expect:
            raise ValueError("nodes are not in preorder")
        expect += 1
        n = tree_nodes[i]
        if n.feature != LEAF:
            stack += [n.right, n.left]
    if expect != len(tree_nodes):
        raise ValueError("unreachable nodes")
    return tree_nodes


def table_version(data: bytes) -> int:
    """The format version of table bytes (not validated)."""
    if len(data) < 6 or data[:4] != MAGIC:
        raise ValueError("not a model table (bad magic)")
    return int(struct.unpack_from("<H", data, 4)[0])


def to_c_source(data: bytes, symbol: str, header_comment: str = "") -> str:
    """A C source file holding the table bytes as a `static const` array and its length, so
    firmware can compile a model in and view it with sg_model_view()."""
    if not symbol.isidentifier():
        raise ValueError(f"{symbol!r} is not a C identifier")
    v = table_version(data)
    lines = [f"/* Generated by subgoal export-c. {header_comment}".rstrip() + " */",
             "#include <stddef.h>", "#include <subgoal/model.h>", "",
             "/* Generated code refuses to compile against a runtime that does not read its format "
             "version. */",
             f"#if SG_MODEL_FORMAT_VERSION < {v}u || (defined(SG_MODEL_FORMAT_VERSION_MIN) && "
             f"SG_MODEL_FORMAT_VERSION_MIN > {v}u)",
             f'#error "this table is SGMT v{v}; the libsubgoal headers do not read that version"',
             "#endif", "",
             f"/* An SGMT v{v} model table; pass both to sg_model_view(). */",
             f"const unsigned char {symbol}[{len(data)}] = {{"]
    for i in range(0, len(data), 12):
        lines.append("    " + ", ".join(f"0x{b:02x}" for b in data[i:i + 12]) + ",")
    lines += ["};", f"const size_t {symbol}_size = {len(data)};", ""]
    return "\n".join(lines)
