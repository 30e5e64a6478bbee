"""The solver comparison: every installed QP backend on recorded step QPs, every LP backend on grasps.

In the manner of qpbenchmark: a fixed test set of problems that graspqp really poses, every
installed backend at two accuracy settings, and a success rate that counts only answers that
pass graspqp's *own* re-check (:meth:`graspqp.optim.qp.QPProblem.check`; a solver's "solved" flag
counts for nothing). ``benchmarks/solvers.py`` records the test set and writes the full
report; ``mesh-grasp bench`` runs a quick version. Both use this module.

**Problem sets.** ``benchmarks/data/step_problems_<name>.npz`` (see :data:`PROBLEM_SET_FILES`),
written by ``benchmarks/solvers.py`` with :func:`save_problem_set`: the step QPs of the
paper's Experiment 1 (free contacts on the ellipsoid with semi-axes 1, 2, 3), of the
towel-roll runs (the gripper with collision limits, cylinder on a table) and of the bottle
runs (the gripper on the YCB mustard and bleach bottles), subsampled across trials and kinds
of step (:func:`select_step_problems`). Their metadata also keep the runs' final grasps, for
the LP comparison. In an installed package without the repository
:func:`generate_problem_sets` makes small sets of the same kinds on the fly (free contacts on
the ellipsoid, the gripper on an analytic towel roll), and the report says so.

**Accuracy settings** (:data:`ACCURACIES`, per backend in :func:`backend_settings`):

* ``default``: each solver's own default tolerances — what a plain call gets. Only options
  that do not change accuracy are set: verbosity off, Clarabel's presolve and zero-dropping
  off (needed for its in-place updates), OSQP polishing off (OSQP 1.x's default; cvxpy turns
  it on, and it prints on every solve without an active set, osqp/osqp#785), cvxpy+OSQP
  warm start off (cvxpy's cached warm start returned stale points, see DESIGN.md), HiGHS
  capped at 1000 QP iterations and 0.5 s (it cycled without end on a test problem).
* ``high_accuracy``: the settings graspqp ships (:func:`graspqp.solvers.make_backend`), chosen
  so that answers pass the re-check: daqp primal_tol 1e-9, OSQP eps 1e-9, Clarabel and PIQP
  duality gap 1e-18 absolute / 1e-12 relative, ProxQP eps 1e-9 with its duality-gap check
  on. quadprog has no tolerance, and graspqp does not tighten HiGHS, so for those two both
  levels are the same settings.

**Per backend and accuracy** (:class:`QPRow`): success (answers passing the re-check at the
default :class:`~graspqp.optim.tolerance.Tolerance`), also at a 100x tighter one (``tight_passed``);
shifted geometric means of the solve time and of build+solve (the backend's own data
conversion/update plus its solve), medians over ``repeats`` passes per problem; the worst
primal residual among the answers that had a point; the largest ‖x − x_ref‖∞ among passed
answers, x_ref a high-accuracy reference (:func:`graspqp.solvers.compare.reference_solution`:
a solver's answer polished on its active set and verified at the tight tolerance; for
problems with at most :data:`ENUMERATION_SIDES` inequality sides it is also compared with the
exhaustive active-set enumeration, which uses no solver).

**Shifted geometric mean** (:func:`~graspqp.solvers.compare.shifted_geometric_mean`):
exp(mean(log(tᵢ + s))) − s, the formula of qpbenchmark's ``shgeom``. qpbenchmark uses a shift
s = 10 in the metric's unit (seconds for run times); on these microsecond solves that would
make every ratio 1.000, so the shift is s = 10 µs, the size of one fast step solve. The
absolute means (µs) use every problem's measured time; ``slowdown`` follows qpbenchmark
exactly otherwise: a problem whose answer failed the re-check counts at a time limit
(:data:`FAILURE_TIME`, 10 ms: a missed step of a 100 Hz loop), and the mean is divided by the
best backend's at the same accuracy (1.0 = best).

**Force-closure LPs** (:class:`LPRow`): the LP of :mod:`graspqp.closure.lp` for the final
grasps of the recorded runs and for random grasps (2 soft or 3 hard contacts on the unit
sphere, μ = 0.5, 8 cone edges), built as :func:`graspqp.closure.force_closure_from_wrenches`
builds it (rank test, row reduction; infeasible LPs are decided before any solver and left
out), solved by every installed LP backend at the settings graspqp ships (1e-10; the LP
backends take no settings), and accepted only when the backend claims an optimum *and* the
answer passes :func:`graspqp.optim.kkt.lp_residuals` at ``RECHECK_TOL``. The
reference margin is the first answer (highspy, daqp, clarabel, ...) whose residuals are
below 1e-9; the distance is |margin − reference margin|.
"""

from __future__ import annotations

import contextlib
import math
import os
import statistics
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from time import perf_counter
from typing import Any, Callable, Iterator, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from .closure.settings import DEFAULT_CLOSURE
from .errors import InvalidInputError, NoSolutionFound, SolverNotAvailable, UnknownNameError
from .optim import QPProblem, Tolerance
from .solvers.base import Backend, BackendAnswer

__all__ = [
    "ACCURACIES",
    "BenchReport",
    "FAILURE_TIME",
    "GraspSet",
    "LPRow",
    "PROBLEM_SET_FILES",
    "ProblemSet",
    "QPRow",
    "TIGHT_TOLERANCE",
    "backend_settings",
    "closure_comparison",
    "data_directory",
    "final_grasps",
    "format_sci",
    "format_table",
    "format_us",
    "generate_problem_sets",
    "load_problem_sets",
    "make_bench_backend",
    "problem_set_from_runs",
    "qp_comparison",
    "quick_bench",
    "lp_grasp_sets",
    "quiet_stdout",
    "random_grasps",
    "reference_solutions",
    "save_problem_set",
    "select_step_problems",
]

Array = NDArray[np.float64]

