"""LCM messages: byte-identical encoding between the C side (lcm-gen C inside libsubgoal) and the
Python side (lcm-gen Python), libsubgoal's decode + check faults seen from Python, a chain built
from a request in C against the same chain in Python, channel names, and generated-code
staleness."""

from __future__ import annotations

import math
import os
import re
import shutil
import struct
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from subgoal.core import _native, lcm_io
from subgoal.core._native import ffi
from subgoal.core.chain import ActionChain
from subgoal.errors import SubgoalError
from subgoal.core.lcm_msgs import (action_request_t, action_status_t, chain_request_t, chain_result_t,
                              robot_state_t)
from random_trees import random_tree
from subgoal.core.tables import ModelTable

TOP = Path(__file__).resolve().parents[2]
SPECIAL = [0.0, -0.0, math.inf, -math.inf, math.nan, 5e-324, 1.7976931348623157e308, -1.5]
INT_RANGES = {"int8_t": 8, "int16_t": 16, "int32_t": 32, "int64_t": 64}


def random_value(rng: np.random.Generator, tname: str) -> Any:
    if tname == "double":
        if rng.random() < 0.2:
            return float(SPECIAL[rng.integers(len(SPECIAL))])
        return float(rng.normal() * 10.0 ** float(rng.integers(-5, 6)))
    if tname == "byte":
        raise AssertionError("byte arrays are filled whole")
    bits = INT_RANGES[tname]
    lo, hi = -(2 ** (bits - 1)), 2 ** (bits - 1) - 1
    pick = rng.integers(4)
    return int(lo if pick == 0 else hi if pick == 1 else rng.integers(max(lo, -1000), min(hi, 1000))
               if pick == 2
               else int(rng.integers(lo, hi, endpoint=True, dtype=np.int64)))


NESTED = {"subgoal.robot_state_t": robot_state_t}


def random_message(cls: type, rng: np.random.Generator) -> Any:
    """Every field random, of its LCM type (not meant to pass the semantic checks); a nested
    message type is random the same way."""
    msg = cls()
    for name, tname, dims in zip(cls.__slots__, cls.__typenames__, cls.__dimensions__):
        if tname in NESTED:
            setattr(msg, name, random_message(NESTED[tname], rng))
        elif tname == "byte":
            n = dims[-1]
            count = dims[0] if len(dims) == 2 else 1
            rows = [bytes(rng.integers(0, 256, n, dtype=np.uint8)) for _ in range(count)]
            setattr(msg, name, rows if len(dims) == 2 else rows[0])
        elif not dims:
            setattr(msg, name, random_value(rng, tname))
        elif len(dims) == 1:
            setattr(msg, name, [random_value(rng, tname) for _ in range(dims[0])])
        else:
            setattr(msg, name, [[random_value(rng, tname) for _ in range(dims[1])]
                                for _ in range(dims[0])])
    return msg


def c_decode_raw(cls: type, data: bytes) -> Any:
    """lcm-gen's C decoder (no checks) into a cffi struct."""
    L = _native.lib()
    c = ffi.new(f"subgoal_{cls.__name__} *")
    n = getattr(L, f"subgoal_{cls.__name__}_decode")(data, 0, len(data), c)
    assert n == len(data)
    return c


def same(a: Any, b: Any) -> bool:
    if isinstance(a, float):
        return struct.pack(">d", a) == struct.pack(">d", b)
    return a == b


def assert_same_fields(cls: type, c: Any, back: Any) -> None:
    """The cffi struct c holds exactly the fields of the Python message back."""
    for name, tname, dims in zip(cls.__slots__, cls.__typenames__, cls.__dimensions__):
        cv = getattr(c, name)
        pv = getattr(back, name)
        if tname in NESTED:
            assert_same_fields(NESTED[tname], cv, pv)
        elif tname == "byte":
            if len(dims) == 1:
                assert bytes(ffi.buffer(cv)) == bytes(pv)
            else:
                assert [bytes(ffi.buffer(cv[i])) for i in range(dims[0])] == [bytes(r) for r in pv]
        elif not dims:
            assert same(cv, pv), name
        elif len(dims) == 1:
            assert all(same(cv[i], pv[i]) for i in range(dims[0])), name
        else:
            assert all(same(cv[i][j], pv[i][j]) for i in range(dims[0]) for j in range(dims[1])), name


