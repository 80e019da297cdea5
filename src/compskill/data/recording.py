"""Helpers shared by the simulated mentors: per-demonstration seeds, parallel recording with a
progress bar, and the per-style summary that ``compskill record`` prints.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np
from tqdm.auto import tqdm

from compskill._validation import check_int
from compskill.data import Demonstration, DemoSet
from compskill.parallel import map_jobs

__all__ = [
    "StyleSummary",
    "check_env_kwargs",
    "demo_seeds",
    "format_summary",
    "run_jobs",
    "summarize",
]

J = TypeVar("J")


def demo_seeds(seed: int, n_demos: int) -> list[int]:
    """One integer seed per demonstration, from ``numpy.random.SeedSequence(seed).spawn(n)``.

    The seeds depend only on ``seed`` and the position of the demonstration, so a recording
    does not depend on the number of workers.

    Raises
    ------
    TypeError, ValueError
        If ``seed`` is not an integer >= 0 or ``n_demos`` not an integer >= 1.
    """
    seed = check_int(seed, "seed", low=0)
    n_demos = check_int(n_demos, "n_demos", low=1)
    children = np.random.SeedSequence(seed).spawn(n_demos)
    return [int(c.generate_state(1, dtype=np.uint32)[0]) for c in children]


def check_env_kwargs(env_kwargs: Mapping[str, Any] | None) -> dict[str, Any]:
    """Return ``env_kwargs`` as a fresh dict (``{}`` for ``None``).

    Raises
    ------
    TypeError
        If it is not a mapping with string keys.
    """
    if env_kwargs is None:
        return {}
    if not isinstance(env_kwargs, Mapping) or not all(isinstance(k, str) for k in env_kwargs):
        raise TypeError(f"env_kwargs: expected a dict with str keys or None, got {env_kwargs!r}")
    return dict(env_kwargs)


def run_jobs(
    fn: Callable[[J], Demonstration],
    jobs: Sequence[J],
    *,
    workers: int | None,
    progress: bool,
    desc: str,
) -> list[Demonstration]:
    """Run the recording jobs through :func:`compskill.parallel.map_jobs` with a tqdm bar."""
    successes = 0
    with tqdm(total=len(jobs), desc=desc, unit="demo", disable=not progress) as bar:

        def tick(_i: int, demo: Demonstration) -> None:
            nonlocal successes
            successes += bool(demo.success)
            bar.update(1)
            bar.set_postfix_str(f"successes={successes}/{bar.n}", refresh=False)

        return map_jobs(fn, jobs, workers=workers, progress=tick)


@dataclass(frozen=True)
class StyleSummary:
    """Counts and mean score of one style's demonstrations."""

    style: str
    count: int
    successes: int
    mean_score: float
    mean_steps: float

    @property
    def success_rate(self) -> float:
        """Fraction of successful demonstrations."""
        return self.successes / self.count if self.count else 0.0


def summarize(demos: DemoSet | Sequence[Demonstration]) -> list[StyleSummary]:
    """Per-style counts, successes and mean scores, styles in sorted order, then ``"all"``."""
    demos = list(demos)
    groups: dict[str, list[Demonstration]] = {}
    for demo in demos:
        groups.setdefault(demo.style, []).append(demo)
    groups = dict(sorted(groups.items()))
    groups["all"] = demos
    rows = []
    for style, ds in groups.items():
        rows.append(
            StyleSummary(
                style=style,
                count=len(ds),
                successes=sum(d.success for d in ds),
                mean_score=float(np.mean([d.score for d in ds])) if ds else 0.0,
                mean_steps=float(np.mean([d.n_steps for d in ds])) if ds else 0.0,
            )
        )
    return rows


def format_summary(rows: Sequence[StyleSummary]) -> str:
    """A plain-text table of :func:`summarize` rows."""
    header = f"{'style':<12} {'demos':>6} {'success':>8} {'rate':>6} {'score':>6} {'steps':>8}"
    lines = [header, "-" * len(header)]
    for r in rows:
        lines.append(
            f"{r.style:<12} {r.count:>6d} {r.successes:>8d} {r.success_rate:>6.0%} "
            f"{r.mean_score:>6.3f} {r.mean_steps:>8.0f}"
        )
    return "\n".join(lines)
