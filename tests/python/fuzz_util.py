"""Shared pieces of the fuzz tests (tests/python/test_fuzz_*.py).

Every fuzz test runs twice: a short budget in the fast tier and a long one in the slow tier, with the same
property. Both are derandomized (the examples follow from the test's name), so a failure in CI reproduces on
any machine; the example database is off, so no state is carried between runs.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

# Fast tier: a few seconds per input kind. Slow tier: tens of times more; GF_FUZZ_EXAMPLES overrides both
# (e.g. GF_FUZZ_EXAMPLES=100000 for an overnight run).
FAST = int(os.environ.get("GF_FUZZ_EXAMPLES", "0")) or None


def fuzz_settings(n: int) -> settings:
    return settings(max_examples=FAST or n, deadline=None, derandomize=True, database=None, print_blob=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much])
