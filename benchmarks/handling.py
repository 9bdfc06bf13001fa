"""The 2016 paper's optimal designs at 2-10 m/s: the global search against CMA-ES, in one run.

At each speed, minimises the peak HQM of the benchmark bicycle over trail,
wheelbase, steer axis tilt and front wheel radius (Moore, Hubbard and Hess
2016; :mod:`bikecore.rider.optimal`), from the benchmark's values:

1. ``global``: :func:`bikecore.rider.global_optimal.optimal_designs` (a
   Sobol screen, short exact-gradient probes, continuation in speed and an
   exact-gradient polish), the speeds in ascending order;
2. ``exact`` (with ``--with-exact``): one SLSQP solve with exact gradients
   from the benchmark (the paper's bounds; a local minimum);
3. ``cma-es``: the paper's own search (the ``cma`` package) from the
   benchmark, on the paper's penalised objective, which it evaluates with
   :func:`bikecore.rider.analysis.at_speed`, the same compiled evaluation
   the global search screens with: the search's own share;
4. ``cma+np`` (unless ``--no-plain``): the same CMA-ES on the same objective
   evaluated by the plain NumPy/SciPy rider model of
   :mod:`benchmarks.plain_rider`: the paper's search with the rider model
   written as a user of NumPy and SciPy would (the paper's own, in
   HumanControl, is Matlab code); its design's peak printed is bikecore's;
5. ``paper``: the paper's design (BMD2016 ``data/bicycles/OptimalNN``,
   commit 5dc3a46) evaluated by bikecore, and the largest value of the
   paper's own HQM curve (BMD2016 ``data/hqmNN.csv``, HumanControl's gains).

The rider model's functions (compiled and symbolic) are built once before
anything is timed. Prints per speed the design, its peak HQM, the evaluations (for ``global``
the screened values plus the exact ones, each a value, a pole and their 26
derivatives; for ``cma-es`` values) and the wall time, then every ratio of
CMA-ES to the global search: wall time, evaluations, and CMA-ES's time to
first reach the global search's peak (or that it never does); and of
CMA-ES on the plain rider model to the global search, the target 100x.

Run: ``make bench-handling`` or ``python -m benchmarks.handling``.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

import bikecore
from benchmarks import plain_rider
from bikecore.model import one_bicycle
from bikecore.rider.analysis import at_speed
from bikecore.rider.global_optimal import Search, optimal_designs
from bikecore.rider.optimal import (
    VARIABLES,
    OptimalDesign,
    bounds,
    cma_search,
    minimize_peak,
    penalized_peak,
)

#: The paper's designs, BMD2016 data/bicycles/OptimalNN/Parameters (commit 5dc3a46):
#: speed -> (c, w, lam, rF).
PAPER: dict[float, tuple[float, float, float, float]] = {
    2.0: (0.328479672899277, 0.326966292134831, 0.523599572020184, 0.331065548645305),
    4.0: (-0.205975736896489, 1.102635437169494, 0.264957942874967, 0.477373500334235),
    6.0: (0.026063868538996, 0.816911478331684, 0.058403771605918, 0.036858622669284),
    8.0: (0.202428473997644, 0.992688165625778, 0.207479161885578, 0.080213284316253),
    10.0: (-0.123609064969935, 0.875541900008060, 0.127121477812460, 0.490206363561080),
}
#: The largest value of the paper's HQM curve, BMD2016 data/hqmNN.csv (commit 5dc3a46).
PAPER_CURVE_PEAK = {2.0: 7.1388, 4.0: 0.62412, 6.0: 0.082259, 8.0: 0.092904, 10.0: 0.0054433}


def _paper_row(p: dict[str, float], speed: float) -> str:
    design = dict(zip(VARIABLES, PAPER[speed], strict=True))
    peak = penalized_peak(one_bicycle(p).vector, np.array(PAPER[speed]), speed)
    h = at_speed(dict(p, **design), speed)
    stable = "stable" if h.closed_loop_stable else "unstable closed loop"
    return (f"{'paper':>8}" + "".join(f"{v:10.4f}" for v in PAPER[speed])
            + f"{peak:12.5g}   bikecore's gains, {stable}; HumanControl's HQM curve peaks "
              f"at {PAPER_CURVE_PEAK[speed]:g}")


def _row(r: OptimalDesign) -> str:
    return (f"{r.method:>8}" + "".join(f"{r.variables[n]:10.4f}" for n in VARIABLES)
            + f"{r.hqm_peak:12.5g}{r.evaluations:8d}{r.seconds:9.1f}")


def plain_cma(p: dict[str, float], speed: float) -> OptimalDesign:
    """CMA-ES from ``p`` on the paper's objective by the plain NumPy/SciPy rider model."""
    def objective(x: np.ndarray) -> float:
        return plain_rider.penalized_peak(dict(p, **dict(zip(VARIABLES, x, strict=True))), speed)

    x0 = np.array([p[n] for n in VARIABLES])
    tic = time.perf_counter()
    res = cma_search(objective, x0, bounds(p))
    seconds = time.perf_counter() - tic
    peak = penalized_peak(one_bicycle(p).vector, res.x, speed)
    own = f"the plain model's own objective there {objective(res.x):.5g}"
    return OptimalDesign("cma+np", dict(zip(VARIABLES, res.x.tolist(), strict=True)), peak,
                         bool(res.success), own, int(res.nfev), 0, seconds)


