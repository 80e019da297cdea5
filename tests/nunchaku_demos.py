"""The nunchaku demonstrations several test files use, recorded once per test session.

A demonstration costs 7-13 s of the mentor's search on a 2-core machine, and recording is
deterministic (the same seed and style give the same arrays), so the tests share one
recording of each; every caller gets its own copy to change as it likes.
"""

from __future__ import annotations

import copy
import functools

from compskill.data import Demonstration
from compskill.tasks.nunchaku.mentor import demonstrate

#: The small search budget of the tests' demonstrations (the mentor's default is larger).
BUDGET = 8


@functools.cache
def _recorded(seed: int, style: str, catch: str) -> Demonstration:
    return demonstrate(seed, style, budget=BUDGET, margin_check=False, catch=catch)


def demonstration(seed: int, style: str = "back_and_forth", catch: str = "plan") -> Demonstration:
    """``demonstrate(seed, style, budget=BUDGET, margin_check=False, catch=catch)``, recorded
    once."""
    return copy.deepcopy(_recorded(seed, style, catch))
