"""Per-trial and per-transition features from robot-sensed signals only (Section II-C).

The learned evaluation criteria must work on the robot's own trials, where no ground truth
exists, so every feature here is computed from what a demonstration or trial *records*: the
sensed states, the controls and which transition of the net was active at each step. Ground
truth (``info`` of the environments) never enters.

Feature layout
--------------
For one record with state variables ``s_1..s_d``, controls ``u_1..u_k`` and transitions
``t_0..t_{n-1}``:

* **trial features** (:func:`trial_features`): total duration; for each state variable the mean
  and standard deviation over the whole record and the mean and standard deviation over the
  final window (the last ``final_window`` seconds: where the skill ended up and how steady it
  is); for each control the mean absolute value; and for each transition the time it was
  active. Length ``1 + 4 d + k + n``.
* **segment features** (:func:`segment_features`): for one transition, the time it was active,
  and for each state variable the mean, standard deviation, first and last value over the steps
  it was active (zeros with time 0 when it never ran); for each control the mean absolute
  value. Length ``1 + 4 d + k``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from compskill._validation import as_float_array, check_int, check_real

__all__ = ["segment_feature_names", "segment_features", "trial_feature_names", "trial_features"]


def _check_record(
    times: np.ndarray, states: np.ndarray, controls: np.ndarray, transition: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    times = as_float_array(times, "times", ndim=1)
    n = len(times)
    states = as_float_array(states, "states", ndim=2)
    controls = as_float_array(controls, "controls", ndim=2)
    transition = np.asarray(transition)
    if n == 0:
        raise ValueError("times: a record needs at least one step, got 0")
    if states.shape[0] != n or controls.shape[0] != n or transition.shape != (n,):
        raise ValueError(
            f"states, controls and transition: expected {n} rows (one per time), got "
            f"{states.shape[0]}, {controls.shape[0]} and {transition.shape[0]}"
        )
    return times, states, controls, transition


def _dt(times: np.ndarray) -> float:
    return float(np.median(np.diff(times))) if len(times) > 1 else 0.0


def trial_features(
    times: np.ndarray,
    states: np.ndarray,
    controls: np.ndarray,
    transition: np.ndarray,
    n_transitions: int,
    *,
    final_window: float = 0.5,
) -> np.ndarray:
    """Features of a whole trial (see the module docstring for the layout).

    Parameters
    ----------
    times : ndarray of shape (T,)
    states : ndarray of shape (T, d)
    controls : ndarray of shape (T, k)
    transition : ndarray of int, shape (T,)
        Active transition index per step (-1 for none).
    n_transitions : int
        Number of transitions in the net.
    final_window : float, default 0.5
        Length in seconds of the final window.

    Returns
    -------
    ndarray of shape (1 + 4 d + k + n_transitions,)

    Raises
    ------
    ValueError
        If the arrays disagree in length or hold non-finite values.
    """
    times, states, controls, transition = _check_record(times, states, controls, transition)
    n_transitions = check_int(n_transitions, "n_transitions", low=1)
    final_window = check_real(final_window, "final_window", low=0.0, low_open=True)
    dt = _dt(times)
    final = states[times >= times[-1] - final_window]
    active = np.bincount(transition[transition >= 0], minlength=n_transitions)[:n_transitions]
    return np.concatenate(
        [
            [times[-1] - times[0] + dt],
            states.mean(axis=0),
            states.std(axis=0),
            final.mean(axis=0),
            final.std(axis=0),
            np.abs(controls).mean(axis=0),
            active * dt,
        ]
    )


def segment_features(
    times: np.ndarray,
    states: np.ndarray,
    controls: np.ndarray,
    transition: np.ndarray,
    index: int,
) -> np.ndarray:
    """Features of the steps during which transition ``index`` was active.

    Returns
    -------
    ndarray of shape (1 + 4 d + k,)
        All zeros when the transition never ran.
    """
    times, states, controls, transition = _check_record(times, states, controls, transition)
    index = check_int(index, "index", low=0)
    d, k = states.shape[1], controls.shape[1]
    steps = np.flatnonzero(transition == index)
    if len(steps) == 0:
        return np.zeros(1 + 4 * d + k)
    seg = states[steps]
    return np.concatenate(
        [
            [len(steps) * _dt(times)],
            seg.mean(axis=0),
            seg.std(axis=0),
            seg[0],
            seg[-1],
            np.abs(controls[steps]).mean(axis=0),
        ]
    )


def trial_feature_names(
    state_names: Sequence[str], control_names: Sequence[str], transition_names: Sequence[str]
) -> list[str]:
    """Names of the entries of :func:`trial_features`, in order."""
    names = ["duration"]
    for stat in ("mean", "std", "final_mean", "final_std"):
        names += [f"{s}.{stat}" for s in state_names]
    names += [f"|{u}|.mean" for u in control_names]
    names += [f"{t}.time" for t in transition_names]
    return names


def segment_feature_names(state_names: Sequence[str], control_names: Sequence[str]) -> list[str]:
    """Names of the entries of :func:`segment_features`, in order."""
    names = ["time"]
    for stat in ("mean", "std", "first", "last"):
        names += [f"{s}.{stat}" for s in state_names]
    names += [f"|{u}|.mean" for u in control_names]
    return names
