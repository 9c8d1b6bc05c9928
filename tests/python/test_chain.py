"""Chains and the catalogue: C costs against an independent numpy computation, and errors."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from subgoal.core.catalogue import action_type, builtin_types
from subgoal.core.chain import ActionChain
from subgoal.errors import SubgoalError
from random_trees import random_tree
from paper_chain import soccer_example_chain
from subgoal.core.tables import ModelTable


def wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def pose_features_numpy(P: np.ndarray) -> np.ndarray:
    """goto_pose's feature map written again from docs/actions.md, independently of the C."""
    dx, dy = P[:, 4] - P[:, 0], P[:, 5] - P[:, 1]
    line = np.arctan2(dy, dx)
    a, b = wrap(line - P[:, 2]), wrap(P[:, 6] - line)
    flip = a < 0
    a, b = np.where(flip, -a, a), np.where(flip, -b, b)
    return np.column_stack([np.hypot(dx, dy), a, b, P[:, 3], P[:, 7]])


def reach_features_numpy(P: np.ndarray) -> np.ndarray:
    cols = []
    for j in range(2):
        d = P[:, 6 + j] - P[:, j]
        s = np.where(d < 0, -1.0, 1.0)
        cols += [np.abs(d), s * P[:, 2 + j], s * P[:, 8 + j], np.abs(P[:, 4 + j]), np.abs(P[:, 10 + j])]
    return np.column_stack(cols)


def arm_ik_numpy(fwd: np.ndarray, left: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The kitchen arm's elbow-right IK from docs/actions.md (targets inside the reach)."""
    from subgoal.core._native import FLOAT_CONSTANTS as K
    l1, l2 = K["SG_KITCHEN_LINK1"], K["SG_KITCHEN_LINK2"]
    tx, ty = fwd - K["SG_KITCHEN_SHOULDER_X"], left
    c = np.clip((tx ** 2 + ty ** 2 - l1 ** 2 - l2 ** 2) / (2 * l1 * l2), -1, 1)
    q2 = -np.arccos(c)
    return np.arctan2(ty, tx) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2)), q2


def arm_target_features_numpy(P: np.ndarray) -> np.ndarray:
    """grip/put: the world target (tx, ty) seen from the base pose (x, y, phi)."""
    c, s = np.cos(P[:, 2]), np.sin(P[:, 2])
    ex, ey = P[:, 3] - P[:, 0], P[:, 4] - P[:, 1]
    fwd, left = c * ex + s * ey, -s * ex + c * ey
    q1, q2 = arm_ik_numpy(fwd, left)
    from subgoal.core._native import FLOAT_CONSTANTS as K
    return np.column_stack([np.abs(q1 - P[:, 5]), np.abs(q2 - P[:, 6]),
                            np.hypot(fwd - K["SG_KITCHEN_SHOULDER_X"], left)])


def test_arm_target_features_match_numpy(rng):
    n = 400
    phi = rng.uniform(-np.pi, np.pi, n)
    x, y = rng.uniform(-3, 3, n), rng.uniform(-3, 3, n)
    # targets within the arm's reach from the base, in the world frame
    r, a = rng.uniform(0.35, 0.9, n), rng.uniform(-1.2, 1.2, n)
    fwd, left = 0.2 + r * np.cos(a), r * np.sin(a)
    tx, ty = x + np.cos(phi) * fwd - np.sin(phi) * left, y + np.sin(phi) * fwd + np.cos(phi) * left
    P = np.column_stack([x, y, phi, tx, ty, rng.uniform(-1.5, 1.5, n), rng.uniform(-2.6, 0, n)])
    for name in ("grip", "put"):
        np.testing.assert_allclose(action_type(name).features(P), arm_target_features_numpy(P),
                                   atol=1e-9)
    # the same situation seen from a base at the origin facing +x gives the same features
    base = np.column_stack([np.zeros(n), np.zeros(n), np.zeros(n), fwd, left, P[:, 5], P[:, 6]])
    np.testing.assert_allclose(action_type("grip").features(P), action_type("grip").features(base),
                               atol=1e-9)


def test_feature_maps_match_numpy(rng):
    P = rng.uniform(-4, 4, (500, 8))
    F = action_type("goto_pose").features(P)
    ref = pose_features_numpy(P)
    # +-pi is the one place where the two wraps may legitimately pick different ends
    same = np.abs(np.abs(ref[:, 2]) - np.pi) > 1e-9
    np.testing.assert_allclose(F[same], ref[same], atol=1e-12)
    R = rng.uniform(-2, 2, (300, 12))
    np.testing.assert_allclose(action_type("reach").features(R), reach_features_numpy(R), atol=1e-12)


