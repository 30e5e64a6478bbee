"""Base class of the force-closure LP backends, and what one solve returns.

A backend takes a :class:`~graspqp.closure.lp.ClosureLP` and returns an :class:`LPAnswer`:
the primal point x = (λ, t) and the multipliers of the M constraints t − λᵢ ≤ 0, in the
solver's own sign convention (the re-check in :mod:`graspqp.closure.recheck` fixes the
sign). A backend never decides the verdict: the re-check does, from these two vectors.

Backends import their package lazily (cvxpy alone costs about a second) and keep any
set-up-once workspace per problem size.
"""

from __future__ import annotations

import importlib.util
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from ..lp import ClosureLP

__all__ = ["LPAnswer", "ClosureBackend"]

SOLVER_TOL = 1e-10
"""Tolerance the backends ask their solvers for (well below the re-check's 1e-7)."""


@dataclass(frozen=True)
class LPAnswer:
    """What one backend returned for one LP.

    Attributes:
        backend: backend name.
        status: the solver's own status, as text ("optimal", "infeasible", "error: ..."...).
        optimal: whether the solver itself claims an optimum (not trusted on its own).
        x: (M+1,) primal point (λ, t), or None.
        bound_duals: (M,) multipliers of t − λᵢ ≤ 0 (any sign convention), or None.
    """

    backend: str
    status: str
    optimal: bool
    x: NDArray[np.float64] | None = None
    bound_duals: NDArray[np.float64] | None = None


class ClosureBackend(ABC):
    """An LP solver behind the force-closure test.

    Subclasses set :attr:`name` (registry key) and :attr:`package` (import name checked by
    :meth:`available`) and implement :meth:`solve`.
    """

    name: ClassVar[str]
    package: ClassVar[str]

    @classmethod
    def available(cls) -> bool:
        """Whether the backend's package is installed (without importing it)."""
        return importlib.util.find_spec(cls.package) is not None

    @abstractmethod
    def solve(self, lp: ClosureLP) -> LPAnswer:
        """Solve ``lp``; may raise anything (the caller records it as a failed answer)."""

    def failed(self, status: str) -> LPAnswer:
        """An answer carrying no point."""
        return LPAnswer(backend=self.name, status=status, optimal=False)

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"
