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
