"""The compiled fast path of free-contact refinement on a sphere or an ellipsoid (Experiment 1's loop).

:func:`compiled_free_refinement` runs the fixed-step loop of
:func:`~graspqp.refinement.run_refinement` for free contacts (:class:`FreeContactStepper`)
in one compiled call (:mod:`~graspqp.refinement.free_kernels`, numba) and returns the same
:class:`~graspqp.refinement.RefineResult` objects; the numpy loop is its twin, tested against
it to 1e-12 on Experiment 1's starts. It answers only what it computes exactly as the numpy
loop does — a :class:`~graspqp.surfaces.Sphere` or :class:`~graspqp.surfaces.Ellipsoid` (not
subclasses), one of the five laws of :mod:`graspqp.laws` (not subclasses), the fixed step
rule (the default on analytic surfaces) — and returns None otherwise, so the caller runs the
numpy loop. One step costs about a microsecond instead of ~300 µs at B = 1.

Fallback (documented in the README): without numba (a dependency; the kernels are optional),
or with the environment variable ``GRASPQP_NO_JIT`` set to anything but "" or "0", every run
takes the numpy loop, with the same results; so does every run after numba failed to compile
the kernels (a :class:`~graspqp.errors.GraspQPWarning` says so, once).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._jit import JIT_SWITCH, jit_disabled
from ..errors import GraspQPWarning
from ..laws import ApproximateNullSpace, ExactNullSpace, ForceResidual, Law, MomentResidual, Switching
from ..surfaces.analytic import Ellipsoid, Sphere
from ..surfaces.base import Surface
from .free import FreeContactStepper
from .loop import CONTACT_TOLERANCE, LoopSettings, Stepper
from .outcomes import Grasp, Outcome
from .result import RefineResult
from .step_rule import FixedStep, get_step_rule

__all__ = ["COMPILED_SURFACES", "DISABLE_VARIABLE", "compiled_free_refinement", "jit_available", "load_kernels"]

Array = NDArray[np.float64]

#: Set to anything but "" or "0" to run the numpy loop even where numba is installed.
DISABLE_VARIABLE = JIT_SWITCH

#: The surfaces the compiled loop computes (exact types: a subclass may change the query).
COMPILED_SURFACES: tuple[type, ...] = (Ellipsoid, Sphere)

_LAW_TYPES: dict[type, str] = {ForceResidual: "force", MomentResidual: "moment", ExactNullSpace: "exact",
                               ApproximateNullSpace: "approximate", Switching: "switching"}
_INITIAL_ROWS = 256
_kernels: Any = None
_missing = False


def load_kernels() -> Any:
    """The kernels module (importing numba), or None when numba is missing or the JIT is disabled."""
    global _kernels, _missing
    if jit_disabled() or _missing:
        return None
    if _kernels is None:
        try:
            from . import free_kernels
        except ImportError:  # numba not installed (or not importable): the numpy loop answers
            _missing = True
            return None
        _kernels = free_kernels
    return _kernels


def jit_available() -> bool:
    """Whether the compiled path is used (numba importable and not disabled)."""
    return load_kernels() is not None


def _law_parameter(law: Law) -> tuple[str, float] | None:
    name = _LAW_TYPES.get(type(law))
    if name is None:
        return None
    parameter = {"exact": "threshold", "approximate": "damping", "switching": "beta"}.get(name)
    return name, float(getattr(law, parameter)) if parameter else 0.0


def _surface_parameters(surface: Surface, kernels: Any) -> tuple[int, Array]:
    """(the kernels' surface code, its parameters) of a Sphere or an Ellipsoid."""
    if type(surface) is Ellipsoid:
        return kernels.SURFACE_ELLIPSOID, np.concatenate([surface.solid.center, surface.solid.semi_axes])
    return kernels.SURFACE_SPHERE, np.concatenate([surface.solid.center, [surface.solid.radius, surface.fingertip_radius]])


def compiled_free_refinement(surface: Surface, stepper: Stepper, state: Array, law: Law,
                             settings: LoopSettings, length_scale: float) -> list[RefineResult] | None:
    """:func:`~graspqp.refinement.run_refinement`'s results for this run from the compiled loop, or None.

    None when the run is not one the kernels compute (see the module docstring) or the JIT is
    unavailable; the caller then runs the numpy loop.
    """
    law_code = _law_parameter(law)
    # Decide on the run first: numba is imported only for a run the kernels compute (a mesh's
    # first step must not pay for it).
    if (law_code is None or type(stepper) is not FreeContactStepper or type(surface) not in COMPILED_SURFACES
            or type(get_step_rule(settings.step_rule)) is not FixedStep):
        return None
    kernels = load_kernels()
    if kernels is None:
        return None
    geometry = _surface_parameters(surface, kernels)
    batch, count = state.shape[0], stepper.contact_count
    run = _Run(batch, count, settings.max_steps)
    states = np.ascontiguousarray(state, dtype=np.float64).copy()
    iterations = np.zeros(batch, dtype=np.int64)
    status = np.zeros(batch, dtype=np.int64)
    while True:
        try:
            _run_kernel(kernels, geometry, law_code, states, iterations, status, settings, length_scale, run)
        except Exception as error:
            if not type(error).__module__.startswith("numba"):
                raise
            _give_up(error)  # a numba that cannot compile the kernels here: the numpy loop answers
            return None
        if np.all(status != 0):
            break
        run.grow()
    return run.results(iterations, status, repr(law), float(length_scale))


def _give_up(error: Exception) -> None:
    """Stop using the kernels in this process, saying why once."""
    global _missing
    _missing = True
    warnings.warn(f"numba could not compile graspqp's free-contact kernels ({type(error).__name__}); "
                  f"using the numpy loop (same results, slower)", GraspQPWarning, stacklevel=4)


def _run_kernel(kernels: Any, geometry: tuple[int, Array], law_code: tuple[str, float], states: Array,
                iterations: NDArray[np.int64], status: NDArray[np.int64], settings: LoopSettings,
                length_scale: float, run: "_Run") -> None:
    """One call of :func:`~graspqp.refinement.free_kernels.run_grasps` on ``run``'s arrays."""
    kernels.run_grasps(geometry[0], geometry[1], kernels.LAW_CODES[law_code[0]], law_code[1], states, iterations,
                       status, settings.step * length_scale, settings.max_move * length_scale, settings.tol,
                       float(length_scale), settings.max_steps, run.history, run.trajectory, run.configurations,
                       run.best_merit, run.best_step, run.best_normals, run.best_contacts, run.final_normals,
                       run.final_contacts, run.final_residual)


class _Run:
    """The kernel's output arrays for a batch, grown (doubling) as the run needs rows."""

    def __init__(self, batch: int, count: int, max_steps: int) -> None:
        rows = min(max_steps + 1, _INITIAL_ROWS)
        self.max_rows = max_steps + 1
        self.history = np.full((batch, rows, 2), np.nan)
        self.trajectory = np.full((batch, rows, count, 3), np.nan)
        self.configurations = np.full((batch, rows, 3 * count), np.nan)
        self.best_merit = np.full(batch, np.inf)
        self.best_step = np.zeros(batch, dtype=np.int64)
        self.best_normals, self.best_contacts = np.zeros((batch, count, 3)), np.zeros((batch, count, 3))
        self.final_normals, self.final_contacts = np.zeros((batch, count, 3)), np.zeros((batch, count, 3))
        self.final_residual = np.zeros((batch, 8))

    def grow(self) -> None:
        rows = min(2 * self.history.shape[1], self.max_rows)

        def grown(array: Array) -> Array:
            out = np.full((array.shape[0], rows) + array.shape[2:], np.nan)
            out[:, : array.shape[1]] = array
            return out

        self.history, self.trajectory = grown(self.history), grown(self.trajectory)
        self.configurations = grown(self.configurations)

    def _grasp(self, index: int, step: int, normals: Array, contacts: Array, touch: float) -> Grasp:
        """The iterate of grasp ``index`` at ``step`` (free contacts: on the surface, so in contact)."""
        count = normals.shape[0]
        return Grasp(step=step, force_error=float(self.history[index, step, 0]),
                     moment_error=float(self.history[index, step, 1]), points=self.trajectory[index, step].copy(),
                     contacts=contacts.copy(), normals=normals.copy(), fingertip_distance=np.zeros(count),
                     in_contact=True, configuration=self.configurations[index, step].copy())

    def results(self, iterations: NDArray[np.int64], status: NDArray[np.int64], law: str,
                length_scale: float) -> list[RefineResult]:
        """The RefineResult of each grasp, as :class:`~graspqp.refinement.trace.RunLog` builds them."""
        touch = CONTACT_TOLERANCE * length_scale
        results = []
        for index in range(iterations.shape[0]):
            taken = int(iterations[index])
            final = self._grasp(index, taken, self.final_normals[index], self.final_contacts[index], touch)
            best = None if not np.isfinite(self.best_merit[index]) else self._grasp(
                index, int(self.best_step[index]), self.best_normals[index], self.best_contacts[index], touch)
            outcome = Outcome(step_rule="fixed", accepted_steps=taken, contact_tolerance=float(touch))
            results.append(RefineResult(
                converged=bool(status[index] == 1), status="converged" if status[index] == 1 else "max_steps",
                points=final.points, contacts=final.contacts, normals=final.normals, steps=taken,
                history=self.history[index, : taken + 1], trajectory=self.trajectory[index, : taken + 1], law=law,
                length_scale=length_scale, force=self.final_residual[index, :3].copy(),
                moment=self.final_residual[index, 3:6].copy(), configuration=self.configurations[index, : taken + 1],
                final=final, best=best, outcome=outcome,
            ))
        return results