def test_builtin_layouts():
    types = builtin_types()
    assert set(types) == {"goto_pose", "dribble_ball", "reach", "goto_pose_arm", "grip", "put"}
    assert types["goto_pose"].param_names == ("x", "y", "phi", "v", "xg", "yg", "phig", "vg")
    assert types["goto_pose"].param_angular[6] and not types["goto_pose"].param_angular[7]
    assert types["reach"].n_features == 10 and types["grip"].n_features == 3


def test_chain_cost_matches_numpy(rng):
    t1 = random_tree(rng, 5, 24, (0.0, 3.0), clamp=True, coef_scale=0.5, intercept=3)
    t2 = random_tree(rng, 5, 20, (0.0, 3.0), clamp=True, coef_scale=0.5, intercept=3)
    chain = soccer_example_chain(ModelTable(t1.to_bytes()), ModelTable(t2.to_bytes()))
    assert chain.free_ids == [13, 14]
    for _ in range(200):
        x = np.array([rng.uniform(-math.pi, math.pi), rng.uniform(0, 0.3)])
        total, per = chain.cost(x)
        p1 = np.array([[0, 1, 0, 0, 3, 1, x[0], x[1]]])
        p2 = np.array([[3, 1, x[0], x[1], 1, 3, 2.6, 0]])
        e1 = t1.predict(pose_features_numpy(p1))[0]
        e2 = t2.predict(pose_features_numpy(p2))[0]
        assert per == pytest.approx([e1, e2], abs=1e-12)
        assert total == pytest.approx(e1 + e2, abs=1e-12)
    np.testing.assert_array_equal(chain.action_params(1, [0.5, 0.2]), [3, 1, 0.5, 0.2, 1, 3, 2.6, 0])
    assert chain.default_x().tolist() == [0.0, 0.0]
    assert "13:phig=[-3.142,3.142]" in chain.listing()


def test_chain_errors_carry_codes(rng):
    chain = ActionChain(max_actions=1, max_ids=3)
    with pytest.raises(SubgoalError, match="SG_E_RANGE_INVERTED"):
        chain.set_free(1, 1.0, 0.0)
    with pytest.raises(SubgoalError, match="SG_E_RANGE_EMPTY"):
        chain.set_free(1, 1.0, 1.0)
    for i in (1, 2, 3):
        chain.bind(i, 0.0)
    with pytest.raises(SubgoalError, match="SG_E_CAPACITY"):
        chain.bind(4, 0.0)
    with pytest.raises(ValueError, match="unknown action type"):
        chain.add("teleport", [1, 2])
    with pytest.raises(SubgoalError, match="SG_E_UNDEFINED_ID"):
        chain.add("grip", [1, 2, 3, 1, 2, 3, 9])
    model = ModelTable(random_tree(rng, 2, 3).to_bytes())
    with pytest.raises(SubgoalError, match="SG_E_FEATURE_COUNT"):
        chain.add("grip", [1, 2, 3, 1, 2, 3, 1], model)
    chain.add("grip", [1, 2, 3, 1, 2, 3, 1])
    with pytest.raises(SubgoalError, match="SG_E_NO_MODEL"):
        chain.cost([])


def test_chain_file(tmp_path, rng):
    (tmp_path / "m.sgmt").write_bytes(random_tree(rng, 5, 4, name="goto_pose").to_bytes())
    spec = {"params": {"1": {"value": 0}, "2": {"value": 0}, "3": {"value": 0}, "4": {"value": 0},
                       "11": {"value": 2}, "12": {"value": 1},
                       "13": {"range": [-3.14, 3.14], "angular": True}, "14": {"range": [0, 0.3]}},
            "actions": [{"type": "goto_pose", "ids": [1, 2, 3, 4, 11, 12, 13, 14], "model": "m.sgmt"}]}
    path = tmp_path / "chain.json"
    path.write_text(json.dumps(spec))
    chain = ActionChain.from_json(path)
    assert chain.n_free == 2 and chain.bounds().tolist() == [[-3.14, 3.14], [0, 0.3]]
    spec["params"]["14"] = {"rang": [0, 1]}
    path.write_text(json.dumps(spec))
    with pytest.raises(ValueError, match="parameter 14 needs"):
        ActionChain.from_json(path)
    path.write_text("{")
    with pytest.raises(ValueError, match="not valid JSON"):
        ActionChain.from_json(path)
