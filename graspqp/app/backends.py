"""The one check of a QP backend named on the command line (``--solver``, ``--backend``)."""

from __future__ import annotations

from .exits import EXIT_SOLVER, EXIT_USAGE, CommandError

__all__ = ["check_backend"]


def check_backend(name: str, option: str) -> None:
    """Raise CommandError unless ``name`` is a known (else EXIT_USAGE), installed (else EXIT_SOLVER) QP backend.

    ``option`` ("--solver", "--backend") is named in the message.
    """
    from ..solvers import available_solvers, backend_names

    if name not in backend_names():
        choices = ", ".join(backend_names())
        raise CommandError(f"unknown {option} {name!r}; choose one of: {choices} (see mesh-grasp solvers)", EXIT_USAGE)
    if name not in available_solvers():
        raise CommandError(f"{option} {name!r} is not installed here (see mesh-grasp solvers)", EXIT_SOLVER)
