"""The one settings profile of the property tests (hypothesis): a bounded number of examples,
derandomized (the examples follow from the test alone, so CI never flakes and a failure repeats),
no example database, no deadline (the first call of a C map loads the library).

    from hypothesis_settings import PROPERTY, SLOW_PROPERTY

    @PROPERTY
    @given(...)
    def test_...(...): ...

SUBGOAL_HYPOTHESIS_EXAMPLES=N scales every test's example count (a longer local search)."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

_SCALE = float(os.environ.get("SUBGOAL_HYPOTHESIS_EXAMPLES", "1"))


def _profile(n: int) -> settings:
    return settings(max_examples=max(1, int(n * _SCALE)), derandomize=True, database=None,
                    deadline=None, print_blob=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


PROPERTY = _profile(150)        # cheap properties (a C call or two per example)
SLOW_PROPERTY = _profile(40)    # properties with a search or a brute force per example
