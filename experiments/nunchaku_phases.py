"""Phase by phase: can the robot imitate the nunchaku mentor's swing-up, trigger and flight?

Three diagnostics on one set of labelled demonstrations (recorded, or loaded with
``--demos-file``), each isolating one phase of the Fig. 5 skill from the others:

``swing``
    A reactive GP policy (Eq. (8), :class:`compskill.gp.GPPolicy` on RRQR-conditioned
    ``t1`` steps of the ``back_and_forth`` demonstrations, the style the robot can execute)
    drives the robot from fresh starts, hand closed. Measured on ground truth: the largest
    swing angle of stick 2 (``psi``, :func:`compskill.tasks.nunchaku._swing.swing_angle`;
    180 deg is straight up) and whether it reached the mentor's trigger (psi past 100 deg,
    rising, with the energy to reach 175 deg) within ``--swing-seconds``. Input sets: with the
    joint speeds (the velocity servos' speeds echo the last command, so a regression that
    reads them can learn to repeat it: "causal confusion") and without them. ``handover``
    rows start the policy mid-swing, after the demonstration's own first ``--handover-ms``.
``trigger``
    Eq. (4) learned on the task's ``condition_inputs`` for ``t2`` (J2-J4 angles and speeds,
    in-plane wrist load), from the successful demonstrations of all styles and of
    ``back_and_forth`` only: is the condition false at rest, and when does it first hold
    along each successful demonstration, against the mentor's trigger step.
``plan``
    Leave one out over the same trigger states: the held-out state's plan from a contextual GP
    (the ``release`` policy's sensed inputs at the trigger -> the 14 plan parameters), from the
    training mean, from the nearest neighbour, and the demonstration's own plan.
``open_loop``
    Open-loop swing-ups on the robot from other starts: each demonstration's swing-up
    commands (does stick 2 reach the trigger, and how far from the demonstration's trigger
    time), the mean swing-up of all demonstrations and of each *mode* (demonstrations whose
    triggers lie within 150 ms of each other, presumably the same number of pumping strokes),
    and each demonstration's whole commands (flip and catch included) from other starts.
``timing``
    Each demonstration's own plan from its own trigger state with the cupping of the hand or
    the release moved by a few milliseconds: which timing the catch is sensitive to.
``coverage``
    The robot's own trigger states (a mode's mean swing-up from other starts, released at the
    mode's mean trigger time; every mode of at least 3 demonstrations): on how many of them
    each demonstrated plan catches.
``practice``
    Trial and keep from the best plan of ``coverage``: a contextual GP on the successful
    trials' (state, plan) pairs, Gaussian exploration; then its mean alone on fresh starts.
``robust_search`` (with ``--robust-search ITERS``)
    Offline, on ground truth: hill climbing in plan space from the best demonstrated plan over
    ``--robust-train`` of the robot's own trigger states (the mode where a demonstrated plan
    covers most), then the plan on 30 unseen ones: how far one open-loop plan can carry.
``offset`` (with ``--offsets STARTS``)
    When to start a plan: each mode's mean swing-up from ``STARTS`` fresh starts, and every
    demonstrated plan started -40..40 ms (4 ms steps) from the mode's mean trigger step; the
    best (plan, offset) pair, the best plan at the mean trigger, and the starts that some pair
    catches on.
``transfer``
    The mentor's plans (:class:`compskill.tasks.nunchaku._plan.Plan`: release delay, close
    delay and fist-pose knots) moved between the robot states at the trigger of the
    ``back_and_forth`` demonstrations: plan j tracked from trigger state i on the robot body
    (each demonstration's swing-up replayed on the robot up to its trigger). The diagonal is
    each plan at its own state; the off-diagonal rate says how far one plan carries to another
    swing-up, which bounds what a contextual policy needs to learn from the state.

Usage::

    python experiments/nunchaku_phases.py --demos 16 --demos-file /tmp/demos16.h5 \\
        --json runs/nunchaku_phases.json
    python experiments/nunchaku_phases.py --quick
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import demo_parser, demo_plan, load_or_record, print_table, swing_modes, write_json
from compskill.data import DemoSet
from compskill.gp import GPPolicy
from compskill.learning.tasks import condition_input_names
from compskill.petri import PrototypeCondition
from compskill.petri.definition import load_skill
from compskill.tasks.nunchaku._physics import NunchakuPhysics
from compskill.tasks.nunchaku._plan import Plan, plan_bounds, rollout
from compskill.tasks.nunchaku._swing import natural_frequency2, swing_angle
from compskill.tasks.nunchaku.env import OBSERVATION_NAMES, NunchakuFlipEnv
from compskill.tasks.nunchaku.spec import NUNCHAKU

_IDX = {n: i for i, n in enumerate(OBSERVATION_NAMES)}
_ANGLES = ("q2", "q3", "q4")
_SPEEDS = ("dq2", "dq3", "dq4")
_WRIST = ("wrist_fx", "wrist_fz", "wrist_ty", "wrist_force")
SWING_INPUTS: dict[str, tuple[str, ...]] = {
    "angles+speeds+wrist": (*_ANGLES, *_SPEEDS, *_WRIST),
    "angles+wrist (no speeds)": (*_ANGLES, *_WRIST),
}
_TRIGGER_ANGLE = np.deg2rad(100.0)
_REACH_ANGLE = np.deg2rad(175.0)
_START_STEPS = 200  # the demonstrations' t0 (start of motion) lasts 0.2 s
PHASE_COLUMNS: dict[str, tuple[str, ...]] = {
    "swing": ("reached_trigger", "median_max_psi_deg", "max_psi_deg"),
    "trigger": ("true_at_rest", "never_true", "median_early_s", "max_early_s"),
    "transfer": ("own_state", "other_states", "best_plan_states"),
    "plan": ("success",),
    "open_loop": ("reached_trigger", "median_abs_offset_ms", "max_abs_offset_ms", "success"),
    "timing": ("success",),
    "coverage": ("best_plan", "median_plan", "plans_over_half"),
    "practice": ("success",),
    "robust_search": ("train", "test"),
    "offset": ("best", "best_plan", "best_offset_ms", "at_mean_trigger", "any_plan_any_offset"),
}


def _swing_policy(demos: list, inputs: tuple[str, ...], seed: int) -> GPPolicy:
    cols = [_IDX[c] for c in inputs]
    X, U = [], []
    for d in demos:
        stop = int(d.metadata["trigger_step"])
        X.append(d.states[_START_STEPS:stop:5, cols])
        U.append(d.controls[_START_STEPS:stop:5, :6])
    X, U = np.vstack(X), np.vstack(U)
    gp = GPPolicy(
        noise=0.05,
        n_subset=min(500, len(X)),
        conditioning="rrqr",
        noisy_selection=False,
        ard=True,
        max_fit_points=600,
        random_state=seed,
    )
    return gp.fit(X, U)


class _ReadyTest:
    """The mentor's trigger test on ground truth, step by step: stick 2 rising past
    ``_TRIGGER_ANGLE`` with the energy to reach ``_REACH_ANGLE``."""

    def __init__(self, ph: NunchakuPhysics) -> None:
        self.ph = ph
        self.w2 = natural_frequency2(ph)
        self.psi = swing_angle(ph)

    def step(self) -> bool:
        """Read the physics after a step: whether stick 2 is ready for the release now."""
        psi = swing_angle(self.ph)
        rate = ((psi - self.psi + np.pi) % (2 * np.pi) - np.pi) / self.ph.model.opt.timestep
        self.psi = psi
        energy = 0.5 * rate**2 >= self.w2 * (np.cos(psi) - np.cos(_REACH_ANGLE))
        return bool(rate > 0 and psi >= _TRIGGER_ANGLE and energy)


def _run_swing(gp: GPPolicy, inputs, seed: int, seconds: float, prefix=None) -> dict[str, Any]:
    """Drive the robot with ``gp`` (after ``prefix`` commands, if given) on ground truth."""
    cols = [_IDX[c] for c in inputs]
    f = gp.compile()
    env = NunchakuFlipEnv()
    obs, _ = env.reset(seed=seed)
    test = _ReadyTest(env.physics)
    max_psi, ready = test.psi, None
    start = _START_STEPS if prefix is None else len(prefix)
    for k in range(round(seconds / env.dt)):
        a = np.zeros(7)
        a[6] = 1.0
        if prefix is not None and k < len(prefix):
            a = prefix[k]
        elif k >= start:
            a[:6] = f(obs[cols])
        obs, _, terminated, truncated, _ = env.step(a)
        is_ready = test.step()
        max_psi = max(max_psi, test.psi)
        if ready is None and k >= start and is_ready:
            ready = k
        if terminated or truncated:
            break
    env.close()
    return {"max_psi_deg": float(np.rad2deg(max_psi)), "ready_step": ready}


def swing_study(bf: list, args) -> list[dict[str, Any]]:
    records = []
    seeds = [int(s) for s in np.random.SeedSequence([args.seed, 7]).generate_state(args.swing)]
    for label, inputs in SWING_INPUTS.items():
        gp = _swing_policy(bf, inputs, args.seed)
        runs = [_run_swing(gp, inputs, s, args.swing_seconds) for s in seeds]
        hand = [
            _run_swing(gp, inputs, d.seed, args.swing_seconds, d.controls[: args.handover_ms])
            for d in bf
            if int(d.metadata["trigger_step"]) > args.handover_ms
        ]
        for case, rows in (("fresh start", runs), (f"handover at {args.handover_ms} ms", hand)):
            psi = [r["max_psi_deg"] for r in rows]
            records.append(
                {
                    "phase": "swing",
                    "case": f"{label}, {case}",
                    "n": len(rows),
                    "reached_trigger": sum(r["ready_step"] is not None for r in rows),
                    "median_max_psi_deg": float(np.median(psi)) if psi else float("nan"),
                    "max_psi_deg": float(np.max(psi)) if psi else float("nan"),
                }
            )
    return records


def trigger_study(demos: DemoSet, n_std: float) -> list[dict[str, Any]]:
    skill = load_skill(NUNCHAKU.skill)
    names = condition_input_names(NUNCHAKU, "t2", skill.state_names)
    cols = [_IDX[c] for c in names]
    records = []
    ok = demos.successes
    for label, train in (
        ("all styles", ok),
        ("back_and_forth only", [d for d in ok if d.style == "back_and_forth"]),
    ):
        if len(train) < 3:
            continue
        states = np.array([d.states[int(d.metadata["trigger_step"]), cols] for d in train])
        cond = PrototypeCondition.from_states(states, [d.score for d in train], names, n_std=n_std)
        f = cond.compile(list(names))
        rest = [bool(f(d.states[0, cols], 0.0, 0.0)) for d in ok]
        early = []
        for d in ok:
            ts = int(d.metadata["trigger_step"])
            hold = [f(x, 0.0, 0.0) for x in d.states[_START_STEPS : ts + 1, cols]]
            first = next((i for i, v in enumerate(hold) if v), None)
            early.append(np.nan if first is None else (ts - _START_STEPS - first) / 1000.0)
        early = np.array(early)
        for style in ("fast", "back_and_forth"):
            sel = np.array([d.style == style for d in ok])
            held = early[sel][~np.isnan(early[sel])]
            records.append(
                {
                    "phase": "trigger",
                    "case": f"Eq. (4) from {label}, {style} demos",
                    "n": int(sel.sum()),
                    "true_at_rest": int(np.sum(np.array(rest)[sel])),
                    "never_true": int(sel.sum() - len(held)),
                    "median_early_s": float(np.median(held)) if len(held) else None,
                    "max_early_s": float(np.max(held)) if len(held) else None,
                }
            )
    return records


def transfer_study(bf: list, starts: list[tuple]) -> tuple[list[dict[str, Any]], list[list[int]]]:
    matrix = np.array([[_plan_success(st, demo_plan(dj)) for dj in bf] for st in starts], int)
    n = len(bf)
    off = (matrix.sum() - np.trace(matrix)) / max(1, n * n - n)
    best = int(matrix.sum(axis=0).max()) if n else 0
    rec = {
        "phase": "transfer",
        "case": "mentor plan j from robot trigger state i (back_and_forth)",
        "n": n,
        "own_state": float(np.trace(matrix) / max(1, n)),
        "other_states": float(off),
        "best_plan_states": best,
    }
    return [rec], matrix.tolist()


def _start_after(seed: int, cmds: np.ndarray) -> tuple:
    """The robot's state after playing ``cmds`` open loop (hand closed) from ``seed``'s start:
    physics snapshot, joint angles and speeds, the physics, the last observation."""
    env = NunchakuFlipEnv()
    obs, _ = env.reset(seed=seed)
    for a in cmds:
        a = a.copy()
        a[6] = 1.0
        obs, *_ = env.step(a)
    ph = env.physics
    return ph.get_state(), ph.arm_q(), ph.arm_dq(), ph, obs


def _trigger_starts(bf: list) -> list[tuple]:
    """Each demonstration's swing-up replayed on the robot up to its trigger."""
    return [_start_after(d.seed, d.controls[: int(d.metadata["trigger_step"])]) for d in bf]


