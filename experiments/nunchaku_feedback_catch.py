"""Does a catch by feedback on the camera's estimate lift the learned nunchaku skill, and can a
reactive GP policy learned from the mentor's feedback catches do it (issue 16, items 3-4)?

A diagnostic of a learned skill (the main job's ``runs/demo/skill`` by default), on
``compskill/NunchakuFlip-v1`` (the camera and the predictive filter in the observation) over
``--eval`` fresh starts (the main job's evaluation seeds). The skill's own swing-up and throw
(t1, t2) run as learned; from a flip of 240 deg on (read from the camera's estimate,
``stick1_angle``), the catch is one of

``open_loop``
    the skill as it is: the learned release plan's fist motion and cupping to the end;
``tracker_truth``
    the mentor's tracking law (:class:`~compskill.tasks.nunchaku._tracking.CatchTracker`) on
    the true stick state (what the mentor perceives; the robot does not);
``tracker_camera`` / ``tracker_hold``
    the same law on the robot's camera: the filter's 1 kHz estimate, or the newest frame held
    (:func:`~compskill.tasks.nunchaku._tracking.stick_state_from_view`);
``gp_camera``
    a reactive GP policy (:class:`compskill.gp.GPPolicy`, the paper's Eq. (8) with RRQR
    subsets) from the camera's estimate of stick 1 and the arm's joints to the joint commands,
    learned from the ``t4`` (catch) steps of the mentor's ``back_and_forth`` feedback
    demonstrations (``record_demos(..., catch="feedback")``: the mentor tracks the true stick,
    the recording holds what the robot's camera and filter gave);
``gp_relabelled``
    the same GP form learned instead from the robot's own flights: ``--train`` starts (a seed
    stream apart from the evaluation's) caught by the tracker on the camera, each tick's
    estimate and arm state labelled with the tracker's command; then ``--dagger`` rounds in
    which the GP itself catches on the same starts and the tracker labels the states the GP
    visits, the rows added and the GP refitted (DAgger's data aggregation).

While catching, the hand is cupped (``READY``) and grips once the finger sensors read 5 N, in
every mode. The study swaps the catch inside the release transition, so it measures the
policies before the net's own t4 runs them.

``--sweep`` runs ``tracker_camera`` instead over cameras: frame rates 30, 60, 120 and 240 Hz
(``--rates``) with 0, 1 and 2 frames of delay through the filter (Taylor order 2), and at one
frame of delay the newest frame held (``estimator="hold"``) and the filter of order 3; with
the true state (``tracker_truth``) beside them. It writes a table, a plot (``--plot``) and the
stick's motion bandwidth in flight (the frequency below which 95 % of the power of stick 1's
end points' velocity lies, from the true-state trials), so that each rate is also a ratio to
it, as in Section III-C's "at least 15 times".

Usage::

    python experiments/nunchaku_feedback_catch.py --skill runs/demo/skill --eval 100 \\
        --demos 32 --demos-file runs/feedback_demos.h5 --json runs/feedback_catch.json
    python experiments/nunchaku_feedback_catch.py --skill runs/demo/skill --sweep --eval 30 \\
        --rates 5 10 15 20 30 60 120 240 --json runs/feedback_sweep.json \\
        --plot docs/nunchaku_feedback_sweep.png
    python experiments/nunchaku_feedback_catch.py --quick --skill DIR
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import demo_parser, load_or_record, print_table, write_json

MODES = (
    "open_loop",
    "tracker_truth",
    "tracker_camera",
    "tracker_hold",
    "gp_camera",
    "gp_relabelled",
)
_GP_MODES = ("gp_camera", "gp_relabelled")
_VIEW = tuple(f"stick1_{k}" for k in ("x", "z", "angle", "vx", "vz", "rate"))
_ARM = (*(f"q{j}" for j in (2, 3, 4, 6)), *(f"dq{j}" for j in (2, 3, 4, 6)))
GP_INPUTS = (*_VIEW, *_ARM)
_MOVING = [1, 2, 3, 5]  # J2, J3, J4, J6: the joints the GP commands
_GRIP_TOUCH = 5.0  # N on the finger sensors: the stick is in the hand

_CACHE: dict[tuple, object] = {}


class _SwappedCatch:
    """The skill's release policy, with the catch from a flip of 240 deg on replaced."""

    gp = None  # the GP modes' policy, set for each trial (``_trial``)

    def __init__(self, inner, mode, names, physics, tracker) -> None:
        self.inner, self.mode, self.ph = inner, mode, physics
        self.tracker = tracker
        self.extras_key = getattr(inner, "extras_key", None)
        ix = {n: i for i, n in enumerate(names)}
        self.view = [ix[n] for n in _VIEW]
        self.q = [ix[f"q{j}"] for j in range(1, 7)]
        self.gp_in = [ix[n] for n in GP_INPUTS]
        self.angle, self.touch = ix["stick1_angle"], ix["touch_fingers"]

    @property
    def params(self):
        return self.inner.params

    @property
    def exemplar(self):
        return getattr(self.inner, "exemplar", None)

    @property
    def exemplar_key(self):
        return getattr(self.inner, "exemplar_key", None)

    ends: list | None = None  # stick 1's end points in flight, when the study asks
    rows: list | None = None  # (GP input, the tracker's command) each catching tick, when asked

    def start(self, x, t):
        self.inner.start(x, t)
        self.a0, self.target = float(x[self.angle]), None

    def _log_ends(self) -> None:
        ph = self.ph
        if ph.phase != "flight":
            return
        cx, cz, a = ph.stick1_pose()
        h = 0.5 * ph.params.stick_length
        ux, uz = h * math.sin(a), h * math.cos(a)
        self.ends.append((cx - ux, cz - uz, cx + ux, cz + uz))

    def __call__(self, x, tau):
        if self.ends is not None:
            self._log_ends()
        from compskill.tasks.nunchaku._plan import READY
        from compskill.tasks.nunchaku._tracking import (
            START_FLIP,
            stick_state_from_view,
            stick_state_of,
        )

        u = np.array(self.inner(x, tau), dtype=float)
        if self.mode == "open_loop":
            return u
        truth = self.mode == "tracker_truth"
        if self.target is None:
            if truth:
                flip, rel0 = self.ph.flip(), self.ph.rel0
            else:
                flip, rel0 = float(x[self.angle]) - self.a0, self.a0
            if abs(flip) < START_FLIP or (truth and self.ph.phase != "flight"):
                return u
            self.target = rel0 + math.copysign(2.0 * math.pi, flip)
        label = None
        if self.rows is not None or self.mode in ("tracker_camera", "tracker_hold"):
            view = stick_state_from_view(x[self.view], self.ph._hand_state())
            label = self.tracker.command(x[self.q], view, self.target)
            if self.rows is not None:
                self.rows.append(np.concatenate([x[self.gp_in], label[_MOVING]]))
        if self.mode in _GP_MODES:
            u[:6] = 0.0
            u[_MOVING] = self.gp.predict(x[self.gp_in][None])[0]
        elif truth:
            u[:6] = self.tracker.command(x[self.q], stick_state_of(self.ph), self.target)
        else:
            u[:6] = label
        u[6] = 1.0 if x[self.touch] >= _GRIP_TOUCH else READY
        return u


