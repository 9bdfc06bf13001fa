"""The problem builder: a study's CasADi expressions, NLP and square system.

The unknowns are the design ``x`` (the free variables) and the auxiliary
``y`` (the weave speeds, capsize speeds and eigenvalues, real and imaginary
parts, that the study uses), tied by one defining equation each,
``G(x, y) = 0``: the Hurwitz condition
``H(p(x), v) = (a3 a2 a1 - a4 a1**2 - a0 a3**2) / v**2`` for a weave speed
(kept on a Hopf crossing by ``a1 / a3 >= OMEGA2_MIN``), ``a0(p(x), v)`` for
a capsize speed, ``Re P(s, v), Im P(s, v)`` for an eigenvalue, with ``a_k``
the coefficients of ``P(s, v) = det(M s**2 + v C1 s + g K0 + v**2 K2)``
(:func:`bikecore.polynomial.characteristic_expressions`). Every number of
the study that enters them (the reference bicycle's quantities, the
configurations' benchmark parameters, the couplings' offsets, the terms'
weights and targets, the equality constraints' values;
:mod:`bikecore.design.shape`) is an input of the functions, so they are
made once per study shape (:func:`functions_of`) and shared by every study
of that shape, whatever its bicycles; the expressions are those of
:mod:`bikecore.design.expressions`. What Newton's method and every result
need (the square system, the reduced objective) is compiled and stored on
disk the first time, for a shape that has a square system
(:mod:`bikecore.design.store`; building it takes about 30 ms, loading it
about 1 ms), the rest (the IPOPT NLP and solver, the
other derivatives) is built from the expressions when first asked for.
:func:`problem_of` adds a study's numbers and bounds (cached apart from
the study). The solvers of :mod:`bikecore.design.solvers` use these
functions and pass the study's numbers at call time.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from bikecore.design import store
from bikecore.design.cache import per_study
from bikecore.design.expressions import Expressions, Numbers, Symbols, expressions
from bikecore.design.measure import State
from bikecore.design.shape import Shape, number_labels, shape_of, study_numbers
from bikecore.design.study import Quantity, Study

#: Studies of this many different shapes keep their built functions (least
#: recently used first out).
SHAPES_KEPT = 32

#: Lower bound on ``a1 / a3`` (the squared weave frequency, (rad/s)**2) that
#: keeps a weave-speed variable on a Hopf crossing rather than a real pair.
OMEGA2_MIN = 1e-6

#: Bounds of a speed variable, m/s: above 1e-2, below ``crossings.MAX_SPEED``.
_MIN_SPEED = 1e-2


#: The fields of :class:`Functions` that describe its functions' inputs and
#: outputs, stored with them on disk (:mod:`bikecore.design.store`).
LAYOUT = ("n_x", "n_y", "n_branch", "n_equalities", "n_ref", "number_labels", "y_labels",
          "y_keys", "n_residuals")


class Built:
    """A shape's expressions, and the functions of them that only some solvers need.

    The IPOPT NLP (``nlp``), the objective's derivatives (``derivatives``,
    ``objective_fn``) and the defining equations' Jacobian in y
    (``jac_G_y``) are made when first asked for.
    """

    def __init__(self, e: Expressions) -> None:
        self.expressions = e
        self.symbols = e.symbols
        self.q_sx = e.q_sx
        self.weave_jac = e.unknowns.weave_jac

    @functools.cached_property
    def nlp(self) -> dict[str, Any]:
        """The NLP (:func:`_nlp`)."""
        return _nlp(self.symbols)

    @functools.cached_property
    def derivatives(self) -> ca.Function:
        """f, its gradient, G, its Jacobian and the Lagrangian's Hessian, in w = [x; y]."""
        s = self.symbols
        w = ca.vertcat(s.x, s.y)
        lam, hess = _lagrangian_hessian(s)
        return ca.Function(
            "design_objective_derivatives", [s.x, s.y, s.r, lam],
            [s.f, ca.jacobian(s.f, w).T, s.G, ca.jacobian(s.G, w), hess],
            ["x", "y", "numbers", "lam_G"], ["f", "grad_f", "G", "jac_G", "hess_L"])

    @functools.cached_property
    def objective_fn(self) -> ca.Function:
        """The objective f(x, y, numbers)."""
        s = self.symbols
        return ca.Function("design_objective", [s.x, s.y, s.r], [s.f],
                           ["x", "y", "numbers"], ["f"])

    @functools.cached_property
    def jac_G_y(self) -> ca.Function:
        """dG/dy (x, y, numbers)."""
        s = self.symbols
        return ca.Function("defining_equations_jac_y", [s.x, s.y, s.r],
                           [ca.jacobian(s.G, s.y)], ["x", "y", "numbers"], ["jac_G_y"])