ACCURACIES: tuple[str, ...] = ("default", "high_accuracy")
#: Time a failed answer counts at in ``slowdown`` (qpbenchmark's time-limit convention).
FAILURE_TIME = 10e-3
#: The shift of every shifted geometric mean here (seconds).
SHIFT = 10e-6
#: The "tight" re-check: 100x the default tolerance (the reference's own test).
TIGHT_TOLERANCE = Tolerance(primal=1e-9, optimality=1e-8, active=1e-6)
#: References are cross-checked by exhaustive enumeration up to this many inequality sides.
ENUMERATION_SIDES = 12
#: LP answers with every re-check residual below this may serve as the reference margin.
LP_REFERENCE_TOL = 1e-9
LP_REFERENCE_ORDER = ("highspy", "daqp", "clarabel", "scipy", "cvxpy")

#: Problem-set name -> file name under :func:`data_directory`.
PROBLEM_SET_FILES: dict[str, str] = {
    "experiment1": "step_problems_experiment1.npz",
    "towel_roll": "step_problems_towel_roll.npz",
    "bottles": "step_problems_bottles.npz",
}

_DATA_DIR = Path(__file__).resolve().parent.parent / "benchmarks" / "data"


def data_directory() -> Path:
    """``benchmarks/data`` of the repository this package sits in (may not exist)."""
    return _DATA_DIR


# --------------------------------------------------------------------------- settings

#: Options set at the ``default`` accuracy level, per backend: none that change accuracy
#: (see the module docstring); the solver's own default tolerances are in :data:`SOLVER_DEFAULTS`.
DEFAULT_LEVEL_OPTIONS: dict[str, dict[str, Any]] = {
    "daqp": {},
    "osqp": {"verbose": False, "polishing": False, "warm_starting": True},
    "clarabel": {"verbose": False, "presolve_enable": False, "input_sparse_dropzeros": False},
    "qpsolvers:daqp": {},
    "qpsolvers:osqp": {"polishing": False},
    "qpsolvers:clarabel": {},
    "qpsolvers:proxqp": {},
    "qpsolvers:piqp": {},
    "qpsolvers:highs": {"qp_iteration_limit": 1000, "time_limit": 0.5},
    "qpsolvers:quadprog": {},
    "cvxpy:clarabel": {},
    "cvxpy:osqp": {"warm_start": False, "polishing": False},
}

#: The solvers' own default tolerances, as installed here (what ``default`` runs with).
SOLVER_DEFAULTS: dict[str, str] = {
    "daqp": "primal_tol 1e-6, dual_tol 1e-12",
    "osqp": "eps_abs = eps_rel = 1e-3, max_iter 4000",
    "clarabel": "tol_gap_abs = tol_gap_rel = tol_feas = 1e-8, tol_ktratio 1e-6",
    "proxqp": "eps_abs 1e-5, eps_rel 0, duality-gap check off",
    "piqp": "eps_abs 1e-8, eps_rel 1e-9, duality gap 1e-8 abs / 1e-9 rel",
    "highs": "HiGHS defaults (feasibility tolerances 1e-7)",
    "quadprog": "none (Goldfarb-Idnani solves its active set's KKT system exactly)",
    "cvxpy:clarabel": "Clarabel's defaults as cvxpy passes them (gap and feasibility 1e-8)",
    "cvxpy:osqp": "cvxpy's OSQP defaults: eps_abs = eps_rel = 1e-5, max_iter 10000",
}


def _solver_of(name: str) -> str:
    """'qpsolvers:osqp' -> 'osqp'; the native and cvxpy names are their own entry."""
    return name.split(":", 1)[1] if name.startswith("qpsolvers:") else name


def _shipped_settings(name: str) -> dict[str, Any]:
    from .solvers.qp.clarabel import CLARABEL_SETTINGS
    from .solvers.qp.cvxpy import CVXPY_OPTIONS
    from .solvers.qp.daqp import DEFAULT_SETTINGS as DAQP_SETTINGS
    from .solvers.qp.osqp import OSQP_SETTINGS
    from .solvers.qp.qpsolvers import QPSOLVERS_OPTIONS

    if name == "daqp":
        return dict(DAQP_SETTINGS)
    if name == "osqp":
        return {**OSQP_SETTINGS, "warm_starting": True}
    if name == "clarabel":
        return dict(CLARABEL_SETTINGS)
    if name.startswith("qpsolvers:"):
        return dict(QPSOLVERS_OPTIONS.get(_solver_of(name), {}))
    if name.startswith("cvxpy:"):
        return dict(CVXPY_OPTIONS.get(name.split(":", 1)[1].upper(), {}))
    return {}


def backend_settings(name: str, accuracy: str) -> dict[str, Any]:
    """The options backend ``name`` runs with at ``accuracy`` (see the module docstring).

    Raises:
        UnknownNameError: an unknown accuracy, or a backend with no ``default`` entry.
    """
    if accuracy not in ACCURACIES:
        raise UnknownNameError("accuracy", accuracy, ACCURACIES)
    if accuracy == "high_accuracy":
        return _shipped_settings(name)
    if name not in DEFAULT_LEVEL_OPTIONS:
        raise UnknownNameError("backend with default-accuracy settings", name, tuple(DEFAULT_LEVEL_OPTIONS))
    return dict(DEFAULT_LEVEL_OPTIONS[name])


def default_tolerances(name: str) -> str:
    """What the solver's own defaults are (text for the report)."""
    return SOLVER_DEFAULTS.get(name, SOLVER_DEFAULTS.get(_solver_of(name), "?"))


def make_bench_backend(name: str, accuracy: str) -> Backend:
    """A new backend ``name`` configured for ``accuracy`` (``high_accuracy`` = as graspqp ships it)."""
    from .solvers import make_backend

    backend = make_backend(name)
    if accuracy == "high_accuracy":
        backend_settings(name, accuracy)  # validates the name of the level
        return backend
    settings = backend_settings(name, accuracy)
    # Every built-in backend keeps its solver options in one dict: `settings` (native) or
    # `options` (qpsolvers, cvxpy); replacing it drops graspqp's tightened tolerances.
    attribute = "settings" if hasattr(backend, "settings") else "options"
    setattr(backend, attribute, settings)
    return backend


# --------------------------------------------------------------------------- problem sets


