"""Save and load fitted GP policies: one NPZ file with the arrays and a JSON ``meta`` entry.

Layout (format version 1): arrays ``X_mean``, ``X_scale``, ``y_mean``, ``y_scale``,
``subset_indices``, ``X_train``, ``y_train``, ``weights``, ``length_scale``, ``L``, ``alpha``,
and ``meta``, a 0-d string array holding JSON with ``format`` (``"compskill.gp.GPPolicy"``),
``format_version``, the constructor parameters, the fitted scalars and the subset report. The file
is written atomically (temporary file, then rename) and read without pickle.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
from sklearn.utils.validation import check_is_fitted

from compskill import __version__
from compskill._io import atomic_path
from compskill._npz import check_npz
from compskill.gp.conditioning import SubsetResult

__all__ = ["FORMAT", "FORMAT_VERSION", "load_policy", "save_policy"]

FORMAT = "compskill.gp.GPPolicy"
FORMAT_VERSION = 1
_ARRAYS = (
    "X_mean",
    "X_scale",
    "y_mean",
    "y_scale",
    "subset_indices",
    "X_train",
    "y_train",
    "weights",
    "L",
    "alpha",
)


def _jsonable(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.random.Generator):
        return None  # a generator's state is not a parameter worth keeping
    return value


def save_policy(policy: Any, path: str | os.PathLike[str]) -> None:
    """Write a fitted policy to ``path`` (one ``.npz`` file), atomically.

    Raises
    ------
    sklearn.exceptions.NotFittedError
        If ``policy`` has not been fitted.
    """
    check_is_fitted(policy, "alpha_")
    sub = policy.subset_
    meta = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "compskill_version": __version__,
        "params": {k: _jsonable(v) for k, v in policy.get_params().items()},
        "n_features_in": int(policy.n_features_in_),
        "n_outputs": int(policy.n_outputs_),
        "y_1d": bool(policy._y_1d),
        "sigma": float(policy.sigma_),
        "noise": float(policy.noise_),
        "log_marginal_likelihood": float(policy.log_marginal_likelihood_value_),
        "selection_length_scale": _jsonable(policy.selection_length_scale_),
        "selection_jitter": policy.selection_jitter_,
        "subset": None
        if sub is None
        else {
            "residual": sub.residual,
            "n_swaps": sub.n_swaps,
            "method": sub.method,
            "max_rho": None if np.isnan(sub.max_rho) else sub.max_rho,
            "converged": sub.converged,
            "exhausted": sub.exhausted,
            "n_filled": sub.n_filled,
        },
    }
    arrays = {
        "X_mean": policy.X_mean_,
        "X_scale": policy.X_scale_,
        "y_mean": policy.y_mean_,
        "y_scale": policy.y_scale_,
        "subset_indices": policy.subset_indices_,
        "X_train": policy.X_train_,
        "y_train": policy.y_train_,
        "weights": policy.weights_,
        "length_scale": np.atleast_1d(policy.length_scale_),
        "L": policy.L_,
        "alpha": policy.alpha_,
    }
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, meta=np.array(json.dumps(meta)), **arrays)


def load_policy(path: str | os.PathLike[str]) -> Any:
    """Read a policy written by :func:`save_policy`.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If the file is not a GP policy file or has another format version, or its arrays are
        not what their headers declare or hold more than :data:`compskill._npz.MAX_NPZ_BYTES`.
    """
    from compskill.gp.gpr import GPPolicy

    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"path: no such file {str(p)!r}")
    try:
        npz = np.load(p, allow_pickle=False)  # reads no array yet
    except Exception as exc:  # numpy raises several types for a non-NPZ file
        raise ValueError(f"path: {str(p)!r} is not an NPZ file ({exc})") from exc
    with npz:
        check_npz(p)  # every array's header, before numpy allocates what it declares
        if "meta" not in npz.files:
            raise ValueError(f"path: {str(p)!r} has no 'meta' entry; not a {FORMAT} file")
        try:
            meta = json.loads(str(npz["meta"]))
        except (ValueError, RecursionError) as exc:  # not JSON, or nested past the reader
            raise ValueError(f"path: {str(p)!r}: its 'meta' entry is not readable JSON") from exc
        if not isinstance(meta, dict):
            raise ValueError(f"path: {str(p)!r}: its 'meta' entry is not a JSON object")
        if meta.get("format") != FORMAT:
            raise ValueError(
                f"path: expected format {FORMAT!r}, got {meta.get('format')!r} in {str(p)!r}"
            )
        version = meta.get("format_version")
        if version != FORMAT_VERSION:
            raise ValueError(
                f"path: expected format_version {FORMAT_VERSION}, got {version!r} in "
                f"{str(p)!r} (written by compskill {meta.get('compskill_version')!r})"
            )
        missing = [a for a in (*_ARRAYS, "length_scale") if a not in npz.files]
        if missing:
            raise ValueError(f"path: {str(p)!r} lacks the arrays {missing}")
        arr = {a: npz[a] for a in (*_ARRAYS, "length_scale")}
    params = dict(meta["params"])
    if isinstance(params.get("length_scale"), list):
        params["length_scale"] = np.asarray(params["length_scale"])
    if isinstance(params.get("noise_bounds"), list):
        params["noise_bounds"] = tuple(params["noise_bounds"])
    pol = GPPolicy(**params)
    pol.n_features_in_ = meta["n_features_in"]
    pol.n_outputs_ = meta["n_outputs"]
    pol._y_1d = meta["y_1d"]
    pol.X_mean_, pol.X_scale_ = arr["X_mean"], arr["X_scale"]
    pol.y_mean_, pol.y_scale_ = arr["y_mean"], arr["y_scale"]
    pol.subset_indices_ = arr["subset_indices"].astype(np.intp)
    pol.X_train_, pol.y_train_, pol.weights_ = arr["X_train"], arr["y_train"], arr["weights"]
    pol.sigma_, pol.noise_ = meta["sigma"], meta["noise"]
    ls = arr["length_scale"]
    pol.length_scale_ = ls if params.get("ard") else float(ls[0])
    pol.L_, pol.alpha_ = arr["L"], arr["alpha"]
    pol.log_marginal_likelihood_value_ = meta["log_marginal_likelihood"]
    sel = meta.get("selection_length_scale")
    pol.selection_length_scale_ = np.asarray(sel) if isinstance(sel, list) else sel
    pol.selection_jitter_ = meta.get("selection_jitter")
    sub = meta["subset"]
    pol.subset_ = (
        None
        if sub is None
        else SubsetResult(
            indices=pol.subset_indices_,
            residual=sub["residual"],
            n_swaps=sub["n_swaps"],
            method=sub["method"],
            max_rho=float("nan") if sub["max_rho"] is None else sub["max_rho"],
            converged=sub["converged"],
            exhausted=sub["exhausted"],
            n_filled=sub.get("n_filled", 0),
        )
    )
    return pol
