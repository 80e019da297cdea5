"""Single-state query cost of a GP policy: compskill's compiled path against scikit-learn.

Both models hold identical data and hyperparameters (the kernel of Eq. (5) is scikit-learn's
``ConstantKernel(sigma**2) * RBF(l / sqrt 2)``; ``optimizer=None``; no output normalisation on
either side), so their predictions must agree to rounding. For each training-set size ``n`` the
script times one query state at a time, cycling over held-out states:

* ``ours_mean_us``: :class:`compskill.gp.CompiledGPPolicy` ``__call__`` (mean, Eq. (8));
* ``ours_std_us``: ``CompiledGPPolicy.mean_std`` (mean and standard deviation);
* ``sklearn_mean_us`` / ``sklearn_std_us``: ``GaussianProcessRegressor.predict(x[None])`` without
  and with ``return_std=True``;
* ``ours_predict_us``: the plain reference :meth:`compskill.gp.GPPolicy.predict` on one state.

Each time is the median over batches (see ``benchmarks/_common.py``); ``max_abs_diff`` is the
largest difference of the means (and ``max_abs_diff_std`` of the standard deviations) between
the compiled path and scikit-learn over the query states.

BLAS threads: by default the timings run with BLAS limited to one thread
(``--blas-threads 1``, both libraries alike), the setting for a control loop: the standard
deviation's ``m x m`` triangular product is threaded by OpenBLAS, and on a loaded 2-core
machine waiting for the second thread cost 3-50x (measured 68 us instead of about 25 us at
n = 500). ``--blas-threads 0`` keeps the libraries' default.

Run: ``python benchmarks/bench_policy.py [--quick] [--blas-threads N] [--json OUT]``.
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np
from sklearn.gaussian_process import GaussianProcessRegressor
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import make_parser, median_us, print_table, write_json
from compskill.gp import GPPolicy, sklearn_equivalent_kernel

D, K = 12, 6
SIGMA, NOISE = 1.0, 0.05
LENGTH_SCALE = float(np.sqrt(D))  # about the typical distance between standard-normal states


def _data(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    X = rng.normal(size=(n, D))
    W = rng.normal(size=(D, K)) / np.sqrt(D)
    U = np.sin(X @ W) + 0.1 * (X[:, :K] ** 2)
    return X, U


def bench(n: int, *, n_queries: int, number: int, repeats: int, seed: int = 0) -> dict:
    """Measure one training-set size; return its record."""
    rng = np.random.default_rng(seed)
    X, U = _data(n, rng)
    Xq = rng.normal(size=(n_queries, D))
    pol = GPPolicy(
        sigma=SIGMA,
        length_scale=LENGTH_SCALE,
        noise=NOISE,
        optimize=False,
        conditioning="none",
        normalize_X=False,
        normalize_y=False,
    ).fit(X, U)
    fast = pol.compile()
    sk = GaussianProcessRegressor(
        sklearn_equivalent_kernel(SIGMA, LENGTH_SCALE), alpha=NOISE**2, optimizer=None
    ).fit(X, U)

    sk_mean, sk_std = sk.predict(Xq, return_std=True)
    ours = np.array([fast(x) for x in Xq])
    ours_std = np.array([fast.mean_std(x)[1].copy() for x in Xq])
    diff = float(np.max(np.abs(ours - sk_mean)))
    diff_std = float(np.max(np.abs(ours_std - sk_std)))

    out = np.empty(K)
    states = itertools.cycle(list(Xq))
    rows = itertools.cycle([x[None, :] for x in Xq])
    rec = {
        "n": n,
        "d": D,
        "k": K,
        "ours_mean_us": median_us(lambda: fast(next(states), out), number=number, repeats=repeats),
        "ours_std_us": median_us(
            lambda: fast.mean_std(next(states), out), number=number, repeats=repeats
        ),
        "sklearn_mean_us": median_us(
            lambda: sk.predict(next(rows)), number=max(number // 10, 5), repeats=repeats
        ),
        "sklearn_std_us": median_us(
            lambda: sk.predict(next(rows), return_std=True),
            number=max(number // 10, 5),
            repeats=repeats,
        ),
        "ours_predict_us": median_us(
            lambda: pol.predict(next(rows)), number=max(number // 10, 5), repeats=repeats
        ),
        "max_abs_diff": diff,
        "max_abs_diff_std": diff_std,
    }
    rec["mean_speedup"] = rec["sklearn_mean_us"] / rec["ours_mean_us"]
    rec["std_speedup"] = rec["sklearn_std_us"] / rec["ours_std_us"]
    return rec


def main(argv: list[str] | None = None) -> list[dict]:
    parser = make_parser(__doc__.splitlines()[0])
    parser.add_argument(
        "--blas-threads",
        type=int,
        default=1,
        metavar="N",
        help="limit BLAS to N threads while timing (0: library default)",
    )
    args = parser.parse_args(argv)
    sizes = [100, 500] if args.quick else [100, 500, 2000]
    kw = (
        {"n_queries": 16, "number": 100, "repeats": 7}
        if args.quick
        else {"n_queries": 64, "number": 500, "repeats": 41}
    )
    limits = None if args.blas_threads == 0 else args.blas_threads
    with threadpool_limits(limits=limits, user_api="blas"):
        records = [bench(n, **kw) for n in sizes]
    for r in records:
        r["blas_threads"] = args.blas_threads
    print_table(
        records,
        [
            "n",
            "d",
            "k",
            "ours_mean_us",
            "sklearn_mean_us",
            "mean_speedup",
            "ours_std_us",
            "sklearn_std_us",
            "std_speedup",
            "ours_predict_us",
            "max_abs_diff",
            "max_abs_diff_std",
        ],
        title="GP policy single-state query (median microseconds per query; BLAS threads: "
        f"{args.blas_threads or 'default'})",
    )
    if args.json:
        write_json(
            args.json,
            records,
            benchmark="bench_policy",
            quick=args.quick,
            hyperparameters={"sigma": SIGMA, "length_scale": LENGTH_SCALE, "noise": NOISE},
        )
    return records


if __name__ == "__main__":
    main()
