"""Bounds for the property-based fuzzers: every test here takes its example count from one place.

``VTA_FUZZ_EXAMPLES`` scales a longer local run (e.g. 5000); CI keeps the default so that the whole
fuzz directory runs in well under a minute on 2 cores.
"""
from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

EXAMPLES = int(os.environ.get("VTA_FUZZ_EXAMPLES", "150"))


def fuzz_settings(examples: int | None = None, deadline_ms: int | None = 2000) -> settings:
    """Hypothesis settings for one fuzzer: bounded examples, a per-example deadline (a hang is a finding)."""
    return settings(max_examples=examples or EXAMPLES, deadline=deadline_ms, derandomize=False,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                           HealthCheck.data_too_large])
