"""The IPOPT options a study may set: only options that change numbers, one table.

A study's ``[solver]`` table and the ``options`` of
:func:`bikecore.design.solve` reach IPOPT (through CasADi's ``nlpsol``) only
through :func:`check_options`: every key must be one of :data:`OPTIONS`,
every value of the option's type and within its range or among its choices
(IPOPT's own ranges, from its options documentation). Nothing else gets
through: not IPOPT's options that write, read or load files
(:data:`FILE_OPTIONS`: ``output_file``, ``option_file_name``, ``hsllib``, ...;
``linear_solver`` only names the solvers built into CasADi's IPOPT, not the
ones it loads from a library at run time), not those that print (the
command line's output is a report or one JSON object; IPOPT prints nothing,
``print_level = 0``), and not CasADi's own options (``jit``, ``compiler``,
``expand``), which a study cannot reach: the checked options are IPOPT's
alone.
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from bikecore.errors import BikecoreError
from bikecore.parameters.checks import show

#: The largest integer IPOPT takes (a C ``int``).
INT_MAX = 2 ** 31 - 1


@dataclass(frozen=True)
class Option:
    """One allowed IPOPT option: its type, range or choices, and what it does.

    ``kind`` is ``int``, ``float`` or ``str``. Numbers lie in ``[low, high]``,
    with the ends excluded where ``low_open`` or ``high_open`` says so, and are
    finite; strings are one of ``choices``.
    """

    kind: type
    doc: str
    low: float = 0.0
    high: float = math.inf
    low_open: bool = False
    high_open: bool = True
    choices: tuple[str, ...] = ()

    @property
    def allowed(self) -> str:
        """What a value must be, in words, e.g. ``a number > 0``."""
        if self.kind is str:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        what = "an integer" if self.kind is int else "a finite number"
        low = f"{'>' if self.low_open else '>='} {self._text(self.low)}"
        if math.isinf(self.low):
            return what
        if math.isinf(self.high):
            return f"{what} {low}"
        high = f"{'<' if self.high_open else '<='} {self._text(self.high)}"
        return f"{what} {low} and {high}"

    def _text(self, bound: float) -> str:
        return str(int(bound)) if self.kind is int else f"{bound:g}"

    def value(self, x: Any) -> int | float | str | None:
        """``x`` as this option's value, or None if it is not one."""
        if self.kind is str:
            return x if isinstance(x, str) and x in self.choices else None
        number: Any = x
        if isinstance(x, bool) or not isinstance(
                x, numbers.Integral if self.kind is int else numbers.Real):
            return None
        try:
            v = int(number) if self.kind is int else float(number)
        except OverflowError:
            return None
        if isinstance(v, float) and not math.isfinite(v):
            return None
        above = v > self.low if self.low_open else v >= self.low
        below = v < self.high if self.high_open else v <= self.high
        return v if above and below else None


def _positive(doc: str) -> Option:
    return Option(float, doc, low_open=True)


def _count(doc: str) -> Option:
    return Option(int, doc, high=INT_MAX, high_open=False)


_YES_NO = ("yes", "no")

