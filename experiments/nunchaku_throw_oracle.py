"""How good can the throw be from the robot's own swing-ups? The mentor's search, run from the
robot's state at t2's start, against the plan the learned skill kept.

The learned nunchaku skill (``compskill demo --vision``) swings stick 2 up with its t1 policy
and, when t2 fires, plays one release plan from the robot's state (the plan practice kept).
For each of ``--starts`` fresh starts this study runs the learned skill, replays its controls
up to t2's first tick on a second environment (the same physics, exactly), and from that
snapshot rolls out, with the mentor's tracking catch on the true stick state:

``kept``
    the plan the skill played in that trial (the kept one, from the robot's state);
``oracle``
    the plan the mentor's own search (``search_plan``: the plan library, then the
    cross-entropy method, the robustness score of ``_search``) finds from that snapshot for
    the robot's body (joint commands within 0.95 of the robot's limits).

It prints how often each catches and, with ``--fit``, how well a contextual GP (the skill's
release policy's form: the state at t2's start to the plan) learned from the oracle's plans on
the first ``--train-share`` of the starts does on the rest: whether the mentor's search, labelling
the robot's own trigger states, gives a release policy that generalises.

    python experiments/nunchaku_throw_oracle.py --run runs/demo-vision [--starts 40] \
        [--budget 64] [--near-kept SCALE] [--target 2.0] [--fit] [--json OUT] [--quick]

``--quick``: 6 starts, 8 candidates a search; its figures mean nothing.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from _common import FRESH_STARTS_STREAM
from compskill.learning.run import evaluation_seeds
from compskill.learning.skill import LearnedSkill
from compskill.tasks.nunchaku._library import PLAN_LIBRARY
from compskill.tasks.nunchaku._physics import NunchakuPhysics
from compskill.tasks.nunchaku._plan import Plan, rollout
from compskill.tasks.nunchaku._search import search_plan
from compskill.tasks.nunchaku._tracking import CatchTracker, zone_depth
from compskill.tasks.nunchaku.mentor import _SPREAD


def _trigger(skill: LearnedSkill, executor, seed: int):
    """The robot's trial of ``seed`` and its physics snapshot at t2's first tick (or None)."""
    trial = executor.run(seed)
    j2 = skill.net.transitions.index("t2")
    ticks = np.flatnonzero(trial.transition == j2)
    if not len(ticks):
        return trial, None
    n2 = int(ticks[0])
    env = executor.env.unwrapped
    obs, _ = env.reset(seed=int(seed), options=executor.reset_options or None)
    for u in trial.controls[:n2]:
        obs, *_ = env.step(u)
    if not np.array_equal(obs[executor._state_idx], trial.states[n2]):
        raise SystemExit(f"seed {seed}: the replay left the trial at t2's start (not the same env)")
    ph = env.physics
    theta = trial.extras["plan_params"][n2]
    return trial, {
        "tick": n2,
        "state": ph.get_state(),
        "q0": ph.arm_q(),
        "dq0": ph.arm_dq(),
        "x": trial.states[n2],
        "theta_kept": theta,
        "physics": ph,
    }


def _catch(snap: dict, theta: np.ndarray, caps: np.ndarray) -> tuple[bool, float]:
    ph = snap["physics"]
    sph = NunchakuPhysics(ph.params, ph.limits, ph.rule)
    tracker = CatchTracker(caps, zone_depth(sph))
    res = rollout(sph, snap["state"], Plan(theta, snap["q0"], snap["dq0"]), caps, tracker=tracker)
    return bool(res.success), float(np.rad2deg(res.max_flip))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", required=True, help="a finished nunchaku_vision run folder")
    parser.add_argument("--starts", type=int, default=40)
    parser.add_argument("--budget", type=int, default=64, help="search candidates per start")
    parser.add_argument("--fit", action="store_true", help="learn the oracle's plans (GP)")
    parser.add_argument("--train-share", type=float, default=0.6, help="starts the fit learns")
    parser.add_argument("--seed", type=int, default=0, help="the search's generator")
    parser.add_argument(
        "--near-kept",
        type=float,
        default=None,
        metavar="SCALE",
        help="search around the kept plan alone, the spread scaled by SCALE (the smallest "
        "correction that catches), instead of from the plan library",
    )
    parser.add_argument("--target", type=float, default=2.0, help="the search's stop score")
    parser.add_argument("--json", help="write the rows here")
    parser.add_argument("--quick", action="store_true", help="a smoke run (module docstring)")
    args = parser.parse_args()
    if args.quick:
        args.starts, args.budget = 6, 8
    if args.starts < 2 or args.budget < 1 or not 0.0 < args.train_share < 1.0:
        parser.error("--starts: expected >= 2; --budget: >= 1; --train-share: in (0, 1)")
    t0 = time.perf_counter()
    skill = LearnedSkill.load(Path(args.run) / "skill")
    executor = skill.executor()
    rng = np.random.default_rng(args.seed)
    rows, snaps = [], []
    for seed in evaluation_seeds(FRESH_STARTS_STREAM, args.starts):
        trial, snap = _trigger(skill, executor, seed)
        row = {"seed": int(seed), "robot": bool(trial.success), "triggered": snap is not None}
        if snap is not None:
            ph = snap["physics"]
            caps = ph.limits.velocity_caps * 0.95
            row["kept"], row["kept_flip_deg"] = _catch(snap, snap["theta_kept"], caps)
            sph = NunchakuPhysics(ph.params, ph.limits, ph.rule)
            near = args.near_kept is not None
            found = search_plan(
                sph,
                snap["state"],
                snap["q0"],
                snap["dq0"],
                caps,
                snap["theta_kept"][None] if near else np.array(PLAN_LIBRARY),
                _SPREAD * (args.near_kept if near else 1.0),
                rng,
                budget=args.budget,
                target=args.target,
                tracker=CatchTracker(caps, zone_depth(sph)),
            )
            row["oracle"] = bool(found.nominal.success)
            row["oracle_robust"] = float(found.robust)
            row["theta_oracle"] = found.theta.tolist()
            snap["theta_oracle"] = found.theta
            snaps.append((row, snap))
        rows.append(row)
        print(
            f"seed {seed}: robot {row['robot']}, "
            + (
                f"kept plan + tracker {row['kept']} ({row['kept_flip_deg']:.0f} deg), "
                f"oracle {row['oracle']} (robust {row['oracle_robust']:.2f})"
                if snap is not None
                else "t2 never fired"
            ),
            flush=True,
        )
    trig = [r for r in rows if r["triggered"]]
    out = {
        "run": args.run,
        "starts": len(rows),
        "robot": float(np.mean([r["robot"] for r in rows])),
        "triggered": len(trig),
        "kept_with_tracker": float(np.mean([r["kept"] for r in trig])) if trig else None,
        "oracle": float(np.mean([r["oracle"] for r in trig])) if trig else None,
    }
    if args.fit and len(snaps) >= 4:
        out.update(_fit(skill, snaps, args.train_share))
    out["wall_s"] = time.perf_counter() - t0
    print(json.dumps({k: v for k, v in out.items() if k != "rows"}, indent=1))
    if args.json:
        out["rows"] = rows
        Path(args.json).write_text(json.dumps(out))


def _fit(skill: LearnedSkill, snaps: list, train_share: float) -> dict:
    """A GP from the state at t2's start (the release policy's inputs) to the oracle plan's
    difference from the kept plan (its correction),
    learned on the first ``train_share`` of the starts whose oracle caught, tested on the rest;
    beside it the nearest training start's oracle plan."""
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, WhiteKernel
    from sklearn.preprocessing import StandardScaler

    pm = skill.policies["release"]
    names = list(skill.net.state_names)
    idx = np.array([names.index(n) for n in pm.inputs])
    half = round(len(snaps) * train_share)
    train = [(r, s) for r, s in snaps[:half] if r["oracle"]]
    test = snaps[half:]
    X = np.array([s["x"][idx] for _, s in train])
    # the correction to the kept plan (the kept plan where it needed none)
    Y = np.array([s["theta_oracle"] - s["theta_kept"] for _, s in train])
    sx, sy = StandardScaler().fit(X), StandardScaler().fit(Y)
    kernel = RBF(np.ones(X.shape[1]), (1e-2, 1e3)) + WhiteKernel(0.1, (1e-4, 1.0))
    gp = GaussianProcessRegressor(kernel, normalize_y=False, random_state=0)
    gp.fit(sx.transform(X), sy.transform(Y))
    hits, near, kept, oracle = [], [], [], []
    Xs = sx.transform(X)
    for r, s in test:
        z = sx.transform(s["x"][idx][None])
        base = s["theta_kept"]
        theta = base + sy.inverse_transform(gp.predict(z))[0]
        caps = s["physics"].limits.velocity_caps * 0.95
        hits.append(_catch(s, theta, caps)[0])
        nearest = Y[int(np.argmin(((Xs - z) ** 2).sum(axis=1)))]
        near.append(_catch(s, base + nearest, caps)[0])
        kept.append(r["kept"])
        oracle.append(r["oracle"])
    print(
        f"GP on {len(train)} oracle plans ({gp.kernel_}): {sum(hits)}/{len(test)} on the "
        f"held-out starts; nearest start's plan {sum(near)}, kept plan {sum(kept)}, "
        f"oracle {sum(oracle)}"
    )
    return {
        "fit_train": len(train),
        "fit_test": len(test),
        "fit_gp": float(np.mean(hits)),
        "fit_nearest": float(np.mean(near)),
        "fit_kept": float(np.mean(kept)),
        "fit_oracle": float(np.mean(oracle)),
    }


if __name__ == "__main__":
    main()