def _plan_success(
    start: tuple, theta: np.ndarray, close_shift: int = 0, release_shift: int = 0
) -> bool:
    """Track plan ``theta`` (close delay in place of the close flip) from a trigger state, the
    cupping and the release moved by the given milliseconds."""
    state, q0, dq0, ph, _ = start
    copy = NunchakuPhysics(ph.params, ph.limits, ph.rule)
    close = max(1, round(float(theta[1]) / 1e-3) + close_shift)
    res = rollout(
        copy,
        state,
        Plan(theta, q0, dq0),
        ph.limits.velocity_caps * 0.95,  # the mentor's plan follower within the robot's limits
        close_step=close,
        release_shift=release_shift,
        hold=True,
        max_steps=2500,
    )
    return bool(res.success)


def plan_study(bf: list, starts: list[tuple], seed: int) -> list[dict[str, Any]]:
    """Leave-one-out: the held-out trigger state's plan predicted from the other demonstrations.

    Contextual GP (the ``release`` policy's inputs -> the 14 plan parameters, with the close
    delay in place of the ground-truth close flip), the training mean, the nearest neighbour
    (standardised inputs), and the demonstration's own plan (an upper bound).
    """
    from compskill.learning.tasks import policy_input_names

    names = policy_input_names(NUNCHAKU, "release")
    cols = [_IDX[c] for c in names]
    X = np.array([s[4][cols] for s in starts])
    Y = np.array([demo_plan(d) for d in bf])
    hits = {"contextual GP": 0, "training mean": 0, "nearest neighbour": 0, "own plan": 0}
    for i in range(len(bf)):
        rest = [j for j in range(len(bf)) if j != i]
        gp = GPPolicy(noise=0.1, conditioning="none", random_state=seed).fit(X[rest], Y[rest])
        sd = X[rest].std(axis=0) + 1e-9
        near = rest[int(np.argmin(np.sum(((X[rest] - X[i]) / sd) ** 2, axis=1)))]
        guesses = {
            "contextual GP": gp.predict(X[i : i + 1])[0],
            "training mean": Y[rest].mean(axis=0),
            "nearest neighbour": Y[near],
            "own plan": Y[i],
        }
        for key, theta in guesses.items():
            hits[key] += _plan_success(starts[i], theta)
    return [
        {"phase": "plan", "case": f"{key} (leave one out)", "n": len(bf), "success": v}
        for key, v in hits.items()
    ]


