"""compskill.gp: learning from demonstration with Gaussian-process policies (Section II-B).

* :func:`se_kernel`: the squared-exponential kernel of Eq. (5);
* :class:`GPPolicy`: a scikit-learn style GP regressor from state to control, Eq. (8), with
  per-sample weights and RRQR data conditioning;
* :func:`select_subset`: well-conditioned subsets by strong RRQR in feature space, Eq. (9)-(10);
* :class:`CompiledGPPolicy`: the fast single-state query path for the control loop.
"""

from compskill.gp.conditioning import SubsetResult, select_subset
from compskill.gp.gpr import GPPolicy
from compskill.gp.kernels import se_kernel, se_kernel_diag, sklearn_equivalent_kernel
from compskill.gp.policy import CompiledGPPolicy

__all__ = [
    "CompiledGPPolicy",
    "GPPolicy",
    "SubsetResult",
    "se_kernel",
    "se_kernel_diag",
    "select_subset",
    "sklearn_equivalent_kernel",
]