def _reach(cma: OptimalDesign, target: float) -> str:
    for evaluations, seconds, value in cma.progress:
        if value <= target * (1 + 1e-6):
            return f"at {seconds:.1f} s ({evaluations} evaluations)"
    return "never"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--speeds", default="2,4,6,8,10",
                        help="design speeds, m/s, of the paper's: 2, 4, 6, 8, 10")
    parser.add_argument("--with-exact", action="store_true",
                        help="also one exact-gradient SLSQP solve from the benchmark")
    parser.add_argument("--no-plain", action="store_true",
                        help="without CMA-ES on the plain NumPy/SciPy rider model (minutes)")
    args = parser.parse_args(argv)
    speeds = [float(s) for s in args.speeds.split(",")]
    p = bikecore.benchmark_parameters()
    totals = {"global": [0.0, 0], "cma-es": [0.0, 0], "cma+np": [0.0, 0]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # designs on the way may bend rigid-body rules
        optimal_designs(p, [5.0], Search(starts=4, budget=40))  # built once, outside the timing
        found = optimal_designs(p, speeds)
        print("peak HQM of the benchmark's geometry, minimised over c, w, lam, rF "
              "(m, m, rad, m), from the benchmark")
        print(f"{'':>8}" + "".join(f"{n:>10}" for n in VARIABLES)
              + f"{'peak HQM':>12}{'evals':>8}{'seconds':>9}")
        for speed, g in zip(speeds, found, strict=True):
            rows = [g] + ([minimize_peak(p, speed, "exact")] if args.with_exact else [])
            cma = minimize_peak(p, speed, "cma-es")
            plain = [] if args.no_plain else [plain_cma(p, speed)]
            print(f"-- {speed:g} m/s")
            for r in (*rows, cma, *plain):
                print(_row(r))
            if speed in PAPER:
                print(_paper_row(p, speed))
            print(f"   CMA-ES / global: wall time {cma.seconds / g.seconds:.2f}x, evaluations "
                  f"{cma.evaluations / g.evaluations:.2f}x; CMA-ES reaches the global peak "
                  f"{g.hqm_peak:.5g} {_reach(cma, g.hqm_peak)}")
            for r in plain:
                at_count = r.seconds / r.evaluations * cma.evaluations
                print(f"   CMA-ES on the plain rider model ({r.message}) / global: wall time "
                      f"{r.seconds / g.seconds:.0f}x (target 100x); at CMA-ES's "
                      f"{cma.evaluations} evaluations {at_count / g.seconds:.0f}x")
            for r in (g, cma, *plain):
                totals[r.method][0] += r.seconds
                totals[r.method][1] += r.evaluations
    _totals(totals)
    return 0


def _totals(totals: dict[str, list[float]]) -> None:
    (gs, ge), (cs, ce), (ps, pe) = totals["global"], totals["cma-es"], totals["cma+np"]
    print(f"all speeds: global {gs:.1f} s, {ge:.0f} evaluations; CMA-ES {cs:.1f} s, {ce:.0f} "
          f"evaluations; CMA-ES / global: wall time {cs / gs:.2f}x, evaluations "
          f"{ce / ge:.2f}x")
    if pe:
        print(f"CMA-ES on the plain rider model: {ps:.1f} s, {pe:.0f} evaluations; / global: "
              f"wall time {ps / gs:.0f}x (target 100x), evaluations {pe / ge:.2f}x")


if __name__ == "__main__":
    raise SystemExit(main())