def _ready_step(cmds: np.ndarray, seed: int, steps: int) -> int | None:
    """Play ``cmds`` open loop (hand closed; the last row held) from ``seed``'s start: the first
    step at which stick 2 is ready for the release (ground truth, the mentor's trigger test)."""
    env = NunchakuFlipEnv()
    env.reset(seed=seed)
    test = _ReadyTest(env.physics)
    for k in range(steps):
        a = cmds[min(k, len(cmds) - 1)].copy()
        a[6] = 1.0
        env.step(a)
        if test.step():
            env.close()
            return k
    env.close()
    return None


def _mean_trigger(demos: list) -> int:
    return int(np.mean([int(d.metadata["trigger_step"]) for d in demos]))


def _swing_commands(demos: list) -> np.ndarray:
    """The mean of the demonstrations' swing-up commands, aligned at the start (each one's
    last command held to the longest one's trigger)."""
    n = max(int(d.metadata["trigger_step"]) for d in demos)
    rows = []
    for d in demos:
        ts = int(d.metadata["trigger_step"])
        rows.append(np.vstack([d.controls[:ts], np.repeat(d.controls[ts - 1 : ts], n - ts, 0)]))
    return np.mean(rows, axis=0)


def open_loop_study(bf: list, modes: list[list], seeds: list[int]) -> list[dict[str, Any]]:
    """Open-loop swing-ups and whole replays on the robot from other starts."""
    records = []
    offsets, reached = [], 0
    for d in bf:
        ts = int(d.metadata["trigger_step"])
        for s in seeds:
            k = _ready_step(d.controls[:ts], s, ts + 300)
            if k is not None:
                reached += 1
                offsets.append(k - ts)
    records.append(
        {
            "phase": "open_loop",
            "case": "each demo's swing-up commands from other starts",
            "n": len(bf) * len(seeds),
            "reached_trigger": reached,
            "median_abs_offset_ms": float(np.median(np.abs(offsets))) if offsets else None,
            "max_abs_offset_ms": float(np.max(np.abs(offsets))) if offsets else None,
        }
    )
    groups = [("all demos", bf)] + [
        (
            f"mode {i} ({len(m)} demos, trigger {_mean_trigger(m)} ms)",
            m,
        )
        for i, m in enumerate(modes)
        if len(m) >= 2
    ]
    for label, group in groups:
        cmds = _swing_commands(group)
        hits = [_ready_step(cmds, s, len(cmds) + 400) for s in seeds]
        records.append(
            {
                "phase": "open_loop",
                "case": f"mean swing-up of {label}",
                "n": len(seeds),
                "reached_trigger": sum(h is not None for h in hits),
            }
        )
    wins = 0
    for d in bf:
        for s in seeds:
            env = NunchakuFlipEnv()
            env.reset(seed=s)
            for k in range(max(len(d.controls), round(env.max_time / env.dt))):
                *_, terminated, truncated, info = env.step(d.controls[min(k, len(d.controls) - 1)])
                if terminated or truncated:
                    break
            wins += bool(info["success"])
            env.close()
    records.append(
        {
            "phase": "open_loop",
            "case": "each demo's whole commands from other starts (flip and catch)",
            "n": len(bf) * len(seeds),
            "success": wins,
        }
    )
    return records


