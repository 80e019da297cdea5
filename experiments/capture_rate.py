"""How fast must a camera sample a motion? A study of the paper's "at least 15x" (Section III-C).

A simulated camera samples band-limited motions at ``f_s`` (30 Hz, as a Kinect), with a delay of
one camera period (image processing) and Gaussian measurement noise; the motion's bandwidth is
``B = f_s / ratio`` for ``ratio`` from 2 to 40. Two estimates of the present motion, at 1 kHz,
are compared with the truth:

* **raw**: the zero-order hold of the delayed samples; velocity by the finite difference of the
  last two samples (held);
* **filter**: the causal dual-rate adaptive Kalman filter of :mod:`compskill.filtering`
  (:func:`~compskill.filtering.filter_samples`);
* **smoother** (offline only): the same followed by the RTS backward pass.

Errors are RMS errors relative to the RMS of the motion (position) and of its velocity,
measured after a warm-up of 20 % of each recording, and reported as medians over the seeds and
both motion families:

* ``sines``: a sum of 5 sinusoids, random frequencies in [0.2 B, B] (the highest at B), random
  amplitudes and phases;
* ``swing``: a pendulum-like swing whose amplitude grows tenfold (0.2 to 2 rad) while its
  frequency drops from B (as a pendulum's does with amplitude).

Usage::

    python experiments/capture_rate.py                  # the default study (about 30 s)
    python experiments/capture_rate.py --json out.json --plot docs/filtering_capture_rate.png
    python experiments/capture_rate.py --variants       # what moves the threshold (minutes)
    python experiments/capture_rate.py --quick          # a smoke run (seconds), no figure

The seed of every channel is derived from ``--seed`` with ``numpy.random.SeedSequence.spawn``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

from compskill._io import atomic_path, atomic_write_json
from compskill.filtering import DualRateKalmanFilter, TaylorModel, filter_samples
from compskill.parallel import map_jobs

CAMERA_HZ = 30.0
ALGO_HZ = 1000.0
WARMUP = 0.2
DEFAULT_RATIOS = (*range(2, 21), *range(22, 41, 2))
EXTRA_RATIOS = (50, 60, 70, 80)  # the variants also look beyond 40
QUICK_RATIOS = (5, 10, 15, 30)  # --quick
FAMILIES = ("sines", "swing")


@dataclasses.dataclass(frozen=True)
class Setting:
    """One configuration of the study."""

    noise: float = 0.005  # measurement noise std, as a fraction of the motion's RMS
    order: int = 3  # Taylor model order r
    delay_periods: float = 1.0  # delay in camera periods
    adaptive: bool = True
    q_factor: float | None = None  # fixed q = q_factor * q_unit (with adaptive=False)
    seeds: int = 8
    seed: int = 0
    smooth: bool = False

    def label(self) -> str:
        q = "adaptive q" if self.adaptive else f"fixed q = {self.q_factor:g} q_unit"
        return (
            f"noise {100 * self.noise:g}%, r = {self.order}, "
            f"delay {self.delay_periods:g} camera periods, {q}"
        )


def motions(family: str, B: float, t: np.ndarray, rng: np.random.Generator):
    """Position and velocity of one motion of ``family`` with bandwidth ``B`` at times ``t``."""
    if family == "sines":
        f = np.sort(rng.uniform(0.2 * B, B, size=5))
        f[-1] = B
        amp = rng.uniform(0.5, 1.5, size=5)
        phase = rng.uniform(0, 2 * np.pi, size=5)
        w = 2 * np.pi * f[:, None]
        arg = w * t[None, :] + phase[:, None]
        return (amp[:, None] * np.sin(arg)).sum(0), (amp[:, None] * w * np.cos(arg)).sum(0)
    # swing: A(t) = A0 exp(t / tau) from 0.2 to 2 rad; phase rate 2 pi B (1 - A^2 / 16)
    span = t[-1] - t[0]
    tau = span / math.log(10.0)
    A = 0.2 * np.exp((t - t[0]) / tau)
    phi0 = rng.uniform(0, 2 * np.pi)
    w0 = 2 * np.pi * B
    # integral of w0 (1 - A^2/16) dt, with A^2 = 0.04 exp(2 (t - t0) / tau)
    e2 = np.exp(2 * (t - t[0]) / tau)
    phi = phi0 + w0 * ((t - t[0]) - 0.04 / 16 * tau / 2 * (e2 - 1))
    dphi = w0 * (1 - A**2 / 16)
    return A * np.sin(phi), A / tau * np.sin(phi) + A * dphi * np.cos(phi)


def _rel_rms(err: np.ndarray, ref: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(err**2, axis=-1) / np.mean(ref**2, axis=-1))


def run_ratio(job: tuple[Setting, float]) -> dict:
    """All channels (seeds x families) at one ratio; per-channel relative errors."""
    setting, ratio = job
    B = CAMERA_HZ / ratio
    duration = max(10.0 / B, 200.0 / CAMERA_HZ)
    delay = setting.delay_periods / CAMERA_HZ
    taken = np.arange(0.0, duration, 1.0 / CAMERA_HZ)
    seqs = np.random.SeedSequence([setting.seed, round(1000 * ratio)]).spawn(
        setting.seeds * len(FAMILIES)
    )
    # The truth on the output grid: output row k is at taken[0] + delay + k / ALGO_HZ.
    n_out = math.ceil((taken[-1] - taken[0]) * ALGO_HZ - 1e-9) + 1
    t_out = taken[0] + delay + np.arange(n_out) / ALGO_HZ
    Y, S, V, std, fam = [], [], [], [], []
    for c, ss in enumerate(seqs):
        family = FAMILIES[c % len(FAMILIES)]
        rng = np.random.default_rng(ss)
        both = np.concatenate([taken, t_out])
        s, v = motions(family, B, both, np.random.default_rng(ss.spawn(1)[0]))
        sigma = setting.noise * np.sqrt(np.mean(s[: taken.size] ** 2))
        Y.append(s[: taken.size] + sigma * rng.normal(size=taken.size))
        S.append(s[taken.size :])
        V.append(v[taken.size :])
        std.append(max(sigma, 1e-6 * np.sqrt(np.mean(s**2))))
        fam.append(family)
    Y, S, V, std = np.array(Y).T, np.array(S), np.array(V), np.array(std)
    kw = dict(
        rate_in=CAMERA_HZ,
        delay=delay,
        rate_out=ALGO_HZ,
        order=setting.order,
        meas_std=std,
        adaptive=setting.adaptive,
    )
    if setting.q_factor is not None:
        kw["q"] = _q_unit(setting, std, delay) * setting.q_factor
    arrivals = taken + delay
    out = filter_samples(arrivals, Y, **kw)
    keep = t_out >= t_out[0] + WARMUP * duration
    # Raw: the last sample arrived by each output time, and the difference of the last two.
    last = np.searchsorted(arrivals, t_out + 1e-9, side="right") - 1
    held = Y[last].T
    held_v = (Y[last] - Y[np.maximum(last - 1, 0)]).T * CAMERA_HZ
    res = {
        "ratio": ratio,
        "family": fam,
        "raw_pos": _rel_rms((held - S)[:, keep], S[:, keep]),
        "raw_vel": _rel_rms((held_v - V)[:, keep], V[:, keep]),
        "filt_pos": _rel_rms((out.x[:, :, 0].T - S)[:, keep], S[:, keep]),
        "filt_vel": _rel_rms((out.x[:, :, 1].T - V)[:, keep], V[:, keep]),
    }
    if setting.smooth:
        sm = filter_samples(arrivals, Y, smooth=True, **kw)
        res["smooth_pos"] = _rel_rms((sm.x[:, :, 0].T - S)[:, keep], S[:, keep])
        res["smooth_vel"] = _rel_rms((sm.x[:, :, 1].T - V)[:, keep], V[:, keep])
    return res


def _q_unit(setting: Setting, std: np.ndarray, delay: float) -> np.ndarray:
    """The filter's natural scale of q for this setting (see DualRateKalmanFilter)."""
    N = round(ALGO_HZ / CAMERA_HZ)
    model = TaylorModel(setting.order, 1 / ALGO_HZ, math.floor(delay * ALGO_HZ + 1e-9), N)
    return DualRateKalmanFilter(model, std**2, n_channels=std.size).q_unit