@dataclass
class GraspSet:
    """Grasps of one kind for the closure LPs: (B, k, 3) contact points and outward normals."""

    name: str
    points: Array
    normals: Array
    contact: str
    center: Array | None = None
    characteristic_length: Array | None = None
    mu: float = DEFAULT_CLOSURE.mu
    edges: int = DEFAULT_CLOSURE.edges

    def __len__(self) -> int:
        return int(self.points.shape[0])


@dataclass
class ProblemSet:
    """Step QPs of one kind of run, in recorded order, and where they came from.

    Attributes:
        name: "experiment1", "towel_roll", "bottles" (or a generated set's name).
        problems: the QPs.
        meta: the file's metadata: ``source``, ``kinds`` and ``trials`` (one per problem),
            ``final_grasps`` (list of dicts: label, contact, points, normals, center, length).
        source: the file it was read from, or "generated on the fly".
    """

    name: str
    problems: list[QPProblem]
    meta: dict[str, Any] = field(default_factory=dict)
    source: str = "generated on the fly"

    def subset(self, count: int | None) -> "ProblemSet":
        """The first problem of every ``len/count``-th stretch (all when count is None or larger)."""
        if count is None or count >= len(self.problems):
            return self
        picks = np.linspace(0, len(self.problems) - 1, count).round().astype(int)
        meta = dict(self.meta)
        for key in ("kinds", "trials"):
            if key in meta and len(meta[key]) == len(self.problems):
                meta[key] = [meta[key][i] for i in picks]
        return ProblemSet(self.name, [self.problems[i] for i in picks], meta, self.source)

    def grasp_sets(self) -> list[GraspSet]:
        """The final grasps in ``meta``, grouped by contact count and model."""
        groups: dict[tuple[int, str], list[dict[str, Any]]] = {}
        for grasp in self.meta.get("final_grasps", []):
            groups.setdefault((len(grasp["points"]), grasp["contact"]), []).append(grasp)
        sets = []
        for (count, contact), grasps in sorted(groups.items()):
            sets.append(GraspSet(
                name=f"{self.name} final, {count} {contact}",
                points=np.array([g["points"] for g in grasps], dtype=np.float64),
                normals=np.array([g["normals"] for g in grasps], dtype=np.float64),
                contact=contact,
                center=np.array([g["center"] for g in grasps], dtype=np.float64),
                characteristic_length=np.array([g["length"] for g in grasps], dtype=np.float64),
            ))
        return sets


def save_problem_set(path: str | Path, problem_set: ProblemSet) -> Path:
    """Write a problem set as ``.npz`` (:func:`graspqp.solvers.compare.save_problems`)."""
    from .solvers.compare import save_problems

    return save_problems(path, problem_set.problems, meta={"name": problem_set.name, **problem_set.meta})


def load_problem_sets(directory: str | Path | None = None, names: Sequence[str] | None = None) -> dict[str, ProblemSet]:
    """The recorded problem sets found in ``directory`` (default :func:`data_directory`).

    Missing files are skipped (an empty dict when there are none); a file that is there but
    unreadable raises :class:`~graspqp.errors.InvalidInputError`.
    """
    from .solvers.compare import load_problems

    directory = data_directory() if directory is None else Path(directory)
    sets: dict[str, ProblemSet] = {}
    for name in names or PROBLEM_SET_FILES:
        path = directory / PROBLEM_SET_FILES[name]
        if path.is_file():
            problems, meta = load_problems(path)
            sets[name] = ProblemSet(name, problems, meta, str(path))
    return sets


