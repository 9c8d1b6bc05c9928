"""Property tests (hypothesis) of every built-in feature map of libsubgoal's catalogue against the
independent numpy versions of test_chain.py (written from docs/actions.md), at random parameters
and at the boundaries: angles exactly at and next to +-pi and at whole turns, zero distances,
goals straight behind the robot, joints that do not move.

The one convention the numpy versions leave open is what happens exactly at +-pi: angles wrap
into [-pi, pi) (docs/actions.md), so goal_heading_rel is never +pi and angle_to_goal lies in
[0, pi]. Where a value lies within rounding of +-pi (or angle_to_goal within rounding of 0, where
the mirroring decision can go either way) the two computations may pick different ends; there
the comparison is modulo 2 pi (and up to the mirror), and the range conventions are checked on
the C values themselves. Exact cases at +-pi are checked to the bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hypothesis_settings import PROPERTY
from subgoal.core._native import FLOAT_CONSTANTS as K
from subgoal.core.catalogue import action_type
from test_chain import arm_target_features_numpy, pose_features_numpy, reach_features_numpy, wrap

PI = math.pi
EDGE_ANGLES = [PI, -PI, 0.0, -0.0, PI / 2, -PI / 2, 2 * PI, -2 * PI, 3 * PI, -3 * PI,
               math.nextafter(PI, 0.0), math.nextafter(-PI, 0.0), math.nextafter(PI, 4.0),
               math.nextafter(-PI, -4.0), 1e-300, -1e-300]
angles = st.one_of(st.sampled_from(EDGE_ANGLES), st.floats(-10.0, 10.0))
# coordinates to the nanometre: sg computes distances as sqrt(dx * dx + dy * dy), which (unlike
# numpy's hypot) underflows to 0 for differences below ~1e-154 m, far below any robot's
coords = st.one_of(st.sampled_from([0.0, -0.0, 1.0, -1.0]),
                   st.floats(-5.0, 5.0).map(lambda v: round(v, 9)))
speeds = st.one_of(st.sampled_from([0.0, 0.3, 2.0]), st.floats(0.0, 3.0))


def circular(a: np.ndarray) -> np.ndarray:
    """|a| modulo 2 pi (the distance of a from the nearest whole turn)."""
    return np.abs(wrap(np.asarray(a, float)))


@st.composite
def pose_params(draw: st.DrawFn) -> list[float]:
    """goto_pose's 8 parameters; a third of the goals lie straight ahead or behind (the line to
    the goal at 0 or +-pi, dy exactly 0 or -0), some on the start (zero distance)."""
    x, y, phi, v = draw(coords), draw(coords), draw(angles), draw(speeds)
    kind = draw(st.sampled_from(["free", "free", "line", "same"]))
    if kind == "line":
        xg, yg = x + draw(st.sampled_from([-2.0, -0.5, 0.5, 2.0])), y + draw(
            st.sampled_from([0.0, -0.0]))
    elif kind == "same":
        xg, yg = x, y
    else:
        xg, yg = draw(coords), draw(coords)
    return [x, y, phi, v, xg, yg, draw(angles), draw(speeds)]


def check_pose_features(F: np.ndarray, P: np.ndarray) -> None:
    """goto_pose's 5 features F of the parameter rows P against the numpy version."""
    ref = pose_features_numpy(P)
    dist, a, b = F[:, 0], F[:, 1], F[:, 2]
    np.testing.assert_allclose(dist, ref[:, 0], rtol=1e-15, atol=0)
    np.testing.assert_array_equal(F[:, 3:5], P[:, [3, 7]])
    # the conventions, on the C values: angle_to_goal in [0, pi], goal_heading_rel in [-pi, pi)
    assert np.all((a >= 0.0) & (a <= PI)), a
    assert np.all((b >= -PI) & (b < PI)), b
    # the values: modulo 2 pi, and up to the mirror where angle_to_goal is within rounding of 0
    # or pi (there the mirroring decision may go either way)
    assert np.all(circular(a - ref[:, 1]) <= 1e-12), (a, ref[:, 1])
    same = circular(b - ref[:, 2]) <= 1e-12
    ambiguous = (np.abs(a) <= 1e-12) | (np.abs(a - PI) <= 1e-12)
    mirrored = ambiguous & (circular(b + ref[:, 2]) <= 1e-12)
    assert np.all(same | mirrored), (P[~(same | mirrored)], F[~(same | mirrored)],
                                     ref[~(same | mirrored)])
    # away from +-pi and the mirror's edge, the two agree without any wrap
    clear = ~ambiguous & (np.abs(np.abs(ref[:, 2]) - PI) > 1e-9) & (np.abs(ref[:, 1] - PI) > 1e-9)
    np.testing.assert_allclose(F[clear, 1:3], ref[clear, 1:3], rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["goto_pose", "dribble_ball"])