def _executor(skill_dir: str, mode: str, camera: tuple = ()):
    key = (skill_dir, mode, camera)
    if key in _CACHE:
        return _CACHE[key]
    import gymnasium as gym

    from compskill.learning.skill import LearnedSkill
    from compskill.learning.tasks import get_task
    from compskill.petri import skill_from_dict
    from compskill.runtime.executor import SkillExecutor
    from compskill.runtime.safety import SafetyLayer
    from compskill.tasks.nunchaku._tracking import CatchTracker, zone_depth

    skill = LearnedSkill.load(skill_dir)
    spec = get_task(skill.task)
    cam = {"estimator": "hold" if mode == "tracker_hold" else "filter", **dict(camera)}
    env = gym.make("compskill/NunchakuFlip-v1", max_time=spec.max_seconds, camera=cam).unwrapped
    names = list(env.observation_names)
    d = skill.definition.to_dict()
    d["state"] = names  # the skill's state with the camera's entries after the paper's senses
    net = skill_from_dict(d).net
    ph = env.physics
    tracker = CatchTracker(ph.limits.velocity_caps * 0.95, zone_depth(ph))
    policies = {name: pm.runtime(names) for name, pm in skill.policies.items()}
    policies["release"] = _SwappedCatch(policies["release"], mode, names, ph, tracker)
    settings = skill.executor_kwargs()
    ex = SkillExecutor(
        net,
        policies,
        env,
        names,
        safety=SafetyLayer(spec.safety(env), names, float(env.dt)),
        max_seconds=spec.max_seconds,
        idle_control=spec.idle_control,
        continue_motion=spec.continue_motion,
        judge=spec.judge(),
        decision_period=settings.get("decision_period", 0.001),
    )
    _CACHE[key] = ex
    return ex


