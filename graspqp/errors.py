"""The package's own exceptions.

Every error that graspqp raises on purpose derives from :class:`GraspQPError`, so a caller
(or the ``mesh-grasp`` command) can catch one type and show one clear line. Each exception
carries the context needed to act on it: the argument that was wrong, the problem that
could not be solved, the answers each solver gave.
"""

from __future__ import annotations

from typing import Any, Sequence


class GraspQPError(Exception):
    """Base class of every exception raised by graspqp."""


class InvalidInputError(GraspQPError, ValueError):
    """An argument has the wrong shape, contains NaN/inf, or is out of its range.

    Attributes:
        argument: name of the offending argument (``"points"``, ``"radius"``...), or None.
    """

    def __init__(self, message: str, argument: str | None = None) -> None:
        super().__init__(message)
        self.argument = argument


class UnknownNameError(InvalidInputError, KeyError):
    """A name (law, solver, surface kind...) is not one graspqp knows.

    Attributes:
        name: the name that was given.
        choices: the names that would have been accepted.
    """

    def __init__(self, kind: str, name: str, choices: Sequence[str]) -> None:
        self.name = name
        self.choices = tuple(choices)
        super().__init__(
            f"unknown {kind} {name!r}; choose one of: {', '.join(self.choices)}", argument=kind
        )

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0])


class MeshError(GraspQPError):
    """A mesh file is missing, unreadable, empty, or cannot be made watertight.

    Attributes:
        path: the file (or description of the mesh) concerned, if any.
    """

    def __init__(self, message: str, path: str | None = None) -> None:
        super().__init__(message)
        self.path = path


class NoSolutionFound(GraspQPError):
    """No solver backend returned an answer that passed graspqp's own re-check.

    Attributes:
        problem: the problem that was posed (a :class:`graspqp.optim.QPProblem` or
            :class:`graspqp.optim.LPProblem`).
        results: one :class:`graspqp.optim.Attempt` per backend tried, in order: what that
            backend returned and why it was rejected.
    """

    def __init__(self, message: str, problem: Any = None, results: Sequence[Any] = ()) -> None:
        super().__init__(message)
        self.problem = problem
        self.results = list(results)


class SolverNotAvailable(GraspQPError):
    """A solver backend was asked for by name but its package is not installed.

    Attributes:
        name: the backend asked for.
        reason: why it cannot be used.
        install: what to ``pip install`` to get it (a package or ``graspqp[extra]``), or None.
    """

    def __init__(self, name: str, reason: str, install: str | None = None) -> None:
        hint = f"; install it with: pip install {install}" if install else ""
        super().__init__(f"solver backend {name!r} is not available: {reason}{hint}")
        self.name = name
        self.reason = reason
        self.install = install


class HandModelError(GraspQPError):
    """A hand model (MJCF or URDF) cannot be loaded or used as a hand: the file does not load,
    a fingertip name is unknown, a coupling or joint type cannot be modelled, too few fingertips.

    Attributes:
        model: the model file (or description) concerned.
        reason: what is wrong, in one line.
    """

    def __init__(self, model: str, reason: str) -> None:
        super().__init__(f"hand model {model}: {reason}")
        self.model = model
        self.reason = reason


class HandsNotAvailable(GraspQPError, ImportError):
    """Hands from models need MuJoCo, which could not be imported.

    Attributes:
        reason: the ImportError's message.
    """

    def __init__(self, reason: str) -> None:
        super().__init__(
            f"hands from MJCF/URDF models need the 'mujoco' package, which could not be imported ({reason}); "
            "install it with: pip install graspqp[hands] (or graspqp[physics])"
        )
        self.reason = reason


class GraspQPWarning(UserWarning):
    """Something graspqp worked around and the user should know about (a mesh that was
    repaired, an offset surface of an open mesh...). Filter it with
    ``warnings.simplefilter("ignore", graspqp.errors.GraspQPWarning)``."""
