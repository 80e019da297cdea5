"""The pendulum's report hook (:attr:`~compskill.learning.tasks.TaskSpec.report`): videos of a
run folder's evaluation, a learned success and an LfD-only failure."""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["write_pendulum_media"]


def _videos(out: Path, rows: list[dict]) -> list[Path]:
    """A learned successful trial and an LfD-only failure, from the evaluation ``rows``."""
    from compskill.learning.skill import LearnedSkill
    from compskill.learning.tasks import get_task
    from compskill.video import write_video

    picks = []
    ok = [r for r in rows if r["skill"] == "learned" and r["success"]]
    bad = [r for r in rows if r["skill"] == "lfd_only" and not r["success"]] or [
        r for r in rows if not r["success"]
    ]
    if ok:
        picks.append(("skill", ok[0]["seed"], "learned_success.gif"))
    if bad:
        picks.append(
            (
                "lfd_skill" if bad[0]["skill"] == "lfd_only" else "skill",
                bad[0]["seed"],
                f"{bad[0]['skill']}_failure.gif",
            )
        )
    written = []
    for folder, seed, name in picks:
        skill = LearnedSkill.load(out / folder)
        env = get_task(skill.task).make_env(render_mode="rgb_array", width=320, height=240)
        try:
            res = skill.executor(env=env).run(seed, render_every=40)  # 25 fps
        finally:
            env.close()
        written.append(write_video(res.frames, out / "videos" / name, fps=25))
    return written


def write_pendulum_media(out: str | Path, *, video: bool = True) -> list[Path]:
    """Videos of the run folder ``out`` once it has been evaluated (``evaluation.jsonl``);
    returns the paths (none without ``video`` or an evaluation, or where offscreen rendering
    fails: a message says so).

    Raises
    ------
    ValueError
        If ``evaluation.jsonl`` is damaged: not UTF-8, a line not JSON (or nested past the JSON
        reader) or not a record with ``skill``, ``success`` and ``seed``; the message names the
        file and the line. Nothing is written then.
    """
    from compskill._io import read_jsonl

    out = Path(out)
    if not video or not (out / "evaluation.jsonl").is_file():
        return []
    # read before the rendering, whose failures are only reported: a damaged file is an error
    rows = read_jsonl(out / "evaluation.jsonl", keys=("skill", "success", "seed"))
    try:
        return _videos(out, rows)
    except Exception as exc:  # rendering needs an OpenGL platform; the run stands without
        print(
            f"      videos skipped: offscreen rendering failed ({exc}); set MUJOCO_GL="
            "egl or osmesa",
            file=sys.stderr,
        )
        return []
