"""The mentor's post-trigger motion: its parameters, its reference trajectory and its rollouts.

From the trigger (stick 2 rising past horizontal) the mentor follows a *plan* of
``4 + 3 * n_knots`` numbers (:data:`PLAN_NAMES`)::

    release_delay   s after the trigger at which the hand opens
    close_flip      rad of stick 1's flip (relative to the fist) at which the hand cups (READY)
    dx_k, dz_k, dp_k  fist pose offsets from the trigger pose at knot k (t_k = k * horizon / n)

The fist pose reference is a cubic spline through the trigger pose (matching the fist's
velocity there) and the knots, clipped to a workspace box, and tracked through the analytic
inverse kinematics like the swing-up. The plan is the "transition parameters" of the release,
chain-rolling and regrasp transitions that a contextual policy learns from the state at the
trigger.

:func:`rollout` runs a plan from a snapshot of the physics on the mentor's private copy of the
model, optionally with the release shifted, noise on the joint commands or the catch by
feedback (:mod:`compskill.tasks.nunchaku._tracking`), and returns a
:class:`RolloutResult`; :func:`score` turns it into a number in [0, 2] (at least 1 only for a
successful catch), which the search in :mod:`compskill.tasks.nunchaku._search` maximises.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from compskill.tasks.nunchaku._kinematics import WORKSPACE, hand_fk, hand_ik
from compskill.tasks.nunchaku._physics import NunchakuPhysics
from compskill.tasks.nunchaku._swing import DT, track_angles, track_feed_forward
from compskill.tasks.nunchaku._tracking import START_FLIP, CatchTracker, stick_state_of

__all__ = [
    "HORIZON",
    "N_KNOTS",
    "PLAN_NAMES",
    "Plan",
    "RolloutResult",
    "plan_bounds",
    "rollout",
    "score",
]

N_KNOTS = 4
HORIZON = 0.8
#: Hand command of the "ready" cupped hand: the fingers half closed (clear of the swing plane),
#: so that the stick is caught wherever it enters the palm; full grip once caught.
READY = 0.55
GRIP_DELAY = 250  # steps from the catch to the full grip (later catches of a replay still fit)
PLAN_NAMES: tuple[str, ...] = (
    "release_delay",
    "close_flip",
    *(f"{c}{k}" for k in range(1, N_KNOTS + 1) for c in ("dx", "dz", "dp")),
)


def plan_bounds() -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of the plan parameters, each of shape (len(PLAN_NAMES),)."""
    lo = [0.0, np.deg2rad(300.0)] + [-0.3, -0.3, -4.0] * N_KNOTS
    hi = [0.35, np.deg2rad(350.0)] + [0.3, 0.3, 4.0] * N_KNOTS
    return np.array(lo), np.array(hi)


class Plan:
    """A plan's reference trajectory from a trigger state.

    Parameters
    ----------
    theta : ndarray of shape (len(PLAN_NAMES),)
        Plan parameters (clipped to :func:`plan_bounds`).
    q0, dq0 : ndarray of shape (6,)
        Joint angles and speeds at the trigger.
    """

    def __init__(self, theta: np.ndarray, q0: np.ndarray, dq0: np.ndarray) -> None:
        lo, hi = plan_bounds()
        self.theta = np.clip(np.asarray(theta, dtype=float), lo, hi)
        self.release_delay = float(self.theta[0])
        self.close_flip = float(self.theta[1])
        pose0 = hand_fk(q0)
        vel0 = (hand_fk(q0 + dq0 * 1e-3) - pose0) / 1e-3
        knots = self.theta[2:].reshape(N_KNOTS, 3)
        t_k = np.linspace(0.0, HORIZON, N_KNOTS + 1)
        poses = np.vstack([pose0, pose0 + knots])
        spline = CubicSpline(t_k, poses, axis=0, bc_type=((1, vel0), (1, np.zeros(3))))
        n = round(HORIZON / DT) + 2
        ref = spline(np.arange(n) * DT)
        ref[:, 0] = np.clip(ref[:, 0], *WORKSPACE[0])
        ref[:, 1] = np.clip(ref[:, 1], *WORKSPACE[1])
        self.poses = ref
        self.q_ref, _ = hand_ik(ref)
        self.q_ref[:, 0] = q0[0]
        self.q_ref[:, 4] = q0[4]
        # track_angles' feed-forward (q_ref[k + 1] - q_ref[k]) / DT of every step, computed
        # once: the robot's policy asks for one step a tick
        self._feed_forward = (self.q_ref[1:] - self.q_ref[:-1]) / DT

    def command(self, ph: NunchakuPhysics, k: int, caps: np.ndarray) -> np.ndarray:
        """Joint velocity commands at step ``k`` after the trigger."""
        return self.command_at(ph.data.qpos[ph._arm_qpos], k, caps)

    def command_at(self, q: np.ndarray, k: int, caps: np.ndarray) -> np.ndarray:
        """:meth:`command` from given joint angles ``q`` (e.g. the robot's sensed ones)."""
        if k >= len(self.q_ref) - 2:
            return track_angles(q, self.q_ref[-1], self.q_ref[-1], caps)
        return track_feed_forward(q, self.q_ref[k], self._feed_forward[k], caps)


@dataclass
class RolloutResult:
    """What happened in one rollout of a plan (ground truth)."""

    success: bool
    failure: str | None
    max_flip: float
    best_slack: float
    release_step: int
    close_step: int | None
    catch_step: int | None
    steps: int
    commands: np.ndarray | None = None