def _trial(shared, job):
    skill_dir, gps = shared
    mode, seed, camera, log = job
    ex = _executor(skill_dir, mode, camera)
    catch = ex.policies["release"]
    catch.gp = gps.get(mode)
    catch.ends = [] if mode == "tracker_truth" else None
    catch.rows = [] if log else None
    r = ex.run(seed=seed)
    return {
        "mode": mode,
        "camera": dict(camera),
        "seed": seed,
        "success": bool(r.success),
        "failure": r.truth.get("failure"),
        "max_flip_deg": r.truth.get("max_flip_deg"),
        "bandwidth_hz": None if not catch.ends else flight_bandwidth(np.array(catch.ends)),
        "rows": np.array(catch.rows) if catch.rows else None,
    }


def flight_bandwidth(ends: np.ndarray, dt: float = 1e-3, share: float = 0.95) -> float | None:
    """The frequency (Hz) below which ``share`` of the power of the end points' velocity lies.

    ``ends`` is ``(n, 4)``: stick 1's two end points ``(x, z)`` each millisecond of the flight
    (from the release to the catch, or to the end); their velocities by finite differences,
    Hann-windowed and zero-padded, their power spectra summed (a flight of 300-400 ms resolves
    about 3 Hz). None for a flight shorter than 50 ms.
    """
    if len(ends) < 50:
        return None
    v = np.diff(ends, axis=0) / dt
    v = (v - v.mean(axis=0)) * np.hanning(len(v))[:, None]
    n = max(4096, len(v))  # zero-padded: a finer grid of the same spectrum
    power = (np.abs(np.fft.rfft(v, n=n, axis=0)) ** 2).sum(axis=1)
    freq = np.fft.rfftfreq(n, dt)
    cum = np.cumsum(power) / power.sum()
    return float(freq[int(np.searchsorted(cum, share))])


def fit_catch_gp(demos, *, stride: int, n_subset: int, seed: int):
    """The reactive catch policy: a GP from :data:`GP_INPUTS` to the moving joints' commands,
    on every ``stride``-th ``t4`` step of the successful ``back_and_forth`` demonstrations."""

    names = list(demos.state_names)
    missing = [n for n in GP_INPUTS if n not in names]
    if missing:
        raise ValueError(
            f"demos: expected the -v1 camera entries (record_demos(catch='feedback')), "
            f"missing {missing}"
        )
    t4 = demos.transition_names.index("t4")
    cols = [names.index(n) for n in GP_INPUTS]
    X, U = [], []
    for d in demos:
        if d.success and d.style == "back_and_forth":
            rows = np.flatnonzero(d.transition == t4)[::stride]
            X.append(d.states[rows][:, cols])
            U.append(d.controls[rows][:, _MOVING])
    if not X:
        raise ValueError("demos: no successful back_and_forth demonstration to learn from")
    return _fit_gp(np.vstack(X), np.vstack(U), n_subset, seed)


def _fit_gp(X: np.ndarray, U: np.ndarray, n_subset: int, seed: int):
    """The catch GP's form (ARD, RRQR subset of at most ``n_subset``) on ``X -> U``; its rows."""
    from compskill.gp import GPPolicy

    gp = GPPolicy(ard=True, n_subset=min(n_subset, len(X)), random_state=seed).fit(X, U)
    return gp, len(X)


def fit_rows_gp(rows: list[np.ndarray], *, stride: int, n_subset: int, seed: int):
    """The reactive catch policy from the robot's own flights: a GP from :data:`GP_INPUTS` to
    the tracker's commands of the moving joints, on every ``stride``-th labelled tick."""
    kept = [r[::stride] for r in rows if r is not None and len(r)]
    if not kept:
        raise ValueError("rows: no labelled catching tick to learn from")
    data = np.vstack(kept)
    return _fit_gp(data[:, : len(GP_INPUTS)], data[:, len(GP_INPUTS) :], n_subset, seed)


