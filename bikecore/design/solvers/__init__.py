"""The solvers of a design study, one module each, behind :func:`bikecore.design.solve`.

* :mod:`~bikecore.design.solvers.newton`: Newton's method on the square
  system ``[G; residuals; equalities] = 0`` (an exact match);
* :mod:`~bikecore.design.solvers.ipopt`: IPOPT on the least-squares problem,
  exact first and second derivatives;
* :mod:`~bikecore.design.solvers.nelder_mead`: scipy's Nelder-Mead on the
  objective computed directly, as the paper did with ``fminsearch``;
* :mod:`~bikecore.design.solvers.auto`: the square system where the study is
  one, else (and after it fails) least squares.

:mod:`~bikecore.design.solvers.exact` holds what the two exact-derivative
solvers share: the options and the prepared start.
"""
