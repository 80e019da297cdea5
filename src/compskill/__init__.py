"""compskill: robot composite skill learning from definition, demonstration and evaluation.

The method follows "Robot Composite Learning and the Nunchaku Flipping Challenge" (Section II):

* learning from **definition**: the mentor's skill as an adaptive Petri net
  (:mod:`compskill.petri`);
* learning from **demonstration**: Gaussian-process policies on RRQR-conditioned data
  (:mod:`compskill.gp`);
* learning from **evaluation**: criteria learned from the mentor's labels, used by the robot to
  grade and improve its own trials (:mod:`compskill.evaluation`, :mod:`compskill.learning`).
"""

from compskill._gym_ids import register_when_gymnasium_loads

__version__ = "0.1.0"

__all__ = ["__version__"]

register_when_gymnasium_loads()