#: The IPOPT options a study may set, by name (IPOPT's options documentation,
#: https://coin-or.github.io/Ipopt/OPTIONS.html, gives each in full).
OPTIONS: dict[str, Option] = {
    "tol": _positive("desired convergence tolerance (relative)"),
    "max_iter": _count("maximum number of iterations (also bounds Newton's method "
                       "on the square system)"),
    "max_cpu_time": _positive("maximum number of CPU seconds"),
    "max_wall_time": _positive("maximum number of wall-clock seconds"),
    "dual_inf_tol": _positive("desired threshold for the dual infeasibility"),
    "constr_viol_tol": _positive("desired threshold for the constraint and variable "
                                 "bound violation"),
    "compl_inf_tol": _positive("desired threshold for the complementarity conditions"),
    "acceptable_tol": _positive("\"acceptable\" convergence tolerance (relative)"),
    "acceptable_iter": _count("number of \"acceptable\" iterates before triggering "
                              "termination (0 disables it)"),
    "acceptable_dual_inf_tol": _positive("\"acceptance\" threshold for the dual "
                                         "infeasibility"),
    "acceptable_constr_viol_tol": _positive("\"acceptance\" threshold for the "
                                            "constraint violation"),
    "acceptable_compl_inf_tol": _positive("\"acceptance\" threshold for the "
                                          "complementarity conditions"),
    "acceptable_obj_change_tol": Option(float, "\"acceptance\" stopping criterion "
                                        "based on objective function change"),
    "diverging_iterates_tol": _positive("threshold for maximal value of primal iterates"),
    "mu_strategy": Option(str, "update strategy for the barrier parameter",
                          choices=("monotone", "adaptive")),
    "mu_oracle": Option(str, "oracle for a new barrier parameter in the adaptive "
                        "strategy", choices=("probing", "loqo", "quality-function")),
    "mu_init": _positive("initial value for the barrier parameter"),
    "mu_min": _positive("minimum value for the barrier parameter (adaptive strategy)"),
    "mu_max": _positive("maximum value for the barrier parameter (adaptive strategy)"),
    "bound_push": _positive("desired minimum absolute distance from the initial "
                            "point to bound"),
    "bound_frac": Option(float, "desired minimum relative distance from the initial "
                         "point to bound", low_open=True, high=0.5, high_open=False),
    "slack_bound_push": _positive("desired minimum absolute distance from the initial "
                                  "slack to bound"),
    "slack_bound_frac": Option(float, "desired minimum relative distance from the "
                               "initial slack to bound", low_open=True, high=0.5,
                               high_open=False),
    "bound_relax_factor": Option(float, "factor for initial relaxation of the bounds"),
    "honor_original_bounds": Option(str, "whether final points should be projected "
                                    "into original bounds", choices=_YES_NO),
    "nlp_scaling_method": Option(str, "the technique used for scaling the NLP "
                                 "(equilibration-based loads a library: not offered)",
                                 choices=("gradient-based", "none")),
    "nlp_scaling_max_gradient": _positive("maximum gradient after NLP scaling"),
    "obj_scaling_factor": Option(float, "scaling factor for the objective function",
                                 low=-math.inf),
    "hessian_approximation": Option(str, "what Hessian information is to be used",
                                    choices=("exact", "limited-memory")),
    "limited_memory_max_history": _count("maximum size of the history for the limited "
                                         "quasi-Newton Hessian approximation"),
    "limited_memory_update_type": Option(str, "quasi-Newton update formula for the "
                                         "limited memory approximation",
                                         choices=("bfgs", "sr1")),
    "linear_solver": Option(str, "linear solver used for step computations (the two "
                            "built into CasADi's IPOPT; the others load a library)",
                            choices=("mumps", "spral")),
    "max_soc": _count("maximum number of second order correction trial steps at each "
                      "iteration"),
}

#: IPOPT's options that write, read or load files (refused, as every option
#: outside :data:`OPTIONS` is; named so that the message says why).
FILE_OPTIONS = ("output_file", "file_print_level", "file_append", "option_file_name",
                "hsllib", "pardisolib")


def check_options(options: Mapping[Any, Any], where: str,
                  error: type[BikecoreError]) -> dict[str, Any]:
    """``options`` checked against :data:`OPTIONS`, numbers as ``int`` or ``float``.

    Parameters
    ----------
    options : mapping
        IPOPT option name -> value, from a study's ``[solver]`` table or a caller.
    where : str
        How messages name them, e.g. ``"study.toml: [solver]"``, ``"IPOPT options"``.
    error : type
        The error class to raise (a study file's, or a caller's).

    Raises
    ------
    BikecoreError
        Of class ``error``, one line: for a key outside :data:`OPTIONS` the
        key, its value and the allowed names; for a bad value the key, the
        value and the type and range or choices it must have.
    """
    out: dict[str, Any] = {}
    for key, value in options.items():
        option = OPTIONS.get(key) if isinstance(key, str) else None
        name = key if isinstance(key, str) and re.fullmatch(r"[A-Za-z0-9_.-]+", key) else show(key)
        if option is None:
            why = (" writes, reads or loads files and is refused"
                   if key in FILE_OPTIONS else " is not allowed")
            raise error(f"{where}: {name} = {show(value)}{why}: allowed are "
                        f"{', '.join(OPTIONS)}")
        checked = option.value(value)
        if checked is None:
            raise error(f"{where}: {name} = {show(value)}: give {option.allowed}, "
                        f"IPOPT's {option.doc}")
        out[key] = checked
    return out


def markdown_table() -> str:
    """:data:`OPTIONS` as the Markdown table of ``docs/design.md``."""
    rows = ["| option | value | what it sets (IPOPT's options documentation) |",
            "| --- | --- | --- |"]
    rows += [f"| `{k}` | {o.allowed} | {o.doc} |" for k, o in OPTIONS.items()]
    return "\n".join(rows) + "\n"
