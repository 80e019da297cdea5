"""Motion primitives: registration, validation and the executor-facing policy."""

import numpy as np
import pytest

from compskill.runtime.primitives import (
    MotionPrimitive,
    PrimitivePolicy,
    get_primitive,
    primitive_names,
    register_primitive,
)


class Ramp(MotionPrimitive):
    """``u = slope * tau + x[0]``: reads the state and the time since the start."""

    name = "test_ramp"
    param_names = ("slope", "unused")
    extras_key = "ramp"
    n_controls = 1

    def start(self, theta, x, state_names):
        slope, x0 = float(theta[0]), float(x[0])
        return lambda x, tau: np.array([slope * tau + x0])


def test_registry_round_trip_and_errors():
    register_primitive(Ramp())
    assert "test_ramp" in primitive_names()
    assert isinstance(get_primitive("test_ramp"), Ramp)
    with pytest.raises(ValueError, match="unknown motion primitive 'nope'"):
        get_primitive("nope")
    with pytest.raises(TypeError, match="expected a MotionPrimitive"):
        register_primitive(object())

    class Empty(Ramp):
        extras_key = ""

    with pytest.raises(ValueError, match="extras_key"):
        register_primitive(Empty())


def test_policy_chooses_parameters_at_the_start_and_runs_the_motion():
    seen = []

    def g(z):
        seen.append(z.copy())
        return np.array([2.0, 0.0])

    pol = PrimitivePolicy(g, Ramp(), ["a", "b", "c"], input_index=[2])
    with pytest.raises(RuntimeError, match="start"):
        pol(np.zeros(3), 0.0)
    pol.start(np.array([1.0, 5.0, 7.0]), t=3.0)
    assert seen[0].tolist() == [7.0]  # g reads the selected columns only
    assert pol.params.tolist() == [2.0, 0.0]
    assert pol(np.array([9.0, 0.0, 0.0]), 0.5).tolist() == [2.0]  # x0 of the start: 1
    assert pol.form == "contextual" and pol.extras_key == "ramp" and pol.n_controls == 1


@pytest.mark.parametrize(
    "theta, match",
    [(np.zeros(3), r"expected 2 parameters .*shape \(3,\)"), (np.array([np.nan, 0.0]), "finite")],
)
def test_bad_parameters_are_refused_with_the_primitive_named(theta, match):
    pol = PrimitivePolicy(lambda z: theta, Ramp(), ["a"])
    with pytest.raises(ValueError, match=match):
        pol.start(np.zeros(1), 0.0)


def test_policy_needs_a_primitive():
    with pytest.raises(TypeError, match="primitive: expected a MotionPrimitive"):
        PrimitivePolicy(lambda z: z, "test_ramp", ["a"])


def test_exploring_policy_draws_exemplars_from_the_trials_generator():
    ex = np.array([[1.0, 0.0], [3.0, 0.0]])
    # Thompson sampling: exemplar 1 has succeeded 50 times in 50, exemplar 0 never in 50
    pol = PrimitivePolicy(
        lambda z: np.zeros(2), Ramp(), ["a"], exemplars=ex, alpha=[1, 51], beta=[51, 1]
    )
    with pytest.raises(RuntimeError, match="reset"):
        pol.start(np.zeros(1), 0.0)
    pol.reset(np.random.default_rng(1))
    pol.start(np.zeros(1), 0.0)
    assert pol.exemplar == 1 and pol.params.tolist() == [3.0, 0.0]
    noisy = PrimitivePolicy(lambda z: np.zeros(2), Ramp(), ["a"], exemplars=ex, noise=[0.5, 0.0])
    draws = []
    for _ in range(2):
        noisy.reset(np.random.default_rng(7))
        noisy.start(np.zeros(1), 0.0)
        draws.append((noisy.exemplar, *noisy.params.tolist()))
    assert draws[0] == draws[1] and draws[0][2] == 0.0 and draws[0][1] != ex[draws[0][0], 0]


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"exemplars": np.zeros((2, 3))}, r"exemplars: expected shape \(E >= 1, 2\)"),
        ({"exemplars": np.zeros((2, 2)), "alpha": [1.0, 0.0]}, "alpha: expected 2 positive"),
        ({"exemplars": np.zeros((2, 2)), "beta": [1.0]}, "beta: expected 2 positive"),
        ({"exemplars": np.zeros((1, 2)), "noise": [-1.0, 0.0]}, "non-negative deviations"),
    ],
)
def test_bad_exploration_is_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        PrimitivePolicy(lambda z: z, Ramp(), ["a"], **kw)
