"""The reach task's report hook: one more file beside compskill's generic plots."""

from __future__ import annotations

import json
from pathlib import Path


def write_report(run: Path, *, video: bool = True) -> list[Path]:
    """``RUN/reach_report.json``: the number of practice trials and whether videos were asked."""
    trials = (run / "trials.jsonl").read_text().splitlines()
    path = run / "reach_report.json"
    path.write_text(json.dumps({"trials": len(trials), "video": video}))
    return [path]
