"""Shared pytest setup: the suite runs against the build tree made by `make build`."""

from __future__ import annotations

import os

import numpy as np
import pytest


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def netns_only() -> pytest.MarkDecorator:
    """Mark for tests that use LCM over udpm://: they run only inside the private network
    namespace that mk/run-pytest.sh makes (never on the host's network)."""
    return pytest.mark.skipif(os.environ.get("SUBGOAL_NETNS") != "1",
                              reason="needs the private network namespace of mk/run-pytest.sh")


@pytest.fixture(scope="session")
def soccer_quick_models(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    """Small soccer tables babbled and fitted once per session (subgoal.learn.quick: M5' on 150
    episodes per action), so LCM tests run on valid learned tables of the right feature counts
    independently of the committed models/."""
    from subgoal.learn.quick import write_quick_models

    out = tmp_path_factory.mktemp("soccer-models")
    write_quick_models("soccer", out, n=150, seed=1, processes=2)
    return out
