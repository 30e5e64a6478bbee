"""Solving a problem: one backend after another until an answer passes graspqp's re-check.

A :class:`SolverChain` holds the backends to try (the requested one, then the fallbacks)
and their workspaces. Every answer is re-checked against the problem (the problem's own
``check``, :mod:`graspqp.optim.kkt`: feasibility and optimality), whatever the solver's
status says. A rejected answer, or an exception raised by a backend, becomes an
:class:`~graspqp.optim.solution.Attempt` with the reason, and the next backend is tried.

* :class:`QPSolver` — the step QP; a control loop keeps one for a whole trajectory. If no
  backend passes, :class:`~graspqp.errors.NoSolutionFound` carries the problem and every
  attempt. An infeasible problem (conflicting limits) therefore ends in NoSolutionFound;
  to stay feasible instead, soften the limits that may conflict
  (:func:`graspqp.optim.soften`) and solve that problem.
* :class:`LPSolver` — the force-closure LP, with process-wide shared backends (the
  closure functions are stateless). :meth:`SolverChain.solve_batch` solves many LPs per
  backend and re-checks their answers in one vectorised pass.
"""

from __future__ import annotations

from functools import partial
from time import perf_counter
from typing import Any, ClassVar, NamedTuple, Sequence, Union

from ..errors import InvalidInputError, NoSolutionFound, SolverNotAvailable
from ..optim.lp import LPProblem
from ..optim.qp import QPProblem
from ..optim.solution import Attempt, LPSolution, QPSolution, Solution
from ..optim.tolerance import LPTolerance, Tolerance
from .base import Backend, BackendAnswer
from .registry import backend_order, get_backend, make_backend, spec

__all__ = ["BatchResult", "LPSolver", "QPSolver", "SolverChain", "SolverChoice", "make_solver", "solve_qp"]


class BatchResult(NamedTuple):
    """What :meth:`SolverChain.solve_batch` found: a solution (or None) and the attempts, per problem."""

    solutions: list[Solution | None]
    attempts: list[list[Attempt]]

    @property
    def unsolved(self) -> list[int]:
        """Indices of the problems no backend solved."""
        return [i for i, solution in enumerate(self.solutions) if solution is None]