def select_step_problems(
    results: Sequence[Any], count: int, rng: np.random.Generator | int = 0, moving: float = 1e-3,
) -> tuple[list[QPProblem], list[int], list[str]]:
    """Up to ``count`` recorded step QPs from refine results, spread over trials and kinds.

    Each step of ``results[i].step_records`` (``refine_batch(..., record_problems=True)``)
    is one kind: ``relaxed`` (a violated limit was relaxed, phase 2 of the step QP),
    ``binding`` (some limit row or bound binding at the answer) or ``free``. Steps that no
    longer move — max |q| below ``moving`` times the largest of the run, the converged
    tail, where any point near 0 solves the QP — are left out. Shares: binding up to a half,
    relaxed up to a sixth, free the rest (then whatever is left), drawn at random, returned
    in recorded order (trial, step).

    Returns:
        (problems, the trial index of each, the kind of each).
    """
    generator = np.random.default_rng(rng)
    steps: list[tuple[int, int, str, QPProblem]] = []
    largest = 0.0
    recorded = [result.step_records for result in results]
    for records in recorded:
        for problem in records.problems if records is not None else ():
            largest = max(largest, float(np.max(np.abs(problem.q))))
    for trial, records in enumerate(recorded):
        if records is None:
            continue
        for step, (problem, labels, relaxed) in enumerate(zip(records.problems, records.binding, records.slack)):
            if float(np.max(np.abs(problem.q))) < moving * largest:
                continue
            kind = "relaxed" if relaxed else ("binding" if labels else "free")
            steps.append((trial, step, kind, problem))
    chosen: set[int] = set()
    by_kind = {kind: [i for i, s in enumerate(steps) if s[2] == kind] for kind in ("binding", "relaxed", "free")}
    for kind, share in (("binding", count // 2), ("relaxed", count // 6), ("free", count)):
        pool = [i for i in by_kind[kind] if i not in chosen]
        take = min(len(pool), share, count - len(chosen))
        if take > 0:
            chosen.update(int(i) for i in generator.choice(pool, size=take, replace=False))
    rest = [i for i in range(len(steps)) if i not in chosen]
    if len(chosen) < count and rest:
        chosen.update(int(i) for i in generator.choice(rest, size=min(len(rest), count - len(chosen)), replace=False))
    order = sorted(chosen)
    return [steps[i][3] for i in order], [steps[i][0] for i in order], [steps[i][2] for i in order]


def final_grasps(results: Sequence[Any], surface: Any, contact: str, label: str) -> list[dict[str, Any]]:
    """The final grasps of ``results`` as JSON-ready records for a problem set's metadata."""
    return [
        {
            "label": f"{label} #{index}",
            "contact": contact,
            "points": np.asarray(result.contacts).tolist(),
            "normals": np.asarray(result.normals).tolist(),
            "center": np.asarray(surface.centroid, dtype=np.float64).tolist(),
            "length": float(surface.characteristic_length),
        }
        for index, result in enumerate(results)
    ]


def problem_set_from_runs(
    name: str, runs: Sequence[tuple[Sequence[Any], Any, str]], count: int, seed: int, meta: Mapping[str, Any],
) -> ProblemSet:
    """One :class:`ProblemSet` from several runs: (results, surface, contact model) each.

    ``count`` problems in all, split evenly among the runs (:func:`select_step_problems`);
    every run's final grasps go into ``meta["final_grasps"]``.
    """
    problems: list[QPProblem] = []
    trials: list[int] = []
    kinds: list[str] = []
    grasps: list[dict[str, Any]] = []
    offset = 0
    for index, (results, surface, contact) in enumerate(runs):
        share = count // len(runs) + (1 if index < count % len(runs) else 0)
        chosen, trial, kind = select_step_problems(results, share, rng=seed + index)
        problems += chosen
        trials += [offset + t for t in trial]
        kinds += kind
        grasps += final_grasps(results, surface, contact, f"{meta.get('labels', [name] * len(runs))[index]}")
        offset += len(results)
    full_meta = {k: v for k, v in meta.items() if k != "labels"}
    full_meta.update({"count": len(problems), "seed": seed, "trials": trials, "kinds": kinds, "final_grasps": grasps})
    return ProblemSet(name, problems, full_meta)


def _towel_roll_starts(hand: Any, surface: Any, watcher: Any, count: int, rng: np.random.Generator) -> Array:
    """Side/side fingertip pairs on the roll, palm spun about their line until every body is 4 mm clear."""
    from .refinement.starts import roll_side_pair, spun_starts

    def clear(q: Array) -> bool:
        return min(watcher.clearances(hand, q).values()) > 0.004

    return spun_starts(hand, roll_side_pair(surface), clear, count, rng)


def generate_problem_sets(seed: int = 0, count: int = 40, trials: int = 2, max_steps: int = 400) -> dict[str, ProblemSet]:
    """Small problem sets made on the fly, for when the recorded ones are not at hand.

    ``experiment1``: free contacts on the ellipsoid with semi-axes 1, 2, 3 under the step QP,
    one start per law (exact, approximate, switching); ``towel_roll``: the two-finger gripper
    on an analytic cylinder (0.05 m x 0.20 m) standing on a table, joint, step and collision
    limits, ``trials`` seeded side/side starts. ``count`` problems each (fewer if the runs
    pose fewer).
    """
    from .hands import FreeContacts, TwoFingerGripper
    from .limits import CollisionLimit, JointLimit, ObjectObstacle, StepLimit, TablePlane
    from .refinement import refine_batch
    from .surfaces.analytic import Cylinder, Ellipsoid

    rng = np.random.default_rng(seed)
    ellipsoid = Ellipsoid((1.0, 2.0, 3.0))
    runs = []
    for law in ("exact", "approximate", "switching"):
        starts = ellipsoid.sample(2, rng=rng).reshape(1, 6)
        results = refine_batch(ellipsoid, starts, law, hand=FreeContacts(2), max_steps=max_steps, record_problems=True,
                               closure=None)
        runs.append((results, ellipsoid, "soft"))
    sets = {"experiment1": problem_set_from_runs("experiment1", runs, count, seed, {
        "source": "graspqp.bench.generate_problem_sets (free contacts, ellipsoid 1, 2, 3)",
        "labels": ["exact", "approximate", "switching"]})}

    gripper = TwoFingerGripper()
    roll = Cylinder(0.05, 0.20, gripper.fingertip_radius, center=(0.0, 0.0, 0.10))
    obstacles = [ObjectObstacle(roll), TablePlane(0.0)]
    limits = [JointLimit(), StepLimit(length=0.2 * roll.characteristic_length, angle=0.2), CollisionLimit(obstacles)]
    starts = _towel_roll_starts(gripper, roll, CollisionLimit(obstacles, safety_distance=0.0), trials, rng)
    results = refine_batch(roll, starts, "approximate", hand=gripper, limits=limits, max_steps=max_steps,
                           record_problems=True, closure=None)
    sets["towel_roll"] = problem_set_from_runs("towel_roll", [(results, roll, "soft")], count, seed, {
        "source": "graspqp.bench.generate_problem_sets (gripper, analytic towel roll, collision limits)",
        "labels": ["towel roll"]})
    return sets


# --------------------------------------------------------------------------- references


def _finite_sides(problem: QPProblem) -> int:
    st = problem.stacked
    k = st.n_box + st.n_ineq
    return int(np.isfinite(st.up[:k]).sum() + np.isfinite(st.lo[:k]).sum())


def reference_solutions(problems: Sequence[QPProblem], enumerate_small: bool = True) -> tuple[list[Array | None], dict[str, Any]]:
    """High-accuracy references for ``problems`` and how well they are cross-checked.

    Returns:
        (one x_ref or None per problem, a summary: ``found``, ``enumerated`` (problems with
        at most :data:`ENUMERATION_SIDES` sides compared with enumeration) and
        ``max_enumeration_gap``, the largest ‖x_ref − x_enum‖∞ among them).
    """
    from .solvers.compare import enumerate_solution, reference_solution

    references: list[Array | None] = []
    enumerated, gap = 0, 0.0
    for problem in problems:
        try:
            reference = reference_solution(problem)
        except NoSolutionFound:
            reference = None
        if reference is not None and enumerate_small and _finite_sides(problem) <= ENUMERATION_SIDES:
            exact = enumerate_solution(problem, max_sides=ENUMERATION_SIDES)
            enumerated += 1
            gap = max(gap, float(np.max(np.abs(reference - exact))))
        references.append(reference)
    summary = {"problems": len(problems), "found": sum(r is not None for r in references), "enumerated": enumerated,
               "max_enumeration_gap": gap if enumerated else None}
    return references, summary


# --------------------------------------------------------------------------- QP measurement


@contextlib.contextmanager
def quiet_stdout() -> Iterator[None]:
    """Send file descriptor 1 to /dev/null meanwhile: some solvers print from C (HiGHS's
    banner when qpsolvers constructs ``highspy.Highs``), which would garble a table on stdout."""
    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (OSError, ValueError, AttributeError):  # no real stdout: nothing to protect
        yield
        return
    try:
        with open(os.devnull, "w") as sink:
            os.dup2(sink.fileno(), 1)
        yield
    finally:
        try:
            sys.stdout.flush()
        except (OSError, ValueError):
            pass
        os.dup2(saved, 1)
        os.close(saved)



class _Recorder(Backend):
    """Passes every call through to ``inner`` and keeps (problem id, answer) of each."""

    def __init__(self, inner: Backend) -> None:
        self.inner = inner
        self.name = inner.name
        self.calls: list[tuple[int, BackendAnswer]] = []

    def reset(self) -> None:
        self.inner.reset()

    def solve(self, problem: QPProblem) -> BackendAnswer:
        answer = self.inner.solve(problem)
        self.calls.append((id(problem), answer))
        return answer


@dataclass
class QPRow:
    """One QP backend at one accuracy over all problem sets (times in seconds).

    Attributes:
        backend, accuracy, settings: what ran, with which options.
        problems, passed: answers passing the re-check at the default tolerance;
            ``tight_passed`` at :data:`TIGHT_TOLERANCE`.
        errors, no_point: calls that raised; answers without a point.
        solve_sgm, build_solve_sgm: shifted geometric means over problems of the per-problem
            medians; ``checked_sgm`` of the whole checked call (build, solve, re-check).
        worst_primal_residual: the largest violation among answers with a point.
        max_distance: the largest ‖x − x_ref‖∞ among passed answers (NaN: no reference).
        per_set: problems and passed per problem set.
        failures: the first few rejected answers, with the re-check's reason.
        penalized_sgm, slowdown: qpbenchmark's convention (failures at :data:`FAILURE_TIME`),
            and that mean over the best one at the same accuracy (filled by :func:`qp_comparison`).
    """

    backend: str
    accuracy: str
    settings: dict[str, Any]
    problems: int
    passed: int
    tight_passed: int
    errors: int
    no_point: int
    success_rate: float
    solve_sgm: float
    build_solve_sgm: float
    checked_sgm: float
    solve_median: float
    build_solve_median: float
    worst_primal_residual: float
    max_distance: float
    per_set: dict[str, dict[str, int]]
    failures: list[str]
    slowdown: float = math.nan
    penalized_sgm: float = math.nan

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _combined_sgm(parts: Sequence[tuple[int, float]]) -> float:
    """The shifted geometric mean of a union of sets from each set's (size, mean): exact, as
    log(mean + s) is the average of log(t + s) over the set."""
    total = sum(size for size, _ in parts)
    if not total:
        return math.nan
    return math.exp(sum(size * math.log(mean + SHIFT) for size, mean in parts) / total) - SHIFT


def _measure_qp(name: str, accuracy: str, sets: Mapping[str, ProblemSet], references: Mapping[str, list[Array | None]],
                repeats: int) -> QPRow:
    from .solvers.compare import measure_backend, shifted_geometric_mean

    recorder = _Recorder(make_bench_backend(name, accuracy))
    solve: dict[int, list[float]] = {}
    build_solve: dict[int, list[float]] = {}
    first: dict[int, BackendAnswer] = {}
    per_set: dict[str, dict[str, int]] = {}
    checked_parts: list[tuple[int, float]] = []
    passed = tight = errors = no_point = 0
    worst, distance = 0.0, math.nan
    failures: list[str] = []
    penalized: list[float] = []
    for set_name, problem_set in sets.items():
        recorder.calls.clear()
        stats = measure_backend(recorder, problem_set.problems, repeats=repeats, references=references[set_name])
        errors += stats.errors
        if stats.checked_sgm == stats.checked_sgm:
            checked_parts.append((len(problem_set.problems), stats.checked_sgm))
        for key, answer in recorder.calls:
            solve.setdefault(key, []).append(answer.solve_time)
            build_solve.setdefault(key, []).append(answer.build_time + answer.solve_time)
            first.setdefault(key, answer)
        set_passed = 0
        for index, problem in enumerate(problem_set.problems):
            answer = first.get(id(problem))
            if answer is None:  # raised on the first pass
                penalized.append(FAILURE_TIME)
                continue
            check = problem.check(answer.x, answer.duals)
            if answer.x is None:
                no_point += 1
            elif math.isfinite(check.primal_residual):
                worst = max(worst, check.primal_residual)
            if check.passed:
                set_passed += 1
                tight += problem.check(answer.x, answer.duals, TIGHT_TOLERANCE).passed
                penalized.append(statistics.median(build_solve[id(problem)]))
            else:
                penalized.append(FAILURE_TIME)
                if len(failures) < 5:
                    failures.append(f"{set_name}[{index}]: {answer.status}: {check.reason}")
        if set_passed != stats.passed:  # the same check on the same answers: cannot differ
            raise RuntimeError(f"{name}: {set_passed} answers passed here but {stats.passed} in measure_backend")
        passed += set_passed
        per_set[set_name] = {"problems": len(problem_set.problems), "passed": set_passed}
        if stats.max_distance == stats.max_distance:
            distance = stats.max_distance if math.isnan(distance) else max(distance, stats.max_distance)
        failures += [f"{set_name}[{i}]: {reason}" for i, reason in stats.failures if reason.startswith("raised")][:2]
    count = sum(len(s.problems) for s in sets.values())

    def summary(samples: dict[int, list[float]]) -> tuple[float, float]:
        medians = [statistics.median(v) for v in samples.values() if v]
        if not medians:
            return math.nan, math.nan
        return shifted_geometric_mean(medians, SHIFT), statistics.median(medians)

    solve_sgm, solve_median = summary(solve)
    build_sgm, build_median = summary(build_solve)
    checked = _combined_sgm(checked_parts)
    row = QPRow(
        backend=name, accuracy=accuracy, settings=backend_settings(name, accuracy), problems=count, passed=passed,
        tight_passed=int(tight), errors=errors, no_point=no_point, success_rate=passed / count if count else math.nan,
        solve_sgm=solve_sgm, build_solve_sgm=build_sgm, checked_sgm=checked, solve_median=solve_median,
        build_solve_median=build_median, worst_primal_residual=worst, max_distance=distance, per_set=per_set,
        failures=failures,
    )
    row.penalized_sgm = shifted_geometric_mean(penalized, SHIFT) if penalized else math.nan
    return row


def qp_comparison(
    sets: Mapping[str, ProblemSet],
    backends: Sequence[str],
    accuracies: Sequence[str] = ACCURACIES,
    *,
    repeats: int = 5,
    references: Mapping[str, list[Array | None]] | None = None,
    progress: Callable[[str], None] | None = None,
) -> list[QPRow]:
    """Every backend at every accuracy on every problem set (each set in order, as one trajectory).

    Args:
        sets: the problem sets.
        backends: registry names (installed ones).
        accuracies: levels of :data:`ACCURACIES`.
        repeats: passes over each set; per-problem times are medians over them.
        references: per set, one x_ref (or None) per problem (default: computed here).
        progress: called with a line after each backend.
    """
    if references is None:
        references = {name: reference_solutions(s.problems, enumerate_small=False)[0] for name, s in sets.items()}
    rows: list[QPRow] = []
    for accuracy in accuracies:
        level = [
            _measure_qp(name, accuracy, sets, references, repeats)
            for name in backends
            if accuracy == "high_accuracy" or name in DEFAULT_LEVEL_OPTIONS
        ]
        best = min((r.penalized_sgm for r in level if r.penalized_sgm == r.penalized_sgm), default=math.nan)
        for row in level:
            row.slowdown = row.penalized_sgm / best if best and best == best else math.nan
            if progress is not None:
                progress(f"{row.backend:<20} {row.accuracy:<13} {row.passed:>4}/{row.problems} passed, "
                         f"build+solve {row.build_solve_sgm * 1e6:8.1f} µs")
        rows += level
    return rows


# --------------------------------------------------------------------------- LP measurement


def random_grasps(count: int, contacts: int, seed: int, noise: float = 0.3) -> GraspSet:
    """``count`` grasps on the unit sphere: contacts uniform (2-contact ones near-antipodal),
    outward normals with Gaussian noise σ = ``noise``; soft contacts for 2, hard for 3."""
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(count, contacts, 3))
    if contacts == 2:
        points[:, 1] = -points[:, 0] + 0.3 * rng.normal(size=(count, 3))
    points /= np.linalg.norm(points, axis=-1, keepdims=True)
    normals = points + noise * rng.normal(size=points.shape)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    contact = "soft" if contacts == 2 else "hard"
    return GraspSet(f"random, {contacts} {contact}", points, normals, contact)


@dataclass
class _LPBatch:
    """The closure LPs of a grasp set that a solver must decide, and their padded wrenches."""

    name: str
    lps: list[Any]
    wrenches: Array  # (n, 6, M), rows past the rank zero (as force_closure_from_wrenches pads them)
    build_time: list[float]
    grasps: int
    decided_before_solving: int


def _closure_lps(grasps: GraspSet) -> _LPBatch:
    from .closure.lp import build_closure_lp, equilibrium_feasible_given_rank, reduce_rows, wrench_ranks
    from .closure.wrench import primitive_wrench_matrix_batch

    w = primitive_wrench_matrix_batch(
        grasps.points, grasps.normals, mu=grasps.mu, contact=grasps.contact, edges=grasps.edges,
        center=grasps.center, characteristic_length=grasps.characteristic_length,
    )
    rank = wrench_ranks(w)
    feasible = equilibrium_feasible_given_rank(w, rank)
    padded, lps, build = [], [], []
    for i in np.flatnonzero(feasible):
        reduced = w[i] if rank[i] == w.shape[1] else reduce_rows(w[i])
        started = perf_counter()
        lp = build_closure_lp(reduced)
        build.append(perf_counter() - started)
        lps.append(lp)
        full = np.zeros_like(w[i])
        full[: reduced.shape[0]] = reduced
        padded.append(full)
    wrenches = np.stack(padded) if padded else np.zeros((0,) + w.shape[1:])
    return _LPBatch(grasps.name, lps, wrenches, build, len(grasps), int((~feasible).sum()))


@dataclass
class LPRow:
    """One closure LP backend over all grasp sets (times in seconds).

    Attributes:
        lps, passed, errors: LPs solved; answers claimed optimal that pass the re-check; raises.
        solve_sgm, build_solve_sgm, solve_median: per-LP medians over the repeats, then the
            shifted geometric mean (``build`` is ``build_closure_lp``).
        worst_residual: the largest re-check residual among answers with a point.
        max_margin_distance: the largest |margin − reference margin| among passed answers.
        per_set, failures, penalized_sgm, slowdown: as for :class:`QPRow`.
    """

    backend: str
    lps: int
    passed: int
    errors: int
    success_rate: float
    solve_sgm: float
    build_solve_sgm: float
    solve_median: float
    worst_residual: float
    max_margin_distance: float
    per_set: dict[str, dict[str, int]]
    failures: list[str]
    slowdown: float = math.nan
    penalized_sgm: float = math.nan

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def closure_comparison(
    grasp_sets: Sequence[GraspSet],
    backends: Sequence[str] | None = None,
    *,
    repeats: int = 5,
    progress: Callable[[str], None] | None = None,
) -> tuple[list[LPRow], dict[str, Any]]:
    """Every closure LP backend on the LPs of ``grasp_sets`` (see the module docstring).

    Returns:
        (one row per backend, a summary per grasp set: grasps, LPs solved, decided before
        solving, references found).
    """
    from .optim import RECHECK_TOL, lp_residuals
    from .solvers import closure_backends, get_backend
    from .solvers.compare import shifted_geometric_mean

    names = list(closure_backends() if backends is None else backends)
    batches = [_closure_lps(g) for g in grasp_sets]
    answers: dict[str, dict[str, tuple[Array, Array, Array, list[bool], list[str]]]] = {}
    times: dict[str, dict[str, list[list[float]]]] = {}
    for name in names:
        backend = get_backend(name)
        answers[name], times[name] = {}, {}
        for batch in batches:
            n, columns = len(batch.lps), batch.wrenches.shape[2]
            x = np.full((n, columns + 1), np.nan)
            duals = np.full((n, columns), np.nan)
            claimed, statuses = [False] * n, [""] * n
            samples: list[list[float]] = [[] for _ in range(n)]
            for repeat in range(max(1, repeats)):
                for j, lp in enumerate(batch.lps):
                    started = perf_counter()
                    try:
                        answer = backend.solve(lp)
                    except Exception as error:  # a crash is a failed answer, as in force_closure
                        if repeat == 0:
                            statuses[j] = f"raised {type(error).__name__}: {error}"
                        continue
                    samples[j].append(perf_counter() - started)
                    if repeat == 0:
                        if answer.x is not None and answer.x.shape == (columns + 1,):
                            x[j] = answer.x
                        if answer.duals is not None and answer.duals.shape == (columns,):
                            duals[j] = answer.duals
                        claimed[j], statuses[j] = bool(answer.optimal), answer.status
            margins, residuals = lp_residuals(batch.wrenches, x, duals) if n else (np.zeros(0), np.zeros((0, 6)))
            answers[name][batch.name] = (margins, residuals.max(axis=1) if n else np.zeros(0), x, claimed, statuses)
            times[name][batch.name] = samples

    # Reference margin per LP: the first answer (in LP_REFERENCE_ORDER) certified to 1e-9.
    order = [b for b in LP_REFERENCE_ORDER if b in names] + [b for b in names if b not in LP_REFERENCE_ORDER]
    reference: dict[str, Array] = {}
    for batch in batches:
        ref = np.full(len(batch.lps), np.nan)
        for name in order:
            margins, worst, _, claimed, _ = answers[name][batch.name]
            good = np.isnan(ref) & np.array(claimed, dtype=bool) & (worst <= LP_REFERENCE_TOL)
            ref[good] = margins[good]
        reference[batch.name] = ref

    rows: list[LPRow] = []
    for name in names:
        passed = errors = 0
        worst_residual, distance = 0.0, math.nan
        per_set: dict[str, dict[str, int]] = {}
        solve_medians, build_solve, penalized, failures = [], [], [], []
        for batch in batches:
            margins, worst, _, claimed, statuses = answers[name][batch.name]
            ok = np.array(claimed, dtype=bool) & (worst <= RECHECK_TOL)
            errors += sum(s.startswith("raised") for s in statuses)
            finite = worst[np.isfinite(worst)]
            if finite.size:
                worst_residual = max(worst_residual, float(finite.max()))
            gaps = np.abs(margins - reference[batch.name])[ok & np.isfinite(reference[batch.name])]
            if gaps.size:
                distance = float(gaps.max()) if math.isnan(distance) else max(distance, float(gaps.max()))
            for j, samples in enumerate(times[name][batch.name]):
                if samples:
                    solve_medians.append(statistics.median(samples))
                    build_solve.append(solve_medians[-1] + batch.build_time[j])
                penalized.append(build_solve[-1] if ok[j] and samples else FAILURE_TIME)
                if not ok[j] and len(failures) < 5:
                    failures.append(f"{batch.name}[{j}]: {statuses[j]}, worst residual {worst[j]:.3g}")
            passed += int(ok.sum())
            per_set[batch.name] = {"lps": len(batch.lps), "passed": int(ok.sum())}
        total = sum(len(b.lps) for b in batches)
        row = LPRow(
            backend=name, lps=total, passed=passed, errors=errors, success_rate=passed / total if total else math.nan,
            solve_sgm=shifted_geometric_mean(solve_medians, SHIFT) if solve_medians else math.nan,
            build_solve_sgm=shifted_geometric_mean(build_solve, SHIFT) if build_solve else math.nan,
            solve_median=statistics.median(solve_medians) if solve_medians else math.nan,
            worst_residual=worst_residual, max_margin_distance=distance, per_set=per_set, failures=failures,
        )
        row.penalized_sgm = shifted_geometric_mean(penalized, SHIFT) if penalized else math.nan
        rows.append(row)
    best = min((r.penalized_sgm for r in rows if r.penalized_sgm == r.penalized_sgm), default=math.nan)
    for row in rows:
        row.slowdown = row.penalized_sgm / best if best and best == best else math.nan
        if progress is not None:
            progress(f"LP {row.backend:<10} {row.passed:>4}/{row.lps} passed, solve {row.solve_sgm * 1e6:8.1f} µs")
    summary = {
        batch.name: {"grasps": batch.grasps, "lps": len(batch.lps), "decided_before_solving": batch.decided_before_solving,
                     "references": int(np.isfinite(reference[batch.name]).sum())}
        for batch in batches
    }
    return rows, summary


# --------------------------------------------------------------------------- tables


def format_us(seconds: float) -> str:
    """Seconds as microseconds for a table: '3.1', '1,056', '-' for NaN."""
    if seconds != seconds:
        return "-"
    value = seconds * 1e6
    return f"{value:,.0f}" if value >= 100 else f"{value:.1f}"


def format_sci(value: float) -> str:
    """A residual for a table: '2.8e-18', '0', '-' for NaN."""
    return "-" if value != value else ("0" if value == 0 else f"{value:.1e}")


def _rate(passed: int, total: int) -> str:
    """'300/300 (100%)', '299/300 (99.7%)': never rounded up to 100% while something failed."""
    if not total:
        return "0/0"
    share = 100.0 * passed / total
    text = f"{share:.0f}" if passed in (0, total) else f"{min(share, 99.9):.1f}"
    return f"{passed}/{total} ({text}%)"


def format_table(rows: Sequence[QPRow | LPRow], markdown: bool = False) -> str:
    """The rows as a fixed-width ASCII table (or a Markdown table, with Unicode headers)."""
    if not rows:
        return ""
    if isinstance(rows[0], QPRow):
        header = ["backend", "accuracy", "success", "solve µs", "build+solve µs", "slowdown", "worst primal",
                  "max ‖x−x_ref‖∞" if markdown else "max |x-x_ref|"]
        body = [[r.backend, r.accuracy, _rate(r.passed, r.problems), format_us(r.solve_sgm),
                 format_us(r.build_solve_sgm), f"{r.slowdown:.1f}" if r.slowdown == r.slowdown else "-",
                 format_sci(r.worst_primal_residual), format_sci(r.max_distance)] for r in rows]
    else:
        header = ["LP backend", "success", "solve µs", "build+solve µs", "slowdown", "worst residual",
                  "max Δt vs ref" if markdown else "max |t-t_ref|"]
        body = [[r.backend, _rate(r.passed, r.lps), format_us(r.solve_sgm),
                 format_us(r.build_solve_sgm), f"{r.slowdown:.1f}" if r.slowdown == r.slowdown else "-",
                 format_sci(r.worst_residual), format_sci(r.max_margin_distance)] for r in rows]
    text_columns = 2 if isinstance(rows[0], QPRow) else 1
    if not markdown:  # plain text stays ASCII: a terminal may not be UTF-8
        header = [h.replace("µs", "us") for h in header]
    if markdown:
        lines = ["| " + " | ".join(header) + " |",
                 "|" + "|".join(["---"] * text_columns + ["---:"] * (len(header) - text_columns)) + "|"]
        lines += ["| " + " | ".join(cells) + " |" for cells in body]
        return "\n".join(lines)
    widths = [max(len(h), *(len(cells[i]) for cells in body)) for i, h in enumerate(header)]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(c.ljust(w) if i < text_columns else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths)))

    return "\n".join([line(header), line(["-" * w for w in widths])] + [line(cells) for cells in body])


