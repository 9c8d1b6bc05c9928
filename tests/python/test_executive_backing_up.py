"""Binding a measured negative speed (the robot backing up) through libsubgoal's executive, in
process from the bytes of a chain request (subgoal.core.executive), with the values checked.

The paper's soccer chain: approachBall then dribbleBall share ids 11-14 (the ball's position, the
heading and the speed there; 13 and 14 free). After the approach the executive binds the measured
state by the catalogue's roles: a speed parameter's domain is [0, 2] m/s (docs/actions.md), so a
robot backing up binds as standing still, and id 14 is then clamped into its free range [0, 0.3]
(dribbleBall's precondition). docs/execution.md."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from paper_chain import soccer_example_chain
from random_trees import random_tree
from subgoal.core import lcm_io
from subgoal.core.executive import Executive, state_of_world
from subgoal.errors import SubgoalError
from subgoal.core.tables import ModelTable


def _models() -> dict[str, ModelTable]:
    rng = np.random.default_rng(8)
    return {f"m{k}": ModelTable(random_tree(rng, 5, 6, (0.0, 3.2), intercept=3.0,
                                            coef_scale=0.2).to_bytes()) for k in (1, 2)}


def _executive(strategy: str, speed_range: tuple[float, float] | None = (0.0, 0.3)) -> Executive:
    """The paper's chain; speed_range None binds id 14 (0.3) instead of leaving it free, so
    only the parameter's domain stands between a reverse speed and the chain."""
    models = _models()
    chain = soccer_example_chain(models["m1"], models["m2"])
    if speed_range is None:
        chain.bind(14, 0.3)
    elif speed_range != (0.0, 0.3):
        chain.set_free(14, *speed_range)
    req = lcm_io.chain_request(chain, 7, strategy=strategy, horizon=1, eval_budget=200, seed=3,
                               utime=0, model_names=["m1", "m2"])
    return Executive(req.encode(), models)


def measured(x: float, y: float, phi: float, v: float) -> object:
    return state_of_world("soccer", SimpleNamespace(x=x, y=y, phi=phi, v=v, omega=0.0,
                                                    q=(0.0, 0.0), dq=(0.0, 0.0)))


@pytest.mark.parametrize("strategy,speed_range", [("default", (0.0, 0.3)), ("greedy", (0.0, 0.3)),
                                                 ("refined", (0.0, 0.3)), ("refined", None)])
@pytest.mark.parametrize("v,bound,clamped", [
    (-0.25, 0.0, True),       # backing up: the domain [0, 2] makes it standing still
    (-1e-9, 0.0, True),       # the smallest reverse speed too
    (-3.0, 0.0, True),        # fast backwards: still 0, not |v| clamped to the range's top
    (0.0, 0.0, False),
    (0.2, 0.2, False),        # forward within dribbleBall's range: the measured value
    (0.7, 0.3, True),         # forward beyond it: the range's top
])
def test_measured_speed_binds_by_its_domain(strategy: str, speed_range, v: float, bound: float,
                                             clamped: bool) -> None:
    if speed_range is None and v > 0.3:         # a bound id has no range to clamp into:
        bound, clamped = v, False               # bound as measured
    ex = _executive(strategy, speed_range)
    first = ex.current()
    assert (first.index, first.action) == (0, "goto_pose")
    ex.report(0, True, 2.5, measured(2.9, 1.05, 0.4, v))
    second = ex.current()
    assert (second.index, second.action) == (1, "dribble_ball")
    # dribbleBall starts where the approach ended: x, y, phi measured, v by its domain and range
    assert second.params[:3] == (2.9, 1.05, 0.4)
    assert second.params[3] == bound
    assert second.params[4:] == (1.0, 3.0, 2.6, 0.0)
    rec = ex.steps()[0]
    # x, y, phi, v of the goal of step 1 (= the start of step 2: ids 11-14, bound once each)
    assert rec.n_bound == 4
    assert rec.n_clamped == (1 if clamped else 0)
    ex.report(1, True, 4.0, measured(1.0, 3.0, 2.6, -0.1))
    s = ex.summary()
    assert s.end == "succeeded" and s.executed_total == 6.5
    assert s.n_bound == rec.n_bound + ex.steps()[1].n_bound


def test_a_free_reverse_speed_is_refused() -> None:
    """A free speed range that admits reverse speeds leaves the speed's domain [0, 2] m/s: the
    chain is refused (SG_E_RANGE_DOMAIN) before any step, so only measured speeds need the
    domain's clamp."""
    with pytest.raises(SubgoalError) as err:
        _executive("refined", (-0.5, 0.3))
    assert err.value.name == "SG_E_RANGE_DOMAIN"
    _executive("refined", (0.0, 2.0))  # up to the soccer robot's top speed: accepted


def test_backing_up_at_the_start_of_an_action_is_standing_still() -> None:
    """The goal speed of the approach (id 14) and the start speed of the dribble are one id:
    the measured reverse speed reaches both, as 0, and the refinement after it plans from 0."""
    ex = _executive("refined")
    ex.report(0, True, 2.0, measured(3.0, 1.0, -math.pi, -0.4))
    nxt = ex.current()
    assert nxt.params[2] == -math.pi and nxt.params[3] == 0.0
    again = _executive("refined")
    again.report(0, True, 2.0, measured(3.0, 1.0, -math.pi, 0.0))
    # bound to the same values, the rest of the chain is refined to the same prediction
    assert again.current().params == nxt.params
    assert again.current().predicted == nxt.predicted