@PROPERTY
@given(rows=st.lists(pose_params(), min_size=1, max_size=8))
def test_pose_features_match_numpy(name: str, rows: list[list[float]]) -> None:
    P = np.array(rows)
    check_pose_features(action_type(name).features(P), P)


@PROPERTY
@given(rows=st.lists(st.tuples(pose_params(), st.lists(
    st.one_of(st.sampled_from([0.0, -1.5, 1.5, -2.6]), st.floats(-3.0, 3.0)),
    min_size=4, max_size=4)), min_size=1, max_size=8))
def test_goto_pose_arm_features_match_numpy(rows: list) -> None:
    P = np.array([pose + arm for pose, arm in rows])
    F = action_type("goto_pose_arm").features(P)
    check_pose_features(F[:, :5], P[:, :8])
    # arm_dq1 = |q1g - q1|, arm_dq2 = |q2g - q2| (q1, q2 at 8, 9; q1g, q2g at 10, 11)
    np.testing.assert_array_equal(F[:, 5], np.abs(P[:, 10] - P[:, 8]))
    np.testing.assert_array_equal(F[:, 6], np.abs(P[:, 11] - P[:, 9]))


def test_pose_features_exactly_at_pi() -> None:
    """Cases where the angles land exactly on +-pi, to the bit: the goal straight behind the
    robot (line pi, or -pi when dy is -0), facing it, and the goal heading opposite."""
    cases = [  # parameters, then (angle_to_goal, goal_heading_rel)
        ([0, 0, 0, 0, -1, 0, 0, 0], (PI, -PI)),       # behind; goal heading 0 = line - pi
        ([0, 0, 0, 0, -1, -0.0, 0, 0], (PI, -PI)),    # the same with dy = -0 (line = -pi)
        ([0, 0, PI, 0, -1, 0, PI, 0], (0.0, 0.0)),    # facing it, goal heading along the line
        ([0, 0, -PI, 0, -1, 0, -PI, 0], (0.0, 0.0)),  # the same, with -pi
        ([0, 0, 0, 0, 1, 0, PI, 0], (0.0, -PI)),      # ahead, goal heading reversed
        ([0, 0, 0, 0, 1, 0, -PI, 0], (0.0, -PI)),
        ([0, 0, PI / 2, 0, 0, -1, PI / 2, 0], (PI, -PI)),  # behind, sideways
        ([0, 0, 0, 0.1, 0, 0, 3 * PI, 0.2], (0.0, -PI)),   # zero distance: line atan2(0, 0) = 0
    ]
    for name in ("goto_pose", "dribble_ball"):
        F = action_type(name).features(np.array([c for c, _ in cases], dtype=float))
        for row, (_, (a, b)) in zip(F, cases):
            assert (row[1], row[2]) == (a, b), (name, row)
        assert F[-1, 0] == 0.0 and list(F[-1, 3:]) == [0.1, 0.2]


def test_mirrored_situations_have_the_same_features() -> None:
    """The robot is left-right symmetric: a situation and its mirror image (y -> -y, headings
    negated) have the same features (angle_to_goal >= 0 picks one of the two)."""
    rng = np.random.default_rng(11)
    P = np.column_stack([rng.uniform(-3, 3, 300), rng.uniform(-3, 3, 300),
                         rng.uniform(-PI, PI, 300), rng.uniform(0, 2, 300),
                         rng.uniform(-3, 3, 300), rng.uniform(-3, 3, 300),
                         rng.uniform(-PI, PI, 300), rng.uniform(0, 2, 300)])
    M = P.copy()
    M[:, [1, 5]] *= -1
    M[:, [2, 6]] *= -1
    t = action_type("goto_pose")
    np.testing.assert_allclose(t.features(P), t.features(M), rtol=0, atol=1e-12)