def crossing(ratios: np.ndarray, err: np.ndarray, level: float) -> float | None:
    """The ratio at which ``err`` first drops below ``level`` (log-log interpolation), if any."""
    below = np.flatnonzero(err < level)
    if below.size == 0:
        return None
    i = int(below[0])
    if i == 0:
        return float(ratios[0])
    x0, x1 = math.log(ratios[i - 1]), math.log(ratios[i])
    y0, y1 = math.log(err[i - 1]), math.log(err[i])
    return float(math.exp(x0 + (math.log(level) - y0) * (x1 - x0) / (y1 - y0)))


def sweep(setting: Setting, ratios, workers: int | None) -> dict:
    """Run every ratio; medians over channels, pooled and per family; crossing ratios."""
    per = map_jobs(run_ratio, [(setting, float(r)) for r in ratios], workers=workers)
    keys = [k for k in per[0] if k not in ("ratio", "family")]
    fam = np.array(per[0]["family"])

    def table(mask):
        return [
            {"ratio": p["ratio"], **{k: float(np.median(p[k][mask])) for k in keys}} for p in per
        ]

    rows = table(np.ones(fam.size, bool))
    families = {f: table(fam == f) for f in FAMILIES}
    r = np.array([row["ratio"] for row in rows])

    def cross(rows_, level, key="filt_vel"):
        return crossing(r, np.array([row[key] for row in rows_]), level)

    result = {
        "setting": dataclasses.asdict(setting),
        "camera_hz": CAMERA_HZ,
        "algorithm_hz": ALGO_HZ,
        "rows": [
            {k: row[k] for k in ("ratio", "raw_pos", "raw_vel", "filt_pos", "filt_vel")}
            for row in rows
        ],
        "ratio_vel_10pct": cross(rows, 0.10),
        "ratio_vel_5pct": cross(rows, 0.05),
        "ratio_pos_10pct": cross(rows, 0.10, "filt_pos"),
        "ratio_pos_5pct": cross(rows, 0.05, "filt_pos"),
        "families": {
            f: {"ratio_vel_10pct": cross(v, 0.10), "ratio_vel_5pct": cross(v, 0.05), "rows": v}
            for f, v in families.items()
        },
    }
    if setting.smooth:
        result["smooth_rows"] = [
            {
                "ratio": row["ratio"],
                "smooth_pos": row["smooth_pos"],
                "smooth_vel": row["smooth_vel"],
            }
            for row in rows
        ]
        result["smooth_ratio_vel_10pct"] = cross(rows, 0.10, "smooth_vel")
        result["smooth_ratio_vel_5pct"] = cross(rows, 0.05, "smooth_vel")
    return result