class Symbolic:
    """A shape's symbolic build (:class:`Built`), made when first needed and kept."""

    def __init__(self, shape: Shape, built: Built | None = None) -> None:
        self.shape = shape
        self._built = built

    def get(self) -> Built:
        """The build, made now if it was not."""
        if self._built is None:
            self._built = Built(expressions(self.shape))
        return self._built


@dataclass
class Functions:
    """CasADi functions of a study shape: design x, auxiliary y, equations G.

    Everything is in the variables' own units; the NLP scales x and G by
    parameters. Every function takes the study's numbers (``numbers``:
    ``n_ref`` values of the reference's quantities, then those
    ``number_labels`` names, :mod:`bikecore.design.shape`). ``square`` is the
    square system's function, or None if the study is not one, and
    ``reduced`` the objective with its gradient and Hessian in x alone:
    what Newton's method and every result need, built from the expressions
    or loaded from disk (:mod:`bikecore.design.store`). The rest
    (``nlp``, ``q_sx``, ``weave_jac``, ``derivatives``, ``objective_fn``,
    ``jac_G_y``) comes from the symbolic build, made the first time one of
    them is asked for (``symbolic``); ``solvers`` keeps the IPOPT solvers
    built, by options.
    """

    n_x: int
    n_y: int
    n_branch: int
    n_equalities: int
    n_ref: int
    number_labels: list[str]
    y_labels: list[str]
    y_keys: list[tuple]
    reduced: ca.Function
    symbolic: Symbolic
    square: Callable[[Any], Any] | None = None
    n_residuals: int = 0
    solvers: dict[tuple, ca.Function] = field(default_factory=dict)

    @property
    def q_sx(self) -> Callable[[Quantity], Any]:
        """A quantity's expression (SX, or an (re, im) pair)."""
        return self.symbolic.get().q_sx

    @property
    def weave_jac(self) -> dict[str, ca.Function]:
        """Configuration -> the Hurwitz condition with its derivatives in x and v."""
        return self.symbolic.get().weave_jac

    @property
    def derivatives(self) -> ca.Function:
        """See :attr:`Built.derivatives`."""
        return self.symbolic.get().derivatives

    @property
    def objective_fn(self) -> ca.Function:
        """See :attr:`Built.objective_fn`."""
        return self.symbolic.get().objective_fn

    @property
    def jac_G_y(self) -> ca.Function:
        """See :attr:`Built.jac_G_y`."""
        return self.symbolic.get().jac_G_y

    @property
    def nlp(self) -> dict[str, Any]:
        """See :attr:`Built.nlp`."""
        return self.symbolic.get().nlp

    def solver(self, options: Mapping[str, Any]) -> ca.Function:
        """IPOPT on the NLP with ``options`` (built once per set of options)."""
        key = tuple(sorted(options.items()))
        if key not in self.solvers:
            opts: dict[str, Any] = {"print_time": False, "error_on_fail": False,
                                    "ipopt": dict(options)}
            self.solvers[key] = ca.nlpsol("design", "ipopt", self.nlp, opts)
        return self.solvers[key]


@dataclass(kw_only=True)
class Problem(Functions):
    """A study's problem: its shape's functions (shared), its numbers and bounds.

    ``fixed`` are the study's numbers after the reference's
    (:meth:`numbers` puts them together); the bounds are in the variables'
    own units (``w_lower``, ``w_upper``) and scaled for the NLP.
    """

    fixed: NDArray
    x_scale: NDArray
    w_lower: NDArray
    w_upper: NDArray
    lbx: NDArray
    ubx: NDArray
    lbg: NDArray
    ubg: NDArray

    def numbers(self, ref: Sequence[float] | None = None) -> NDArray:
        """The functions' ``numbers`` input: the reference's values (0 if None), then ``fixed``."""
        r = np.zeros(self.n_ref) if ref is None else np.asarray(ref, dtype=float)
        return np.concatenate([r, self.fixed])


def _lagrangian_hessian(s: Symbols) -> tuple[ca.SX, ca.SX]:
    """The multipliers' symbols and the Hessian of ``L = f + lam^T G`` in w = [x; y]."""
    lam = ca.SX.sym("lam_G", s.y.shape[0])
    L = s.f + ca.dot(lam, s.G) if s.y.shape[0] else s.f
    return lam, ca.hessian(L, ca.vertcat(s.x, s.y))[0]


