"""The dense quadratic program that every controller step solves, and its own re-check.

A :class:`QPProblem` is

    minimise    ½ xᵀ P x + qᵀ x
    subject to  G x ≤ h          (inequality rows, optionally named by ``row_labels``)
                A x = b          (equality rows)
                lb ≤ x ≤ ub      (box bounds)

with dense numpy arrays; any constraint group may be absent (None). ``h`` and ``ub`` may
hold +inf and ``lb`` −inf (that row or bound is then absent); nothing else may be non-finite.

Building a problem is kept apart from solving it (:mod:`graspqp.solvers`), so a step can be
inspected, saved and re-solved by every backend. :meth:`QPProblem.check` is the re-check
that every solver answer must pass before graspqp uses it: it never trusts a solver's
"solved" flag. :func:`soften` turns chosen inequality rows into penalised soft rows so that
conflicting limits still give a feasible problem, and its :class:`SlackMap` reports which
soft rows were violated and by how much.

**Stacked form.** Every problem also carries (:attr:`QPProblem.stacked`) its constraints
as one two-sided block ``lo ≤ C x ≤ up`` with the rows in the order *box, G, A*:
C = [I; G; A] (the identity only when ``lb`` or ``ub`` is given), lo = [lb; −∞; b],
up = [ub; h; b]. The re-check and the fast backends (daqp, osqp) all read this one block,
so it is built once per problem. Multipliers (:class:`QPDuals`) use the same rows:

    P x + q + Cᵀ y = 0,   yᵢ > 0 only where row i is at ``up``, yᵢ < 0 only at ``lo``

(so y ≥ 0 on the rows of G, free on the rows of A, and on the box rows yⱼ > 0 at ub,
yⱼ < 0 at lb: the convention of OSQP, daqp and qpsolvers' ``z_box``).

**Optimality test** (:meth:`QPProblem.check`: the KKT conditions of a convex QP, with
tolerances). Let ``s = max(1, largest finite |entry| of h, b, lb, ub)``. The point passes
when it is feasible, ``max violation ≤ tol.primal · s``, and multipliers y exist with

    ‖P x + q + Cᵀ y‖∞ ≤ tol.optimality · max(‖P x‖∞, ‖q‖∞) + ‖P‖max · tol.primal · s,

where each yᵢ pushes on a side (upper if yᵢ > 0, lower if yᵢ < 0) whose slack σᵢ is small
enough for complementarity: ``|yᵢ| · σᵢ ≤ tol.optimality · (|xᵀPx| + |qᵀx|) + ‖P‖max ·
(tol.primal · s)²`` — a bound on the objective that row could still gain, so the test
certifies the objective to about ``tol.optimality`` relative; an absent side has infinite
slack, so a wrong-sign multiplier never survives. The last term of the first inequality
allows for a point within the primal tolerance of the optimum. The multipliers are the
solver's own, with every multiplier failing the complementarity bound set to 0; if that
leaves the residual too large, or the solver gave none, the best multipliers on the sides
with slack ≤ ``tol.active · s`` are computed by non-negative least squares (equality
multipliers split into two non-negative halves) and tried instead. The test does not check
that P is positive semidefinite (that would cost an eigen-decomposition per step);
:meth:`QPProblem.is_convex` does, on request.

Speed: each numpy call costs ~1-3 µs on the machines this was measured on, so building a
problem and re-checking an answer are written as a handful of whole-array operations on
the stacked form (``benchmarks/perf_solvers.py`` reports both).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any, Iterable, NamedTuple, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidInputError

if TYPE_CHECKING:  # pragma: no cover - typing only
    import qpsolvers

Array = NDArray[np.float64]

__all__ = [
    "QPProblem",
    "StackedRows",
    "QPDuals",
    "QPCheck",
    "Tolerance",
    "Attempt",
    "QPSolution",
    "SlackMap",
    "SoftRowViolation",
    "soften",
]

_add_reduce = np.add.reduce
_HUGE = 1e300  # stands for an infinite slack where 0 · inf would be NaN
_isfinite = math.isfinite


# --------------------------------------------------------------------------- tolerances


@dataclass(frozen=True)
class Tolerance:
    """How far an answer may be from exact before :meth:`QPProblem.check` rejects it.

    All three are relative to the problem's right-hand-side scale
    ``s = max(1, largest finite |entry| of h, b, lb, ub)`` — absolute for step problems
    measured in metres and radians. See the module docstring for the exact test.

    Attributes:
        primal: allowed constraint violation / s.
        optimality: allowed KKT stationarity residual relative to max(‖Px‖∞, ‖q‖∞).
        active: a row side whose slack is ≤ active·s counts as binding: for reporting
            active rows, and for the multipliers the re-check computes itself when the
            solver's fail or are missing.
    """

    primal: float = 1e-7
    optimality: float = 1e-6
    active: float = 1e-6

    def __post_init__(self) -> None:
        for name in ("primal", "optimality", "active"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and _isfinite(value) and value > 0):
                raise InvalidInputError(
                    f"tolerance {name} must be a finite number > 0, got {value!r}", f"tolerance.{name}"
                )

    @classmethod
    def of(cls, value: "Tolerance | float | None") -> "Tolerance":
        """Accept a :class:`Tolerance`, None (the defaults), or one number for all three."""
        if value is None:
            return DEFAULT_TOLERANCE
        if isinstance(value, Tolerance):
            return value
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise InvalidInputError(f"tolerance must be a Tolerance or a number, got {value!r}", "tolerance") from None
        return cls(primal=number, optimality=number, active=number)


DEFAULT_TOLERANCE = Tolerance()


# --------------------------------------------------------------------------- validation helpers

_constants: dict[tuple[float, int], Array] = {}
_identities: dict[int, Array] = {}


def _constant(value: float, size: int) -> Array:
    """A cached read-only array filled with ``value`` (concatenate copies it anyway)."""
    array = _constants.get((value, size))
    if array is None:
        array = np.full(size, value)
        array.flags.writeable = False
        _constants[(value, size)] = array
    return array


def _identity(n: int) -> Array:
    eye = _identities.get(n)
    if eye is None:
        eye = np.eye(n)
        eye.flags.writeable = False
        _identities[n] = eye
    return eye


def _numeric(value: ArrayLike, name: str) -> Array:
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a numeric array, got {type(value).__name__}", name) from None


def _matrix(value: ArrayLike, name: str, cols: int) -> Array:
    array = _numeric(value, name)
    if array.ndim != 2 or array.shape[1] != cols:
        raise InvalidInputError(f"{name} must have shape (m, {cols}), got {array.shape}", name)
    return array


def _vector(value: ArrayLike, name: str, length: int) -> Array:
    array = _numeric(value, name)
    if array.ndim == 2 and 1 in array.shape and array.size == length:
        array = array.reshape(length)  # a column or row vector: a common slip, not an error
    if array.ndim != 1 or array.shape[0] != length:
        raise InvalidInputError(f"{name} must have shape ({length},), got {array.shape}", name)
    return array


def _first_bad(array: Array, allowed_inf: float | None) -> tuple[int, ...] | None:
    bad = np.isnan(array) | (np.isinf(array) & (array != allowed_inf if allowed_inf is not None else True))
    where = np.argwhere(bad)
    return tuple(int(i) for i in where[0]) if where.size else None


def _raise_first_bad(P: Array, q: Array, G: Array | None, h: Array | None, A: Array | None, b: Array | None,
                     lb: Array | None, ub: Array | None) -> None:
    """Say which argument made the fast validation fail (the slow path of __post_init__)."""
    for name, value, allowed in (("P", P, None), ("q", q, None), ("G", G, None), ("A", A, None), ("b", b, None),
                                 ("h", h, math.inf), ("lb", lb, -math.inf), ("ub", ub, math.inf)):
        if value is not None:
            index = _first_bad(value, allowed)
            if index is not None:
                allowed_text = "" if allowed is None else f" ({'+' if allowed > 0 else '-'}inf is allowed there)"
                raise InvalidInputError(
                    f"{name} contains NaN or an infinity{allowed_text}; first bad entry at index {index}", name
                )
    if lb is not None and ub is not None:
        j = int(np.argmax(lb > ub))
        raise InvalidInputError(
            f"lb > ub at index {j} ({lb[j]:.6g} > {ub[j]:.6g}): the bounds are inconsistent; "
            f"the limit builder should clip them before building the QP",
            "lb",
        )
    raise InvalidInputError("the problem data failed validation", None)  # pragma: no cover - unreachable


# --------------------------------------------------------------------------- the problem


def _stack(P: Array, q: Array, G: Array | None, h: Array | None, A: Array | None, b: Array | None,
           lb: Array | None, ub: Array | None) -> tuple[Array, Array, Array, int, int, int]:
    """(M = [P; qᵀ; C], lo, up, n_box, n_ineq, n_eq) of converted arrays (:class:`StackedRows`)."""
    n = P.shape[0]
    m = 0 if G is None else G.shape[0]
    p = 0 if A is None else A.shape[0]
    n_box = n if (lb is not None or ub is not None) else 0
    blocks, lows, ups = [P, q[None, :]], [], []
    if n_box:
        blocks.append(_identity(n))
        lows.append(lb if lb is not None else _constant(-math.inf, n))
        ups.append(ub if ub is not None else _constant(math.inf, n))
    if m:
        blocks.append(G)
        lows.append(_constant(-math.inf, m))
        ups.append(h)
    if p:
        blocks.append(A)
        lows.append(b)
        ups.append(b)
    M = np.concatenate(blocks)
    lo = np.concatenate(lows) if lows else np.empty(0)
    up = np.concatenate(ups) if ups else np.empty(0)
    return M, lo, up, n_box, m, p


class StackedRows(NamedTuple):
    """All constraints of a problem as ``lo ≤ C x ≤ up`` (rows: box, G, A), plus [P; qᵀ; C].

    Attributes:
        M: (n + 1 + k, n) the matrix [P; qᵀ; C], so that one product gives (P x, qᵀx, C x).
        C: (k, n) view of M's constraint rows.
        lo, up: (k,) the row bounds.
        n_box: number of box rows (n if lb or ub is given, else 0).
        n_ineq: number of rows of G.
        n_eq: number of rows of A.
    """

    M: Array
    C: Array
    lo: Array
    up: Array
    n_box: int
    n_ineq: int
    n_eq: int


@dataclass(eq=False, frozen=True)
class QPProblem:
    """minimise ½ xᵀPx + qᵀx  s.t.  G x ≤ h,  A x = b,  lb ≤ x ≤ ub  (dense arrays).

    Arguments are converted to float arrays and validated on construction: a bad shape,
    NaN, an asymmetric P, −inf in ``h`` or ``ub``, +inf in ``lb``, or ``lb > ub`` raises
    :class:`~graspqp.errors.InvalidInputError` naming the argument. ``G`` needs ``h`` (and
    ``A`` needs ``b``); ``lb`` and ``ub`` may be given alone. Treat a problem as immutable
    (use :meth:`replace`): its stacked form is built once, on construction.

    Attributes:
        P: (n, n) symmetric positive semidefinite cost matrix.
        q: (n,) linear cost.
        G, h: (m, n) and (m,) inequality rows G x ≤ h, or None.
        A, b: (p, n) and (p,) equality rows A x = b, or None.
        lb, ub: (n,) box bounds, or None.
        row_labels: one name per row of G (e.g. ``"collision:palm/object"``), used to
            report binding and violated rows; ``"G[i]"`` when not given.
    """

    P: Array
    q: Array
    G: Array | None = None
    h: Array | None = None
    A: Array | None = None
    b: Array | None = None
    lb: Array | None = None
    ub: Array | None = None
    row_labels: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        # Kept to a handful of numpy calls (each costs ~1-2 µs): this runs every control step.
        P = _numeric(self.P, "P")
        if P.ndim != 2 or P.shape[0] != P.shape[1] or P.shape[0] == 0:
            raise InvalidInputError(f"P must be a square (n, n) array with n >= 1, got shape {P.shape}", "P")
        n = P.shape[0]
        q = _vector(self.q, "q", n)
        G = h = A = b = lb = ub = None
        if (self.G is None) != (self.h is None):
            raise InvalidInputError("G and h must be given together (or both None)", "G" if self.G is None else "h")
        if self.G is not None:
            G = _matrix(self.G, "G", n)
            h = _vector(self.h, "h", G.shape[0])
        if (self.A is None) != (self.b is None):
            raise InvalidInputError("A and b must be given together (or both None)", "A" if self.A is None else "b")
        if self.A is not None:
            A = _matrix(self.A, "A", n)
            b = _vector(self.b, "b", A.shape[0])
        if self.lb is not None:
            lb = _vector(self.lb, "lb", n)
        if self.ub is not None:
            ub = _vector(self.ub, "ub", n)
        labels = None
        if self.row_labels is not None:
            labels = (self.row_labels,) if isinstance(self.row_labels, str) else tuple(self.row_labels)
            rows = 0 if G is None else G.shape[0]
            if len(labels) != rows:
                raise InvalidInputError(f"row_labels needs one label per row of G ({rows}), got {len(labels)}", "row_labels")
            if not all(isinstance(label, str) for label in labels):
                raise InvalidInputError("row_labels must be strings", "row_labels")

        M, lo, up, n_box, m, p = _stack(P, q, G, h, A, b, lb, ub)

        # Two reductions validate everything: [P; q; G; A] must be finite, and
        # min(up - lo) >= 0 fails (is NaN or negative) exactly when a bound is NaN, b is
        # infinite, h or ub holds -inf, lb holds +inf, or lb > ub. Only then do we pay
        # for finding which argument it was.
        if lo.size:
            with np.errstate(invalid="ignore"):  # inf - inf only for invalid input, reported below
                bounds_ok = float((up - lo).min()) >= 0.0
        else:
            bounds_ok = True
        if not (bounds_ok and _isfinite(float(_add_reduce(M, axis=None)))):
            _raise_first_bad(P, q, G, h, A, b, lb, ub)
        if (P != P.T).any():
            asymmetry = float(np.max(np.abs(P - P.T)))
            if asymmetry > 1e-10 * max(1.0, float(np.max(np.abs(P)))):
                raise InvalidInputError(f"P must be symmetric; max |P - Pᵀ| = {asymmetry:.3g} (pass (P + P.T) / 2)", "P")
            M[:n] = 0.5 * (P + P.T)  # rounding-level asymmetry: solvers disagree on which half they read
        self._set(M, lo, up, n_box, m, p, G, h, A, b, lb, ub, labels)

    def _set(self, M: Array, lo: Array, up: Array, n_box: int, m: int, p: int, G: Array | None, h: Array | None,
             A: Array | None, b: Array | None, lb: Array | None, ub: Array | None,
             labels: tuple[str, ...] | None) -> None:
        n = M.shape[1]
        setattr_ = object.__setattr__
        setattr_(self, "P", M[:n])
        setattr_(self, "q", M[n])
        setattr_(self, "G", G)
        setattr_(self, "h", h)
        setattr_(self, "A", A)
        setattr_(self, "b", b)
        setattr_(self, "lb", lb)
        setattr_(self, "ub", ub)
        setattr_(self, "row_labels", labels)
        setattr_(self, "stacked", StackedRows(M, M[n + 1 :], lo, up, n_box, m, p))

    @classmethod
    def trusted(
        cls,
        P: Array,
        q: Array,
        G: Array | None = None,
        h: Array | None = None,
        *,
        lb: Array | None = None,
        ub: Array | None = None,
        row_labels: tuple[str, ...] | None = None,
    ) -> "QPProblem":
        """The same problem as ``QPProblem(P, q, G, h, lb=lb, ub=ub, row_labels=row_labels)``,
        built without validating its arguments (no equality rows).

        Only for arrays a graspqp builder made itself: float64 arrays of the right
        shapes, P symmetric up to rounding, ``row_labels`` a tuple with one string per row
        of G. Their conversions and shape checks are skipped (about half of the
        constructor's cost, ~10 µs on a step QP); the two reductions that catch bad
        *values* still run — NaN or infinite P, q, G, NaN or −inf in h, lb > ub — and on
        failure the validating constructor is called, which raises its usual
        :class:`~graspqp.errors.InvalidInputError`. A rounding-level asymmetric P is
        symmetrized the same way, so the stacked form is identical; nothing changes for
        the solvers or for the re-check of their answers, which every solve still runs.
        """
        M, lo, up, n_box, m, p = _stack(P, q, G, h, None, None, lb, ub)
        with np.errstate(invalid="ignore"):
            bounds_ok = float((up - lo).min()) >= 0.0 if lo.size else True
        if not (bounds_ok and _isfinite(float(_add_reduce(M, axis=None)))):
            return cls(P, q, G, h, lb=lb, ub=ub, row_labels=row_labels)  # raises, naming the argument
        if (P != P.T).any():
            return cls(P, q, G, h, lb=lb, ub=ub, row_labels=row_labels)  # the constructor's symmetry check
        self = object.__new__(cls)
        self._set(M, lo, up, n_box, m, p, G, h, None, None, lb, ub, row_labels)
        return self

    stacked: StackedRows = field(init=False, repr=False)

    # ------------------------------------------------------------------ sizes and names

    @property
    def n(self) -> int:
        """Number of variables."""
        return self.P.shape[0]

    @property
    def n_ineq(self) -> int:
        """Number of rows of G (0 if none)."""
        return self.stacked.n_ineq

    @property
    def n_eq(self) -> int:
        """Number of rows of A (0 if none)."""
        return self.stacked.n_eq

    @cached_property
    def labels(self) -> tuple[str, ...]:
        """The name of each row of G: ``row_labels``, or ``"G[i]"``."""
        if self.row_labels is not None:
            return self.row_labels
        return tuple(f"G[{i}]" for i in range(self.n_ineq))

    @cached_property
    def stacked_labels(self) -> tuple[str, ...]:
        """The name of each stacked row: ``"x[j]"`` (box), the G labels, ``"A[k]"``."""
        box = tuple(f"x[{j}]" for j in range(self.stacked.n_box))
        return box + self.labels + tuple(f"A[{k}]" for k in range(self.n_eq))

    @cached_property
    def _scales(self) -> tuple[float, float, float]:
        # (rhs scale s, max |P_ij|, max |q_i|) in a few numpy calls: the re-check needs
        # them once for every new problem, i.e. every control step. For a PSD matrix
        # max |P_ij| is its largest diagonal entry. The lower sides of the G rows are
        # always -inf and left out; b appears among the upper sides.
        st = self.stacked
        bounds = np.abs(np.concatenate((st.lo[: st.n_box], st.up)))
        finite_max = float(bounds.max()) if bounds.size else 0.0
        if not _isfinite(finite_max):
            finite = bounds[bounds < math.inf]
            finite_max = float(finite.max()) if finite.size else 0.0
        return max(1.0, finite_max), max(0.0, float(self.P.diagonal().max())), float(np.abs(self.q).max())

    @property
    def rhs_scale(self) -> float:
        """s = max(1, largest finite |entry| of h, b, lb, ub): the scale of every tolerance."""
        return self._scales[0]

    @property
    def p_max(self) -> float:
        """max |P_ij| (the largest diagonal entry, as P is positive semidefinite)."""
        return self._scales[1]

    @property
    def q_max(self) -> float:
        """max |q_i|."""
        return self._scales[2]

    def replace(self, **changes: Any) -> "QPProblem":
        """A validated copy with some fields changed (``problem.replace(q=new_q)``)."""
        fields = {k: v for k, v in self.arrays().items()}
        fields.update(changes)
        return QPProblem(**fields)

    def arrays(self) -> dict[str, Any]:
        """The problem's fields as a dict (None for absent groups)."""
        return {
            "P": self.P, "q": self.q, "G": self.G, "h": self.h, "A": self.A, "b": self.b,
            "lb": self.lb, "ub": self.ub, "row_labels": self.row_labels,
        }

    def is_convex(self, tol: float = 1e-12) -> bool:
        """True if P is positive semidefinite (smallest eigenvalue ≥ −tol·max(1, |λ|max))."""
        eigenvalues = np.linalg.eigvalsh(self.P)
        return bool(eigenvalues[0] >= -tol * max(1.0, float(np.max(np.abs(eigenvalues)))))

    def __repr__(self) -> str:
        return (f"QPProblem(n={self.n}, ineq={self.n_ineq}, eq={self.n_eq}, "
                f"box={'yes' if self.stacked.n_box else 'no'})")

    # ------------------------------------------------------------------ evaluation

    def objective(self, x: ArrayLike) -> float:
        """½ xᵀPx + qᵀx."""
        x = self._as_x(x)
        return float(x @ (0.5 * (self.P @ x) + self.q))

    def active_rows(self, x: ArrayLike, tol: float | None = None) -> NDArray[np.intp]:
        """Indices i of the rows of G with h_i − G_i x ≤ tol·s (violated rows included).

        ``tol`` defaults to :attr:`Tolerance.active`; s is :attr:`rhs_scale`.
        """
        if self.G is None:
            return np.empty(0, dtype=np.intp)
        tol = DEFAULT_TOLERANCE.active if tol is None else tol
        x = self._as_x(x)
        return np.flatnonzero(self.h - self.G @ x <= tol * self.rhs_scale)

    def active_labels(self, x: ArrayLike, tol: float | None = None) -> tuple[str, ...]:
        """Names of the binding rows and bounds at x: G labels, then ``"lb[j]"``/``"ub[j]"``.

        Equality rows are always binding and are not listed.
        """
        tol = DEFAULT_TOLERANCE.active if tol is None else tol
        x = self._as_x(x)
        st = self.stacked
        r = st.C @ x
        threshold = tol * self.rhs_scale
        return _active_names(self, st.up - r <= threshold, r - st.lo <= threshold)

    def _as_x(self, x: ArrayLike) -> Array:
        array = np.asarray(x, dtype=np.float64)
        if array.shape != (self.n,):
            raise InvalidInputError(f"x must have shape ({self.n},), got {array.shape}", "x")
        return array

    def check(
        self,
        x: ArrayLike | None,
        duals: "QPDuals | None" = None,
        tolerance: "Tolerance | float | None" = None,
    ) -> "QPCheck":
        """Re-check a candidate solution x (see the module docstring for the exact test).

        Args:
            x: candidate point; None, a wrong shape or non-finite entries give a failed
                check, not an exception.
            duals: the solver's multipliers in graspqp's convention, if it gave them.
            tolerance: a :class:`Tolerance`, or one number for all of its fields.

        Returns:
            a :class:`QPCheck`; ``check.passed`` is the verdict, ``check.reason`` says why not.
        """
        tol = DEFAULT_TOLERANCE if tolerance is None else Tolerance.of(tolerance)
        if x is None:
            return QPCheck.failure(self, "the backend returned no point", tol)
        x = np.asarray(x, dtype=np.float64)
        n = self.P.shape[0]
        if x.shape != (n,):
            return QPCheck.failure(self, f"the point has shape {x.shape}, expected ({n},)", tol)
        if not _isfinite(float(_add_reduce(x))):
            return QPCheck.failure(self, "the point contains NaN or inf", tol)
        st = self.stacked
        v = st.M @ x  # (P x, qᵀx, C x) in one product
        Px, r = v[:n], v[n + 1 :]
        slack_up = st.up - r
        slack_lo = r - st.lo
        if r.size:
            worst_up, worst_lo = float(slack_up.min()), float(slack_lo.min())  # NaN if x is not finite
            violation = max(0.0, -min(worst_up, worst_lo)) if worst_up == worst_up and worst_lo == worst_lo else math.nan
        else:
            violation = 0.0
        if not _isfinite(violation):  # overflow: x is finite but astronomically far out
            return QPCheck.failure(self, "the point is infinitely far outside the constraints", tol)
        gradient = Px + self.q
        scale, p_max, q_max = self._scales
        stationary_scale = max(float(np.abs(Px).max()), q_max)
        allowed_residual = tol.optimality * stationary_scale + p_max * tol.primal * scale
        # Complementarity allowance per row, in objective units (|y_i|·slack_i ≤ it): the
        # optimality tolerance times the size of the objective's terms |xᵀPx| + |qᵀx|.
        xPx, qx = float(x @ Px), float(v[n])
        allowed_gap = tol.optimality * (abs(xPx) + abs(qx)) + p_max * (tol.primal * scale) ** 2

        ok = False
        stationarity = math.inf
        y = None
        method = "active-set"
        if duals is not None and duals.y.shape == r.shape:
            raw = duals.y
            pushes_up = raw > 0
            # The slack of the side each multiplier pushes on (huge, not inf, for an absent
            # side, so that 0 · slack stays 0); keep the multiplier only where
            # |y|·slack is within the allowance: KKT signs and complementarity in one test.
            side_slack = np.minimum(np.where(pushes_up, slack_up, slack_lo), _HUGE)
            y = raw * (np.abs(raw) * side_slack <= allowed_gap)
            residual = float(np.abs(gradient + y @ st.C).max()) if r.size else float(np.abs(gradient).max())
            ok = residual <= allowed_residual
            stationarity = _relative(residual, stationary_scale)
            method = "duals"
        if not ok:
            threshold = tol.active * scale
            y_nnls = _best_multipliers(st.C, gradient, slack_up <= threshold, slack_lo <= threshold)
            residual = float(np.abs(gradient + y_nnls @ st.C).max()) if r.size else float(np.abs(gradient).max())
            relative = _relative(residual, stationary_scale)
            if y is None or relative < stationarity:
                ok = residual <= allowed_residual
                stationarity, y = relative, y_nnls
                method = "active-set" if duals is None else "active-set (solver duals failed)"

        primal_ok = violation <= tol.primal * scale  # False for NaN
        reason = ""
        if not primal_ok or not ok:
            reasons = []
            if not primal_ok:
                reasons.append(
                    f"infeasible: the worst constraint ({_worst_row(self, slack_up, slack_lo)}) is violated by "
                    f"{violation:.3g}, allowed {tol.primal * scale:.3g}"
                )
            if not ok:
                reasons.append(
                    f"not optimal: KKT stationarity residual {stationarity:.3g} (relative) exceeds {tol.optimality:.3g}"
                )
            reason = "; ".join(reasons)
        return QPCheck(
            problem=self, x=x, Px=Px, qx=qx, xPx=xPx, slack_up=slack_up, slack_lo=slack_lo,
            passed=not reason, reason=reason, primal_residual=violation, stationarity=stationarity,
            optimality_method=method, multipliers=None if y is None else QPDuals(y, st.n_box, st.n_ineq, st.n_eq),
            tolerance=tol,
        )

    # ------------------------------------------------------------------ conversions

    def to_qpsolvers(self) -> "qpsolvers.Problem":
        """The same problem as a :class:`qpsolvers.Problem` (imports qpsolvers)."""
        import qpsolvers  # lazy: qpsolvers imports every installed backend (~0.5 s)

        return qpsolvers.Problem(self.P, self.q, self.G, self.h, self.A, self.b, self.lb, self.ub)


def _relative(residual: float, scale: float) -> float:
    if scale > 0:
        return residual / scale
    return 0.0 if residual == 0 else math.inf


def _best_multipliers(C: Array, gradient: Array, at_up: NDArray[np.bool_], at_lo: NDArray[np.bool_]) -> Array:
    """Non-negative least squares on the active sides: min ‖g + Cᵀy‖ with y signed by side."""
    y = np.zeros(C.shape[0])
    up_rows = np.flatnonzero(at_up)
    lo_rows = np.flatnonzero(at_lo)
    if not up_rows.size and not lo_rows.size:
        return y
    from scipy.optimize import nnls  # lazy: only reached when the solver's multipliers fail

    basis = np.concatenate([C[up_rows], -C[lo_rows]]).T
    try:
        weights, _ = nnls(basis, -gradient, maxiter=50 * basis.shape[1] + 50)
    except RuntimeError:  # iteration limit: the zero multipliers (the check then fails)
        return y
    np.add.at(y, up_rows, weights[: up_rows.size])
    np.add.at(y, lo_rows, -weights[up_rows.size :])
    return y


def _worst_row(problem: QPProblem, slack_up: Array, slack_lo: Array) -> str:
    if not slack_up.size:
        return "none"
    with np.errstate(invalid="ignore"):
        worst = np.fmin(slack_up, slack_lo)
    if np.isnan(worst).all():
        return "x is not finite"
    i = int(np.nanargmin(worst))
    side = "upper" if slack_up[i] <= slack_lo[i] else "lower"
    return f"{problem.stacked_labels[i]}, {side} side"


def _active_names(problem: QPProblem, at_up: NDArray[np.bool_], at_lo: NDArray[np.bool_]) -> tuple[str, ...]:
    st = problem.stacked
    names: list[str] = []
    box, m = st.n_box, st.n_ineq
    if box:
        names += [f"lb[{j}]" for j in np.flatnonzero(at_lo[:box] & ~at_up[:box])]
        names += [f"ub[{j}]" for j in np.flatnonzero(at_up[:box])]
    if m:
        labels = problem.labels
        names[:0] = [labels[i] for i in np.flatnonzero(at_up[box : box + m])]
    return tuple(names)


# --------------------------------------------------------------------------- duals and checks


@dataclass(frozen=True)
class QPDuals:
    """Lagrange multipliers on the stacked rows: P x + q + Cᵀ y = 0 (module docstring).

    Attributes:
        y: (n_box + n_ineq + n_eq,) multipliers in stacked row order (box, G, A).
        n_box, n_ineq, n_eq: the stacked layout.
    """

    y: Array
    n_box: int
    n_ineq: int
    n_eq: int

    @property
    def box(self) -> Array | None:
        """Bound multipliers (> 0 at ub, < 0 at lb), or None if the problem has no box."""
        return self.y[: self.n_box] if self.n_box else None

    @property
    def ineq(self) -> Array | None:
        """Multipliers of G x ≤ h (≥ 0), or None."""
        return self.y[self.n_box : self.n_box + self.n_ineq] if self.n_ineq else None

    @property
    def eq(self) -> Array | None:
        """Multipliers of A x = b, or None."""
        return self.y[self.n_box + self.n_ineq :] if self.n_eq else None

    @classmethod
    def from_parts(
        cls, problem: QPProblem, ineq: ArrayLike | None = None, eq: ArrayLike | None = None, box: ArrayLike | None = None
    ) -> "QPDuals":
        """Assemble from per-group multipliers (missing or misshapen groups become 0)."""
        st = problem.stacked
        parts = []
        for size, value in ((st.n_box, box), (st.n_ineq, ineq), (st.n_eq, eq)):
            if not size:
                continue
            array = None if value is None else np.asarray(value, dtype=np.float64).reshape(-1)
            parts.append(array if array is not None and array.shape == (size,) else np.zeros(size))
        y = np.concatenate(parts) if parts else np.empty(0)
        return cls(y, st.n_box, st.n_ineq, st.n_eq)


@dataclass(eq=False)
class QPCheck:
    """graspqp's verdict on a candidate solution (see :meth:`QPProblem.check`).

    Attributes:
        passed: feasible within tolerance and satisfies the KKT test.
        reason: why not ("" if passed).
        primal_residual: the largest constraint violation (≥ 0; inf/NaN if no usable point).
        stationarity: relative KKT stationarity residual (module docstring).
        optimality_method: "duals", "active-set", "active-set (solver duals failed)", or
            "none" (no usable point).
        multipliers: the multipliers the stationarity residual was computed with.
        tolerance: the tolerances applied.

    ``objective``, the per-group violations and ``active`` are computed on first access.
    """

    problem: QPProblem = field(repr=False)
    x: Array | None = field(repr=False)
    Px: Array | None = field(repr=False)
    qx: float = field(repr=False)
    xPx: float = field(repr=False)
    slack_up: Array | None = field(repr=False)
    slack_lo: Array | None = field(repr=False)
    passed: bool
    reason: str
    primal_residual: float
    stationarity: float
    optimality_method: str
    multipliers: QPDuals | None
    tolerance: Tolerance

    @classmethod
    def failure(cls, problem: QPProblem, reason: str, tolerance: Tolerance) -> "QPCheck":
        return cls(problem, None, None, math.nan, math.nan, None, None, False, reason, math.inf, math.inf, "none", None,
                   tolerance)

    @property
    def objective(self) -> float:
        """½ xᵀPx + qᵀx at x (NaN if there was no usable point)."""
        if self.x is None:
            return math.nan
        return 0.5 * self.xPx + self.qx

    def _group_violation(self, start: int, stop: int) -> float:
        if self.x is None:
            return math.inf
        if stop <= start:
            return 0.0
        worst = min(float(self.slack_up[start:stop].min()), float(self.slack_lo[start:stop].min()))
        return max(0.0, -worst)

    @property
    def bound_violation(self) -> float:
        """max of (lb − x)⁺ and (x − ub)⁺ (0 if no box)."""
        return self._group_violation(0, self.problem.stacked.n_box)

    @property
    def ineq_violation(self) -> float:
        """max (G x − h)⁺ (0 if no G)."""
        st = self.problem.stacked
        return self._group_violation(st.n_box, st.n_box + st.n_ineq)

    @property
    def eq_violation(self) -> float:
        """max |A x − b| (0 if no A)."""
        st = self.problem.stacked
        return self._group_violation(st.n_box + st.n_ineq, st.n_box + st.n_ineq + st.n_eq)

    @property
    def active(self) -> tuple[str, ...]:
        """Labels of the binding G rows and bounds (:meth:`QPProblem.active_labels`)."""
        if self.slack_up is None:
            return ()
        threshold = self.tolerance.active * self.problem.rhs_scale
        return _active_names(self.problem, self.slack_up <= threshold, self.slack_lo <= threshold)


# --------------------------------------------------------------------------- solutions


@dataclass(eq=False)
class Attempt:
    """What one backend returned for one problem, and graspqp's verdict on it.

    Attributes:
        backend: registry name of the backend ("daqp", "qpsolvers:osqp", ...).
        accepted: True if the answer passed the re-check and was used.
        reason: why it was rejected ("" if accepted).
        status: the backend's own status string ("solved", "infeasible", "error", ...).
        x: the point it returned (None if none).
        check: the re-check of that point (None if the backend raised).
        build_time: seconds spent setting up or updating the backend's problem data.
        solve_time: seconds spent in the backend's solve call.
        error: the exception the backend raised, if any, as "Type: message".
    """

    backend: str
    accepted: bool
    reason: str
    status: str
    x: Array | None = None
    check: QPCheck | None = None
    build_time: float = 0.0
    solve_time: float = 0.0
    error: str | None = None


@dataclass(eq=False)
class QPSolution:
    """A solution that passed graspqp's own re-check (see :meth:`QPProblem.check`).

    Attributes:
        x: the solution.
        backend: the name of the backend whose answer was accepted.
        status: that backend's own status string.
        build_time: seconds the accepted backend spent setting up/updating its data.
        solve_time: seconds the accepted backend spent solving.
        check_time: seconds spent re-checking answers (all attempts).
        total_time: wall time of the whole call, fallbacks included.
        check: the accepted re-check (its multipliers included).
        attempts: one :class:`Attempt` per backend tried, in order (the last one accepted).

    ``objective``, ``primal_residual``, ``active`` and ``duals`` are read from the check.
    """

    x: Array
    backend: str
    status: str
    build_time: float
    solve_time: float
    check_time: float
    total_time: float
    check: QPCheck = field(repr=False)
    attempts: list[Attempt] = field(default_factory=list, repr=False)

    @property
    def objective(self) -> float:
        """½ xᵀPx + qᵀx at x."""
        return self.check.objective

    @property
    def primal_residual(self) -> float:
        """The largest constraint violation at x."""
        return self.check.primal_residual

    @property
    def active(self) -> tuple[str, ...]:
        """Labels of the binding G rows and bounds at x."""
        return self.check.active

    @property
    def duals(self) -> QPDuals | None:
        """The multipliers the re-check verified (graspqp's sign convention)."""
        return self.check.multipliers

    @property
    def fell_back(self) -> bool:
        """True if an earlier backend's answer was rejected before this one was accepted."""
        return len(self.attempts) > 1


# --------------------------------------------------------------------------- soft rows


@dataclass(frozen=True)
class SoftRowViolation:
    """A soft row that the solution violates: G_row x − h_row = ``amount`` > 0."""

    label: str
    row: int
    amount: float


@dataclass(frozen=True, eq=False)
class SlackMap:
    """How :func:`soften` extended a problem, to read a solution back in its terms.

    The softened problem's variables are z = (x, s): the first ``n`` entries are the
    original x, then one slack s_k ≥ 0 per soft row, s_k belonging to row ``rows[k]`` of G.

    Attributes:
        n: number of original variables.
        rows: the softened row indices of G, in slack order.
        labels: their labels.
        penalty: quadratic weight (cost ½·penalty·‖s‖²).
        linear_penalty: linear weight (cost linear_penalty·Σ s).
        original: the problem before softening.
    """

    n: int
    rows: tuple[int, ...]
    labels: tuple[str, ...]
    penalty: float
    linear_penalty: float
    original: QPProblem

    def x(self, z: "ArrayLike | QPSolution") -> Array:
        """The original variables of a softened solution (z or a QPSolution)."""
        return self._z(z)[: self.n].copy()

    def slacks(self, z: "ArrayLike | QPSolution") -> Array:
        """The slack of each soft row (same order as ``rows``)."""
        return self._z(z)[self.n :].copy()

    def violations(self, z: "ArrayLike | QPSolution", tol: float | None = None) -> list[SoftRowViolation]:
        """Soft rows whose original inequality x violates by more than ``tol·s``.

        The amount is G_i x − h_i measured on the original row (not read from the slack),
        so it is right even if a solver left a slack larger than needed. ``tol`` defaults
        to :attr:`Tolerance.primal`; s is the original problem's :attr:`QPProblem.rhs_scale`.
        """
        tol = DEFAULT_TOLERANCE.primal if tol is None else tol
        x = self.x(z)
        rows = list(self.rows)
        amounts = self.original.G[rows] @ x - self.original.h[rows]
        limit = tol * self.original.rhs_scale
        return [
            SoftRowViolation(label, row, float(amount))
            for row, label, amount in zip(self.rows, self.labels, amounts)
            if amount > limit
        ]

    def _z(self, z: "ArrayLike | QPSolution") -> Array:
        array = np.asarray(z.x if isinstance(z, QPSolution) else z, dtype=np.float64)
        if array.shape != (self.n + len(self.rows),):
            raise InvalidInputError(
                f"expected a softened solution of length {self.n + len(self.rows)}, got shape {array.shape}", "z"
            )
        return array


def _select_rows(problem: QPProblem, rows: "Iterable[int | str] | str") -> tuple[int, ...]:
    m = problem.n_ineq
    labels = problem.labels
    chosen: list[int] = []
    for item in [rows] if isinstance(rows, str) else rows:
        if isinstance(item, str):
            if item == "all":
                matches = list(range(m))
            else:
                # An exact label, or a group prefix: "collision" matches "collision:palm/object".
                matches = [i for i, label in enumerate(labels) if label == item or label.startswith(item + ":")]
            if not matches:
                raise InvalidInputError(f"no row of G is labelled {item!r} (labels: {', '.join(labels)})", "rows")
            chosen += matches
        else:
            if isinstance(item, (bool, np.bool_)) or not isinstance(item, (int, np.integer)):
                raise InvalidInputError(f"rows must be row indices or labels, got {item!r}", "rows")
            index = int(item)
            if not -m <= index < m:
                raise InvalidInputError(f"row index {index} is out of range for G with {m} rows", "rows")
            chosen.append(index % m)
    if not chosen:
        raise InvalidInputError("no rows chosen to soften", "rows")
    return tuple(dict.fromkeys(chosen))  # keep the order, drop repeats


def soften(
    problem: QPProblem,
    rows: "Sequence[int | str] | str",
    penalty: float = 1e6,
    linear_penalty: float = 0.0,
) -> tuple[QPProblem, SlackMap]:
    """Make chosen rows of G soft: each gets its own slack s_i ≥ 0 and

        minimise   ½ xᵀPx + qᵀx + ½·penalty·‖s‖² + linear_penalty·Σ s
        subject to G_i x − s_i ≤ h_i   (the soft rows; the other rows, A x = b and the
                                        bounds stay as they were)

    Then any x meeting the hard rows and bounds is feasible, so conflicting soft limits no
    longer make the problem infeasible. With a quadratic penalty alone a soft row is
    violated by (its multiplier)/penalty even when it could be met; a ``linear_penalty``
    larger than the row's multiplier makes the penalty exact (no violation whenever the
    soft rows can all be met), so use both for limits that must hold whenever they can.

    Args:
        problem: the problem to soften.
        rows: row indices, row labels, label groups (``"collision"`` matches every
            ``"collision:..."`` row), or ``"all"``.
        penalty: the quadratic weight, > 0.
        linear_penalty: the linear weight, ≥ 0.

    Returns:
        (the softened problem over z = (x, s), the :class:`SlackMap` that reads it back).
    """
    if problem.G is None or problem.n_ineq == 0:
        raise InvalidInputError("the problem has no inequality rows to soften", "problem")
    for name, value, allow_zero in (("penalty", penalty, False), ("linear_penalty", linear_penalty, True)):
        if not (isinstance(value, (int, float)) and _isfinite(value) and (value > 0 or (allow_zero and value == 0))):
            raise InvalidInputError(f"{name} must be a finite number {'>= 0' if allow_zero else '> 0'}, got {value!r}",
                                    name)
    chosen = _select_rows(problem, rows)
    n, k = problem.n, len(chosen)
    P = np.zeros((n + k, n + k))
    P[:n, :n] = problem.P
    P[n:, n:] = penalty * np.eye(k)
    q = np.concatenate([problem.q, np.full(k, float(linear_penalty))])
    G = np.hstack([problem.G, np.zeros((problem.n_ineq, k))])
    G[list(chosen), n + np.arange(k)] = -1.0
    A = None if problem.A is None else np.hstack([problem.A, np.zeros((problem.n_eq, k))])
    lb = np.concatenate([problem.lb if problem.lb is not None else np.full(n, -np.inf), np.zeros(k)])
    ub = np.concatenate([problem.ub if problem.ub is not None else np.full(n, np.inf), np.full(k, np.inf)])
    softened = QPProblem(P, q, G, problem.h, A, problem.b, lb, ub, problem.labels)
    mapping = SlackMap(n, chosen, tuple(problem.labels[i] for i in chosen), float(penalty), float(linear_penalty),
                       problem)
    return softened, mapping