def _fmt_ratio(x: float | None) -> str:
    return "not reached" if x is None else f"{x:.1f}"


def print_table(result: dict) -> None:
    smooth = {row["ratio"]: row for row in result.get("smooth_rows", [])}
    head = f"{'ratio':>6} {'raw_pos':>8} {'raw_vel':>8} {'filt_pos':>9} {'filt_vel':>9}"
    if smooth:
        head += f" {'smth_pos':>9} {'smth_vel':>9}"
    print(head)
    for row in result["rows"]:
        line = (
            f"{row['ratio']:6g} {row['raw_pos']:8.3f} {row['raw_vel']:8.3f} "
            f"{row['filt_pos']:9.4f} {row['filt_vel']:9.4f}"
        )
        if smooth:
            s = smooth[row["ratio"]]
            line += f" {s['smooth_pos']:9.4f} {s['smooth_vel']:9.4f}"
        print(line)
    print(
        f"filter velocity error below 10% from ratio {_fmt_ratio(result['ratio_vel_10pct'])}, "
        f"below 5% from {_fmt_ratio(result['ratio_vel_5pct'])}"
    )
    print(
        f"filter position error below 10% from ratio {_fmt_ratio(result['ratio_pos_10pct'])}, "
        f"below 5% from {_fmt_ratio(result['ratio_pos_5pct'])}"
    )
    for f, v in result["families"].items():
        print(
            f"  {f}: 10% at {_fmt_ratio(v['ratio_vel_10pct'])}, "
            f"5% at {_fmt_ratio(v['ratio_vel_5pct'])}"
        )
    if smooth:
        print(
            f"smoother velocity error below 10% from ratio "
            f"{_fmt_ratio(result['smooth_ratio_vel_10pct'])}, below 5% from "
            f"{_fmt_ratio(result['smooth_ratio_vel_5pct'])}"
        )


