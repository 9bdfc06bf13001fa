"""The outer gains: each loop crosses over at its given frequency, exactly.

Moore, Hubbard and Hess (2016) set the roll, heading and lateral gains so
that their open loops cross over at 2, 1 and 0.5 rad/s (HumanControl's
``find_open_gain`` in ``generate_data.m`` reads the magnitude off a
1000-point logarithmic grid and interpolates). Here the crossover is
solved, not read off a grid: the loop transfer is ``k L(s)`` with ``L``
the loop broken at its gain (:class:`bikecore.rider.loops.Loop`), so
``|k L(j omega_c)| = 1`` has the one positive solution
``k = |den(j omega_c)| / |num(j omega_c)|``.
"""

from __future__ import annotations

from typing import Any

from bikecore.rider.loops import Loop
from bikecore.rider.polynomials import on_axis

#: Crossover frequency of each outer loop, rad/s (Moore, Hubbard and Hess 2016).
FREQUENCIES: dict[str, float] = {"roll": 2.0, "heading": 1.0, "lateral": 0.5}


def crossover_gain(loop: Loop, omega: float, sqrt: Any = None) -> Any:
    """The positive gain at which ``loop`` crosses over at ``omega`` rad/s.

    ``sqrt`` is the square root to use (``casadi.sqrt`` on expressions);
    by default ``x ** 0.5``.
    """
    nr, ni = on_axis(loop.numerator, omega)
    dr, di = on_axis(loop.denominator, omega)
    ratio = (dr * dr + di * di) / (nr * nr + ni * ni)
    return ratio ** 0.5 if sqrt is None else sqrt(ratio)

