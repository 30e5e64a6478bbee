"""Comparing backends on a set of QPs: problem sets, references, and per-backend measurement.

Used by ``benchmarks/perf_solvers.py`` (random problems of the step sizes) and meant for the
solver-comparison report on step problems recorded from real runs: record the problems
with :func:`save_problems`, load them with :func:`load_problems`, and call
:func:`compare_backends`.

What is measured per backend (:class:`BackendStats`), over the problems taken *in order*
as one trajectory (so a stateful backend is set up on the first and updated after),
repeated ``repeats`` times, the per-problem time being the median over the repeats:

* success: answers that pass graspqp's re-check (:meth:`~graspqp.optim.qp.QPProblem.check`);
  a solver's own "solved" flag does not count;
* shifted geometric mean (shift 10 µs) and median of the solve time, of the build+solve
  time (the backend's own data conversion/update plus its solve), and of the whole
  checked call (build + solve + re-check, as :class:`~graspqp.solvers.QPSolver` does it;
  what a problem caches on its first check is dropped before each call, since every
  control step checks a new problem);
* the worst primal residual, and the largest distance ‖x − x_ref‖∞ to a reference.

References: :func:`enumerate_solution` solves small problems exactly by trying every
active set (independent of every solver); :func:`reference_solution` polishes the best
backend answer on its active set and keeps it only if it passes a re-check 100x tighter.
"""

from __future__ import annotations

import itertools
import json
import math
import statistics
from dataclasses import asdict, dataclass, field
from pathlib import Path
from time import perf_counter
from typing import Callable, Iterable, Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInputError, NoSolutionFound
from ..optim.qp import QPProblem
from ..optim.tolerance import Tolerance
from .base import Backend
from .registry import make_backend

__all__ = [
    "BackendStats",
    "compare_backends",
    "drifting_problems",
    "enumerate_solution",
    "load_problems",
    "measure_backend",
    "polish",
    "random_problem",
    "reference_solution",
    "save_problems",
    "shifted_geometric_mean",
]

Array = NDArray[np.float64]
_FIELDS = ("P", "q", "G", "h", "A", "b", "lb", "ub")


# --------------------------------------------------------------------------- problem sets


def save_problems(path: str | Path, problems: Sequence[QPProblem], meta: dict | None = None) -> Path:
    """Write problems to one ``.npz`` (arrays ``{i}/{field}``, labels and meta as JSON)."""
    path = Path(path)
    arrays: dict[str, np.ndarray] = {}
    labels = []
    for i, problem in enumerate(problems):
        for name in _FIELDS:
            value = getattr(problem, name)
            if value is not None:
                arrays[f"{i}/{name}"] = np.asarray(value)
        labels.append(list(problem.row_labels) if problem.row_labels is not None else None)
    header = {"count": len(problems), "labels": labels, "meta": meta or {}}
    arrays["header"] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **arrays)
    return path


def load_problems(path: str | Path) -> tuple[list[QPProblem], dict]:
    """Read a file written by :func:`save_problems`: (problems, meta)."""
    path = Path(path)
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as error:
        raise InvalidInputError(f"cannot read a problem set from {path}: {error}", "path") from None
    with data:
        if "header" not in data:
            raise InvalidInputError(f"{path} is not a graspqp problem set (no header)", "path")
        header = json.loads(bytes(data["header"]).decode())
        problems = []
        for i in range(header["count"]):
            fields = {name: data[f"{i}/{name}"] for name in _FIELDS if f"{i}/{name}" in data}
            labels = header["labels"][i]
            problems.append(QPProblem(**fields, row_labels=tuple(labels) if labels is not None else None))
    return problems, header.get("meta", {})


