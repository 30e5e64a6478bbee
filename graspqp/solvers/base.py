"""The base class of every QP solver backend, and the raw answer a backend gives.

A backend turns a :class:`~graspqp.qp.QPProblem` into one solver's own data, solves it,
and hands back a :class:`BackendAnswer` in graspqp's terms: the point, the solver's status
string, the multipliers in graspqp's stacked sign convention (see :mod:`graspqp.qp`), and
the time spent building and solving. A backend does **not** decide whether its answer is
good: :class:`graspqp.solvers.QPSolver` re-checks every answer against the problem with
:meth:`QPProblem.check` and falls back to the next backend when it fails. A backend may
raise any exception on bad luck (a solver's ValueError, a failed factorisation); the
QPSolver records it as a rejected attempt.

Backends are stateful: one instance keeps its solver's workspace between calls and, when
the next problem has the same structure (shapes, and whichever infinite-bound pattern the
solver cares about), only updates the numbers. That is what a control loop wants: hold one
:class:`~graspqp.solvers.QPSolver` (and so one backend instance) for a whole trajectory.
"""

from __future__ import annotations

import importlib.util
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ..qp import QPDuals, QPProblem

__all__ = ["Backend", "BackendAnswer", "modules_installed"]


@dataclass(eq=False)
class BackendAnswer:
    """What a backend returned, before graspqp's re-check.

    Attributes:
        x: the point (a fresh array the caller may keep), or None if the solver gave none.
        status: the solver's own status, as a short lower-case string ("solved",
            "infeasible", "max iterations", ...).
        duals: the multipliers in graspqp's stacked convention, or None.
        build_time: seconds spent converting the problem and setting up/updating the solver.
        solve_time: seconds spent in the solver's solve call.
        iterations: the solver's iteration count, if it reports one.
        info: anything else worth keeping (solver-specific).
    """

    x: NDArray[np.float64] | None
    status: str
    duals: QPDuals | None = None
    build_time: float = 0.0
    solve_time: float = 0.0
    iterations: int | None = None
    info: dict[str, Any] = field(default_factory=dict)


def modules_installed(*modules: str) -> bool:
    """True if every named top-level module can be imported (without importing it)."""
    return all(importlib.util.find_spec(module) is not None for module in modules)


class Backend(ABC):
    """One QP solver behind graspqp's interface.

    Subclasses set ``requires`` (the modules they import) and implement :meth:`solve`;
    they import their solver package inside methods, never at module level, so that
    ``import graspqp.solvers`` stays cheap.

    Attributes:
        name: the registry name ("daqp", "qpsolvers:osqp", "cvxpy:clarabel", ...).
    """

    requires: ClassVar[tuple[str, ...]] = ()
    name: str = "backend"

    @classmethod
    def installed(cls) -> bool:
        """True if the packages this backend needs are installed."""
        return modules_installed(*cls.requires)

    @abstractmethod
    def solve(self, problem: QPProblem) -> BackendAnswer:
        """Solve ``problem`` (reusing this instance's workspace when the structure allows)."""

    def reset(self) -> None:
        """Forget any workspace kept between calls (the next solve sets up from scratch)."""

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r}>"
