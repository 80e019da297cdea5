"""RRQR data conditioning (Eq. (9)-(10)) against random subsets and the full data.

Two data sets of ``n`` candidate (state, control) pairs with 12-D states:

* ``smooth12``: independent uniform states in [-2, 2]^12 and three smooth functions of them
  (sums of sines of random projections), plus 1 % noise;
* ``arm6_1khz_wide`` and ``arm6_1khz_narrow``: a 6-joint arm simulated in MuJoCo (model
  built from the XML string below, 1 ms step) under a nonlinear state-feedback controller,
  ``u = bias(q, qdot) + Kp tanh(q* - q) - Kd qdot`` (gravity and Coriolis compensation from
  MuJoCo's ``qfrc_bias``, saturating proportional action); the state is ``(q, qdot)``
  (12-D) and the controller's six torques are the targets. Several 1 s trajectories from random
  initial states are recorded at 1 kHz: consecutive states are nearly equal, as in real
  demonstrations. ``wide``: initial joint offsets up to 1.2 rad from the target; ``narrow``:
  up to 0.4 rad (demonstrations that vary little). Test states: every 10th state of other
  trajectories from the same distribution. These recordings stop after 1 s, before the arm
  has settled (``frac_held``, the share of states within 0.01 rad and 0.05 rad/s of the
  set-point, is small; the hold recordings below show how long settling takes);
* ``arm6_hold_wide`` and ``arm6_hold_narrow``: the same arm, controller and initial states,
  but each demonstration is recorded until the arm has stayed within 0.01 rad and 0.05 rad/s
  of the set-point for 1.5 s, the hold the project's pendulum mentor records before it counts
  a success (``compskill.tasks.pendulum.mentor.HOLD_SECONDS``), as real demonstrations of a
  feedback controller include the settling and holding phase. Demonstrations are recorded
  until ``n`` states are reached (the last one cut there); test states: every 10th state of
  other demonstrations recorded the same way.

For each, with ``m`` selected points:

* ``selection_s``: time of :func:`compskill.gp.select_subset` (strong RRQR, ``f = 2``) on the
  standardised candidates with the length scale and noise the policy fitted on a random
  subsample (the selection inside the policy, repeated and timed alone);
* ``cond_subset`` / ``cond_full``: 2-norm condition numbers of the noise-free kernel matrix
  (Eq. (6), the policy's fitted hyperparameters) of the RRQR subset and of all ``n`` candidates,
  from their eigenvalues (values at or above ``1 / eps = 4.5e15`` mean numerically singular and
  are capped there); ``cond_random`` is the median over the random subsets; the ``_noisy``
  variants include the fitted noise, ``K + sigma_n^2 I`` (what the fit factorises);
* ``rmse_rrqr`` / ``rmse_random`` / ``rmse_full``: test error of a :class:`compskill.gp.GPPolicy`
  conditioned on the RRQR subset, on a uniformly random subset of the same size (median over
  the seeds) and on all ``n`` points (the same estimator with ``conditioning="none"``). Each
  policy fits its own hyperparameters (marginal likelihood on a random subsample of 500 points,
  then refined on its subset). Errors are normalised: each output divided by its standard
  deviation on the test set, then the root mean square over test states and outputs.

When the data hold fewer numerically distinct points than ``m`` at the fitted length scale, the
RRQR selection stops early (``m_selected < m``, see :mod:`compskill.gp.conditioning`);
``rmse_random_same_m`` then compares against random subsets of ``m_selected`` points.

Variants of the selection (each a :class:`compskill.gp.GPPolicy`, ``random_state=0``):

* ``rmse_rank``: strong RRQR on the noise-free kernel (``noisy_selection=False``, the paper's
  RRQR and the learner's setting), which stops at the numerical rank, ``m_rank <= m`` points;
  ``rmse_random_rank``: random subsets of ``m_rank`` points (median over the seeds);
* ``rmse_fill_random`` / ``rmse_fill_greedy``: the same ``m_rank`` points completed to ``m``
  (``subset_fill="random"`` / ``"greedy"``).

``rmse_span_ls`` bounds what ``m`` points can do: the least-squares fit, on all ``n``
training pairs, of a combination of the ``m`` RRQR points' kernel columns (the RRQR policy's
length scale). A subset GP's mean is such a combination, fitted on ``m`` pairs only; if this
fit is far from ``rmse_full``, no GP on those ``m`` points can reach the full data.
``rmse_span_oracle`` (where there are at least ``4 m`` test states) fits the combination on the
test pairs themselves: a strict lower bound on the test error of any predictor in that span;
``rmse_span_oracle_best`` is the lowest such bound over the RRQR points and one random subset
of ``m`` points, each with 0.5, 1 and 2 times the length scale.

Run: ``python benchmarks/bench_conditioning.py [--quick] [--json OUT]``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import mujoco
import numpy as np
import scipy.linalg

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import make_parser, print_table, write_json
from compskill.gp import GPPolicy, se_kernel, select_subset

CAP = 1.0 / np.finfo(float).eps

ARM_XML = """
<mujoco model="arm6">
  <option timestep="0.001" gravity="0 0 -9.81" integrator="implicitfast"/>
  <default>
    <joint type="hinge" damping="0.1" armature="0.01" limited="false"/>
    <geom type="capsule" size="0.035" density="1200" contype="0" conaffinity="0"/>
    <motor ctrllimited="false"/>
  </default>
  <worldbody>
    <body name="base" pos="0 0 0.1">
      <joint name="j1" axis="0 0 1"/>
      <geom fromto="0 0 0 0 0 0.15"/>
      <body name="upper" pos="0 0 0.15">
        <joint name="j2" axis="0 1 0"/>
        <geom fromto="0 0 0 0.4 0 0"/>
        <body name="fore" pos="0.4 0 0">
          <joint name="j3" axis="0 1 0"/>
          <geom fromto="0 0 0 0.35 0 0" size="0.03"/>
          <body name="wrist1" pos="0.35 0 0">
            <joint name="j4" axis="1 0 0"/>
            <geom fromto="0 0 0 0.1 0 0" size="0.025"/>
            <body name="wrist2" pos="0.1 0 0">
              <joint name="j5" axis="0 1 0"/>
              <geom fromto="0 0 0 0.08 0 0" size="0.025"/>
              <body name="hand" pos="0.08 0 0">
                <joint name="j6" axis="1 0 0"/>
                <geom type="box" size="0.04 0.05 0.02" pos="0.04 0 0"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="j1"/><motor joint="j2"/><motor joint="j3"/>
    <motor joint="j4"/><motor joint="j5"/><motor joint="j6"/>
  </actuator>