def plot(result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    r = [row["ratio"] for row in result["rows"]]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    for ax, q, title in zip(axes, ("pos", "vel"), ("position", "velocity"), strict=True):
        ax.loglog(r, [row[f"raw_{q}"] for row in result["rows"]], "o-", label="raw (held, delayed)")
        ax.loglog(r, [row[f"filt_{q}"] for row in result["rows"]], "s-", label="causal filter")
        if "smooth_rows" in result:
            ax.loglog(
                r, [row[f"smooth_{q}"] for row in result["smooth_rows"]], "^-", label="RTS smoother"
            )
        for level in (0.1, 0.05):
            ax.axhline(level, color="grey", lw=0.8, ls="--")
        ax.axvline(15, color="red", lw=0.8, ls=":", label="15x (paper)")
        ticks = [t for t in (2, 3, 5, 10, 15, 20, 30, 40, 60, 80) if r[0] <= t <= r[-1]]
        ax.set_xticks(ticks, [str(t) for t in ticks])
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("sampling rate / motion bandwidth")
        ax.set_ylabel(f"relative RMS error of {title}")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    s = result["setting"]
    fig.suptitle(
        f"{CAMERA_HZ:g} Hz camera, delay {s['delay_periods']:g} period, noise "
        f"{100 * s['noise']:g}% RMS, r = {s['order']}, medians of {2 * s['seeds']} motions",
        fontsize=10,
    )
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


def variants(base: Setting, ratios, workers: int | None) -> list[dict]:
    """What moves the threshold: noise, order, delay, adaptive vs fixed q (ratios up to 80)."""
    out = []
    ratios = (*ratios, *(r for r in EXTRA_RATIOS if r > max(ratios)))
    plain = dataclasses.replace(base, smooth=False)
    tries = [plain]
    tries += [
        dataclasses.replace(plain, noise=n) for n in (0.0, 0.002, 0.01, 0.02) if n != base.noise
    ]
    tries += [dataclasses.replace(plain, order=r) for r in (1, 2, 4) if r != base.order]
    tries += [dataclasses.replace(plain, delay_periods=d) for d in (0.0, 0.5, 2.0)]
    # Fixed q: the best of a log grid at ratio 15 (tuned once, then used at every ratio).
    grid = [10.0**k for k in range(-3, 7)]
    score = [
        float(
            np.median(
                run_ratio((dataclasses.replace(plain, adaptive=False, q_factor=g), 15.0))[
                    "filt_vel"
                ]
            )
        )
        for g in grid
    ]
    best = grid[int(np.argmin(score))]
    tries += [dataclasses.replace(plain, adaptive=False, q_factor=best)]
    tries += [dataclasses.replace(plain, adaptive=False, q_factor=1.0)]
    for s in tries:
        res = sweep(s, ratios, workers)
        at15 = next(row for row in res["rows"] if row["ratio"] == 15.0)
        out.append(
            {
                "setting": s.label(),
                "ratio_vel_10pct": res["ratio_vel_10pct"],
                "ratio_vel_5pct": res["ratio_vel_5pct"],
                "ratio_pos_10pct": res["ratio_pos_10pct"],
                "filt_vel_at_15": at15["filt_vel"],
                "filt_pos_at_15": at15["filt_pos"],
            }
        )
        print(
            f"{s.label():70s} 10%: {_fmt_ratio(res['ratio_vel_10pct']):>12} "
            f"5%: {_fmt_ratio(res['ratio_vel_5pct']):>12}  vel err at 15x {at15['filt_vel']:.3f}"
            f"  pos 10%: {_fmt_ratio(res['ratio_pos_10pct']):>12}",
            flush=True,
        )
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--noise", type=float, default=0.005, help="noise std / motion RMS (0.005)")
    p.add_argument("--order", type=int, default=3, help="Taylor model order r (3)")
    p.add_argument("--delay-periods", type=float, default=1.0, help="delay in camera periods (1)")
    p.add_argument(
        "--fixed-q",
        type=float,
        default=None,
        metavar="FACTOR",
        help="fixed q = FACTOR * q_unit instead of adaptive q",
    )
    p.add_argument("--seeds", type=int, default=8, help="seeds per motion family (8)")
    p.add_argument("--seed", type=int, default=0, help="experiment seed (0)")
    p.add_argument("--ratios", type=str, default=None, help="comma-separated ratios")
    p.add_argument("--no-smooth", action="store_true", help="skip the RTS smoother")
    p.add_argument(
        "--plot",
        type=Path,
        default=None,
        help="figure to write (default docs/filtering_capture_rate.png; none with --quick)",
    )
    p.add_argument("--no-plot", action="store_true")
    p.add_argument("--json", type=Path, default=None, metavar="OUT")
    p.add_argument("--variants", action="store_true", help="also sweep noise, r, delay, fixed q")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument(
        "--quick",
        action="store_true",
        help=f"a smoke run: ratios {QUICK_RATIOS}, 1 seed per family, no figure unless --plot",
    )
    args = p.parse_args(argv)
    if args.quick:
        args.seeds = 1
        args.ratios = args.ratios or ",".join(map(str, QUICK_RATIOS))
        args.no_plot = args.no_plot or args.plot is None
    if args.plot is None:
        args.plot = Path("docs/filtering_capture_rate.png")
    ratios = (
        DEFAULT_RATIOS if args.ratios is None else tuple(float(x) for x in args.ratios.split(","))
    )
    setting = Setting(
        noise=args.noise,
        order=args.order,
        delay_periods=args.delay_periods,
        adaptive=args.fixed_q is None,
        q_factor=args.fixed_q,
        seeds=args.seeds,
        seed=args.seed,
        smooth=not args.no_smooth,
    )
    start = time.perf_counter()
    print(f"study: {CAMERA_HZ:g} Hz camera, {ALGO_HZ:g} Hz filter; {setting.label()}")
    result = sweep(setting, ratios, args.workers)
    print_table(result)
    if "smooth_rows" in result:
        gain = _smoother_gain(result)
        result["smoother_gain"] = gain
        print(
            "smoother vs causal filter, median over ratios of the error ratio: "
            f"position {gain['pos']:.3f}, velocity {gain['vel']:.3f}"
        )
    if args.variants:
        print("\nvariants (one change each from the setting above):")
        result["variants"] = variants(setting, ratios, args.workers)
    result["seconds"] = round(time.perf_counter() - start, 1)
    if not args.no_plot:
        plot(result, args.plot)
        print(f"plot: {args.plot}")
    if args.json is not None:
        atomic_write_json(args.json, result)
        print(f"json: {args.json}")
    print(f"done in {result['seconds']} s")
    return 0


def _smoother_gain(result: dict) -> dict:
    """Median over ratios of smoother error / causal filter error."""
    pos = [
        s["smooth_pos"] / r["filt_pos"]
        for s, r in zip(result["smooth_rows"], result["rows"], strict=True)
    ]
    vel = [
        s["smooth_vel"] / r["filt_vel"]
        for s, r in zip(result["smooth_rows"], result["rows"], strict=True)
    ]
    return {"pos": float(np.median(pos)), "vel": float(np.median(vel))}


if __name__ == "__main__":
    sys.exit(main())
