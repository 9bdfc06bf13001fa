"""Eigenvalues and eigenvectors labelled by mode, followed along speed.

The four eigenvalues of the bicycle are named as in Meijaard et al. (2007),
doi:10.1098/rspa.2007.1857, Section 3: ``weave`` (the oscillatory pair),
``capsize`` (real, lean-dominated) and ``caster`` (large, negative, real and
steer-dominated). Below the speed at which the weave pair is born, its two
members are real: they are still labelled ``weave``, being the same branch.
Real eigenvalues that join no named branch are labelled ``real``, and a
second oscillatory pair, where one exists, ``oscillatory``.

Labels follow the eigenvalues continuously. Real eigenvalues can only meet
where the characteristic polynomial has a double root; those speeds are
known exactly (:mod:`bikecore.speeds`), so between them the real
eigenvalues keep their order, and at each of them exactly two adjacent real
eigenvalues turn into a complex pair or back. Labels are assigned where the
weave pair exists at the weave speed (or at the highest speeds) from the
eigenvectors, and carried through each double root to every other speed.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bikecore import quartic
from bikecore.double_roots import DoubleRoot
from bikecore.model import Linearized, ParameterInput, one_bicycle
from bikecore.parameters.inputs import speed_vector
from bikecore.speeds import CriticalSpeeds, critical_speeds

#: Every label :func:`modes` may give.
MODE_LABELS = ("weave", "capsize", "caster", "real", "oscillatory")


@dataclass(frozen=True)
class Modes:
    """Eigenvalues and eigenvectors at each speed, labelled by mode.

    Attributes
    ----------
    speeds : numpy.ndarray
        Forward speeds, m/s, shape (n,), in the order given.
    eigenvalues : numpy.ndarray
        Complex, shape (n, 4), 1/s. In each row, complex pairs come with
        positive imaginary part first.
    eigenvectors : numpy.ndarray
        Complex, shape (n, 4, 4); ``eigenvectors[k, :, j]`` belongs to
        ``eigenvalues[k, j]``, in the state ``[phi, delta, phi', delta']``,
        scaled so that its ``[phi, delta]`` part has unit norm and its
        largest of those two entries is real and positive.
    labels : numpy.ndarray
        Strings, shape (n, 4): the mode of each eigenvalue.
    critical : CriticalSpeeds
        The critical speeds the labelling was based on.
    """

    speeds: NDArray[np.float64]
    eigenvalues: NDArray[np.complex128]
    labels: NDArray[np.str_]
    critical: CriticalSpeeds
    #: The bicycle, for the eigenvectors (computed on first use).
    linearized: Linearized = field(repr=False, compare=False)

    @functools.cached_property
    def eigenvectors(self) -> NDArray[np.complex128]:
        """Complex, (n, 4, 4); column ``j`` of ``[k]`` belongs to ``eigenvalues[k, j]``."""
        vecs = _normalize(quartic.vectors(self.linearized, self.speeds, self.eigenvalues))
        # Complex pairs of a real matrix: exact conjugates.
        second = np.zeros(self.eigenvalues.shape, dtype=bool)
        second[:, 1:] = (self.eigenvalues[:, 1:].imag < 0) & (
            self.eigenvalues[:, 1:] == np.conj(self.eigenvalues[:, :-1]))
        rows, cols = np.nonzero(second)
        vecs[rows, :, cols] = np.conj(vecs[rows, :, cols - 1])
        return vecs

    def branches(self) -> tuple[list[str], NDArray[np.complex128]]:
        """The eigenvalues as continuous branches over the speeds, by mode.

        Returns the label of each branch and an array (n, k) whose column
        ``j`` is that mode's ``m``-th eigenvalue at each speed (``m`` counting
        the branches with the same label; NaN where the mode has fewer
        members). With the speeds in increasing order the columns are
        continuous: labels follow the eigenvalues through every double root,
        and a pair's first member (positive imaginary part) continues the
        lower of the two reals it is born from.
        """
        counts: dict[str, int] = {}
        for row in self.labels:
            for label in set(row):
                counts[label] = max(counts.get(label, 0), int(np.sum(row == label)))
        names = [label for label in MODE_LABELS for _ in range(counts.get(label, 0))]
        out = np.full((self.speeds.size, len(names)), np.nan + 0j)
        start = 0
        for label in MODE_LABELS:
            m = counts.get(label, 0)
            if m:
                for k in range(self.speeds.size):
                    vals = self.eigenvalues[k, self.labels[k] == label]
                    out[k, start:start + vals.size] = vals
                start += m
        return names, out

    def of(self, label: str) -> NDArray[np.complex128]:
        """Eigenvalues with ``label`` at each speed, NaN where absent, (n, 2)."""
        out = np.full((self.speeds.size, 2), np.nan + 0j)
        for k in range(self.speeds.size):
            vals = self.eigenvalues[k, self.labels[k] == label][:2]
            out[k, :vals.size] = vals
        return out


def modes(p: ParameterInput, speeds: ArrayLike) -> Modes:
    """Return eigenvalues and eigenvectors labelled by mode at each speed.

    Parameters
    ----------
    p : mapping or array_like
        Benchmark parameters of one bicycle.
    speeds : float or array_like
        Forward speeds, m/s, in any order; at least one. At a negative speed
        (riding backwards) the eigenvalues are those at ``|v|`` negated, since
        ``P(s, -v) = P(-s, v)``, and each keeps its mode's label.

    Returns
    -------
    Modes

    Examples
    --------
    >>> import bikecore
    >>> m = modes(bikecore.benchmark_parameters(), [0.0, 5.0])
    >>> [str(x) for x in m.labels[1]]
    ['caster', 'capsize', 'weave', 'weave']
    """
    lin = one_bicycle(p)
    v_given = speed_vector(speeds)
    # P(s, -v) = P(-s, v): at a negative speed the eigenvalues are those at
    # |v|, negated, and the modes are those at |v|.
    v = np.abs(v_given)
    crit = critical_speeds(lin)
    # The polynomial's coefficients as the critical speeds computed them.
    vals = quartic.quartic_roots(quartic.characteristic_at(crit.coefficients, v))
    events = sorted(d.speed for d in crit.double_roots)
    edges = np.array([-math.inf] + events + [math.inf])

    # Structure (number of complex pairs) of each interval between events.
    reps = [_representative(lo, hi) for lo, hi in zip(edges[:-1], edges[1:])]
    n_pairs = [_count_pairs(r) for r in np.linalg.eigvals(lin.state_matrices(reps))]
    # Rank-ordered labels of each interval: reals ascending, then pairs.
    interval_labels = _interval_labels(lin, crit, events, reps, n_pairs)

    out_vals = np.empty_like(vals)
    out_labels = np.empty(vals.shape, dtype="<U11")
    which = np.searchsorted(edges, v, side="right") - 1
    for i in np.unique(which):
        rows = _rows(np.flatnonzero(which == i))
        order = _canonical_orders(vals[rows], n_pairs[i])
        out_vals[rows] = vals[rows][np.arange(order.shape[0])[:, None], order]
        out_labels[rows] = interval_labels[i]
        # Real eigenvalues: drop the round-off imaginary parts.
        n_real = 4 - 2 * n_pairs[i]
        out_vals[rows, :n_real] = out_vals[rows, :n_real].real
        # Complex pairs of a real matrix are exact conjugates.
        for j in range(n_real, 4, 2):
            z = 0.5 * (out_vals[rows, j] + np.conj(out_vals[rows, j + 1]))
            out_vals[rows, j], out_vals[rows, j + 1] = z, np.conj(z)
    _mirror(out_vals, out_labels, v_given < 0)
    return Modes(v_given, out_vals, out_labels, crit, lin)


def _rows(index: NDArray[np.intp]) -> NDArray[np.intp] | slice:
    """``index`` as a slice where it is a run of consecutive rows (speeds in order).

    Rows selected by a slice are views, which cost far less than a gather.
    """
    if index.size and index[-1] - index[0] + 1 == index.size:
        return slice(int(index[0]), int(index[-1]) + 1)
    return index


def _mirror(vals: NDArray[np.complex128], labels: NDArray[np.str_],
            rows: NDArray[np.bool_]) -> None:
    """Negate the eigenvalues of ``rows`` (negative speeds), keeping each row's order.

    Reals stay ascending and each pair keeps its positive imaginary part first,
    the labels travelling with their eigenvalues.
    """
    for k in np.flatnonzero(rows):
        row = -vals[k]
        row = np.where(row.imag == 0, row.real + 0j, row)  # no -0 imaginary parts
        order = _canonical_order(row, _count_pairs(row))
        vals[k], labels[k] = row[order], labels[k][order]


def _representative(lo: float, hi: float) -> float:
    if math.isinf(lo) and math.isinf(hi):
        return 5.0
    if math.isinf(lo):
        return max(hi - 1.0, hi / 2) if hi > 0 else hi - 1.0
    if math.isinf(hi):
        return lo + 1.0 + abs(lo)
    return 0.5 * (lo + hi)


def _count_pairs(row: NDArray[np.complex128]) -> int:
    scale = max(1.0, float(np.abs(row).max()))
    return int(np.sum(np.abs(row.imag) > 1e-9 * scale) // 2)


def _canonical_orders(rows: NDArray[np.complex128], n_pairs: int) -> NDArray[np.intp]:
    """Reals ascending first, then complex pairs (positive imaginary first).

    ``rows`` has shape (m, 4) and ``n_pairs`` complex pairs in every row.
    """
    # Row r's entries by an index array: what np.take_along_axis(x, i, axis=1)
    # gives, by plain indexing (which costs less for these small rows).
    r = np.arange(rows.shape[0])[:, None]
    by_imag = np.argsort(-np.abs(rows.imag), axis=1, kind="stable")
    cplx, real = by_imag[:, :2 * n_pairs], by_imag[:, 2 * n_pairs:]
    real = real[r, np.argsort(rows.real[r, real], axis=1, kind="stable")]
    if n_pairs:
        # Pairs by ascending real part (rounded, so a pair stays together),
        # each with its positive imaginary member first.
        vals = rows[r, cplx]
        cplx = cplx[r, np.lexsort((-vals.imag, np.round(vals.real, 9)), axis=1)]
    return np.concatenate([real, cplx], axis=1)


def _canonical_order(row: NDArray[np.complex128], n_pairs: int) -> NDArray[np.intp]:
    """:func:`_canonical_orders` for a single row."""
    return _canonical_orders(row[None, :], n_pairs)[0]


def _normalize(vecs: NDArray[np.complex128]) -> NDArray[np.complex128]:
    """Scale eigenvectors (columns of each (4, 4) block) as :class:`Modes` says."""
    q = vecs[..., :2, :]
    big = np.argmax(np.abs(q), axis=-2)[..., None, :]
    top = np.take_along_axis(q, big, axis=-2)
    norm = np.linalg.norm(q, axis=-2, keepdims=True)
    scale = np.conj(top) / np.abs(top) / norm
    return vecs * scale


def _reference_labels(lin: Linearized, speed: float, n_pairs: int) -> list[str]:
    """Labels at one speed, from the eigenvectors.

    Capsize is the most lean-dominated real eigenvalue, caster the most
    steer-dominated of the other reals; then the pairs.
    """
    vals, vecs = np.linalg.eig(lin.state_matrices([speed])[0])
    order = _canonical_order(vals, n_pairs)
    vecs = vecs[:, order]
    n_real = 4 - 2 * n_pairs
    names = ["real"] * n_real
    if n_real:
        share = np.abs(vecs[0, :n_real]) / (np.abs(vecs[0, :n_real])
                                            + np.abs(vecs[1, :n_real]))
        capsize = int(np.argmax(share))
        names[capsize] = "capsize"
        rest = [j for j in range(n_real) if j != capsize]
        if rest:
            names[min(rest, key=lambda j: share[j])] = "caster"
    pair_names = ["weave", "oscillatory"][:n_pairs]
    return names + [x for name in pair_names for x in (name, name)]


def _merge_index(lin: Linearized, reals: int, root: DoubleRoot, sign: float) -> int:
    """Index of the lower of the two adjacent reals meeting at ``root``.

    ``reals`` real eigenvalues exist just to the ``sign`` side of the
    double root; they are ranked in ascending order.
    """
    speed = root.speed
    probe = speed + sign * 1e-6 * max(1.0, speed)
    row = np.linalg.eigvals(lin.state_matrices([probe])[0])
    row = np.sort(row[np.argsort(np.abs(row.imag), kind="stable")][:reals].real)
    at = root.eigenvalue
    gaps = [abs(row[j] - at) + abs(row[j + 1] - at) for j in range(reals - 1)]
    return int(np.argmin(gaps))


def _carry(lin: Linearized, src: list[str], ns: int, nd: int, root: DoubleRoot,
           upward: bool) -> list[str]:
    """Labels carried across the double root ``root``.

    From ``src`` (with ``ns`` reals) to the neighbouring interval with
    ``nd`` reals, going up or down in speed.
    """
    src_real, src_pairs = src[:ns], src[ns:]
    sign = 1 if upward else -1
    if nd == ns + 2:  # a pair on the known side is two reals here
        pair, others = src_pairs[:2], src_pairs[2:]
        j = _merge_index(lin, nd, root, sign)
        return src_real[:j] + [pair[0], pair[0]] + src_real[j:] + others
    if nd == ns - 2:  # two reals on the known side are a pair here
        j = _merge_index(lin, ns, root, -sign)
        name = src_real[j]
        return src_real[:j] + src_real[j + 2:] + [name, name] + src_pairs
    return list(src)


def _interval_labels(lin: Linearized, crit: CriticalSpeeds, events: list[float],
                     reps: list[float], n_pairs: list[int]) -> list[list[str]]:
    n = len(reps)
    # Reference interval: the one holding the weave speed, else the one
    # with a complex pair at the highest speed, else the highest speeds.
    ref = n - 1
    if crit.weave is not None:
        ref = int(np.searchsorted(events, crit.weave, side="right"))
    else:
        with_pair = [i for i in range(n) if n_pairs[i] > 0]
        if with_pair:
            ref = with_pair[-1]
    labels: dict[int, list[str]] = {ref: _reference_labels(lin, reps[ref], n_pairs[ref])}
    roots = {d.speed: d for d in crit.double_roots}
    # Downward and upward from the reference interval.
    for i in list(range(ref - 1, -1, -1)) + list(range(ref + 1, n)):
        known = i + 1 if i < ref else i - 1
        event = events[i] if i < ref else events[i - 1]
        labels[i] = _carry(lin, labels[known], 4 - 2 * n_pairs[known], 4 - 2 * n_pairs[i],
                           roots[event], upward=i > ref)
    return [labels.get(i, ["real"] * 4) for i in range(n)]