def timing_study(bf: list, starts: list[tuple]) -> list[dict[str, Any]]:
    """Each demonstration's own plan from its own trigger state with the hand's timing moved."""
    records = []
    for what, shifts in (("close", (-200, -100, -50, 0, 20, 50)), ("release", (-10, -5, 5, 10))):
        for shift in shifts:
            moved = {"close_shift": shift} if what == "close" else {"release_shift": shift}
            wins = sum(
                _plan_success(st, demo_plan(d), **moved) for d, st in zip(bf, starts, strict=True)
            )
            records.append(
                {
                    "phase": "timing",
                    "case": f"{what} moved {shift:+d} ms",
                    "n": len(bf),
                    "success": wins,
                }
            )
    return records


def _mode_starts(mode: list, seeds: list[int]) -> list[tuple]:
    """Trigger states of the robot after a mode's mean swing-up, released at its mean trigger."""
    cmds = _swing_commands(mode)[: _mean_trigger(mode)]
    return [_start_after(s, cmds) for s in seeds]


def coverage_study(bf: list, mode: list, seeds: list[int]) -> tuple[list[dict[str, Any]], int]:
    """Each demonstrated plan on the robot's own trigger states (one mode's mean swing-up)."""
    starts = _mode_starts(mode, seeds)
    wins = []
    for d in bf:
        theta = demo_plan(d)
        wins.append(sum(_plan_success(st, theta) for st in starts))
    best = int(np.argmax(wins))
    record = {
        "phase": "coverage",
        "case": f"demo plans on the robot's states after the mode's swing ({len(mode)} demos)",
        "n": len(seeds),
        "best_plan": wins[best],
        "median_plan": float(np.median(wins)),
        "plans_over_half": int(sum(w > len(seeds) / 2 for w in wins)),
    }
    return [record], best