def _reduced(s: Symbols) -> ca.Function:
    """The objective, its gradient and Hessian reduced to x alone (see evaluation).

    ``lam`` and ``Z`` from the symbolic solution of the (small,
    block-diagonal) ``G_y``. One input and one output, ``[x; y; numbers] ->
    [f; grad; vec(hess)]``.
    """
    x, y, f, G = s.x, s.y, s.f, s.G
    n = x.shape[0]
    w = ca.vertcat(x, y)
    lam, hess = _lagrangian_hessian(s)
    jac_G = ca.jacobian(G, w)
    grad_f = ca.jacobian(f, w).T
    if y.shape[0]:
        Gx, Gy = jac_G[:, :n], jac_G[:, n:]
        lam_red = -ca.solve(Gy.T, grad_f[n:])
        Z = ca.vertcat(ca.SX.eye(n), -ca.solve(Gy, Gx))
        g_red = grad_f[:n] + Gx.T @ lam_red
        h_red = Z.T @ ca.substitute(hess, lam, ca.densify(lam_red)) @ Z
    else:
        g_red, h_red = grad_f, hess
    return ca.Function(
        "design_reduced_derivatives", [ca.vertcat(x, y, s.r)],
        [ca.vertcat(f, g_red, ca.vec(h_red))], ["x_y_numbers"], ["f_grad_hess"])


def _nlp(s: Symbols) -> dict[str, Any]:
    """The NLP: variables, parameters, objective and constraints.

    Variables ``z = [x / x_scale; y]``, parameters ``[x_scale; G_scale; numbers]``,
    constraints ``[G * G_scale; a1/a3; C]``.
    """
    n, n_y = s.x.shape[0], s.y.shape[0]
    x_scale = ca.SX.sym("x_scale", n)
    g_scale = ca.SX.sym("G_scale", n_y)
    z_x = ca.SX.sym("z_x", n)
    z = ca.vertcat(z_x, s.y)

    def sub(e: ca.SX) -> ca.SX:
        return ca.substitute(e, s.x, x_scale * z_x)

    g_all = ca.vertcat(s.G * g_scale, s.B, s.C)
    return {"x": z, "p": ca.vertcat(x_scale, g_scale, s.r), "f": sub(s.f), "g": sub(g_all)}


def _y_lower(key: tuple) -> float:
    return _MIN_SPEED if key[0] in ("weave_speed", "capsize_speed") else -np.inf


def _y_upper(key: tuple) -> float:
    from bikecore.crossings import MAX_SPEED

    return MAX_SPEED if key[0] in ("weave_speed", "capsize_speed") else np.inf