# --------------------------------------------------------------------------- the quick run




def lp_grasp_sets(sets: Mapping[str, ProblemSet], random_count: int, seed: int) -> list[GraspSet]:
    """The final grasps kept in the problem sets, plus ``random_count`` random 2-contact (soft)
    and 3-contact (hard) grasps each (:func:`random_grasps`)."""
    grasp_sets = [g for s in sets.values() for g in s.grasp_sets()]
    if random_count:
        grasp_sets += [random_grasps(random_count, 2, seed + 2), random_grasps(random_count, 3, seed + 3)]
    return grasp_sets


@dataclass
class BenchReport:
    """What :func:`quick_bench` measured: the rows, and everything the report says about them."""

    qp: list[QPRow]
    lp: list[LPRow]
    info: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``info`` with ``qp`` and ``lp`` (lists of row dicts)."""
        return {**self.info, "qp": [row.to_dict() for row in self.qp], "lp": [row.to_dict() for row in self.lp]}


def quick_bench(
    *,
    problems: int = 10,
    repeats: int = 3,
    accuracies: Sequence[str] = ("high_accuracy",),
    backends: Sequence[str] | None = None,
    lp_grasps: int = 20,
    generate: bool = False,
    seed: int = 0,
) -> BenchReport:
    """The quick comparison behind ``mesh-grasp bench``: a few recorded problems per set.

    Args:
        problems: problems taken from each problem set (evenly spread).
        repeats: timing passes.
        accuracies: levels of :data:`ACCURACIES`.
        backends: QP backend names (default: every installed one).
        lp_grasps: random grasps per contact count (2 soft, 3 hard) for the LP comparison,
            besides the sets' final grasps (0: no LP comparison).
        generate: make the problem sets on the fly even when recorded ones exist.
        seed: seed of the generated sets and the random grasps.

    Returns:
        a :class:`BenchReport`; its ``info`` has ``problem_sets`` (name -> problems,
        source), ``source_note``, ``references``, ``lp_sets``, ``default_solver``,
        ``default_closure_backend``, ``repeats``, ``accuracies``, ``shift_seconds``,
        ``failure_time_seconds``.

    Raises:
        UnknownNameError, SolverNotAvailable: a backend name that is unknown or not installed.
        InvalidInputError: a count below 1.
    """
    from .solvers import available_solvers, backend_names, closure_backends, default_closure_backend, default_solver

    installed = available_solvers()
    chosen = list(installed if backends is None else backends)
    for name in chosen:
        if name not in backend_names():
            raise UnknownNameError("solver backend", name, backend_names())
        if name not in installed:
            raise SolverNotAvailable(name, "its package is not installed")
    for accuracy in accuracies:
        if accuracy not in ACCURACIES:
            raise UnknownNameError("accuracy", accuracy, ACCURACIES)
    for label, value, minimum in (("problems", problems, 1), ("repeats", repeats, 1), ("lp_grasps", lp_grasps, 0)):
        if value < minimum:
            raise InvalidInputError(f"{label} must be >= {minimum}, got {value}", label)

    sets = {} if generate else load_problem_sets()
    if sets:
        note = f"recorded problem sets from {data_directory()}"
    else:
        sets = generate_problem_sets(seed=seed, count=max(problems, 10), trials=1, max_steps=300)
        note = "problem sets generated on the fly " + (
            "(--generate)" if generate else f"({data_directory()} not found: run from the repository for the recorded sets)"
        )
    sets = {name: s.subset(problems) for name, s in sets.items()}
    lp_rows: list[LPRow] = []
    lp_summary: dict[str, Any] = {}
    with quiet_stdout():
        references = {name: reference_solutions(s.problems, enumerate_small=False) for name, s in sets.items()}
        if lp_grasps:
            lp_rows, lp_summary = closure_comparison(lp_grasp_sets(sets, lp_grasps, seed), repeats=repeats)
        rows = qp_comparison(sets, chosen, accuracies, repeats=repeats,
                             references={name: refs for name, (refs, _) in references.items()})
    info = {
        "problem_sets": {name: {"problems": len(s.problems), "source": s.source} for name, s in sets.items()},
        "source_note": note,
        "repeats": repeats,
        "accuracies": list(accuracies),
        "references": {name: summary for name, (_, summary) in references.items()},
        "lp_sets": lp_summary,
        "default_solver": default_solver() if installed else None,
        "default_closure_backend": default_closure_backend() if closure_backends() else None,
        "shift_seconds": SHIFT,
        "failure_time_seconds": FAILURE_TIME,
    }
    return BenchReport(rows, lp_rows, info)
