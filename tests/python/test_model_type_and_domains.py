"""A table checked against its action type, and free ranges within the parameters' domains
(libsubgoal's sg_model_check_type and sg_chain_validate, issue 16), as the harness sees them:
one-line errors that name the table or the action, parameter, id, range and domain; and the
catalogue's domains against what the planner, babbling and the simulator use (docs/actions.md,
"Domains": never narrower)."""

from __future__ import annotations

import importlib
import json
import math
from pathlib import Path

import numpy as np
import pytest

from paper_chain import soccer_example_chain
from random_trees import random_tree
from subgoal.cli import main as cli_main
from subgoal.core.catalogue import action_type
from subgoal.core.chain import ActionChain
from subgoal.core.tables import ModelTable
from subgoal.errors import SubgoalError
from subgoal.paths import REPO
from subgoal.sim import babble

# the module (subgoal.planning's attribute of that name is its function)
instantiate = importlib.import_module("subgoal.planning.instantiate")


def _table(rng: np.random.Generator, name: str, n_features: int = 5) -> ModelTable:
    tree = random_tree(rng, n_features, 6, (0.0, 3.2), name=name, intercept=3.0,
                       coef_scale=0.2)
    return ModelTable(tree.to_bytes(), f"{name or 'unnamed'}.sgmt")


def test_a_table_named_for_another_type_is_refused(rng: np.random.Generator) -> None:
    approach, dribble = _table(rng, "goto_pose"), _table(rng, "dribble_ball")
    with pytest.raises(SubgoalError) as err:
        soccer_example_chain(dribble, approach)  # swapped: both have 5 features
    assert err.value.name == "SG_E_MODEL_TYPE"
    text = str(err.value)
    assert "\n" not in text
    assert "dribble_ball.sgmt (for dribble_ball, 5 features)" in text
    chain = soccer_example_chain(approach, dribble)
    with pytest.raises(SubgoalError) as err:
        chain.set_model(1, approach)
    assert err.value.name == "SG_E_MODEL_TYPE"
    assert chain.actions[1].model is dribble  # unchanged
    chain.validate()


def test_an_unnamed_table_is_checked_on_its_feature_count(rng: np.random.Generator) -> None:
    anon = _table(rng, "")
    chain = soccer_example_chain(anon, anon)  # one unnamed table serves both types
    chain.validate()
    with pytest.raises(SubgoalError) as err:
        chain.set_model(0, _table(rng, "", n_features=4))
    assert err.value.name == "SG_E_FEATURE_COUNT"
    with pytest.raises(SubgoalError) as err:
        chain.set_model(0, _table(rng, "goto_pose", n_features=4))  # right name, wrong count
    assert err.value.name == "SG_E_FEATURE_COUNT"


def test_the_committed_tables_carry_their_types_names() -> None:
    for path in sorted((REPO / "models").glob("*.sgmt")):
        table = ModelTable.load(path)
        kind = path.stem.split("-", 1)[1]
        assert table.name == kind, path
        assert table.n_features == action_type(kind).n_features


def test_a_free_range_outside_a_domain_is_one_line(rng: np.random.Generator) -> None:
    chain = soccer_example_chain(_table(rng, "goto_pose"), _table(rng, "dribble_ball"))
    chain.set_free(14, 0.0, 1e300)  # the speed range
    with pytest.raises(SubgoalError) as err:
        chain.validate()
    assert err.value.name == "SG_E_RANGE_DOMAIN"
    assert str(err.value).startswith("chain: action 1 (approachBall) parameter vg: free id 14 "
                                     "in [0, 1e+300], domain [0, 2] m/s: SG_E_RANGE_DOMAIN")
    chain.set_free(14, 0.0, 2.0)  # exactly the top speed
    chain.validate()
    chain.set_free(14, 0.0, math.nextafter(2.0, 3.0))
    with pytest.raises(SubgoalError):
        chain.validate()


