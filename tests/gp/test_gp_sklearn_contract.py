"""GPPolicy against scikit-learn's estimator checks (``check_estimator``), one test per check.

The checks that do not apply are declared, with the reason, in
``compskill.gp.gpr._EXPECTED_FAILED_CHECKS`` and passed to scikit-learn as
``expected_failed_checks``; they run as strict xfails, so one that starts passing fails here and
its declaration must go. Checks that scikit-learn itself skips for lack of an optional package
(pandas) or setting (``SCIPY_ARRAY_API``) show as skipped with scikit-learn's reason.
"""

import numpy as np
from sklearn.utils import get_tags
from sklearn.utils.estimator_checks import parametrize_with_checks

from compskill.gp import GPPolicy
from compskill.gp.gpr import _EXPECTED_FAILED_CHECKS

# Small and fast: one optimiser start on at most 50 points; the second also selects a subset.
FAST = {"n_restarts": 0, "max_fit_points": 50, "random_state": 0}
ESTIMATORS = [GPPolicy(**FAST), GPPolicy(subset_tol=1e-3, **FAST)]


def _expected_failed_checks(estimator):
    return _EXPECTED_FAILED_CHECKS


@parametrize_with_checks(
    ESTIMATORS, expected_failed_checks=_expected_failed_checks, xfail_strict=True
)
def test_sklearn_estimator_checks(estimator, check):
    check(estimator)


def test_tags_declare_multi_output_dense_finite_input():
    tags = get_tags(GPPolicy())
    assert tags.target_tags.multi_output and tags.target_tags.required
    assert tags.estimator_type == "regressor"
    assert not tags.input_tags.sparse and not tags.input_tags.allow_nan


def test_fit_takes_y_by_keyword_and_sets_n_features_in():
    rng = np.random.default_rng(0)
    X, y = rng.normal(size=(20, 3)), rng.normal(size=(20, 2))
    pol = GPPolicy(optimize=False).fit(X=X, y=y, sample_weight=np.ones(20))
    assert pol.n_features_in_ == 3 and pol.n_outputs_ == 2
    assert pol.predict(X[:4]).shape == (4, 2)
    assert GPPolicy(optimize=False).fit(X, y[:, 0]).predict(X[:4]).shape == (4,)
