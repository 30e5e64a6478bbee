"""The exit codes of ``mesh-grasp`` and the one error type its commands raise.

A command ends with one line on stderr and one of :data:`EXIT_CODES`; :func:`exit_for`
says which line and which code for any exception that ends a command.
"""

from __future__ import annotations

from ..errors import GraspQPError, NoSolutionFound, SolverNotAvailable

__all__ = [
    "EXIT_OK",
    "EXIT_INTERNAL",
    "EXIT_USAGE",
    "EXIT_INPUT",
    "EXIT_SOLVER",
    "EXIT_OUTPUT",
    "EXIT_INTERRUPTED",
    "EXIT_TERMINATED",
    "EXIT_BROKEN_PIPE",
    "Terminated",
    "EXIT_CODES",
    "CommandError",
    "exit_for",
]

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_USAGE = 2
EXIT_INPUT = 3
EXIT_SOLVER = 4
EXIT_OUTPUT = 5
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143
EXIT_BROKEN_PIPE = 141

EXIT_CODES: dict[int, str] = {
    EXIT_OK: "success (also when some trials did not converge: the report says which)",
    EXIT_INTERNAL: "internal error (a bug: please report it; MESH_GRASP_TRACEBACK=1 shows the traceback)",
    EXIT_USAGE: (
        "bad usage: unknown or malformed option, impossible combination, feature not available yet, or an optional "
        "extra not installed (pip install graspqp[physics] for validate and --validate)"
    ),
    EXIT_INPUT: "bad input: missing, unreadable, empty or unrepairable mesh; bad spec; bad or NaN points",
    EXIT_SOLVER: (
        "solver failure: no backend's answer passed graspqp's re-check (a run whose hand stopped at an "
        "unsolved step QP still writes its complete report, trial status solver_failed), or a backend is not installed"
    ),
    EXIT_OUTPUT: "an output file (--json, --plot) cannot be written",
    EXIT_INTERRUPTED: "interrupted (Ctrl-C, SIGINT): temporaries removed, no output written",
    EXIT_BROKEN_PIPE: "stdout closed early (mesh-grasp ... | head): ended quietly, as a tool killed by SIGPIPE",
    EXIT_TERMINATED: "terminated (SIGTERM): temporaries removed, no output written",
}
"""Every exit code of ``mesh-grasp`` and what it means (also listed by ``--help``)."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised by ``mesh-grasp``'s handler: a KeyboardInterrupt, so Ctrl-C's cleanup runs for it too."""


class CommandError(Exception):
    """An error the command reports as one line and an exit code (see :data:`EXIT_CODES`)."""

    def __init__(self, message: str, code: int) -> None:
        super().__init__(message)
        self.code = code


def exit_for(error: BaseException) -> tuple[str, int]:
    """The message (before whitespace is collapsed) and exit code of an error ending a command.

    A :class:`CommandError` carries its own code; a missing optional extra (MuJoCo or coacd
    for physics validation: :class:`~graspqp.physics.PhysicsNotAvailable`, whose message
    names ``pip install graspqp[physics]``) is :data:`EXIT_USAGE`, as the dataset command
    answers a missing pyarrow; a solver that found no answer, or is not installed, is
    :data:`EXIT_SOLVER`; any other graspqp error (a bad mesh, spec or argument) is
    :data:`EXIT_INPUT`; Ctrl-C is :data:`EXIT_INTERRUPTED`, SIGTERM
    (:class:`Terminated`) :data:`EXIT_TERMINATED`; anything else is a bug,
    :data:`EXIT_INTERNAL`.
    """
    if isinstance(error, CommandError):
        return str(error), error.code
    if isinstance(error, GraspQPError):
        # Imported here, on the error path: the physics package stays out of the start-up.
        from ..physics.errors import PhysicsNotAvailable

        if isinstance(error, PhysicsNotAvailable):
            return str(error), EXIT_USAGE
    if isinstance(error, (NoSolutionFound, SolverNotAvailable)):
        return f"solver failure: {error}", EXIT_SOLVER
    if isinstance(error, GraspQPError):  # MeshError, InvalidInputError, ...
        return str(error), EXIT_INPUT
    if isinstance(error, Terminated):
        return "terminated", EXIT_TERMINATED
    if isinstance(error, KeyboardInterrupt):
        return "interrupted", EXIT_INTERRUPTED
    message = f"internal error: {type(error).__name__}: {error} (a bug; MESH_GRASP_TRACEBACK=1 shows where)"
    return message, EXIT_INTERNAL