def random_problem(
    rng: np.random.Generator,
    n: int,
    m: int,
    *,
    p: int = 0,
    box: float | None = 0.05,
    step: float = 0.02,
    condition: float = 1e3,
) -> QPProblem:
    """A random strictly convex QP shaped like a control step (for tests and benchmarks).

    P = JᵀJ + λI with a random J (condition number about ``condition``), q = −P x* for a
    desired displacement x* of size ``step``, ``m`` random inequality rows placed so that
    about a third cut off x* (so some are active), ``p`` equality rows through a feasible
    point, and a box |x_j| ≤ ``box`` (None: no box).
    """
    J = rng.standard_normal((max(n, 3), n))
    U, _, Vt = np.linalg.svd(J, full_matrices=False)
    singular = np.geomspace(1.0, 1.0 / math.sqrt(condition), n)
    P = (Vt.T * singular**2) @ Vt + 1e-6 * np.eye(n)
    P = 0.5 * (P + P.T)
    target = step * rng.standard_normal(n)
    q = -P @ target
    G = h = A = b = None
    if m:
        G = rng.standard_normal((m, n))
        G /= np.linalg.norm(G, axis=1, keepdims=True)
        # Every row keeps 0 feasible; a third of them cut the target off.
        reach = G @ target
        h = np.where(rng.random(m) < 1 / 3, np.abs(reach) * rng.uniform(0.1, 0.9, m), np.abs(reach) + step)
        h = np.maximum(h, 1e-4)
    if p:
        A = rng.standard_normal((p, n))
        b = A @ (0.2 * target)  # through a point that is likely inside the box and rows
    lb = ub = None
    if box is not None:
        lb, ub = -box * np.ones(n), box * np.ones(n)
    return QPProblem(P, q, G, h, A, b, lb, ub)


def drifting_problems(
    rng: np.random.Generator,
    n: int,
    m: int,
    steps: int,
    *,
    drift: float = 0.05,
    box: float | None = 0.05,
    step: float = 0.02,
    condition: float = 1e3,
) -> list[QPProblem]:
    """A trajectory of ``steps`` problems of one shape whose data drift a little each step.

    Consecutive control steps look like this: the same limits, moved slightly, and a new
    desired displacement. Each step perturbs P's factor, the target, the row normals and
    the right-hand sides by ``drift`` (relative); rows that become active or inactive along
    the way exercise warm starts. Starts from :func:`random_problem`.
    """
    first = random_problem(rng, n, m, box=box, step=step, condition=condition)
    L = np.linalg.cholesky(first.P)
    target = -np.linalg.solve(first.P, first.q)
    G, h = first.G, first.h
    problems = [first]
    for _ in range(steps - 1):
        L = L + drift * np.tril(rng.standard_normal((n, n))) * np.abs(np.diag(L)).min() / math.sqrt(n)
        P = L @ L.T + 1e-6 * np.eye(n)
        target = target + drift * step * rng.standard_normal(n)
        if m:
            G = G + drift * rng.standard_normal(G.shape) / math.sqrt(n)
            G /= np.linalg.norm(G, axis=1, keepdims=True)
            h = np.maximum(h * (1 + drift * rng.standard_normal(m)), 1e-4)
        problems.append(QPProblem(P, -P @ target, G, h, None, None, first.lb, first.ub))
    return problems


# --------------------------------------------------------------------------- references


def _kkt_on(problem: QPProblem, upper: Sequence[int], lower: Sequence[int]) -> tuple[Array, Array] | None:
    """Solve the QP with the given stacked sides as equalities: (x, stacked y) or None."""
    st = problem.stacked
    n = problem.n
    eq_rows = list(range(st.n_box + st.n_ineq, st.n_box + st.n_ineq + st.n_eq))
    rows = list(upper) + list(lower) + eq_rows
    C = st.C[rows] if rows else np.zeros((0, n))
    rhs = np.concatenate([st.up[list(upper)], st.lo[list(lower)], st.up[eq_rows]]) if rows else np.zeros(0)
    K = np.block([[problem.P, C.T], [C, np.zeros((len(rows), len(rows)))]])
    try:
        solution = np.linalg.solve(K, np.concatenate([-problem.q, rhs]))
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(solution)):
        return None
    x = solution[:n]
    y = np.zeros(st.lo.shape[0])
    np.add.at(y, rows, solution[n:])
    return x, y