def practice_study(
    bf: list, mode: list, best: int, trials: int, explore: float, seed: int, n_eval: int
) -> list[dict[str, Any]]:
    """Trial and keep: plans from a contextual GP on the best plan and the successful trials.

    Each trial draws the robot's trigger state (the mode's mean swing-up from a new start),
    predicts the plan (GP mean), adds Gaussian exploration of ``explore`` times the spread of
    the demonstrated plans, and keeps (state, plan) when the trial succeeds (the learner's
    step 10, without a critic: ground truth grades). Then the GP mean alone on fresh states.
    """
    from compskill.learning.tasks import policy_input_names

    cols = [_IDX[c] for c in policy_input_names(NUNCHAKU, "release")]
    plans = np.array([demo_plan(d) for d in bf])
    spread = plans.std(axis=0)
    lo, hi = plan_bounds()
    lo[1], hi[1] = 0.0, 1.5  # the close delay (s) in place of the close flip
    rng = np.random.default_rng(seed)
    train_seeds = [int(s) for s in np.random.SeedSequence([seed, 11]).generate_state(trials)]
    eval_seeds = [int(s) for s in np.random.SeedSequence([seed, 12]).generate_state(n_eval)]
    X, Y = [None], [plans[best]]
    gp = None
    outcomes = []
    for s in train_seeds:
        start = _mode_starts(mode, [s])[0]
        x = start[4][cols]
        if X[0] is None:
            X[0] = x
        mean = plans[best] if gp is None else gp.predict(x[None])[0]
        theta = np.clip(mean + explore * spread * rng.standard_normal(len(spread)), lo, hi)
        ok = _plan_success(start, theta)
        outcomes.append(ok)
        if ok:
            X.append(x)
            Y.append(theta)
            gp = GPPolicy(noise=0.1, conditioning="none", random_state=seed).fit(
                np.array(X), np.array(Y)
            )
    final = [
        _plan_success(st, plans[best] if gp is None else gp.predict(st[4][cols][None])[0])
        for st in _mode_starts(mode, eval_seeds)
    ]
    records = []
    step = max(1, trials // 4)
    for a in range(0, trials, step):
        window = outcomes[a : a + step]
        records.append(
            {
                "phase": "practice",
                "case": f"trials {a + 1}-{a + len(window)} (exploration {explore:g})",
                "n": len(window),
                "success": int(sum(window)),
            }
        )
    records.append(
        {
            "phase": "practice",
            "case": f"GP mean after {trials} trials, fresh starts",
            "n": len(final),
            "success": int(sum(final)),
        }
    )
    return records


def robust_search_study(
    bf: list, mode: list, n_train: int, iters: int, seed: int
) -> list[dict[str, Any]]:
    """Is there one plan for most of the robot's own trigger states? Hill climbing (ground
    truth, offline) from the demonstrated plan that catches on most of ``n_train`` training
    states: Gaussian steps of 10 % of the plans' spread (close delay kept: closing early is
    harmless), accepted when they catch on at least as many; then 30 unseen states."""
    plans = np.array([demo_plan(d) for d in bf])
    spread = plans.std(axis=0)
    lo, hi = plan_bounds()
    lo[1], hi[1] = 0.0, 1.5
    ss = np.random.SeedSequence([seed, 13])
    train_seeds, test_seeds = (
        [int(x) for x in c.generate_state(k)]
        for c, k in zip(ss.spawn(2), (n_train, 30), strict=True)
    )
    train, test = _mode_starts(mode, train_seeds), _mode_starts(mode, test_seeds)

    def catches(theta: np.ndarray, starts: list[tuple]) -> int:
        return sum(_plan_success(st, theta) for st in starts)

    start_wins = [catches(p, train) for p in plans]
    best = plans[int(np.argmax(start_wins))].copy()
    best_wins = max(start_wins)
    start_test = catches(best, test)
    rng = np.random.default_rng(seed)
    for _ in range(iters):
        cand = np.clip(best + 0.1 * spread * rng.standard_normal(len(spread)), lo, hi)
        cand[1] = best[1]
        wins = catches(cand, train)
        if wins >= best_wins:
            best, best_wins = cand, wins
    return [
        {
            "phase": "robust_search",
            "case": f"best demonstrated plan ({n_train} training states)",
            "n": 30,
            "train": max(start_wins),
            "test": start_test,
        },
        {
            "phase": "robust_search",
            "case": f"after {iters} hill-climbing steps",
            "n": 30,
            "train": best_wins,
            "test": catches(best, test),
        },
    ]


def _offset_job(job: tuple) -> list[list[bool]]:
    """One start: a mode's mean swing-up played open loop, each plan started at each offset from
    the mode's mean trigger step; success per (plan, offset)."""
    seed, cmds, trigger, offsets, plans = job
    env = NunchakuFlipEnv()
    env.reset(seed=seed)
    ph = env.physics
    snaps = {}
    for k in range(trigger + max(offsets)):
        a = cmds[min(k, len(cmds) - 1)].copy()
        a[6] = 1.0
        obs, *_ = env.step(a)
        if k + 1 - trigger in offsets:
            snaps[k + 1 - trigger] = (ph.get_state(), ph.arm_q(), ph.arm_dq(), ph, obs.copy())
    return [[_plan_success(snaps[o], th) for o in offsets] for th in plans]


def offset_study(
    bf: list, modes: list[list], seeds: list[int], offsets: list[int], workers: int
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """When to start a plan: from the robot's own swing-ups (each mode's mean command, open
    loop, from ``seeds``' starts), every demonstrated plan started ``offsets`` ms after the
    mode's mean trigger step. The release instant is part of the plan, so starting it later
    moves the release and the whole fist motion with it."""
    from compskill.parallel import map_jobs

    plans = [demo_plan(d) for d in bf]
    records, counts = [], {}
    for i, mode in enumerate(modes):
        if len(mode) < 3:
            continue
        trigger = _mean_trigger(mode)
        cmds = _swing_commands(mode)
        jobs = [(s, cmds, trigger, offsets, plans) for s in seeds]
        hits = np.array(map_jobs(_offset_job, jobs, workers=workers), dtype=bool)  # (s, p, o)
        table = hits.sum(axis=0)
        p, o = np.unravel_index(int(np.argmax(table)), table.shape)
        zero = offsets.index(0) if 0 in offsets else None
        counts[f"mode {i}"] = table.tolist()
        records.append(
            {
                "phase": "offset",
                "case": f"mode {i} ({len(mode)} demos, mean trigger {trigger} ms)",
                "n": len(seeds),
                "best": int(table[p, o]),
                "best_plan": int(p),
                "best_offset_ms": int(offsets[o]),
                "at_mean_trigger": None if zero is None else int(table[:, zero].max()),
                "any_plan_any_offset": int(hits.any(axis=(1, 2)).sum()),
            }
        )
    return records, {"offsets_ms": offsets, "successes_by_mode_plan_offset": counts}


def main(argv: list[str] | None = None) -> int:
    parser = demo_parser(__doc__.splitlines()[0], demos=16, seed=2026)
    parser.add_argument("--swing", type=int, default=6, help="fresh starts per swing policy")
    parser.add_argument("--swing-seconds", type=float, default=4.0)
    parser.add_argument("--handover-ms", type=int, default=800)
    parser.add_argument("--n-std", type=float, default=2.0, help="Eq. (4) tolerance")
    parser.add_argument("--others", type=int, default=10, help="other starts per replay test")
    parser.add_argument("--trials", type=int, default=120, help="practice trials")
    parser.add_argument("--explore", type=float, default=0.05, help="practice exploration")
    parser.add_argument("--eval-starts", type=int, default=40, help="fresh starts after practice")
    parser.add_argument(
        "--robust-search",
        type=int,
        default=0,
        metavar="ITERS",
        help="hill-climbing steps of the robust-plan search on the best mode (0: skip)",
    )
    parser.add_argument("--robust-train", type=int, default=30, help="its training states")
    parser.add_argument(
        "--offsets",
        type=int,
        default=0,
        metavar="STARTS",
        help="starts of the plan-start offset study, -40..40 ms in 4 ms steps (0: skip)",
    )
    args = parser.parse_args(argv)
    if args.quick:
        args.swing, args.swing_seconds = 1, 1.5  # and fewer demonstrations (load_or_record)
        args.others, args.trials, args.eval_starts = 2, 6, 4
    t0 = time.perf_counter()
    demos, _ = load_or_record(args)
    bf = [d for d in demos.successes if d.style == "back_and_forth"]
    if len(bf) < 2:
        raise SystemExit(f"{len(bf)} successful back_and_forth demonstrations: record more")
    records = swing_study(bf, args)
    records += trigger_study(demos, args.n_std)
    starts = _trigger_starts(bf)
    transfer, matrix = transfer_study(bf, starts)
    records += transfer
    records += plan_study(bf, starts, args.seed)
    others = [int(x) for x in np.random.SeedSequence([args.seed, 9]).generate_state(args.others)]
    modes = swing_modes(bf)
    records += open_loop_study(bf, modes, others)
    records += timing_study(bf, starts)
    covered: dict[int, int] = {}  # mode -> states its best demonstrated plan catches on
    for i, mode in enumerate(modes):
        if len(mode) < 3 and not args.quick:
            continue
        coverage, best = coverage_study(bf, mode, others)
        covered[i] = coverage[0]["best_plan"]
        for r in coverage:
            r["case"] = f"mode {i}: {r['case']}"
        records += coverage
        practice = practice_study(
            bf, mode, best, args.trials, args.explore, args.seed, args.eval_starts
        )
        for r in practice:
            r["case"] = f"mode {i}: {r['case']}"
        records += practice
    if args.robust_search:
        i = max(covered, key=covered.get)
        records += robust_search_study(
            bf, modes[i], args.robust_train, args.robust_search, args.seed
        )
    offset_detail: dict[str, Any] = {}
    if args.offsets:
        ss = np.random.SeedSequence([args.seed, 99])
        seeds = [int(x) for x in ss.generate_state(args.offsets)]
        rows, offset_detail = offset_study(bf, modes, seeds, list(range(-40, 41, 4)), args.workers)
        records += rows
    for phase, cols in PHASE_COLUMNS.items():
        rows = [r for r in records if r["phase"] == phase]
        if not rows:  # e.g. robust_search without --robust-search
            continue
        print_table(rows, ["case", "n", *cols], title=f"nunchaku phases: {phase}")
    print("transfer matrix (row: trigger state, column: plan):")
    for row in matrix:
        print("  " + " ".join(str(v) for v in row))
    took = time.perf_counter() - t0
    print(f"done in {took:.0f} s")
    if args.json:
        write_json(
            args.json,
            records,
            transfer_matrix=matrix,
            offsets=offset_detail,
            seed=args.seed,
            demos=len(demos),
            seconds=took,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
