"""The 2016 paper's optimal handling problem: exact gradients against Nelder-Mead, in one run.

Minimises the peak HQM of the benchmark bicycle at 5 m/s over trail,
wheelbase, steer axis tilt and front wheel radius with the bounds of Moore,
Hubbard and Hess (2016) (:mod:`bikecore.rider.optimal`), from the
benchmark's values, twice:

1. SLSQP with the exact gradients of the peak and of the closed loop's least
   stable pole (implicit differentiation, :mod:`bikecore.rider.derivatives`),
   stability as a constraint;
2. Nelder-Mead (derivative-free, adaptive) on the paper's penalised
   objective;
3. CMA-ES, the paper's own derivative-free search (the ``cma`` package), on
   the same objective.

Prints, side by side, the optimum, its peak HQM, the model evaluations (for
1 each evaluation is the peak, the pole and their 26 derivatives at one
design; for 2 and 3 the peak at one design) and the wall time, beside the paper's
optimum (c = -0.239 m, w = 1.507 m, lam = 0.678 rad, rF = 0.188 m, peak
0.41).

Run: ``make bench-handling`` or ``python -m benchmarks.handling``.
"""

from __future__ import annotations

import argparse
import warnings

import bikecore
from bikecore.rider.optimal import VARIABLES, minimize_peak

PAPER = {"c": -0.239, "w": 1.507, "lam": 0.678, "rF": 0.188}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--speed", type=float, default=5.0, help="design speed, m/s")
    args = parser.parse_args(argv)
    p = bikecore.benchmark_parameters()
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # designs on the way may bend rigid-body rules
        for method in ("exact", "nelder-mead", "cma-es"):
            rows.append(minimize_peak(p, args.speed, method))
    print(f"peak HQM of the benchmark's geometry at {args.speed:g} m/s, minimised "
          f"over {', '.join(VARIABLES)}")
    print(f"{'':>12}" + "".join(f"{r.method:>16}" for r in rows) + f"{'paper':>16}")
    for name in VARIABLES:
        print(f"{name:>12}" + "".join(f"{r.variables[name]:16.5f}" for r in rows)
              + f"{PAPER[name]:16.3f}")
    print(f"{'peak HQM':>12}" + "".join(f"{r.hqm_peak:16.5f}" for r in rows) + f"{0.41:16.2f}")
    print(f"{'evaluations':>12}" + "".join(f"{r.evaluations:16d}" for r in rows))
    print(f"{'seconds':>12}" + "".join(f"{r.seconds:16.1f}" for r in rows))
    print(f"{'converged':>12}" + "".join(f"{str(r.success):>16}" for r in rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