joint = st.one_of(st.sampled_from([0.0, -0.0, 1.0, -1.0, 2.7, -2.7]), st.floats(-3.0, 3.0))
signed = st.one_of(st.sampled_from([0.0, -0.0, 1.0, -1.0]), st.floats(-3.0, 3.0))


@st.composite
def reach_params(draw: st.DrawFn) -> list[float]:
    """reach's 12 parameters; a quarter of the joints do not move (q_g == q0: direction +)."""
    q0 = [draw(joint), draw(joint)]
    qg = [q if draw(st.integers(0, 3)) == 0 else draw(joint) for q in q0]
    dq0, vc, dqg, acc = ([draw(signed), draw(signed)] for _ in range(4))
    return q0 + dq0 + vc + qg + dqg + acc


@PROPERTY
@given(rows=st.lists(reach_params(), min_size=1, max_size=8))
def test_reach_features_match_numpy(rows: list[list[float]]) -> None:
    R = np.array(rows)
    np.testing.assert_array_equal(action_type("reach").features(R), reach_features_numpy(R))


@st.composite
def arm_target_params(draw: st.DrawFn) -> list[float]:
    """grip/put: a base pose (heading at +-pi too) and a world target inside the arm's reach
    (its ring, with a margin), a start posture anywhere in the joint ranges."""
    x, y, phi = draw(coords), draw(coords), draw(angles)
    l1, l2, sx = K["SG_KITCHEN_LINK1"], K["SG_KITCHEN_LINK2"], K["SG_KITCHEN_SHOULDER_X"]
    r = draw(st.floats(abs(l1 - l2) + 1e-3, l1 + l2 - 1e-3))
    bearing = draw(st.one_of(st.sampled_from([0.0, PI / 2, -PI / 2, 3.0, -3.0]),
                             st.floats(-3.1, 3.1)))
    fwd, left = sx + r * math.cos(bearing), r * math.sin(bearing)
    tx = x + math.cos(phi) * fwd - math.sin(phi) * left
    ty = y + math.sin(phi) * fwd + math.cos(phi) * left
    q1 = draw(st.one_of(st.sampled_from([0.0, -1.5, 1.5]), st.floats(-2.7, 2.7)))
    q2 = draw(st.one_of(st.sampled_from([0.0, -2.6]), st.floats(-2.7, 0.0)))
    return [x, y, phi, tx, ty, q1, q2]


@pytest.mark.parametrize("name", ["grip", "put"])
@PROPERTY
@given(rows=st.lists(arm_target_params(), min_size=1, max_size=8))
def test_arm_target_features_match_numpy(name: str, rows: list[list[float]]) -> None:
    P = np.array(rows)
    F = action_type(name).features(P)
    ref = arm_target_features_numpy(P)
    # the joint travel is |IK - start|: compare it, and the reach, to rounding of the IK
    np.testing.assert_allclose(F, ref, rtol=0, atol=1e-9)


def test_arm_target_out_of_reach_stretches_the_arm() -> None:
    """A target beyond the arm's reach: the IK posture is the stretched arm pointing at it
    (q2 = 0 up to the reach margin), the reach feature the target's real distance."""
    t = action_type("grip")
    sx = K["SG_KITCHEN_SHOULDER_X"]
    for phi in (0.0, PI, -PI, 1.0):
        c, s = math.cos(phi), math.sin(phi)
        fwd, left = sx + 1.5 * math.cos(0.4), 1.5 * math.sin(0.4)
        P = np.array([[1.0, -2.0, phi, 1.0 + c * fwd - s * left, -2.0 + s * fwd + c * left,
                       0.0, 0.0]])
        F = t.features(P)[0]
        assert F[0] == pytest.approx(0.4, abs=1e-3)      # q1 points at the target
        assert F[1] == pytest.approx(0.0, abs=1e-3)      # the elbow straight
        assert F[2] == pytest.approx(1.5, abs=1e-12)     # its real distance from the shoulder