@pytest.mark.parametrize("cls", lcm_io.MESSAGE_TYPES, ids=lambda c: c.__name__)
def test_c_and_python_encode_identical_bytes(cls, rng):
    for _ in range(6):
        msg = random_message(cls, rng)
        py = msg.encode()
        assert lcm_io.c_encode(msg) == py
        # and the C decoder reads back exactly what Python wrote, NaN payloads and -0.0 included
        assert_same_fields(cls, c_decode_raw(cls, py), cls.decode(py))


def test_fingerprints_match_c():
    L = _native.lib()
    for cls in lcm_io.MESSAGE_TYPES:
        h = getattr(L, f"__subgoal_{cls.__name__}_get_hash")() & (2 ** 64 - 1)
        assert struct.pack(">Q", h) == cls._get_packed_fingerprint()
        assert lcm_io.type_of(cls._get_packed_fingerprint() + b"rest") is cls


def test_encoded_sizes_within_documented_bound():
    header = (TOP / "libsubgoal/include/subgoal/messages.h").read_text()
    bound = int(re.search(r"#define SG_MSG_MAX_BYTES (\d+)u", header).group(1))
    sizes = {cls.__name__: len(lcm_io.new_message(cls).encode()) for cls in lcm_io.MESSAGE_TYPES}
    assert max(sizes.values()) <= bound, sizes
    readme = (TOP / "lcm_types/README.md").read_text()
    documented = {m.group(1): int(m.group(2))
                  for m in re.finditer(r"\| `(\w+_t)` \|[^|]*\| (\d+) \|", readme)}
    assert documented == sizes


def test_channel_names_agree_with_c_header():
    header = (TOP / "libsubgoal/include/subgoal/messages.h").read_text()
    c_channels = dict(re.findall(r'#define SG_CHANNEL_(\w+) "(\w+)"', header))
    py_channels = {n[len("CHANNEL_"):]: getattr(lcm_io, n) for n in dir(lcm_io)
                   if n.startswith("CHANNEL_") and isinstance(getattr(lcm_io, n), str)}
    assert c_channels == py_channels
    assert set(lcm_io.CHANNEL_TYPES) == set(c_channels.values())


# --- a realistic chain and its request -------------------------------------------------------

def soccer_chain(models: dict[str, ModelTable] | None = None) -> ActionChain:
    """approachBall then dribbleBall (docs/architecture.md), an affine reference in the second."""
    models = models or {}
    c = ActionChain()
    for i, v in [(1, 0.0), (2, 1.0), (3, 0.0), (4, 0.0), (11, 3.0), (12, 1.0), (21, 1.0), (22, 3.0),
                 (23, 2.6), (24, 0.0)]:
        c.bind(i, v)
    c.set_free(13, -math.pi, math.pi, angular=True)
    c.set_free(14, 0.0, 0.3)
    c.add("goto_pose", [1, 2, 3, 4, 11, 12, 13, 14], models.get("goto_pose"))
    c.add("dribble_ball", [11, 12, 13, 14, (21, 0.5, 0.5), 22, 23, 24], models.get("dribble_ball"))
    return c


def encoded_request(**kw: Any) -> bytes:
    return lcm_io.chain_request(soccer_chain(), 42, eval_budget=500, seed=7, utime=1, **kw).encode()


def test_chain_request_roundtrip_and_listing():
    data = encoded_request()
    msg = lcm_io.decode(lcm_io.CHANNEL_CHAIN_REQUEST, data)
    assert msg.request_id == 42 and msg.n_actions == 2 and msg.n_ids == 12
    assert lcm_io.unpack_name(msg.action_type[1]) == "dribble_ball"
    assert msg.param_scale[1][4] == 0.5 and msg.param_offset[1][4] == 0.5
    text = lcm_io.request_listing(msg)
    assert "13:phig=[-3.142,3.142]" in text and "14:vg=[0,0.3]" in text
    assert "21:xg=0.5*#21+0.5=1, 22:yg=3" in text


