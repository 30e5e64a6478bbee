"""solve_step: agreement with the law when no limit binds, and every backend on recorded steps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import graspqp as gq
from graspqp.hands import FreeContacts, TwoFingerGripper
from graspqp.limits import StepLimit, default_limits
from graspqp.solvers import available_solvers, make_solver
from graspqp.step import StepSettings, build_step, solve_step, take_step

STEP_PROBLEMS = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "step_problems.npz"

#: How far a backend's step may be from the reference (metres / radians). The active-set
#: backends (daqp, quadprog) are exact to rounding; interior-point (clarabel, piqp), ADMM
#: (osqp, proxqp) and HiGHS stop at their own tolerances, which on the step QP's least curved
#: directions (eigenvalue ~1e-4: the damped spin and rotations) leave errors in Δq of up to a
#: few 1e-5 (measured on the recorded towel-roll steps: highs 5.4e-5, clarabel 2.7e-5,
#: proxqp 9.9e-6, osqp 7.6e-6, piqp 5.7e-6).
EXACT_BACKENDS = {"daqp", "qpsolvers:daqp", "qpsolvers:quadprog"}
EXACT_TOLERANCE = 1e-8
ITERATIVE_TOLERANCE = 1e-4


def backend_tolerance(name: str) -> float:
    return EXACT_TOLERANCE if name in EXACT_BACKENDS else ITERATIVE_TOLERANCE


@pytest.mark.parametrize("backend", available_solvers())
def test_unconstrained_step_equals_the_law(backend, roll, roll_starts, sense):
    """No limit active: the QP returns the damped least-squares step of the law, per backend."""
    gripper = TwoFingerGripper()
    solver = make_solver(backend, fallback=False)
    tolerance = backend_tolerance(backend)
    for q in roll_starts(gripper):
        point, desired = sense(roll, gripper, q)
        limits = default_limits(gripper, roll, table_height=0.0)
        problem, metadata = build_step(gripper, q, point, desired, limits)
        outcome = solve_step(problem, metadata, solver)
        assert outcome.binding == () and outcome.slack == {}
        settings = StepSettings()
        expected = metadata.unconstrained(settings.damping, gripper.step_metric, gripper.null_space(q),
                                          settings.null_damping)
        # The null-space damping changes nothing here: the least-squares step has no spin.
        assert np.allclose(expected, metadata.unconstrained(settings.damping, gripper.step_metric), atol=1e-10)
        assert np.allclose(outcome.dq, expected, atol=tolerance, rtol=0), np.abs(outcome.dq - expected).max()
        # And that step realizes the law's displacement up to the small damping.
        achieved = gripper.jacobian(q) @ outcome.dq
        assert np.linalg.norm(achieved - metadata.target) <= 1e-3 * np.linalg.norm(metadata.target) + tolerance
    # Free contacts without damping: exactly Δx*.
    hand = FreeContacts(2)
    ellipsoid = gq.Ellipsoid([1.0, 2.0, 3.0])
    q = (ellipsoid.sample(2, rng=1) * 1.01).ravel()
    point, desired = sense(ellipsoid, hand, q, law="exact")
    problem, metadata = build_step(hand, q, point, desired, [StepLimit(1.0)], settings=StepSettings(damping=0.0))
    outcome = solve_step(problem, metadata, solver)
    assert np.allclose(outcome.dq, metadata.target, atol=tolerance, rtol=0)


def test_take_step_is_build_then_solve_and_times_the_build(roll, roll_starts, sense):
    gripper = TwoFingerGripper()
    q = roll_starts(gripper)[0]
    point, desired = sense(roll, gripper, q)
    limits = tuple(default_limits(gripper, roll, table_height=0.0))
    solver = make_solver("daqp", fallback=False)
    outcome = take_step(gripper, q, point.normal, point.distance, desired, limits, StepSettings(), solver)
    reference = solve_step(*build_step(gripper, q, point, desired, limits), solver)
    assert np.allclose(outcome.dq, reference.dq, atol=EXACT_TOLERANCE, rtol=0)
    assert outcome.binding == reference.binding and outcome.build_time > 0 and reference.build_time == 0.0


# --------------------------------------------------------------------------- recorded problems


def _recorded_problems():
    from graspqp.bench import load_problems

    problems, meta = load_problems(STEP_PROBLEMS)
    return problems, meta


@pytest.fixture(scope="module")
def recorded_references():
    """The recorded towel-roll step problems and a reference step for each.

    Reference: daqp's answer re-solved exactly on its active set (compare.polish), kept only
    where quadprog (another active-set method) agrees to 1e-10 and it passes a re-check
    100x tighter than the default.
    """
    from graspqp.optim import Tolerance
    from graspqp.bench import polish

    problems, meta = _recorded_problems()
    assert len(problems) >= 20 and meta.get("source", "").startswith("benchmarks/towel_roll.py")
    tight = Tolerance(primal=1e-9, optimality=1e-8, active=1e-6)
    daqp, quadprog = make_solver("daqp", fallback=False), make_solver("qpsolvers:quadprog", fallback=False)
    references = []
    for problem in problems:
        x = daqp.solve(problem).x
        reference = polish(problem, x)
        reference = x if reference is None else reference
        assert np.max(np.abs(quadprog.solve(problem).x - reference)) <= 1e-10
        assert problem.check(reference, None, tight).passed
        references.append(reference)
    return problems, references


@pytest.mark.parametrize("backend", available_solvers())
def test_backends_agree_on_recorded_step_problems(backend, recorded_references):
    """Every step a backend returns (its answer passed the re-check) is the reference step.

    A backend may refuse a problem (NoSolutionFound: its answer failed the re-check; the
    default chain then falls back): that is never a wrong step. The exact active-set
    backends refuse none; the others' refusals are counted in benchmarks/perf_step.py.
    """
    from graspqp.errors import NoSolutionFound

    problems, references = recorded_references
    solver = make_solver(backend, fallback=False)
    tolerance = backend_tolerance(backend)
    refused = []
    for index, (problem, reference) in enumerate(zip(problems, references)):
        try:
            solution = solver.solve(problem)
        except NoSolutionFound:
            refused.append(index)
            continue
        gap = float(np.max(np.abs(solution.x - reference)))
        assert gap <= tolerance, (index, gap)
    if backend in EXACT_BACKENDS:
        assert not refused
    assert len(refused) < len(problems) / 2, refused


def test_default_chain_solves_every_recorded_problem(recorded_references):
    problems, references = recorded_references
    solver = make_solver()
    for problem, reference in zip(problems, references):
        assert np.max(np.abs(solver.solve(problem).x - reference)) <= EXACT_TOLERANCE


def test_binding_read_off_the_slacks_equals_the_labels_of_the_active_set(roll, roll_starts, sense):
    """The step's one-pass binding labels are those of ``solution.active`` mapped by binding_labels."""
    from graspqp.solvers import solve_qp
    from graspqp.step import binding_labels
    from graspqp.step.solve import _binding_of

    gripper = TwoFingerGripper()
    seen = 0
    for step in (1e-4, 1e-3, 1e-2):
        limits = [*default_limits(gripper, roll, table_height=0.0), StepLimit(step)]
        for q in roll_starts(gripper):
            point, desired = sense(roll, gripper, q)
            problem, metadata = build_step(gripper, q, point, 20.0 * desired, limits)
            if metadata.soft_rows:
                continue
            solution = solve_qp(problem, make_solver("daqp", fallback=False))
            expected = binding_labels(metadata, list(solution.active))
            assert _binding_of(metadata, solution.check) == expected
            seen += bool(expected)
    assert seen  # some steps bind a limit