class SolverChain:
    """Backends of one problem kind, tried in order, each answer re-checked; keeps workspaces.

    Args:
        backends: names or :class:`~graspqp.solvers.base.Backend` instances, tried in this
            order. Names are instantiated on first use, so a fallback that is never
            reached is never imported.
        tolerance: the re-check's tolerance (the problem kind's tolerance type, or one number).
    """

    kind: ClassVar[str]
    problem_type: ClassVar[type]
    solution_type: ClassVar[type[Solution]]
    tolerance_type: ClassVar[type]
    #: Use the registry's process-wide instances (:func:`~graspqp.solvers.registry.get_backend`).
    shared: ClassVar[bool] = False

    def __init__(self, backends: Sequence[str | Backend], tolerance: Any = None) -> None:
        if not hasattr(type(self), "kind"):
            raise InvalidInputError("SolverChain is abstract: make a QPSolver or an LPSolver", "backends")
        if isinstance(backends, (str, Backend)):
            backends = [backends]
        if not isinstance(backends, (list, tuple)):
            raise InvalidInputError(f"backends must be a name, a Backend or a list of them, got {type(backends).__name__}",
                                    "backends")
        if not backends:
            raise InvalidInputError(f"a {type(self).__name__} needs at least one backend", "backends")
        self.tolerance = self.tolerance_type.of(tolerance)
        #: The re-check (problem, x, duals, tolerance) -> check when not the problem's own (prefer_compiled).
        self._check: Any = None
        self._names: list[str] = []
        self._instances: list[Backend | None] = []
        for item in backends:
            if isinstance(item, Backend):
                self._names.append(item.name)
                self._instances.append(item)
            elif isinstance(item, str):
                spec(item, self.kind)  # an unknown name fails here, not at the first solve
                self._names.append(item)
                self._instances.append(None)
            else:
                raise InvalidInputError(f"backends must be names or Backend instances, got {item!r}", "backends")

    @classmethod
    def make(cls, first: str | Backend | None = None, *, fallback: bool | str | Sequence[str] = True,
             tolerance: Any = None) -> "SolverChain":
        """A chain for ``first`` (default: the kind's default backend) and its fallbacks.

        Raises:
            UnknownNameError: a name is not registered (checked now, not at the first solve).
        """
        return cls(backend_order(cls.kind, first, fallback), tolerance)

    @property
    def names(self) -> tuple[str, ...]:
        """The backend names, in the order they are tried."""
        return tuple(self._names)

    @property
    def name(self) -> str:
        """The first (preferred) backend's name."""
        return self._names[0]

    def reset(self) -> None:
        """Drop every backend's workspace (the next solve sets up from scratch)."""
        for backend in self._instances:
            if backend is not None:
                backend.reset()

    def backend(self, index: int) -> Backend:
        """The backend at ``index`` of the chain (made on first use).

        Raises:
            SolverNotAvailable: its package is not installed.
        """
        backend = self._instances[index]
        if backend is None:
            name = self._names[index]
            backend = get_backend(name, self.kind) if self.shared else make_backend(name, self.kind)
            self._instances[index] = backend
        return backend

    # ------------------------------------------------------------------ one problem

    def solve(self, problem: Any) -> Solution:
        """Solve ``problem``; the first answer that passes the re-check is returned.

        Raises:
            InvalidInputError: ``problem`` is not of this chain's problem type.
            NoSolutionFound: no backend's answer passed (``error.results`` lists the
                attempts, ``error.problem`` is the problem).
        """
        if not isinstance(problem, self.problem_type):
            raise InvalidInputError(f"expected a {self.problem_type.__name__}, got {type(problem).__name__}", "problem")
        started = perf_counter()
        attempts: list[Attempt] = []
        check_time = 0.0
        tolerance = self.tolerance
        for index, name in enumerate(self._names):
            backend = self._available(index, attempts)
            if backend is None:
                continue
            answer = self._ask(backend, name, problem, attempts)
            if answer is None:
                continue
            checked = perf_counter()
            if self._check is None:
                check = problem.check(answer.x, answer.duals, tolerance)
            else:
                check = self._check(problem, answer.x, answer.duals, tolerance)
            check_time += perf_counter() - checked
            attempt = _attempt(name, answer, check)
            attempts.append(attempt)
            if attempt.accepted:
                return self.solution_type(
                    x=answer.x, backend=name, status=answer.status, build_time=answer.build_time,
                    solve_time=answer.solve_time, check_time=check_time, total_time=perf_counter() - started,
                    check=check, attempts=attempts,
                )
            backend.reset()  # never warm-start the next problem from a rejected answer
        raise NoSolutionFound(self.no_solution_message(problem, attempts), problem=problem, results=attempts)

    def no_solution_message(self, problem: Any, attempts: Sequence[Attempt]) -> str:
        """What NoSolutionFound says when every backend failed on ``problem``."""
        summary = "; ".join(attempt.describe() for attempt in attempts)
        return f"no backend returned a solution that passes graspqp's re-check for {problem!r}. {summary}."

    # ------------------------------------------------------------------ many problems

    def solve_batch(self, problems: Sequence[Any]) -> BatchResult:
        """Solve many problems: each backend in turn on every one not yet solved.

        The answers of one backend are re-checked together (the problem type's
        ``check_many``: one vectorised pass for LPs). Nothing is raised for an unsolved
        problem: its entry of :attr:`BatchResult.solutions` is None and its attempts say
        why, so that the caller, who knows what the problems stand for (grasps), can say so.
        Times: ``check_time`` is a solution's share of its backend's re-check pass,
        ``total_time`` its build + solve + that share.
        """
        for problem in problems:
            if not isinstance(problem, self.problem_type):
                raise InvalidInputError(f"expected {self.problem_type.__name__}s, got {type(problem).__name__}",
                                        "problems")
        solutions: list[Solution | None] = [None] * len(problems)
        attempts: list[list[Attempt]] = [[] for _ in problems]
        pending = list(range(len(problems)))
        for index, name in enumerate(self._names):
            if not pending:
                break
            backend = self._available(index, attempts[pending[0]])
            if backend is None:
                for i in pending[1:]:
                    attempts[i].append(attempts[pending[0]][-1])
                continue
            asked = [(i, self._ask(backend, name, problems[i], attempts[i])) for i in pending]
            answered = [(i, answer) for i, answer in asked if answer is not None]
            checked = perf_counter()
            checks = self.problem_type.check_many(
                [problems[i] for i, _ in answered], [a.x for _, a in answered], [a.duals for _, a in answered],
                self.tolerance,
            )
            share = (perf_counter() - checked) / max(1, len(answered))
            for (i, answer), check in zip(answered, checks):
                attempt = _attempt(name, answer, check)
                attempts[i].append(attempt)
                if attempt.accepted:
                    solutions[i] = self.solution_type(
                        x=answer.x, backend=name, status=answer.status, build_time=answer.build_time,
                        solve_time=answer.solve_time, check_time=share,
                        total_time=answer.build_time + answer.solve_time + share, check=check, attempts=attempts[i],
                    )
                else:
                    backend.reset()
            pending = [i for i in pending if solutions[i] is None]
        return BatchResult(solutions, attempts)

    # ------------------------------------------------------------------ shared steps

    def _available(self, index: int, attempts: list[Attempt]) -> Backend | None:
        """The backend at ``index``, or None (recorded as an attempt) if it is not installed."""
        try:
            return self.backend(index)
        except SolverNotAvailable as error:
            attempts.append(Attempt(self._names[index], False, str(error), "not available",
                                    error=f"SolverNotAvailable: {error}"))
            return None

    @staticmethod
    def _ask(backend: Backend, name: str, problem: Any, attempts: list[Attempt]) -> BackendAnswer | None:
        """The backend's answer, or None (recorded as an attempt) if it raised."""
        try:
            return backend.solve(problem)
        except Exception as error:  # a solver's own failure is an attempt, not a traceback
            backend.reset()
            text = f"{type(error).__name__}: {error}"
            attempts.append(Attempt(name, False, f"the backend raised {text}", "error", error=text))
            return None

    def __repr__(self) -> str:
        return f"{type(self).__name__}({list(self._names)!r})"


