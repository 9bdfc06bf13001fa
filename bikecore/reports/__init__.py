"""Text reports: what ``make demo`` and the command line print.

* :mod:`bikecore.reports.bicycles`: the benchmark bicycle beside its
  published values, and the Raptobike recumbents' critical speeds;
* :mod:`bikecore.reports.design`: a design study worked through (speeds at
  each design, the solvers side by side, the conditioning);
* :mod:`bikecore.reports.names`: how designs, results and variables are
  named in the reports and in the design figures' titles.
"""