def rollout(
    ph: NunchakuPhysics,
    state: tuple,
    plan: Plan,
    caps: np.ndarray,
    *,
    release_shift: int = 0,
    close_step: int | None = None,
    grip_step: int | None = None,
    commands: np.ndarray | None = None,
    noise: float = 0.0,
    rng: np.random.Generator | None = None,
    hold: bool = False,
    max_steps: int = 1500,
    tracker: CatchTracker | None = None,
) -> RolloutResult:
    """Run ``plan`` from the snapshot ``state`` until the catch (or a failure).

    Parameters
    ----------
    ph : NunchakuPhysics
        The mentor's copy of the physics (its state is overwritten).
    state : tuple
        A snapshot from :meth:`NunchakuPhysics.get_state` taken at the trigger.
    plan : Plan
    caps : ndarray of shape (6,)
        Joint command limits of the plan's tracking controller.
    release_shift : int, default 0
        Steps (ms) by which the release is delayed (negative: earlier).
    close_step : int, optional
        Cup the hand at this step after the trigger instead of by the flip rule (as an
        open-loop replay of the nominal rollout does).
    grip_step : int, optional
        Full grip command from this step on (a replay's recorded grip).
    commands : ndarray of shape (n, 6), optional
        Play these joint commands open loop (the last one held) instead of tracking the plan:
        an imitator's replay of the nominal rollout.
    noise : float, default 0.0
        Standard deviation (rad/s) of white noise on the joint commands (then clipped to the
        body's speed limits, as the environment does).
    rng : numpy.random.Generator, optional
        Source of the noise.
    hold : bool, default False
        Go on through the hold after the catch (until success) instead of stopping at it.
    max_steps : int, default 1500
    tracker : CatchTracker, optional
        Catch by feedback: from a flip of :data:`~compskill.tasks.nunchaku._tracking.START_FLIP`
        on, the tracker's commands on the true stick state (the mentor's perception) replace
        the plan's, and the hand cups as tracking starts (``close_step``; the plan's flip rule
        and ``close_step`` are then not used). Not with ``commands``.

    Returns
    -------
    RolloutResult
        With the joint commands sent (``commands``) when the plan was tracked.
    """
    if tracker is not None and commands is not None:
        raise ValueError("tracker: a replay of recorded commands cannot also track the stick")
    ph.set_state(state)
    tracking: float | None = None  # the stick's relative angle to catch at, once tracking
    release_step = max(0, round(plan.release_delay / DT) + release_shift)
    closed_at: int | None = None
    caught: int | None = None
    best_slack = -1.0
    rule = ph.rule
    body_caps = ph.limits.velocity_caps
    sent: list[np.ndarray] | None = [] if commands is None else None
    hand = 1.0
    for k in range(max_steps):
        if k == release_step:
            hand = 0.0
        if tracker is not None:
            if tracking is None and ph.phase == "flight" and abs(ph.flip()) >= START_FLIP:
                tracking = ph.rel0 + math.copysign(2.0 * math.pi, ph.flip())
                closed_at, hand = k, READY
        elif closed_at is None and k > release_step:
            if close_step is not None:
                if k >= close_step:
                    closed_at = k
            elif ph.phase == "flight" and abs(ph.flip()) >= plan.close_flip:
                closed_at = k
            if closed_at is not None:
                hand = READY
        if (grip_step is not None and k >= grip_step) or (
            caught is not None and k - caught >= GRIP_DELAY
        ):
            hand = 1.0
        if tracking is not None:  # after a catch too: the held stick's pose is the fist's
            cmd = tracker.command(ph.data.qpos[ph._arm_qpos], stick_state_of(ph), tracking)
            sent.append(cmd)
        elif commands is None:
            cmd = plan.command(ph, k, caps)
            sent.append(cmd)
        else:
            cmd = commands[min(k, len(commands) - 1)]
        if noise > 0 and rng is not None:
            cmd = np.clip(cmd + noise * rng.standard_normal(6), -body_caps, body_caps)
        ph.step(cmd, hand)
        phase = ph.phase
        if phase == "flight" and abs(ph.flip()) >= 0.75 * rule.min_flip:
            best_slack = max(best_slack, ph.capture_slack()[0])
        if caught is None and phase in ("caught", "success"):
            caught = k
        if phase in ("success", "failed") or (phase == "caught" and not hold):
            break
    success = caught is not None and ph.phase != "failed"
    if success:
        best_slack = max(best_slack, 0.0)
    return RolloutResult(
        success=success,
        failure=ph.failure if ph.phase == "failed" else (None if success else "timed_out"),
        max_flip=ph.max_flip,
        best_slack=best_slack,
        release_step=release_step,
        close_step=closed_at,
        catch_step=caught,
        steps=k + 1,
        commands=None if sent is None else np.asarray(sent),
    )


def score(res: RolloutResult, min_flip: float) -> float:
    """A rollout's score in [0, 2]: >= 1 for a catch, else the progress towards one."""
    if res.success:
        return 1.0 + min(1.0, max(0.0, res.best_slack))
    flip = min(res.max_flip / min_flip, 1.0)
    reach = float(np.clip(1.0 + res.best_slack, 0.0, 1.0))
    return 0.999 * (0.6 * flip + 0.4 * reach)
