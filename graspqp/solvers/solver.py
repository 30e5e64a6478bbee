"""Solving a QPProblem: one backend after another until an answer passes the re-check.

:class:`QPSolver` holds a chain of backends (the requested one, then the fallbacks) and
their workspaces; a control loop keeps one for a whole trajectory. Every answer is
re-checked with :meth:`graspqp.qp.QPProblem.check` (feasibility and the KKT conditions),
whatever the solver's status says. A rejected answer, or an exception raised by a backend,
becomes an :class:`~graspqp.qp.Attempt` with the reason, and the next backend is tried. If
none passes, :class:`~graspqp.errors.NoSolutionFound` carries the problem and every attempt.

An infeasible problem (conflicting limits) therefore ends in NoSolutionFound. To stay
feasible instead, soften the limits that may conflict with :func:`graspqp.qp.soften` and
solve that problem; its :class:`~graspqp.qp.SlackMap` reports the violated rows.
"""

from __future__ import annotations

from time import perf_counter
from typing import Sequence, Union

from ..errors import InvalidInputError, NoSolutionFound, SolverNotAvailable
from ..qp import Attempt, QPCheck, QPProblem, QPSolution, Tolerance
from .base import Backend
from .registry import FALLBACK_ORDER, available_solvers, default_solver, make_backend

__all__ = ["QPSolver", "make_solver", "solve_qp", "SolverChoice"]

SolverChoice = Union[str, Backend, "QPSolver", None]


class QPSolver:
    """A chain of backends, tried in order, each answer re-checked; keeps workspaces.

    Args:
        backends: names (``"daqp"``...) or :class:`~graspqp.solvers.base.Backend`
            instances, tried in this order. Names are instantiated on first use, so a
            fallback that is never reached is never imported.
        tolerance: the re-check's :class:`~graspqp.qp.Tolerance` (or one number).
    """

    def __init__(self, backends: Sequence[str | Backend], tolerance: Tolerance | float | None = None) -> None:
        if isinstance(backends, (str, Backend)):
            backends = [backends]
        if not backends:
            raise InvalidInputError("a QPSolver needs at least one backend", "backends")
        self.tolerance = Tolerance.of(tolerance)
        self._names: list[str] = []
        self._instances: list[Backend | None] = []
        for item in backends:
            if isinstance(item, Backend):
                self._names.append(item.name)
                self._instances.append(item)
            elif isinstance(item, str):
                self._names.append(item)
                self._instances.append(None)
            else:
                raise InvalidInputError(f"backends must be names or Backend instances, got {item!r}", "backends")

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

    def _backend(self, index: int) -> Backend:
        backend = self._instances[index]
        if backend is None:
            backend = make_backend(self._names[index])
            self._instances[index] = backend
        return backend

    def solve(self, problem: QPProblem) -> QPSolution:
        """Solve ``problem``; the first answer that passes the re-check is returned.

        Raises:
            InvalidInputError: ``problem`` is not a QPProblem.
            NoSolutionFound: no backend's answer passed (``error.results`` lists the
                attempts, ``error.problem`` is the problem).
        """
        if not isinstance(problem, QPProblem):
            raise InvalidInputError(f"expected a QPProblem, got {type(problem).__name__}", "problem")
        started = perf_counter()
        attempts: list[Attempt] = []
        check_time = 0.0
        tolerance = self.tolerance
        for index, name in enumerate(self._names):
            try:
                backend = self._backend(index)
            except SolverNotAvailable as error:
                attempts.append(Attempt(name, False, str(error), "not available", error=f"SolverNotAvailable: {error}"))
                continue
            try:
                answer = backend.solve(problem)
            except Exception as error:  # a solver's own failure is an attempt, not a traceback
                backend.reset()
                attempts.append(Attempt(name, False, f"the backend raised {type(error).__name__}: {error}", "error",
                                        error=f"{type(error).__name__}: {error}"))
                continue
            checked = perf_counter()
            check: QPCheck = problem.check(answer.x, answer.duals, tolerance)
            check_time += perf_counter() - checked
            attempt = Attempt(name, check.passed, check.reason, answer.status, answer.x, check,
                              answer.build_time, answer.solve_time)
            attempts.append(attempt)
            if check.passed:
                return QPSolution(
                    x=answer.x, backend=name, status=answer.status, build_time=answer.build_time,
                    solve_time=answer.solve_time, check_time=check_time, total_time=perf_counter() - started,
                    check=check, attempts=attempts,
                )
            backend.reset()  # never warm-start the next step from a rejected answer
        summary = "; ".join(f"{a.backend} ({a.status}): {a.reason}" for a in attempts)
        raise NoSolutionFound(
            f"no backend returned a solution that passes graspqp's re-check for the QP with n={problem.n}, "
            f"{problem.n_ineq} inequality and {problem.n_eq} equality rows. {summary}. If limits conflict, "
            f"soften them (graspqp.qp.soften) so the step stays feasible.",
            problem=problem,
            results=attempts,
        )

    def __repr__(self) -> str:
        return f"QPSolver({list(self._names)!r})"


def _chain(solver: str | Backend, fallback: bool | Sequence[str]) -> list[str | Backend]:
    chain: list[str | Backend] = [solver]
    first = solver.name if isinstance(solver, Backend) else solver
    if fallback is True:
        installed = set(available_solvers())
        chain += [name for name in FALLBACK_ORDER if name != first and name in installed]
    elif fallback:
        if isinstance(fallback, str):
            fallback = [fallback]
        chain += [name for name in fallback if name != first]
    return chain


def make_solver(
    solver: str | Backend | None = None,
    *,
    fallback: bool | Sequence[str] = True,
    tolerance: Tolerance | float | None = None,
) -> QPSolver:
    """A :class:`QPSolver` for ``solver`` (default: :func:`default_solver`).

    Args:
        solver: a backend name or instance.
        fallback: True for :data:`~graspqp.solvers.registry.FALLBACK_ORDER` (installed
            ones, the requested backend left out), False for none, or a list of names.
        tolerance: the re-check's tolerance.

    Raises:
        UnknownNameError: a name is not registered (checked now, not at the first solve).
    """
    from .registry import spec

    solver = default_solver() if solver is None else solver
    chain = _chain(solver, fallback)
    for item in chain:
        if isinstance(item, str):
            spec(item)  # unknown names fail here, with the list of known ones
    return QPSolver(chain, tolerance)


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
        NoSolutionFound: no backend's answer passed (see :meth:`QPSolver.solve`).
    """
    if isinstance(solver, QPSolver):
        return solver.solve(problem)
    return make_solver(solver, fallback=fallback, tolerance=tolerance).solve(problem)
