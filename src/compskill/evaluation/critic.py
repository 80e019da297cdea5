"""The learned evaluation criteria: success probability, score and per-transition scores.

Section II-C of the paper: "the scoring formulae are not explicitly specified by the human
mentor. Instead, the human mentor labels his/her demonstration with success/failure flags and
performance scores. The learning agent learns the scoring criteria from the labeled data and
use it to self-evaluate the robot's practices." The critic therefore learns, from labelled
records and from robot-sensed features only (:mod:`compskill.evaluation.features`):

* a success classifier: L2-regularised logistic regression on standardised trial features,
  with balanced class weights (mentors succeed more often than they fail);
* a score regressor: ridge regression on the same features, clipped to [0, 1];
* one ridge regressor per transition from that transition's segment features to its
  per-subprocedure score (the mentor's ``transition_scores`` where given, else the overall
  score), used to locate the weakest transition of a failed trial (step 8 of the algorithm).

Linear models are deliberate: mentors give tens of labels, not thousands, and a linear critic
saved as plain coefficients (NPZ + JSON, no pickle) reloads bit-identically. scikit-learn fits
them; prediction is a dot product.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from compskill._io import atomic_path, atomic_write_json, read_json
from compskill._npz import check_npz
from compskill._validation import as_float_array, check_real
from compskill.evaluation.features import segment_features, trial_features

__all__ = ["CRITIC_FORMAT_VERSION", "Critic", "Evaluation", "Record"]

CRITIC_FORMAT_VERSION = 1


class Record(Protocol):
    """What the critic reads of a demonstration or a trial: the sensed signals only."""

    times: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    transition: np.ndarray


@dataclass(frozen=True)
class Evaluation:
    """The critic's grade of one record.

    Attributes
    ----------
    success_prob : float
        Probability that the record is a success.
    success : bool
        ``success_prob >= threshold``.
    score : float
        Predicted overall score in [0, 1].
    transition_scores : dict of str to float
        Predicted score in [0, 1] of each transition that ran in the record.
    """

    success_prob: float
    success: bool
    score: float
    transition_scores: dict[str, float]

    def weakest_transition(self) -> str | None:
        """The transition with the lowest predicted score (ties: first in net order)."""
        if not self.transition_scores:
            return None
        return min(self.transition_scores, key=self.transition_scores.__getitem__)


@dataclass
class _Linear:
    mean: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    intercept: float

    def __call__(self, X: np.ndarray) -> np.ndarray:
        return ((X - self.mean) / self.scale) @ self.coef + self.intercept


def _standardise(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    mean = X.mean(axis=0)
    scale = X.std(axis=0)
    scale[scale < 1e-12] = 1.0
    return mean, scale


def _sigmoid(z: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * z))


class Critic:
    """Learned success classifier, score regressor and per-transition scores.

    Parameters
    ----------
    state_names, control_names, transition_names : sequence of str
        The names of the records' columns and of the net's transitions.
    C : float, default 1.0
        Inverse L2 regularisation of the success classifier.
    ridge_alpha : float, default 1.0
        L2 regularisation of the score regressors.
    threshold : float, default 0.5
        Success probability at or above which a record is graded a success.
    final_window : float, default 0.5
        Final window (seconds) of the trial features.
    """

    def __init__(
        self,
        state_names: Sequence[str],
        control_names: Sequence[str],
        transition_names: Sequence[str],
        *,
        C: float = 1.0,
        ridge_alpha: float = 1.0,
        threshold: float = 0.5,
        final_window: float = 0.5,
    ) -> None:
        self.state_names = list(state_names)
        self.control_names = list(control_names)
        self.transition_names = list(transition_names)
        self.C = check_real(C, "C", low=0.0, low_open=True)
        self.ridge_alpha = check_real(ridge_alpha, "ridge_alpha", low=0.0)
        self.threshold = check_real(threshold, "threshold", low=0.0, high=1.0)
        self.final_window = check_real(final_window, "final_window", low=0.0, low_open=True)
        self.success_model_: _Linear | None = None
        self.score_model_: _Linear | None = None
        self.transition_models_: dict[str, _Linear] = {}
        #: Transitions with a score of their own in at least one training record (the others'
        #: models learn the overall score from their segment's features).
        self.labelled_transitions_: tuple[str, ...] = ()

    # ------------------------------------------------------------------ features
    def _trial_X(self, records: Sequence[Record]) -> np.ndarray:
        return np.array(
            [
                trial_features(
                    r.times,
                    r.states,
                    r.controls,
                    r.transition,
                    len(self.transition_names),
                    final_window=self.final_window,
                )
                for r in records
            ]
        )

    def _check_records(self, records: Sequence[Record], name: str) -> None:
        d, k = len(self.state_names), len(self.control_names)
        for i, r in enumerate(records):
            if np.shape(r.states)[1:] != (d,) or np.shape(r.controls)[1:] != (k,):
                raise ValueError(
                    f"{name}[{i}]: expected states with {d} and controls with {k} columns, got "
                    f"{np.shape(r.states)} and {np.shape(r.controls)}"
                )

    # ------------------------------------------------------------------ fitting
    def fit(
        self,
        records: Sequence[Any],
        *,
        success: Sequence[bool] | None = None,
        score: Sequence[float] | None = None,
        transition_scores: Sequence[dict[str, float]] | None = None,
    ) -> Critic:
        """Learn the criteria from labelled records (step 4 of the algorithm).

        Parameters
        ----------
        records : sequence of Demonstration-like records
            Each has ``times``, ``states``, ``controls`` and ``transition``; labels are read
            from their ``success``, ``score`` and ``transition_scores`` attributes unless given.
        success, score, transition_scores : sequences, optional
            Labels overriding the records' own.

        Returns
        -------
        self

        Raises
        ------
        ValueError
            If there are fewer than 2 records, the labels do not include both a success and a
            failure, or any record has the wrong number of columns.
        """
        from sklearn.linear_model import LogisticRegression, Ridge

        records = list(records)
        if len(records) < 2:
            raise ValueError(
                f"records: the critic needs at least 2 labelled records, got {len(records)}"
            )
        self._check_records(records, "records")
        y = np.array([bool(r.success) for r in records] if success is None else success)
        s = as_float_array(
            [r.score for r in records] if score is None else score, "score", shape=(len(records),)
        )
        ts = (
            [dict(getattr(r, "transition_scores", {}) or {}) for r in records]
            if transition_scores is None
            else list(transition_scores)
        )
        if y.shape != (len(records),):
            raise ValueError(f"success: expected {len(records)} labels, got {y.shape[0]}")
        if y.all() or not y.any():
            which = "failed" if y.all() else "successful"
            raise ValueError(
                f"success: the critic needs both successful and failed records to learn the "
                f"success criterion; got no {which} one among {len(records)}"
            )
        X = self._trial_X(records)
        mean, scale = _standardise(X)
        Z = (X - mean) / scale
        clf = LogisticRegression(C=self.C, class_weight="balanced", max_iter=2000).fit(Z, y)
        self.success_model_ = _Linear(
            mean, scale, clf.coef_.ravel().copy(), float(clf.intercept_[0])
        )
        reg = Ridge(alpha=self.ridge_alpha).fit(Z, s)
        self.score_model_ = _Linear(mean, scale, reg.coef_.ravel().copy(), float(reg.intercept_))
        self.transition_models_ = {}
        self.labelled_transitions_ = tuple(
            name for name in self.transition_names if any(name in labels for labels in ts)
        )
        for j, name in enumerate(self.transition_names):
            rows, targets = [], []
            for r, labels, overall in zip(records, ts, s, strict=True):
                if np.any(np.asarray(r.transition) == j):
                    rows.append(segment_features(r.times, r.states, r.controls, r.transition, j))
                    targets.append(float(labels.get(name, overall)))
            if len(rows) < 2:
                continue
            F = np.array(rows)
            fm, fs = _standardise(F)
            reg = Ridge(alpha=self.ridge_alpha).fit((F - fm) / fs, np.array(targets))
            self.transition_models_[name] = _Linear(
                fm, fs, reg.coef_.ravel().copy(), float(reg.intercept_)
            )
        return self

    # ------------------------------------------------------------------ grading
    def _require_fitted(self) -> None:
        if self.success_model_ is None or self.score_model_ is None:
            raise RuntimeError("this Critic is not fitted yet: call fit(records) first")

    def success_probability(self, records: Sequence[Record]) -> np.ndarray:
        """Success probability of each record, shape (n_records,)."""
        self._require_fitted()
        records = list(records)
        self._check_records(records, "records")
        return _sigmoid(self.success_model_(self._trial_X(records)))

    def evaluate(self, record: Record) -> Evaluation:
        """Grade one record (step 5 of the algorithm: the robot's self-evaluation)."""
        self._require_fitted()
        self._check_records([record], "record")
        x = self._trial_X([record])
        p = float(_sigmoid(self.success_model_(x))[0])
        score = float(np.clip(self.score_model_(x)[0], 0.0, 1.0))
        per: dict[str, float] = {}
        for j, name in enumerate(self.transition_names):
            model = self.transition_models_.get(name)
            if model is None or not np.any(np.asarray(record.transition) == j):
                continue
            f = segment_features(record.times, record.states, record.controls, record.transition, j)
            per[name] = float(np.clip(model(f[None, :])[0], 0.0, 1.0))
        return Evaluation(p, p >= self.threshold, score, per)

    # ------------------------------------------------------------------ persistence
    def save(self, path: str | os.PathLike[str]) -> Path:
        """Save to ``path`` (``.npz`` arrays) and ``path`` with ``.json`` (metadata)."""
        self._require_fitted()
        path = Path(path).with_suffix(".npz")
        arrays: dict[str, np.ndarray] = {}
        models = {"success": self.success_model_, "score": self.score_model_}
        models.update({f"transition.{k}": v for k, v in self.transition_models_.items()})
        for key, m in models.items():
            arrays[f"{key}.mean"] = m.mean
            arrays[f"{key}.scale"] = m.scale
            arrays[f"{key}.coef"] = m.coef
            arrays[f"{key}.intercept"] = np.array(m.intercept)
        with atomic_path(path) as tmp:
            np.savez(tmp, **arrays)
        atomic_write_json(
            path.with_suffix(".json"),
            {
                "format": "compskill-critic",
                "format_version": CRITIC_FORMAT_VERSION,
                "state_names": self.state_names,
                "control_names": self.control_names,
                "transition_names": self.transition_names,
                "params": {
                    "C": self.C,
                    "ridge_alpha": self.ridge_alpha,
                    "threshold": self.threshold,
                    "final_window": self.final_window,
                },
                "models": sorted(models),
                "labelled_transitions": list(self.labelled_transitions_),
            },
        )
        return path

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Critic:
        """Load a critic written by :meth:`save`.

        Raises
        ------
        ValueError
            If the metadata is not JSON (or nested past the JSON reader) or not a compskill
            critic of this format version, or the arrays are not what their headers declare
            (:func:`compskill._npz.check_npz`).
        """
        path = Path(path).with_suffix(".npz")
        meta = read_json(path.with_suffix(".json"))  # a ValueError naming the file
        if meta.get("format") != "compskill-critic":
            raise ValueError(f"{path}: not a compskill critic (format={meta.get('format')!r})")
        if meta.get("format_version") != CRITIC_FORMAT_VERSION:
            raise ValueError(
                f"{path}: format_version {meta.get('format_version')!r} is not "
                f"supported (this compskill reads {CRITIC_FORMAT_VERSION})"
            )
        critic = cls(
            meta["state_names"], meta["control_names"], meta["transition_names"], **meta["params"]
        )
        check_npz(path)  # every array's header before numpy allocates it
        with np.load(path, allow_pickle=False) as z:

            def model(key: str) -> _Linear:
                return _Linear(
                    z[f"{key}.mean"],
                    z[f"{key}.scale"],
                    z[f"{key}.coef"],
                    float(z[f"{key}.intercept"]),
                )

            critic.success_model_ = model("success")
            critic.score_model_ = model("score")
            critic.transition_models_ = {
                key.split(".", 1)[1]: model(key)
                for key in meta["models"]
                if key.startswith("transition.")
            }
        critic.labelled_transitions_ = tuple(
            meta.get("labelled_transitions", critic.transition_models_)
        )
        return critic
