"""The base class of every solver backend, QP and LP, and the raw answer a backend gives.

A backend turns a problem of its kind — a :class:`~graspqp.optim.qp.QPProblem` (``kind =
"qp"``) or the force-closure :class:`~graspqp.optim.lp.LPProblem` (``kind = "lp"``) — into
one solver's own data, solves it, and hands back a :class:`BackendAnswer` in graspqp's
terms: the point, the solver's status string, the multipliers in graspqp's convention, and
the time spent building and solving. A backend does **not** decide whether its answer is
good: the solver chain (:mod:`graspqp.solvers.chain`) re-checks every answer against the
problem (:mod:`graspqp.optim.kkt`) and falls back to the next backend when it fails. A
backend may raise any exception on bad luck (a solver's ValueError, a failed
factorisation); the chain records it as a rejected attempt.

Backends are stateful: one instance keeps its solver's workspace between calls and, when
the next problem has the same structure (shapes, and whichever infinite-bound pattern the
solver cares about), only updates the numbers. That is what a control loop wants: hold one
:class:`~graspqp.solvers.QPSolver` (and so one backend instance) for a whole trajectory.
Backends import their solver package inside methods (or ``__init__``), never at module
level, so that ``import graspqp.solvers`` stays cheap.
"""

from __future__ import annotations

import importlib.util
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar, Union

import numpy as np
from numpy.typing import NDArray

from ..optim.lp import LPProblem
from ..optim.qp import QPProblem
from ..optim.solution import QPDuals

__all__ = ["Backend", "BackendAnswer", "PROBLEM_KINDS", "Problem", "modules_installed"]

Problem = Union[QPProblem, LPProblem]

#: The problem kinds a backend can solve, and their problem types.
PROBLEM_KINDS: dict[str, type] = {"qp": QPProblem, "lp": LPProblem}


@dataclass(eq=False)
class BackendAnswer:
    """What a backend returned, before graspqp's re-check.

    Attributes:
        x: the point (a fresh array the caller may keep), or None if the solver gave none.
        status: the solver's own status, as a short string ("solved", "infeasible",
            "max iterations", ...).
        duals: the multipliers in graspqp's convention, or None: a
            :class:`~graspqp.optim.solution.QPDuals` on the stacked rows for a QP; for the
            LP the (M,) multipliers of the rows t − λᵢ ≤ 0 (any sign: the re-check fixes it).
        build_time: seconds spent converting the problem and setting up/updating the solver.
        solve_time: seconds spent in the solver's solve call.
        iterations: the solver's iteration count, if it reports one.
        optimal: whether the solver itself reports an optimum; None if it does not say
            (the QP backends: their status is informational). An answer whose solver says
            False is rejected even when the re-check passes it; True is never trusted alone.
        info: anything else worth keeping (solver-specific).
    """

    x: NDArray[np.float64] | None
    status: str
    duals: QPDuals | NDArray[np.float64] | None = None
    build_time: float = 0.0
    solve_time: float = 0.0
    iterations: int | None = None
    optimal: bool | None = None
    info: dict[str, Any] = field(default_factory=dict)


def modules_installed(*modules: str) -> bool:
    """True if every named top-level module can be imported (without importing it)."""
    return all(importlib.util.find_spec(module) is not None for module in modules)


class Backend(ABC):
    """One solver behind graspqp's interface, for one problem kind.

    Subclasses set ``kind`` ("qp" or "lp"), ``requires`` (the modules they import) and
    ``install`` (what to ``pip install`` to get them, default: the modules' names), and
    implement :meth:`solve`.

    Attributes:
        name: the registry name ("daqp", "qpsolvers:osqp", "cvxpy:clarabel", ...).
    """

    kind: ClassVar[str] = "qp"
    requires: ClassVar[tuple[str, ...]] = ()
    install: ClassVar[str] = ""
    name: str = "backend"

    @classmethod
    def installed(cls) -> bool:
        """True if the packages this backend needs are installed."""
        return modules_installed(*cls.requires)

    @classmethod
    def install_hint(cls) -> str:
        """The ``pip install`` argument that provides this backend's packages."""
        return cls.install or " ".join(cls.requires)

    @abstractmethod
    def solve(self, problem: Any) -> BackendAnswer:
        """Solve ``problem`` (reusing this instance's workspace when the structure allows)."""

    def reset(self) -> None:
        """Forget any workspace kept between calls (the next solve sets up from scratch)."""

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r}>"
