"""Handling qualities with a rider in the loop.

The rider model of Hess, Moore and Hubbard (2012), "Modeling the manually
controlled bicycle", IEEE Trans. SMC-A 42(3):545-557, with the gains and the
handling quality metric (HQM) as Moore, Hubbard and Hess (2016), "An optimal
handling bicycle", Bicycle and Motorcycle Dynamics 2016, set them, around
the linearized Whipple model. One idea per module:

* :mod:`~bikecore.rider.polynomials`: polynomial algebra for numbers and CasADi;
* :mod:`~bikecore.rider.plant`: steer torque to lean, steer, heading, lateral position;
* :mod:`~bikecore.rider.neuromuscular`: the rider's second-order lag;
* :mod:`~bikecore.rider.loops`: the five nested loops as polynomials;
* :mod:`~bikecore.rider.gains` and :mod:`~bikecore.rider.crossover`:
  the inner gains by pole placement on damping-ratio rays, the outer by
  exact crossover;
* :mod:`~bikecore.rider.hqm`: the HQM, its exact peak, its levels;
* :mod:`~bikecore.rider.kernel`: all of it in C for one bicycle or many per
  call, and :mod:`~bikecore.rider.numeric` the same in NumPy without a compiler;
* :mod:`~bikecore.rider.analysis`: all of it at each speed, for one bicycle
  (:func:`handling`) or many (:func:`handling_many`);
* :mod:`~bikecore.rider.derivatives`: exact derivatives by implicit
  differentiation in CasADi;
* :mod:`~bikecore.rider.optimal`: the 2016 paper's optimal design at one
  speed, by a local exact-gradient solve, Nelder-Mead or CMA-ES;
* :mod:`~bikecore.rider.global_optimal`: its designs at many speeds, searched
  globally from one bicycle.
"""

from __future__ import annotations

from bikecore.rider.analysis import (
    SpeedHandling,
    handling,
    handling_many,
    hqm_curve,
    hqm_maxima,
)
from bikecore.rider.hqm import LEVEL_BOUNDARIES
from bikecore.rider.loops import Gains

__all__ = ["Gains", "LEVEL_BOUNDARIES", "SpeedHandling", "handling", "handling_many",
           "hqm_curve", "hqm_maxima"]