def _bounds(study: Study, fns: Functions) -> dict[str, Any]:
    """Bounds, in the variables' own units (w) and scaled for the NLP (x, g)."""
    n, n_y, n_branch = len(study.variables), fns.n_y, fns.n_branch
    x_scale = np.array([v.scale for v in study.variables])
    w_lower = np.concatenate([[v.lower for v in study.variables],
                              [_y_lower(key) for _, key in fns.y_keys]])
    w_upper = np.concatenate([[v.upper for v in study.variables],
                              [_y_upper(key) for _, key in fns.y_keys]])
    lbx, ubx = w_lower.copy(), w_upper.copy()
    lbx[:n] /= x_scale
    ubx[:n] /= x_scale
    lbg = np.concatenate([np.zeros(n_y), np.full(n_branch, OMEGA2_MIN),
                          [c.lower for c in study.constraints]])
    ubg = np.concatenate([np.zeros(n_y), np.full(n_branch, np.inf),
                          [c.upper for c in study.constraints]])
    return {"x_scale": x_scale, "w_lower": w_lower, "w_upper": w_upper,
            "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}


def _square_system(shape: Shape, s: Symbols, q_sx: Callable[[Quantity], Any],
                   nums: Numbers) -> tuple[Any, int]:
    """The square system's function and its number of residuals, or (None, 0).

    When the objective is a sum of squared residuals (targets) and these,
    with any equality constraints, are as many as the free variables, an
    exact match solves ``[G; residuals; equalities] = 0``, square in
    ``w = [x; y]``. One input and one output, ``[w; numbers] -> [R;
    vec(dR/dw) (by columns); a1/a3]``: the call from Python is the solver's
    overhead.
    """
    per_term = [t.residuals(q_sx, nums.ref) for t in nums.objective]
    if any(t is None for t in per_term) or len(shape.equalities) != len(shape.constraints):
        return None, 0
    residuals = [e for t in per_term if t is not None for e in t]
    residuals += [q_sx(q) - value for q, value in zip(shape.equalities, nums.equalities)]
    n = s.x.shape[0]
    if not n or len(residuals) != n:
        return None, 0
    w = ca.vertcat(s.x, s.y)
    R = ca.vertcat(s.G, *residuals)
    fn = ca.Function("design_square_system", [ca.vertcat(w, s.r)],
                     [ca.vertcat(R, ca.vec(ca.jacobian(R, w)), s.B)],
                     ["w_numbers"], ["R_jac_branch"])
    return fn, len(residuals)


def build_functions(shape: Shape) -> Functions:
    """Build the CasADi functions of a study shape (use :func:`functions_of`, which keeps them)."""
    e = expressions(shape)
    s, u, nums = e.symbols, e.unknowns, e.numbers
    square, n_residuals = _square_system(shape, s, e.q_sx, nums)
    return Functions(n_x=s.x.shape[0], n_y=s.y.shape[0], n_branch=len(u.branch),
                     n_equalities=len(shape.equalities),
                     n_ref=nums.vector.shape[0] - len(number_labels(shape)),
                     number_labels=number_labels(shape), y_labels=u.labels, y_keys=u.keys,
                     reduced=_reduced(s), symbolic=Symbolic(shape, Built(e)), square=square,
                     n_residuals=n_residuals)


def _from_store(shape: Shape, functions: Mapping[str, ca.Function],
                layout: Mapping[str, Any]) -> Functions | None:
    """The functions of an entry on disk, or None if they are not those of ``shape``."""
    try:
        fields_ = {k: layout[k] for k in LAYOUT}
        fields_["y_keys"] = [(cfg, tuple(key)) for cfg, key in layout["y_keys"]]
        fns = Functions(**fields_, reduced=functions[_REDUCED],
                        square=functions.get(_SQUARE), symbolic=Symbolic(shape))
    except (KeyError, TypeError, ValueError):
        return None
    n_numbers = fns.n_ref + len(number_labels(shape))
    expected = {_REDUCED: (fns.n_x + fns.n_y + n_numbers, 1 + fns.n_x + fns.n_x ** 2)}
    if fns.n_residuals:
        m = fns.n_x + fns.n_y
        expected[_SQUARE] = (m + n_numbers, m + m * m + fns.n_branch)
    if set(functions) != set(expected) or fns.number_labels != number_labels(shape) or any(
            (functions[k].numel_in(0), functions[k].numel_out(0)) != v
            for k, v in expected.items()):
        return None
    return fns


#: The names of the stored functions.
_REDUCED, _SQUARE = "design_reduced_derivatives", "design_square_system"


def load_functions(shape: Shape) -> Functions:
    """A shape's functions: compiled, from disk (:mod:`bikecore.design.store`), or built.

    Built where nothing usable is stored (and then stored, if the shape has
    a square system), or nothing is stored at all (no compiler,
    ``BIKECORE_COMPILED=0``): the same numbers either way (the stored C
    evaluates the same operations in the same order).
    """
    path = store.entry(repr(shape))
    if path is not None:
        found = store.read(path)
        fns = _from_store(shape, *found) if found is not None else None
        if fns is not None:
            return fns
    fns = build_functions(shape)
    # Only a square study's solve can do without the symbolic build (IPOPT's
    # NLP needs it), so only its functions are worth compiling.
    if path is not None and isinstance(fns.square, ca.Function):
        store.write(path, [fns.reduced, fns.square], {k: getattr(fns, k) for k in LAYOUT})
    return fns


@functools.lru_cache(maxsize=SHAPES_KEPT)
def functions_of(shape: Shape) -> Functions:
    """The CasADi functions of a study shape, made once (:func:`load_functions`) and kept."""
    return load_functions(shape)


def build_problem(study: Study) -> Problem:
    """A study's problem: its shape's functions with its numbers and bounds.

    Use :func:`problem_of`, which caches it per study; the functions are
    built once per shape (:func:`functions_of`).
    """
    fns = functions_of(shape_of(study))
    shared: dict[str, Any] = {f.name: getattr(fns, f.name) for f in fields(Functions)}
    return Problem(**shared, fixed=study_numbers(study), **_bounds(study, fns))


#: The study's problem, made once per study object and kept apart from it.
problem_of = per_study(build_problem)


def y_vector(study: Study, state: State) -> tuple[NDArray | None, list[str]]:
    """The auxiliary NLP variables at a design, or the quantities that are missing."""
    prob = problem_of(study)
    y, missing = [], []
    for (cfg, key), label in zip(prob.y_keys, prob.y_labels):
        if key[0] == "handling":
            z = state.values[cfg].get(key[:2])
            if z is None or key[2] >= len(z):  # no gains, or a real least stable pole
                missing.append(label.rsplit(".", 1)[0])
                y.append(math.nan)
            else:
                y.append(float(z[key[2]]))
        elif key[0] == "eigenvalue":
            s = state.values[cfg].get(key[:3])
            if s is None:
                missing.append(label.rsplit(".", 1)[0])
                y.append(math.nan)
            else:
                y.append(s.real if key[3] == "real" else s.imag)
        else:
            v = state.values[cfg].get(key)
            if v is None:
                missing.append(label)
            y.append(math.nan if v is None else v)
    return (None if missing else np.array(y)), list(dict.fromkeys(missing))