def enumerate_solution(problem: QPProblem, max_sides: int = 14) -> Array:
    """The exact minimiser of a small strictly convex QP, by trying every active set.

    Independent of every solver: for each set of at most n − p finite inequality sides it
    solves the equality-constrained KKT system and keeps the KKT point (feasible, with
    multipliers of the right sign) of lowest objective. Exponential: only for problems
    with at most ``max_sides`` finite inequality sides.

    Raises:
        InvalidInputError: too many sides to enumerate.
        NoSolutionFound: no KKT point (the problem is infeasible).
    """
    st = problem.stacked
    k_ineq = st.n_box + st.n_ineq
    sides = [(i, "up") for i in range(k_ineq) if np.isfinite(st.up[i])]
    sides += [(i, "lo") for i in range(k_ineq) if np.isfinite(st.lo[i])]
    if len(sides) > max_sides:
        raise InvalidInputError(f"{len(sides)} inequality sides are too many to enumerate (max {max_sides})",
                                "problem")
    tolerance = 1e-9 * problem.rhs_scale
    best: tuple[float, Array] | None = None
    for size in range(0, min(len(sides), problem.n - problem.n_eq) + 1):
        for chosen in itertools.combinations(sides, size):
            rows = [i for i, _ in chosen]
            if len(set(rows)) < len(rows):  # both sides of one row
                continue
            result = _kkt_on(problem, [i for i, s in chosen if s == "up"], [i for i, s in chosen if s == "lo"])
            if result is None:
                continue
            x, y = result
            r = st.C @ x
            if np.any(r > st.up + tolerance) or np.any(r < st.lo - tolerance):
                continue
            signs_ok = all((y[i] >= -1e-12) if s == "up" else (y[i] <= 1e-12) for i, s in chosen)
            if not signs_ok:
                continue
            value = problem.objective(x)
            if best is None or value < best[0]:
                best = (value, x)
    if best is None:
        raise NoSolutionFound("no KKT point found by enumeration: the problem is infeasible", problem=problem)
    return best[1]


def polish(problem: QPProblem, x: Array, tol: float | None = None) -> Array | None:
    """Re-solve on the active set of x (sides with slack ≤ tol·s): the exact point, or None."""
    st = problem.stacked
    tol = Tolerance().active if tol is None else tol
    threshold = tol * problem.rhs_scale
    r = st.C @ x
    k_ineq = st.n_box + st.n_ineq
    upper = [i for i in range(k_ineq) if st.up[i] - r[i] <= threshold]
    lower = [i for i in range(k_ineq) if r[i] - st.lo[i] <= threshold and i not in upper]
    result = _kkt_on(problem, upper, lower)
    return None if result is None else result[0]


def reference_solution(problem: QPProblem, backends: Sequence[str] = ("clarabel", "daqp", "qpsolvers:quadprog")) -> Array:
    """A high-accuracy solution: a backend's answer polished on its active set.

    Each backend's answer is polished (:func:`polish`) and kept if it passes a re-check
    100x tighter than the default; the first that does is returned.

    Raises:
        NoSolutionFound: no polished answer passed.
    """
    tight = Tolerance(primal=1e-9, optimality=1e-8, active=1e-6)
    tried = []
    for name in backends:
        try:
            answer = make_backend(name).solve(problem)
        except Exception as error:  # a reference is best effort over several solvers
            tried.append(f"{name}: {type(error).__name__}: {error}")
            continue
        if answer.x is None:
            tried.append(f"{name}: no point ({answer.status})")
            continue
        for candidate in (polish(problem, answer.x), answer.x):
            if candidate is not None and problem.check(candidate, None, tight).passed:
                return candidate
        tried.append(f"{name}: {answer.status}, not verified at tight tolerance")
    raise NoSolutionFound("no reference solution: " + "; ".join(tried), problem=problem, results=tried)


# --------------------------------------------------------------------------- measurement


def shifted_geometric_mean(values: Iterable[float], shift: float = 10e-6) -> float:
    """exp(mean(log(v + shift))) − shift: the usual solver-benchmark mean (Mittelmann)."""
    values = [float(v) for v in values]
    if not values:
        return math.nan
    return math.exp(sum(math.log(v + shift) for v in values) / len(values)) - shift


@dataclass
class BackendStats:
    """One backend's results on one problem set (times in seconds).

    Attributes:
        backend: its name.
        problems: number of problems.
        passed: answers that passed graspqp's re-check (on the first repeat).
        errors: calls that raised.
        success_rate: passed / problems.
        solve_sgm, build_solve_sgm, checked_sgm: shifted geometric means (shift 10 µs).
        solve_median, build_solve_median, checked_median: medians.
        worst_primal_residual: the largest violation among the answers (inf if one had no point).
        max_distance: the largest ‖x − x_ref‖∞ among passed answers (NaN without references).
        failures: (problem index, reason) of the first few rejected answers.
    """

    backend: str
    problems: int
    passed: int
    errors: int
    success_rate: float
    solve_sgm: float
    build_solve_sgm: float
    checked_sgm: float
    solve_median: float
    build_solve_median: float
    checked_median: float
    worst_primal_residual: float
    max_distance: float
    failures: list[tuple[int, str]] = field(default_factory=list)

    def to_dict(self) -> dict:
        return asdict(self)


