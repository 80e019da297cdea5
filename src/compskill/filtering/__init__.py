"""Motion-capture filtering: compensating a slow, delayed sensor (Section III-C of the paper).

* :mod:`~compskill.filtering.taylor` -- the r-th order Taylor state-space model, Eq. (11)-(13);
* :mod:`~compskill.filtering.kalman` -- the dual-rate adaptive Kalman filter with delay
  compensation (class :class:`DualRateKalmanFilter`, pure :func:`predict` / :func:`update`);
* :mod:`~compskill.filtering.smoother` -- the RTS smoother for recorded demonstrations;
* :mod:`~compskill.filtering.samples` and :mod:`~compskill.filtering.files` -- filtering a
  recorded capture (arrays or CSV), the library side of ``compskill filter``.
"""

from compskill.filtering.files import filter_csv, read_samples_csv, write_estimates_csv
from compskill.filtering.kalman import DualRateKalmanFilter, predict, update
from compskill.filtering.samples import FilterOutput, filter_samples
from compskill.filtering.smoother import rts_smooth
from compskill.filtering.taylor import (
    TaylorModel,
    input_vector,
    output_matrix,
    transition_matrix,
)

__all__ = [
    "DualRateKalmanFilter",
    "FilterOutput",
    "TaylorModel",
    "filter_csv",
    "filter_samples",
    "input_vector",
    "output_matrix",
    "predict",
    "read_samples_csv",
    "rts_smooth",
    "transition_matrix",
    "update",
    "write_estimates_csv",
]