def test_chain_built_in_c_matches_python(rng):
    trees = {n: random_tree(rng, 5, 6, clamp=True, name=n) for n in ("goto_pose", "dribble_ball")}
    models = {n: ModelTable(t.to_bytes()) for n, t in trees.items()}
    py_chain = soccer_chain(models)
    msg = lcm_io.chain_request(py_chain, 7, utime=1)
    L = _native.lib()
    size = L.sg_chain_size(16, 256)
    mem = ffi.new("double[]", (size + 7) // 8)
    out = ffi.new("sg_chain **")
    _native.check(L.sg_chain_init(mem, size, 16, 256, out), "init")
    names = [ffi.new("char[]", n.encode()) for n in models]
    entries = ffi.new("sg_model_entry[]", len(models))
    for e, (n, m), cname in zip(entries, models.items(), names):
        e.name, e.model = cname, m.c_view
    err = ffi.new("sg_msg_error *")
    _native.check(L.sg_msg_build_chain(lcm_io.to_c(msg), lcm_io._registry(), entries, len(models),
                                       out[0], err), "build")
    c_chain = out[0]
    assert L.sg_chain_n_free(c_chain) == py_chain.n_free == 2
    total = ffi.new("double *")
    per = ffi.new("double[]", 2)
    for x in rng.uniform([-math.pi, 0.0], [math.pi, 0.3], (20, 2)):
        xs = ffi.new("double[]", list(x))
        _native.check(L.sg_chain_cost(c_chain, xs, 2, total, per, 2), "cost")
        t_py, per_py = py_chain.cost(x)
        assert total[0] == t_py and list(per) == list(per_py)


def test_executive_requests_carry_what_the_python_chain_computes(rng):
    """The action requests of the C executive, started from the encoded chain request, carry
    the parameters and predictions the Python chain computes at the executive's values."""
    from subgoal.core.executive import Executive

    trees = {n: random_tree(rng, 5, 6, clamp=True, name=n) for n in ("goto_pose", "dribble_ball")}
    models = {n: ModelTable(t.to_bytes()) for n, t in trees.items()}
    py_chain = soccer_chain(models)
    for strategy in ("default", "greedy", "refined"):
        data = lcm_io.chain_request(py_chain, 7, strategy=strategy, eval_budget=200, seed=3,
                                    utime=1).encode()
        ex = Executive(data, models)
        step = ex.current()
        x = np.array([step.params[6], step.params[7]])      # ids 13, 14: approach phig, vg
        msg = lcm_io.decode(lcm_io.CHANNEL_ACTION_REQUEST, ex.action_request_message(2, 5))
        assert msg.request_id == 7 and msg.step == 0 and msg.attempt == 2 and msg.utime == 5
        assert list(msg.params[: msg.n_params]) == list(py_chain.action_params(0, x))
        assert msg.predicted_duration == max(0.0, py_chain.cost(x)[1][0])
        assert lcm_io.unpack_name(msg.action_type) == "goto_pose"
        if strategy == "default":
            assert list(x) == list(py_chain.default_x())


# --- faults, through libsubgoal's decoder ------------------------------------------------------

def _decode_fails(data: bytes, name: str, field: str | None = None) -> None:
    with pytest.raises(SubgoalError) as exc:
        lcm_io.decode(lcm_io.CHANNEL_CHAIN_REQUEST, data)
    assert exc.value.name == name, str(exc.value)
    if field:
        assert f"field {field}" in str(exc.value)


def _mutated(**changes: Any) -> bytes:
    msg = chain_request_t.decode(encoded_request())
    for key, fn in changes.items():
        fn(msg) if callable(fn) else setattr(msg, key, fn)
    return msg.encode()


def _set(name: str, index: Any, value: Any):
    def f(msg: Any) -> None:
        seq = list(getattr(msg, name))
        if isinstance(index, tuple):
            row = list(seq[index[0]])
            row[index[1]] = value
            seq[index[0]] = row
        else:
            seq[index] = value
        setattr(msg, name, seq)
    return f


def _free_slot(msg_bytes: bytes, id_: int) -> int:
    msg = chain_request_t.decode(msg_bytes)
    return list(msg.id[: msg.n_ids]).index(id_)


def test_decode_faults(rng):
    good = encoded_request()
    k14 = _free_slot(good, 14)
    # malformed and truncated
    _decode_fails(good[:-1], "SG_E_MSG_DECODE")
    _decode_fails(good[:100], "SG_E_MSG_DECODE")
    _decode_fails(good + b"\0", "SG_E_MSG_DECODE")
    _decode_fails(b"", "SG_E_MSG_DECODE")
    _decode_fails(bytes(rng.integers(0, 256, len(good), dtype=np.uint8)), "SG_E_MSG_TYPE")
    _decode_fails(lcm_io.new_message(chain_result_t).encode(), "SG_E_MSG_TYPE")
    # wrong version, beyond capacity
    _decode_fails(_mutated(format_version=2), "SG_E_MSG_VERSION", "format_version")
    _decode_fails(_mutated(n_actions=17), "SG_E_MSG_CAPACITY", "n_actions")
    _decode_fails(_mutated(n_ids=257), "SG_E_MSG_CAPACITY", "n_ids")
    _decode_fails(_mutated(n_params=_set("n_params", 0, 17)), "SG_E_MSG_CAPACITY", "n_params[0]")
    # unknown action type, wrong parameter count, bad names
    _decode_fails(_mutated(t=_set("action_type", 1, lcm_io.pack_name("juggle"))),
                  "SG_E_UNKNOWN_ACTION", "action_type[1]")
    _decode_fails(_mutated(n_params=_set("n_params", 1, 5)), "SG_E_PARAM_COUNT", "n_params[1]")
    _decode_fails(_mutated(t=_set("action_type", 0, b"goto_pose\0x" + bytes(21))),
                  "SG_E_MSG_NAME", "action_type[0]")
    # ranges and numbers
    _decode_fails(_mutated(lo=_set("id_lo", k14, 0.5), hi=_set("id_hi", k14, 0.1)),
                  "SG_E_RANGE_INVERTED", f"id_lo[{k14}]")
    _decode_fails(_mutated(hi=_set("id_hi", k14, 0.0)), "SG_E_RANGE_EMPTY", f"id_lo[{k14}]")
    _decode_fails(_mutated(v=_set("id_value", 0, math.nan)), "SG_E_NONFINITE_INPUT", "id_value[0]")
    _decode_fails(_mutated(p=_set("param_id", (1, 7), 99)), "SG_E_UNDEFINED_ID", "param_id[1][7]")
    _decode_fails(_mutated(strategy=5), "SG_E_MSG_ENUM", "strategy")
    _decode_fails(_mutated(eval_budget=0), "SG_E_BUDGET", "eval_budget")
    # and the valid one still passes
    assert lcm_io.decode(lcm_io.CHANNEL_CHAIN_REQUEST, good).n_actions == 2


def test_peek_request_id_of_a_broken_request():
    L = _native.lib()
    data = encoded_request()
    rid = ffi.new("int64_t *")
    for cut in (26, 100, len(data) - 1):
        _native.check(L.sg_msg_peek_request_id(data[:cut], cut, rid), "peek")
        assert rid[0] == 42
    assert L.sg_msg_peek_request_id(data[:25], 25, rid) == 80  # SG_E_MSG_DECODE
    assert L.sg_msg_peek_request_id(b"x" * 40, 40, rid) == 87  # SG_E_MSG_TYPE


def test_request_builder_refuses_beyond_capacity():
    c = ActionChain(max_actions=20, max_ids=300)
    c.bind(1, 0.0)
    for _ in range(17):
        c.add("goto_pose", [1] * 8)
    with pytest.raises(ValueError, match="at most 16"):
        lcm_io.chain_request(c, 1)
    with pytest.raises(ValueError, match="strategy"):
        lcm_io.chain_request(soccer_chain(), 1, strategy="fast")
    with pytest.raises(ValueError, match="at most 31"):
        lcm_io.pack_name("x" * 32)


def test_other_messages_check_and_decode():
    st = lcm_io.new_message(action_status_t)
    st.request_id, st.step, st.status, st.duration = 3, 1, action_status_t.STATUS_FAILED, 1.5
    st.reason = action_status_t.REASON_LOST_BALL
    st.reason_text = lcm_io.pack_text("ball lost")
    back = lcm_io.decode(lcm_io.CHANNEL_ACTION_STATUS, st.encode())
    assert lcm_io.unpack_name(back.reason_text) == "ball lost" and back.duration == 1.5
    st.reason = action_status_t.REASON_NONE
    with pytest.raises(SubgoalError, match="field reason"):
        lcm_io.decode(lcm_io.CHANNEL_ACTION_STATUS, st.encode())
    rs = lcm_io.new_message(robot_state_t)
    rs.n_joints, rs.q = 2, [0.1, 0.2] + [0.0] * 6
    assert lcm_io.decode(lcm_io.CHANNEL_STATE, rs.encode()).q[1] == 0.2
    rs.n_objects = 9
    with pytest.raises(SubgoalError, match="SG_E_MSG_CAPACITY"):
        lcm_io.check(rs)
    with pytest.raises(ValueError, match="not a subgoal channel"):
        lcm_io.decode("OTHER", rs.encode())


# --- the checked-in generated code -------------------------------------------------------------

def test_generated_code_is_up_to_date():
    r = subprocess.run([sys.executable, str(TOP / "lcm_types/generate.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_staleness_check_detects_a_change(tmp_path):
    """The check itself can fail: in a copy of the tree, change a .lcm file and it reports."""
    for rel in ("lcm_types", "libsubgoal/src/lcm", "libsubgoal/include/subgoal/lcm",
                "harness/subgoal/core/lcm_msgs"):
        shutil.copytree(TOP / rel, tmp_path / rel, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(TOP / "libsubgoal/src/lcm_types.c", tmp_path / "libsubgoal/src/lcm_types.c")
    lcm_file = tmp_path / "lcm_types/action_status_t.lcm"
    lcm_file.write_text(lcm_file.read_text().replace("double  duration;", "double  duration_s;"))
    r = subprocess.run([sys.executable, str(tmp_path / "lcm_types/generate.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 1
    assert "libsubgoal/src/lcm/subgoal_action_status_t.c differs" in r.stdout
    assert "harness/subgoal/core/lcm_msgs/action_status_t.py differs" in r.stdout


def test_installed_headers_encode_without_liblcm(tmp_path):
    """`make install` ships the generated headers with messages.h: a firmware-style program built
    with pkg-config only (libsubgoal + lcm/lcm_coretypes.h, no liblcm) encodes a status that the
    Python side decodes."""
    prefix = tmp_path / "prefix"
    subprocess.run(["make", "-s", "--no-print-directory", "install", f"PREFIX={prefix}"], cwd=TOP,
                   check=True, capture_output=True)
    assert (prefix / "include/subgoal/lcm/subgoal_chain_request_t.h").is_file()
    src = tmp_path / "fw.c"
    src.write_text(r'''
#include <stdio.h>
#include <subgoal/messages.h>
int main(void)
{
    subgoal_action_status_t st;
    unsigned char buf[SG_MSG_MAX_BYTES];
    size_t len, i;
    sg_msg_init_action_status(&st);
    st.request_id = 9;
    st.step = 2;
    st.status = SUBGOAL_ACTION_STATUS_T_STATUS_SUCCEEDED;
    st.duration = 0.75;
    if (sg_msg_encode_action_status(&st, buf, sizeof buf, &len) != SG_OK)
        return 1;
    for (i = 0; i < len; ++i)
        printf("%02x", buf[i]);
    return 0;
}
''')
    env = {**os.environ, "PKG_CONFIG_PATH": str(prefix / "lib/pkgconfig")}
    flags = subprocess.run(["pkg-config", "--cflags", "--libs", "subgoal"], env=env, check=True,
                           capture_output=True, text=True).stdout.split()
    exe = tmp_path / "fw"
    subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", str(src), *flags,
                    "-o", str(exe)], check=True, capture_output=True, text=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    msg = lcm_io.decode(lcm_io.CHANNEL_ACTION_STATUS, bytes.fromhex(out))
    assert (msg.request_id, msg.step, msg.duration) == (9, 2, 0.75)
    nm = subprocess.run(["nm", "-u", str(exe)], check=True, capture_output=True, text=True).stdout
    assert "lcm_" not in nm  # no liblcm symbol needed