def _relabelled_gp(args, workers) -> tuple[object, list[dict]]:
    """``gp_relabelled``'s policy: the tracker's flights, then ``--dagger`` rounds of the GP's
    own flights, each labelled by the tracker (module docstring); and a row per round."""
    from compskill.learning.run import evaluation_seeds
    from compskill.parallel import map_jobs

    seeds = evaluation_seeds(args.train_seed, args.train)
    rows: list[np.ndarray] = []
    gp, history = None, []
    for k in range(args.dagger + 1):
        mode = "tracker_camera" if gp is None else "gp_relabelled"
        jobs = [(mode, s, (), True) for s in seeds]
        out = map_jobs(_trial, jobs, workers=workers, shared=(args.skill, {mode: gp}))
        rows += [r["rows"] for r in out]
        gp, n = fit_rows_gp(rows, stride=args.stride, n_subset=args.n_subset, seed=0)
        ok = sum(r["success"] for r in out)
        history.append({"round": k, "flown_by": mode, "caught": f"{ok}/{len(out)}", "rows": n})
    return gp, history


#: ``--sweep``'s default frame rates (Hz), issue 16's.
RATES = (30.0, 60.0, 120.0, 240.0)


def sweep_cases(rates=RATES) -> tuple[tuple[str, str, tuple], ...]:
    """``--sweep``'s cases: (label, mode, camera settings), the true state first."""
    return (
        ("true state", "tracker_truth", ()),
        *(
            (
                f"filter r=2, {rate:g} Hz, {d} frame(s) late",
                "tracker_camera",
                (("rate", rate), ("delay_frames", d)),
            )
            for rate in rates
            for d in (0, 1, 2)
        ),
        *(
            (
                f"filter r=3, {rate:g} Hz, 1 frame(s) late",
                "tracker_camera",
                (("rate", rate), ("order", 3)),
            )
            for rate in rates
        ),
        *(
            (f"held frames, {rate:g} Hz, 1 frame(s) late", "tracker_hold", (("rate", rate),))
            for rate in rates
        ),
    )


def _summary(label: str, rs: list[dict]) -> dict:
    ok = [r["success"] for r in rs]
    first = ok[: min(40, len(ok))]
    fails: dict[str, int] = {}
    for r in rs:
        if not r["success"]:
            fails[str(r["failure"])] = fails.get(str(r["failure"]), 0) + 1
    return {
        "mode": label,
        "camera": rs[0]["camera"] if rs else {},
        "success": f"{sum(ok)}/{len(ok)}",
        "rate": float(np.mean(ok)) if ok else 0.0,
        "first_40": f"{sum(first)}/{len(first)}",
        "failures": ", ".join(f"{k} {v}" for k, v in sorted(fails.items())),
    }