def measure_backend(
    backend: str | Backend | Callable[[], Backend],
    problems: Sequence[QPProblem],
    *,
    repeats: int = 5,
    references: Sequence[Array | None] | None = None,
    tolerance: Tolerance | float | None = None,
) -> BackendStats:
    """Measure one backend on ``problems`` (taken in order, as one trajectory).

    Args:
        backend: a registry name, a Backend instance, or a zero-argument factory.
        problems: the problem set.
        repeats: passes over the whole set; per-problem times are medians over passes.
        references: one reference x per problem (or None entries) for ``max_distance``.
        tolerance: the re-check's tolerance.
    """
    if isinstance(backend, str):
        instance = make_backend(backend)
    elif isinstance(backend, Backend):
        instance = backend
    else:
        instance = backend()
    tol = Tolerance.of(tolerance)
    count = len(problems)
    solve = [[] for _ in range(count)]
    build_solve = [[] for _ in range(count)]
    checked = [[] for _ in range(count)]
    passed = errors = 0
    worst = 0.0
    distance = math.nan
    failures: list[tuple[int, str]] = []
    for repeat in range(max(1, repeats)):
        instance.reset()
        for index, problem in enumerate(problems):
            _forget_cached_scales(problem)  # every control step checks a new problem
            started = perf_counter()
            try:
                answer = instance.solve(problem)
            except Exception as error:  # measured as a failure, like QPSolver does
                instance.reset()
                if repeat == 0:
                    errors += 1
                    if len(failures) < 10:
                        failures.append((index, f"raised {type(error).__name__}: {error}"))
                continue
            check = problem.check(answer.x, answer.duals, tol)
            finished = perf_counter()
            if not check.passed:
                instance.reset()
            solve[index].append(answer.solve_time)
            build_solve[index].append(answer.build_time + answer.solve_time)
            checked[index].append(finished - started)
            if repeat:
                continue
            worst = max(worst, check.primal_residual)
            if check.passed:
                passed += 1
                if references is not None and references[index] is not None:
                    gap = float(np.max(np.abs(answer.x - references[index])))
                    distance = gap if math.isnan(distance) else max(distance, gap)
            elif len(failures) < 10:
                failures.append((index, f"{answer.status}: {check.reason}"))

    def summary(samples: list[list[float]]) -> tuple[float, float]:
        per_problem = [statistics.median(s) for s in samples if s]
        if not per_problem:
            return math.nan, math.nan
        return shifted_geometric_mean(per_problem), statistics.median(per_problem)

    solve_sgm, solve_median = summary(solve)
    build_sgm, build_median = summary(build_solve)
    checked_sgm, checked_median = summary(checked)
    return BackendStats(
        backend=instance.name, problems=count, passed=passed, errors=errors,
        success_rate=passed / count if count else math.nan,
        solve_sgm=solve_sgm, build_solve_sgm=build_sgm, checked_sgm=checked_sgm,
        solve_median=solve_median, build_solve_median=build_median, checked_median=checked_median,
        worst_primal_residual=worst, max_distance=distance, failures=failures,
    )


def _forget_cached_scales(problem: QPProblem) -> None:
    """Drop what a QPProblem caches on its first re-check, so repeats time a first check."""
    for name in ("_scales", "labels", "stacked_labels"):
        problem.__dict__.pop(name, None)


def compare_backends(
    problems: Sequence[QPProblem],
    backends: Sequence[str | Backend | Callable[[], Backend]],
    *,
    repeats: int = 5,
    references: Sequence[Array | None] | None = None,
    tolerance: Tolerance | float | None = None,
) -> list[BackendStats]:
    """:func:`measure_backend` for each backend, on the same problems and references."""
    return [measure_backend(b, problems, repeats=repeats, references=references, tolerance=tolerance)
            for b in backends]
