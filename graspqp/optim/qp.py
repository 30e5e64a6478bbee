"""The dense quadratic program that every controller step solves, as plain arrays.

A :class:`QPProblem` is

    minimise    ½ xᵀ P x + qᵀ x
    subject to  G x ≤ h          (inequality rows, optionally named by ``row_labels``)
                A x = b          (equality rows)
                lb ≤ x ≤ ub      (box bounds)

with dense numpy arrays; any constraint group may be absent (None). ``h`` and ``ub`` may
hold +inf and ``lb`` −inf (that row or bound is then absent); nothing else may be non-finite.

Building a problem is kept apart from solving it (:mod:`graspqp.solvers`), so a step can be
inspected, saved and re-solved by every backend. :meth:`QPProblem.check` is the re-check
that every solver answer must pass before graspqp uses it (:mod:`graspqp.optim.kkt`: it
never trusts a solver's "solved" flag); :func:`graspqp.optim.soften.soften` turns chosen
rows into penalised soft rows.

**Stacked form.** Every problem also carries (:attr:`QPProblem.stacked`) its constraints
as one two-sided block ``lo ≤ C x ≤ up`` with the rows in the order *box, G, A*:
C = [I; G; A] (the identity only when ``lb`` or ``ub`` is given), lo = [lb; −∞; b],
up = [ub; h; b]. The re-check and the fast backends (daqp, osqp) all read this one block,
so it is built once per problem; multipliers (:class:`~graspqp.optim.solution.QPDuals`)
use the same rows.

Speed: each numpy call costs ~1-3 µs on the machines this was measured on, so building a
problem and re-checking an answer are written as a handful of whole-array operations on
the stacked form (``benchmarks/perf_solvers.py`` reports both).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError
from ._arrays import as_matrix, as_numeric, as_vector, raise_first_bad, stack_rows
from .kkt import check_qp_unchecked
from .solution import QPCheck, QPDuals, binding_labels
from .tolerance import DEFAULT_TOLERANCE, Tolerance

if TYPE_CHECKING:  # pragma: no cover - typing only
    import qpsolvers

Array = NDArray[np.float64]

__all__ = ["QPProblem", "StackedRows"]

_add_reduce = np.add.reduce
_isfinite = math.isfinite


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

    #: The problem kind the solver registry files this problem's backends under.
    kind: ClassVar[str] = "qp"

    def __post_init__(self) -> None:
        # Kept to a handful of numpy calls (each costs ~1-2 µs): this runs every control step.
        P = as_numeric(self.P, "P")
        if P.ndim != 2 or P.shape[0] != P.shape[1] or P.shape[0] == 0:
            raise InvalidInputError(f"P must be a square (n, n) array with n >= 1, got shape {P.shape}", "P")
        n = P.shape[0]
        q = as_vector(self.q, "q", n)
        G = h = A = b = lb = ub = None
        if (self.G is None) != (self.h is None):
            raise InvalidInputError("G and h must be given together (or both None)", "G" if self.G is None else "h")
        if self.G is not None:
            G = as_matrix(self.G, "G", n)
            h = as_vector(self.h, "h", G.shape[0])
        if (self.A is None) != (self.b is None):
            raise InvalidInputError("A and b must be given together (or both None)", "A" if self.A is None else "b")
        if self.A is not None:
            A = as_matrix(self.A, "A", n)
            b = as_vector(self.b, "b", A.shape[0])
        if self.lb is not None:
            lb = as_vector(self.lb, "lb", n)
        if self.ub is not None:
            ub = as_vector(self.ub, "ub", n)
        labels = None
        if self.row_labels is not None:
            labels = (self.row_labels,) if isinstance(self.row_labels, str) else tuple(self.row_labels)
            rows = 0 if G is None else G.shape[0]
            if len(labels) != rows:
                raise InvalidInputError(f"row_labels needs one label per row of G ({rows}), got {len(labels)}", "row_labels")
            if not all(isinstance(label, str) for label in labels):
                raise InvalidInputError("row_labels must be strings", "row_labels")

        M, lo, up, n_box, m, p = stack_rows(P, q, G, h, A, b, lb, ub)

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
            raise_first_bad(P, q, G, h, A, b, lb, ub)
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
        M, lo, up, n_box, m, p = stack_rows(P, q, G, h, None, None, lb, ub)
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
        return binding_labels(self, st.up - r <= threshold, r - st.lo <= threshold)

    def _as_x(self, x: ArrayLike) -> Array:
        array = np.asarray(x, dtype=np.float64)
        if array.shape != (self.n,):
            raise InvalidInputError(f"x must have shape ({self.n},), got {array.shape}", "x")
        return array


    def check(
        self,
        x: ArrayLike | None,
        duals: QPDuals | None = None,
        tolerance: Tolerance | float | None = None,
    ) -> QPCheck:
        """Re-check a candidate solution x (the test: :mod:`graspqp.optim.kkt`).

        Args:
            x: candidate point; None, a wrong shape or non-finite entries give a failed
                check, not an exception.
            duals: the solver's multipliers in graspqp's convention, if it gave them.
            tolerance: a :class:`~graspqp.optim.tolerance.Tolerance`, or one number for all
                of its fields.

        Returns:
            a :class:`~graspqp.optim.solution.QPCheck`; ``check.passed`` is the verdict,
            ``check.reason`` says why not.
        """
        return check_qp_unchecked(self, x, duals, DEFAULT_TOLERANCE if tolerance is None else Tolerance.of(tolerance))

    @classmethod
    def check_many(
        cls,
        problems: Sequence["QPProblem"],
        points: Sequence[ArrayLike | None],
        duals: Sequence[QPDuals | None],
        tolerance: Tolerance | None = None,
    ) -> list[QPCheck]:
        """:meth:`check` of each (problem, point, duals) triple (the solver chain's batch path)."""
        return [problem.check(x, y, tolerance) for problem, x, y in zip(problems, points, duals)]

    # ------------------------------------------------------------------ conversions

    def to_qpsolvers(self) -> "qpsolvers.Problem":
        """The same problem as a :class:`qpsolvers.Problem` (imports qpsolvers)."""
        import qpsolvers  # lazy: qpsolvers imports every installed backend (~0.5 s)

        return qpsolvers.Problem(self.P, self.q, self.G, self.h, self.A, self.b, self.lb, self.ub)