def _plot(rows: list[dict], bandwidth: float | None, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    truth = next(r["rate"] for r in rows if r["mode"] == "true state")
    for kind, marker in (("filter r=2", "o"), ("filter r=3", "s"), ("held frames", "^")):
        for d in (0, 1, 2):
            pts = [
                (r["camera"]["rate"], r["rate"])
                for r in rows
                if r["mode"].startswith(kind) and r["mode"].endswith(f"{d} frame(s) late")
            ]
            if pts:
                x, y = zip(*sorted(pts), strict=True)
                ax.plot(x, y, marker=marker, label=f"{kind}, {d} frame(s) late")
    ax.axhline(truth, color="k", ls="--", lw=1, label="true stick state")
    rates = sorted({r["camera"]["rate"] for r in rows if "rate" in r["camera"]})
    ax.set_xscale("log", base=2)
    ax.set_xticks(rates, [f"{r:g}" for r in rates])
    ax.set_xlabel("camera frame rate (Hz)")
    if bandwidth:  # the same axis as a ratio to the flight's bandwidth (Section III-C's 15x)
        top = ax.secondary_xaxis(
            "top", functions=(lambda f: f / bandwidth, lambda k: k * bandwidth)
        )
        top.set_xticks([r / bandwidth for r in rates], [f"{r / bandwidth:.1f}" for r in rates])
        top.set_xticks([], minor=True)
        top.set_xlabel(f"frame rate / flight bandwidth ({bandwidth:.1f} Hz)")
        ax.axvline(15 * bandwidth, color="0.6", ls=":", lw=1, label="15x the bandwidth")
    ax.set_ylabel("success rate (tracker in the loop)")
    ax.set_ylim(0, 1.02)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    parser = demo_parser(__doc__.splitlines()[0], demos=32, seed=2027)
    parser.add_argument("--skill", default="runs/demo/skill", help="a learned skill's folder")
    parser.add_argument("--eval", type=int, default=100, help="fresh starts per mode")
    parser.add_argument("--eval-seed", type=int, default=2028, help="the main job's seed + 1")
    parser.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    parser.add_argument("--stride", type=int, default=2, help="ms between the GP's rows")
    parser.add_argument("--n-subset", type=int, default=1000, help="the GP's RRQR subset")
    parser.add_argument("--sweep", action="store_true", help="the camera sweep (docstring)")
    parser.add_argument("--plot", help="with --sweep: write the figure here (PNG)")
    parser.add_argument(
        "--rates", type=float, nargs="+", default=list(RATES), help="--sweep's frame rates (Hz)"
    )
    parser.add_argument("--train", type=int, default=40, help="gp_relabelled: robot flights")
    parser.add_argument("--train-seed", type=int, default=4056, help="their seed stream")
    parser.add_argument("--dagger", type=int, default=1, help="gp_relabelled: GP-flown rounds")
    args = parser.parse_args(argv)
    if not Path(args.skill).is_dir():
        parser.error(f"--skill: no learned skill at {args.skill} (run make demo first)")
    if args.plot and not args.sweep:
        parser.error("--plot: only with --sweep")
    if args.quick:
        args.eval, args.stride, args.n_subset = min(args.eval, 4), max(args.stride, 5), 200
        args.train, args.dagger = min(args.train, 3), min(args.dagger, 1)
    if args.train < 1 or args.dagger < 0:
        parser.error("--train: expected >= 1 and --dagger >= 0")
    if args.train_seed == args.eval_seed:
        parser.error("--train-seed: must differ from --eval-seed (train on other starts)")

    from compskill.learning.run import evaluation_seeds
    from compskill.parallel import map_jobs

    gp, n_rows, took = None, 0, math.nan
    if "gp_camera" in args.modes and not args.sweep:
        demos, took = load_or_record(args, catch="feedback")
        gp, n_rows = fit_catch_gp(demos, stride=args.stride, n_subset=args.n_subset, seed=0)
    gps, history = {"gp_camera": gp}, []
    if "gp_relabelled" in args.modes and not args.sweep:
        gps["gp_relabelled"], history = _relabelled_gp(args, args.workers)
        print_table(history, ["round", "flown_by", "caught", "rows"])
    seeds = evaluation_seeds(args.eval_seed, args.eval)
    if args.sweep:
        if not all(1.0 <= r <= 1000.0 for r in args.rates):
            parser.error(f"--rates: expected frame rates in [1, 1000] Hz, got {args.rates}")
        sweep = sweep_cases(tuple(args.rates))
        cases = sweep if not args.quick else sweep[:1] + sweep[4:5] + sweep[-3:-2]
    else:
        cases = tuple((m, m, ()) for m in args.modes)
    jobs = [(mode, s, camera, False) for _, mode, camera in cases for s in seeds]
    t0 = time.perf_counter()
    out = map_jobs(_trial, jobs, workers=args.workers, shared=(args.skill, gps))
    for r in out:
        del r["rows"]
    wall = time.perf_counter() - t0
    rows = []
    for label, mode, camera in cases:
        rs = [r for r in out if r["mode"] == mode and r["camera"] == dict(camera)]
        rows.append(_summary(label, rs))
    bws = [r["bandwidth_hz"] for r in out if r["bandwidth_hz"] is not None]
    bandwidth = float(np.median(bws)) if bws else None
    for r in rows:
        rate = r["camera"].get("rate")
        r["rate_over_bandwidth"] = None if rate is None or not bandwidth else rate / bandwidth
    print_table(rows, ["mode", "success", "rate", "first_40", "failures", "rate_over_bandwidth"])
    if bandwidth:
        print(
            f"stick 1's flight bandwidth (95 % of the end points' velocity power): "
            f"median {bandwidth:.1f} Hz over {len(bws)} true-state flights"
        )
    print(f"{len(jobs)} trials in {wall:.0f} s; GP rows {n_rows}; recording {took:.0f} s")
    if args.plot:
        _plot(rows, bandwidth, args.plot)
    if args.json:
        write_json(
            args.json,
            rows,
            skill=args.skill,
            eval_seed=args.eval_seed,
            seeds=seeds,
            gp_rows=n_rows,
            relabelled=history,
            bandwidth_hz=bandwidth,
            trials=out,
            wall_s=wall,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
