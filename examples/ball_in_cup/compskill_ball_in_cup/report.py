"""The ball-in-a-cup report hook (``TaskSpec.report``): what ``compskill report`` draws for this
task beside compskill's generic plots.

Once a run folder has been evaluated (``evaluation.jsonl``): a plot of one learned trial (the
ball's height over the anchor, true and as the camera's filter estimated it, the cup's x and
the transitions that ran) and GIFs (real time) of the shortest learned success and of the
shortest LfD-only failure.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

__all__ = ["write_report"]


def _rows(path: Path) -> list[dict[str, Any]]:
    """The evaluation records; a ValueError naming the file and line if one is damaged."""
    rows = []
    with open(path, encoding="utf-8") as fh:
        for n, line in enumerate(fh, 1):
            if not line.strip():
                continue
            try:
                row = json.loads(line)
            except (json.JSONDecodeError, RecursionError) as exc:
                raise ValueError(f"{path}: line {n} is not JSON ({exc})") from None
            if not isinstance(row, dict) or not {"skill", "success", "seed"} <= set(row):
                raise ValueError(f"{path}: line {n}: expected a record with skill, success, seed")
            rows.append(row)
    return rows


def _picks(rows: list[dict[str, Any]]) -> list[tuple[str, int, str]]:
    """The shortest learned success and the shortest LfD-only failure (short GIFs)."""

    def shortest(skill: str, success: bool) -> int | None:
        found = [r for r in rows if r["skill"] == skill and bool(r["success"]) == success]
        if not found:
            return None
        return int(min(found, key=lambda r: float(r.get("duration_s") or 0.0))["seed"])

    picks = []
    ok, bad = shortest("learned", True), shortest("lfd_only", False)
    if ok is not None:
        picks.append(("skill", ok, "learned_success"))
    if bad is not None:
        picks.append(("lfd_skill", bad, "lfd_only_failure"))
    return picks


def _trial_plot(out: Path, folder: str, seed: int) -> Path:
    """The ball's height and the cup's x over one trial, true and estimated."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    import compskill_ball_in_cup.env as env_module
    from compskill.learning.skill import LearnedSkill

    skill = LearnedSkill.load(out / folder)
    env = env_module.BallInCupEnv()
    truth: list[tuple[float, float]] = []
    step = env.step

    def recording_step(action: Any) -> Any:
        res = step(action)
        truth.append(res[4]["ball_true"])
        return res

    env.step = recording_step  # type: ignore[method-assign]
    try:
        res = skill.executor(env=env).run(seed)
    finally:
        env.close()
    names = list(skill.definition.state_names)
    t = res.times
    z_est = res.states[:, names.index("ball_z")]
    n = min(len(truth), len(t))
    z_true = np.array([b[1] for b in truth[:n]])
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    ax1.plot(t[1 : n + 1] if n < len(t) else t[:n], z_true, label="true", lw=1.5)
    ax1.plot(t, z_est, label="camera + filter", lw=1, ls="--")
    ax1.axhline(env.cup.rim_offset, color="k", lw=0.5, ls=":", label="rim")
    ax1.set_ylabel("ball height over the anchor (m)")
    ax1.legend(loc="lower right", fontsize=8)
    ax2.plot(t, res.states[:, names.index("cup_x")], label="cup x")
    tn = skill.definition.net.transitions
    active = res.transition
    for j in sorted({int(a) for a in active if a >= 0}):
        on = active == j
        ax2.fill_between(t, -0.3, 0.3, where=on, alpha=0.15, step="post", label=tn[j])
    ax2.set_ylim(-0.3, 0.3)
    ax2.set_ylabel("cup x (m)")
    ax2.set_xlabel("time (s)")
    ax2.legend(loc="lower right", fontsize=8, ncol=4)
    fig.suptitle(f"learned skill, seed {seed}: {'success' if res.success else 'failure'}")
    fig.tight_layout()
    path = out / "plots" / "ball_in_cup_trial.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _gif(out: Path, folder: str, seed: int, name: str) -> Path:
    from compskill.learning.skill import LearnedSkill
    from compskill.learning.tasks import get_task
    from compskill.video import write_video

    skill = LearnedSkill.load(out / folder)
    env = get_task(skill.task).make_env(render_mode="rgb_array")
    try:
        res = skill.executor(env=env).run(seed, render_every=5)  # 20 fps at 100 Hz
    finally:
        env.close()
    return write_video(res.frames, out / "videos" / f"{name}.gif", fps=20)


def write_report(out: str | Path, *, video: bool = True) -> list[Path]:
    """The trial plot and (with ``video``) the GIFs of the evaluated run folder ``out``;
    nothing before its evaluation. Returns the paths written.

    Raises
    ------
    ValueError
        If ``evaluation.jsonl`` is damaged (the message names the file and the line).
    """
    out = Path(out)
    if not (out / "evaluation.jsonl").is_file():
        return []
    picks = _picks(_rows(out / "evaluation.jsonl"))
    paths = []
    learned = [p for p in picks if p[0] == "skill"]
    if learned:
        paths.append(_trial_plot(out, "skill", learned[0][1]))
    if not video:
        return paths
    try:
        paths += [_gif(out, folder, seed, name) for folder, seed, name in picks]
    except Exception as exc:  # rendering needs an OpenGL platform; the run stands without
        print(
            f"      GIFs skipped: offscreen rendering failed ({exc}); set MUJOCO_GL=egl or osmesa",
            file=sys.stderr,
        )
    return paths