def test_an_affine_reference_maps_the_range_first(rng: np.random.Generator) -> None:
    """grip's x = -d + 2 (a base facing a table edge at x = 2): d in [0.4, 0.8] is fine; a d
    that reaches 52 m behind the edge makes x -50 - ulp, outside [-50, 50]."""
    chain = ActionChain(max_actions=1, max_ids=8)
    for i, v in ((2, 0.0), (3, 0.0), (4, 2.2), (5, 0.1), (6, 1.2), (7, -2.4)):
        chain.bind(i, v)
    chain.set_free(1, 0.4, 0.8)
    chain.add("grip", [(1, -1.0, 2.0), 2, 3, 4, 5, 6, 7], _table(rng, "grip", 3))
    chain.validate()
    chain.set_free(1, 0.4, 52.0)  # x down to -50: at the limit
    chain.validate()
    chain.set_free(1, 0.4, math.nextafter(52.0, 60.0))
    with pytest.raises(SubgoalError) as err:
        chain.validate()
    assert "parameter x: free id 1 in [0.4, 52], as x [-50, 1.6], domain [-50, 50] m" in str(
        err.value)


def test_the_cli_says_it_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = json.loads((REPO / "docs" / "chain-format.md").read_text().split("```json")[1]
                      .split("```")[0])
    for action in spec["actions"]:
        action["model"] = str(REPO / "models" / action["model"])
    spec["params"]["14"] = {"range": [0.0, 1e300]}
    path = tmp_path / "wide.json"
    path.write_text(json.dumps(spec))
    assert cli_main(["refine", str(path)]) != 0
    err = capsys.readouterr().err.strip()
    assert "SG_E_RANGE_DOMAIN" in err and "parameter vg" in err and "\n" not in err
    assert "Traceback" not in err


def _domain(kind: str, param: str) -> tuple[float, float]:
    p = action_type(kind).params[action_type(kind).param_index(param)]
    return p.min, p.max


def _covers(kind: str, param: str, lo: float, hi: float) -> bool:
    dlo, dhi = _domain(kind, param)
    return dlo <= lo and hi <= dhi


def test_domains_are_never_narrower_than_what_the_harness_uses() -> None:
    """The planner's ranges (instantiate.py), babbling's (babble.py) and the simulator's checks
    (docs/sim.md), read from those modules or the documentation, against the catalogue."""
    for kind in ("goto_pose", "dribble_ball", "goto_pose_arm"):
        for v in ("v", "vg"):
            assert _covers(kind, v, 0.0, instantiate.SOCCER_VMAX)
            assert _covers(kind, v, 0.0, instantiate.KITCHEN_VMAX)
        assert _covers(kind, "x", -babble.FIELD[0], babble.FIELD[0])
        assert _covers(kind, "y", -babble.FIELD[1], babble.FIELD[1])
        for xy in ("x", "y", "xg", "yg"):
            assert _covers(kind, xy, -20.0, 20.0)  # the soccer simulator's position check
        assert _domain(kind, "phi") == (-1e300, 1e300)  # headings wrap: no domain
    assert _covers("goto_pose", "x", *babble.KITCHEN_FLOOR[0])
    for kind, params in (("goto_pose_arm", ("q1", "q1g")), ("grip", ("q1",)), ("put", ("q1",))):
        for q in params:
            assert _covers(kind, q, *instantiate.KITCHEN_Q1)
            assert _covers(kind, q, -2.7, 2.7)  # the simulator's goto_pose_arm check
    for kind, params in (("goto_pose_arm", ("q2", "q2g")), ("grip", ("q2",)), ("put", ("q2",))):
        for q in params:
            assert _covers(kind, q, *instantiate.KITCHEN_Q2)
            assert _covers(kind, q, min(instantiate.KITCHEN_REST), max(instantiate.KITCHEN_REST))
    assert _covers("reach", "q1", *babble.ARM2_Q1) and _covers("reach", "q1g", -2.88, 2.88)
    assert _covers("reach", "q2", *babble.ARM2_Q2) and _covers("reach", "q2g", -1.58, 1.58)
    for p in ("dq1", "dq2", "dq1g", "dq2g"):
        assert _covers("reach", p, -4.0, 4.0)
    for p in ("vc1", "vc2"):
        assert _covers("reach", p, 0.0, 4.0)
    for p in ("acc1", "acc2"):
        assert _covers("reach", p, 0.0, 30.0)
    assert _domain("goto_pose", "v")[0] == 0.0  # a reverse speed binds as standing still