</mujoco>
"""
Q_TARGET = np.array([0.3, -0.6, 1.0, 0.2, -0.4, 0.5])
KP = np.array([30.0, 40.0, 25.0, 6.0, 5.0, 3.0])
KD = np.array([6.0, 8.0, 5.0, 0.8, 0.6, 0.3])


def simulate_arm(
    n_traj: int, duration: float, rng: np.random.Generator, spread: float = 1.2, vel: float = 0.5
) -> tuple:
    """Record ``n_traj`` trajectories at 1 kHz; return states (N, 12) and controls (N, 6).

    Each starts at ``Q_TARGET`` plus a uniform offset in ``[-spread, spread]`` rad per joint,
    with normal joint velocities of standard deviation ``vel`` rad/s.
    """
    model = mujoco.MjModel.from_xml_string(ARM_XML)
    data = mujoco.MjData(model)
    steps = round(duration / model.opt.timestep)
    X = np.empty((n_traj * steps, 12))
    U = np.empty((n_traj * steps, 6))
    row = 0
    for _ in range(n_traj):
        mujoco.mj_resetData(model, data)
        data.qpos[:] = Q_TARGET + rng.uniform(-spread, spread, 6)
        data.qvel[:] = rng.normal(0.0, vel, 6)
        for _ in range(steps):
            mujoco.mj_forward(model, data)
            q, qd = data.qpos.copy(), data.qvel.copy()
            u = data.qfrc_bias + KP * np.tanh(Q_TARGET - q) - KD * qd
            X[row, :6], X[row, 6:], U[row] = q, qd, u
            data.ctrl[:] = u
            mujoco.mj_step(model, data)
            row += 1
        if data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
            raise RuntimeError("simulation diverged (bad qacc)")
    return X, U


HOLD_TOL_Q, HOLD_TOL_V = 0.01, 0.05  # rad, rad/s: "at the set-point"
HOLD_S = 1.5  # the pendulum mentor's HOLD_SECONDS


def _held(X: np.ndarray) -> np.ndarray:
    """Which states (rows of ``X``, ``(q, qdot)``) are at the set-point."""
    near_q = np.abs(X[:, :6] - Q_TARGET).max(axis=1) < HOLD_TOL_Q
    return near_q & (np.abs(X[:, 6:]).max(axis=1) < HOLD_TOL_V)


def record_until_held(
    n: int, rng: np.random.Generator, spread: float, vel: float, cap_s: float = 8.0
) -> tuple:
    """Record demonstrations until each has been held at the set-point for ``HOLD_S``.

    Initial states as in :func:`simulate_arm`; demonstrations are recorded until ``n`` states
    (the last one cut there). Returns states (n, 12), controls (n, 6) and the lengths.
    """
    model = mujoco.MjModel.from_xml_string(ARM_XML)
    data = mujoco.MjData(model)
    hold_steps = round(HOLD_S / model.opt.timestep)
    cap = round(cap_s / model.opt.timestep)
    X = np.empty((n, 12))
    U = np.empty((n, 6))
    row, lengths = 0, []
    while row < n:
        mujoco.mj_resetData(model, data)
        data.qpos[:] = Q_TARGET + rng.uniform(-spread, spread, 6)
        data.qvel[:] = rng.normal(0.0, vel, 6)
        start, held = row, 0
        for _ in range(cap):
            mujoco.mj_forward(model, data)
            q, qd = data.qpos.copy(), data.qvel.copy()
            u = data.qfrc_bias + KP * np.tanh(Q_TARGET - q) - KD * qd
            X[row, :6], X[row, 6:], U[row] = q, qd, u
            row += 1
            held = held + 1 if _held(X[row - 1 : row])[0] else 0
            if held >= hold_steps or row == n:
                break
            data.ctrl[:] = u
            mujoco.mj_step(model, data)
        lengths.append(row - start)
        if data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
            raise RuntimeError("simulation diverged (bad qacc)")
    return X, U, lengths


def smooth12(n: int, rng: np.random.Generator) -> tuple:
    """Independent states in [-2, 2]^12 and three smooth outputs."""
    W = rng.normal(size=(12, 3, 3)) / np.sqrt(12)

    def f(X: np.ndarray) -> np.ndarray:
        return np.stack([np.sin(X @ W[:, j, :]).sum(axis=1) for j in range(3)], axis=1)

    return f, rng.uniform(-2, 2, size=(n, 12))


def _conds(X_std: np.ndarray, pol: GPPolicy) -> tuple[float, float]:
    K = se_kernel(X_std, sigma=pol.sigma_, length_scale=pol.length_scale_)
    lam = scipy.linalg.eigvalsh(K, overwrite_a=True, check_finite=False)
    lmax, lmin = float(lam[-1]), float(lam[0])
    noise2 = pol.noise_**2
    cond = CAP if lmin <= lmax / CAP else lmax / lmin
    return min(cond, CAP), (lmax + noise2) / (max(lmin, 0.0) + noise2)


def _nrmse(pred: np.ndarray, truth: np.ndarray) -> float:
    return float(np.sqrt(np.mean(((pred - truth) / truth.std(axis=0)) ** 2)))


def _span_fits(pol: GPPolicy, X, U, Xt, Ut, m: int) -> dict:
    """Least-squares fits in the span of ``m`` kernel columns (see the module docstring)."""
    Z, Zt = ((A - pol.X_mean_) / pol.X_scale_ for A in (X, Xt))
    ls = pol.length_scale_
    Phi, Phit = (
        se_kernel(Z, pol.X_train_, length_scale=ls),
        se_kernel(Zt, pol.X_train_, length_scale=ls),
    )
    G = Phi.T @ Phi
    G[np.diag_indices_from(G)] += 1e-10 * np.trace(G) / G.shape[0]
    c = scipy.linalg.solve(G, Phi.T @ U, assume_a="pos")
    out = {"rmse_span_ls": _nrmse(Phit @ c, Ut), "rmse_span_oracle": None}
    out["rmse_span_oracle_best"] = None
    if Xt.shape[0] >= 4 * m:
        random_P = Z[np.random.default_rng(0).choice(Z.shape[0], size=m, replace=False)]
        oracles = {}
        for label, P in (("rrqr", pol.X_train_), ("random", random_P)):
            for factor in (0.5, 1.0, 2.0):
                Phit = se_kernel(Zt, P, length_scale=factor * ls)
                c_t = np.linalg.lstsq(Phit, Ut, rcond=1e-12)[0]
                oracles[label, factor] = _nrmse(Phit @ c_t, Ut)
        out["rmse_span_oracle"] = oracles["rrqr", 1.0]
        out["rmse_span_oracle_best"] = min(oracles.values())
    return out


def run_dataset(name, X, U, Xt, Ut, m, seeds, full: bool, arm: bool) -> dict:
    """Fit and score the three policies on one data set; return its record."""
    n = X.shape[0]
    print(f"[{name}] n={n}, m={m}: fitting the RRQR policy", flush=True)
    rrqr = GPPolicy(n_subset=m, conditioning="rrqr", random_state=0).fit(X, U)
    Z = (X - rrqr.X_mean_) / rrqr.X_scale_
    t0 = time.perf_counter()
    sel = {"length_scale": rrqr.selection_length_scale_, "jitter": rrqr.selection_jitter_}
    res = select_subset(Z, m, method="rrqr", f=2.0, **sel)
    selection_s = time.perf_counter() - t0
    if not np.array_equal(res.indices, rrqr.subset_indices_):
        raise RuntimeError("the timed selection differs from the policy's")
    t0 = time.perf_counter()
    select_subset(Z, m, method="pivoted_cholesky", **sel)
    greedy_s = time.perf_counter() - t0
    rec = {
        "name": name,
        "n": n,
        "m": m,
        "selection_s": selection_s,
        "greedy_selection_s": greedy_s,
        "n_swaps": res.n_swaps,
        "subset_residual": res.residual,
        "length_scale": float(np.mean(rrqr.length_scale_)),
        "noise": rrqr.noise_,
    }
    rec["m_selected"] = res.m
    rec["exhausted"] = res.exhausted
    rec["cond_subset"], rec["cond_subset_noisy"] = _conds(rrqr.X_train_, rrqr)
    rec["rmse_rrqr"] = _nrmse(rrqr.predict(Xt), Ut)
    rec["frac_held"] = float(_held(X).mean()) if arm else None
    rec.update(_span_fits(rrqr, X, U, Xt, Ut, m))

    print(f"[{name}] noise-free RRQR (to the numerical rank) and its fills", flush=True)
    free = dict(n_subset=m, conditioning="rrqr", noisy_selection=False, random_state=0)
    rank = GPPolicy(**free).fit(X, U)
    rec["m_rank"] = int(rank.subset_indices_.shape[0])
    rec["rmse_rank"] = _nrmse(rank.predict(Xt), Ut)
    for fill in ("random", "greedy"):
        pol = GPPolicy(**free, subset_fill=fill).fit(X, U)
        rec[f"rmse_fill_{fill}"] = _nrmse(pol.predict(Xt), Ut)

    def random_subsets(size: int) -> tuple[list[float], list[float]]:
        rmse_r, cond_r = [], []
        for seed in seeds:
            pr = GPPolicy(n_subset=size, conditioning="random", random_state=seed).fit(X, U)
            rmse_r.append(_nrmse(pr.predict(Xt), Ut))
            cond_r.append(_conds(pr.X_train_, pr)[0])
        return rmse_r, cond_r

    print(f"[{name}] fitting {len(seeds)} random-subset policies", flush=True)
    rmse_r, cond_r = random_subsets(m)
    rec["rmse_random"] = float(np.median(rmse_r))
    rec["rmse_random_min"], rec["rmse_random_max"] = float(min(rmse_r)), float(max(rmse_r))
    rec["cond_random"] = float(np.median(cond_r))
    rec["rmse_random_same_m"] = rec["rmse_random"]
    if res.m < m:  # the data held fewer numerically distinct points: compare at that size too
        print(f"[{name}] RRQR stopped at {res.m} points; random subsets of that size", flush=True)
        rec["rmse_random_same_m"] = float(np.median(random_subsets(res.m)[0]))
    rec["rmse_random_rank"] = rec["rmse_random"]
    if rec["m_rank"] < m:
        print(f"[{name}] random subsets of {rec['m_rank']} points", flush=True)
        rec["rmse_random_rank"] = float(np.median(random_subsets(rec["m_rank"])[0]))

    print(f"[{name}] condition number of the full {n} x {n} kernel matrix", flush=True)
    rec["cond_full"], rec["cond_full_noisy"] = _conds(Z, rrqr)
    rec["rmse_full"] = None
    if full:
        print(f"[{name}] fitting the full-data policy", flush=True)
        t0 = time.perf_counter()
        pf = GPPolicy(conditioning="none", random_state=0).fit(X, U)
        rec["full_fit_s"] = time.perf_counter() - t0
        rec["rmse_full"] = _nrmse(pf.predict(Xt), Ut)
    rec["rrqr_over_random_same_m"] = rec["rmse_rrqr"] / rec["rmse_random_same_m"]
    rec["rank_over_random_rank"] = rec["rmse_rank"] / rec["rmse_random_rank"]
    for key in ("rrqr", "rank", "fill_random", "fill_greedy"):
        rec[f"{key}_over_random"] = rec[f"rmse_{key}"] / rec["rmse_random"]
        rec[f"{key}_over_full"] = (
            None if rec["rmse_full"] is None else rec[f"rmse_{key}"] / rec["rmse_full"]
        )
        rec[f"target_met_{key}"] = rec[f"{key}_over_random"] <= 0.8 and (
            rec[f"{key}_over_full"] is not None and rec[f"{key}_over_full"] <= 1.2
        )
    return rec


def main(argv: list[str] | None = None) -> list[dict]:
    args = make_parser(__doc__.splitlines()[0]).parse_args(argv)
    n_traj, n_test_traj = (4, 2) if args.quick else (10, 5)
    m = 200 if args.quick else 500
    seeds = list(range(3 if args.quick else 10))
    rng = np.random.default_rng(2024)

    records = []
    n = n_traj * 1000
    f, X = smooth12(n + 2000, rng)
    U = f(X)
    U_noisy = U + 0.01 * U.std(axis=0) * rng.normal(size=U.shape)
    records.append(run_dataset("smooth12", X[:n], U_noisy[:n], X[n:], U[n:], m, seeds, True, False))

    keep = slice(None, None, 10)  # test every 10th state of the held-out trajectories
    for label, spread, vel in (("wide", 1.2, 0.5), ("narrow", 0.4, 0.2)):
        X, U = simulate_arm(n_traj, 1.0, rng, spread, vel)
        Xt, Ut = simulate_arm(n_test_traj, 1.0, rng, spread, vel)
        name = f"arm6_1khz_{label}"
        records.append(run_dataset(name, X, U, Xt[keep], Ut[keep], m, seeds, True, True))
    for label, spread, vel in (("wide", 1.2, 0.5), ("narrow", 0.4, 0.2)):
        X, U, lengths = record_until_held(n, rng, spread, vel)
        Xt, Ut, _ = record_until_held(n_test_traj * 1000, rng, spread, vel)
        name = f"arm6_hold_{label}"
        print(f"[{name}] demonstration lengths {lengths} (ms)", flush=True)
        records.append(run_dataset(name, X, U, Xt[keep], Ut[keep], m, seeds, True, True))

    print_table(
        records,
        [
            "name",
            "n",
            "m",
            "selection_s",
            "cond_subset",
            "cond_random",
            "cond_full",
            "rmse_rrqr",
            "rmse_random",
            "rmse_full",
            "rrqr_over_random",
            "rrqr_over_full",
        ],
        title="RRQR data conditioning (normalised test RMSE; cond of the noise-free K)",
    )
    print_table(
        records,
        [
            "name",
            "m_selected",
            "n_swaps",
            "greedy_selection_s",
            "subset_residual",
            "length_scale",
            "noise",
            "cond_subset_noisy",
            "cond_full_noisy",
            "rmse_random_min",
            "rmse_random_max",
            "rmse_random_same_m",
            "rrqr_over_random_same_m",
            "full_fit_s",
        ],
        title="Details",
    )
    print_table(
        records,
        [
            "name",
            "frac_held",
            "m_rank",
            "rmse_rank",
            "rmse_random_rank",
            "rank_over_random_rank",
            "rank_over_random",
            "rank_over_full",
            "fill_random_over_random",
            "fill_random_over_full",
            "fill_greedy_over_random",
            "fill_greedy_over_full",
            "rmse_span_ls",
            "rmse_span_oracle",
            "rmse_span_oracle_best",
        ],
        title="Noise-free RRQR to the numerical rank, filled to m; the span of the m RRQR points",
    )
    print_table(
        records,
        ["name", *(f"target_met_{k}" for k in ("rrqr", "rank", "fill_random", "fill_greedy"))],
        title="Target (<= 0.8x random and <= 1.2x full) met?",
    )
    if args.json:
        out = [{k: r[k] for k in r} for r in records]
        write_json(
            args.json,
            out,
            benchmark="bench_conditioning",
            quick=args.quick,
            seeds=seeds,
            rrqr_f=2.0,
        )
    return records


if __name__ == "__main__":
    main()