def _attempt(name: str, answer: BackendAnswer, check: Any) -> Attempt:
    """The attempt of one answer: accepted if the re-check passes and the solver did not deny an optimum."""
    accepted = check.passed and answer.optimal is not False
    reason = check.reason
    if check.passed and not accepted:
        reason = "the backend did not report an optimum"
    return Attempt(name, accepted, reason, answer.status, answer.x, check, answer.build_time, answer.solve_time)


class QPSolver(SolverChain):
    """A chain of QP backends (:class:`SolverChain`); tolerance: a :class:`~graspqp.optim.tolerance.Tolerance`."""

    kind = "qp"
    problem_type = QPProblem
    solution_type = QPSolution
    tolerance_type = Tolerance

    def prefer_compiled(self) -> bool:
        """Re-check each answer with the compiled check from now on, when numba is in use.

        The same test, one compiled call instead of ~25 numpy calls; every answer it does not
        pass is re-checked by the numpy check, whose verdict stands
        (:mod:`graspqp.optim.kkt_compiled`). A loop of many steps opts in (the hand stepper
        does); numba's import (~0.4 s) is not worth it for a few solves. Returns whether the
        compiled check is in use.
        """
        from ..optim.kkt_compiled import check_qp_compiled, compiled_qp_check

        kernel = compiled_qp_check()
        self._check = None if kernel is None else partial(check_qp_compiled, kernel=kernel)
        return kernel is not None

    def no_solution_message(self, problem: Any, attempts: Sequence[Attempt]) -> str:
        summary = "; ".join(attempt.describe() for attempt in attempts)
        return (
            f"no backend returned a solution that passes graspqp's re-check for the QP with n={problem.n}, "
            f"{problem.n_ineq} inequality and {problem.n_eq} equality rows. {summary}. If limits conflict, "
            f"soften them (graspqp.optim.soften) so the step stays feasible."
        )


class LPSolver(SolverChain):
    """A chain of force-closure LP backends, shared process-wide; tolerance: an :class:`~graspqp.optim.tolerance.LPTolerance`."""

    kind = "lp"
    problem_type = LPProblem
    solution_type = LPSolution
    tolerance_type = LPTolerance
    shared = True

    @classmethod
    def make(cls, first: str | Backend | None = None, *, fallback: bool | str | Sequence[str] = True,
             tolerance: Any = None) -> "LPSolver":
        """As :meth:`SolverChain.make`; the requested backend must be installed.

        Raises:
            UnknownNameError: an unknown name.
            SolverNotAvailable: the requested backend is not installed (names what to install).
        """
        chain = super().make(first, fallback=fallback, tolerance=tolerance)
        chain.backend(0)
        return chain  # type: ignore[return-value]


SolverChoice = Union[str, Backend, QPSolver, None]


def make_solver(
    solver: str | Backend | None = None,
    *,
    fallback: bool | Sequence[str] = True,
    tolerance: Tolerance | float | None = None,
) -> QPSolver:
    """A :class:`QPSolver` for ``solver`` (default: :func:`~graspqp.solvers.registry.default_solver`).

    Args:
        solver: a backend name or instance.
        fallback: True for :data:`~graspqp.solvers.registry.FALLBACK_ORDER` (installed
            ones, the requested backend left out), False for none, or a list of names.
        tolerance: the re-check's tolerance.

    Raises:
        UnknownNameError: a name is not registered (checked now, not at the first solve).
    """
    return QPSolver.make(solver, fallback=fallback, tolerance=tolerance)  # type: ignore[return-value]


def solve_qp(
    problem: QPProblem,
    solver: SolverChoice = None,
    *,
    fallback: bool | Sequence[str] = True,
    tolerance: Tolerance | float | None = None,
) -> QPSolution:
    """Solve ``problem`` and return a solution that passed graspqp's re-check.

    ``solver`` is a backend name, a Backend, or a :class:`QPSolver` (then ``fallback`` and
    ``tolerance`` are its own). A one-off call sets every backend up from scratch; a loop
    should hold a QPSolver (:func:`make_solver`) so that workspaces are reused.

    Raises:
        NoSolutionFound: no backend's answer passed (see :meth:`SolverChain.solve`).
    """
    if isinstance(solver, QPSolver):
        return solver.solve(problem)  # type: ignore[return-value]
    return make_solver(solver, fallback=fallback, tolerance=tolerance).solve(problem)  # type: ignore[return-value]
