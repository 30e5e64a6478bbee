"""The step QP: its problem, agreement with the law, limits along trajectories, infeasible cases."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import graspqp as gq
from graspqp.errors import InvalidInputError
from graspqp.hands import FreeContacts, TwoFingerGripper
from graspqp.limits import (
    ApertureLimit,
    CollisionLimit,
    JointLimit,
    ObjectObstacle,
    StepLimit,
    TablePlane,
    default_limits,
)
from graspqp.optim import QPProblem
from graspqp.refine import run_refinement
from graspqp.solvers import available_solvers, make_solver
from graspqp.solvers.base import Backend, BackendAnswer
from graspqp.step import (
    QPStepper,
    StepSettings,
    build_relaxation,
    build_step,
    refine_hand,
    refine_hand_batch,
    relaxed_step,
    solve_step,
)

RHO = 0.0125
ROLL_RADIUS = 0.05 + RHO
STEP_PROBLEMS = Path(__file__).resolve().parents[1] / "benchmarks" / "data" / "step_problems.npz"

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


def roll() -> gq.Cylinder:
    return gq.Cylinder(0.05, 0.20, RHO, center=(0.0, 0.0, 0.10))


def start_configurations(gripper: TwoFingerGripper) -> list[np.ndarray]:
    """A few towel-roll starts, every limit met: side/side off the equilibrium, top/side, low."""
    return [
        gripper.from_contacts([ROLL_RADIUS, 0, 0.12], [ROLL_RADIUS * np.cos(2.5), ROLL_RADIUS * np.sin(2.5), 0.08],
                              approach=[0, -1, 0.3]),
        gripper.from_contacts([0.02, 0.0, 0.2 + RHO], [-ROLL_RADIUS, 0.0, 0.12], approach=[0.3, -1, -0.2]),
        gripper.from_contacts([ROLL_RADIUS * np.cos(0.3), ROLL_RADIUS * np.sin(0.3), 0.05],
                              [-ROLL_RADIUS, 0.0, 0.07], approach=[0.0, 1.0, 0.0]),
    ]


def query_and_law(surface, hand, q, law="approximate", step=0.05):
    """What the refinement loop hands the stepper at q: surface query and the law's Δx*."""
    from graspqp.residuals import residuals_from_surface

    tips = hand.fingertips(q)
    point = surface.query(tips)
    residuals = residuals_from_surface(point, 1, surface.characteristic_length)
    desired = step * surface.characteristic_length * gq.get_law(law).displacement(residuals)[0]
    return point, desired


# --------------------------------------------------------------------------- the problem itself


def test_build_step_objective_and_rows():
    gripper = TwoFingerGripper()
    surface = roll()
    q = start_configurations(gripper)[0]
    point, desired = query_and_law(surface, gripper, q)
    limits = default_limits(gripper, surface, table_height=0.0)
    settings = StepSettings(damping=1e-3, normal_gain=0.5)
    problem, metadata = build_step(gripper, q, point, desired, limits, settings=settings)
    J = gripper.jacobian(q)
    target = desired.ravel() - 0.5 * (point.distance[:, None] * point.normal).ravel()
    assert np.allclose(metadata.target, target)
    spin = gripper.null_space(q)
    assert np.allclose(J @ spin, 0.0) and spin.shape == (7, 1)
    assert np.allclose(problem.P, J.T @ J + 1e-3 * np.diag(gripper.step_metric) + 1e-4 * spin @ spin.T)
    assert np.allclose(problem.q, -J.T @ target)
    # Joint and step limits are the box, the collision rows are G.
    step_bound = limits[1].bounds(gripper)
    low, high = gripper.aperture_range
    assert np.allclose(problem.ub[:6], step_bound[:6])
    assert problem.ub[6] == pytest.approx(min(step_bound[6], 0.95 * (high - q[6])))
    assert problem.lb[6] == pytest.approx(max(-step_bound[6], -0.95 * (q[6] - low)))
    expected = limits[2].compute(gripper, q)
    assert problem.row_labels == expected.labels
    assert np.allclose(problem.G, expected.G) and np.allclose(problem.h, expected.h)
    assert metadata.soft_rows == ()  # nothing violated: nothing to relax
    with pytest.raises(InvalidInputError, match="no violated rows"):
        build_relaxation(problem, metadata)


def test_build_step_rejects_bad_input():
    gripper = TwoFingerGripper()
    surface = roll()
    q = start_configurations(gripper)[0]
    point, desired = query_and_law(surface, gripper, q)
    with pytest.raises(InvalidInputError, match="desired"):
        build_step(gripper, q, point, desired[:1])
    with pytest.raises(InvalidInputError, match="desired"):
        build_step(gripper, q, point, np.full((2, 3), np.nan))
    with pytest.raises(InvalidInputError, match="surface_point"):
        build_step(gripper, q, surface.query(np.zeros((3, 3))), desired)
    with pytest.raises(InvalidInputError):
        build_step(gripper, q[:6], point, desired)
    with pytest.raises(InvalidInputError, match="limits"):
        build_step(gripper, q, point, desired, ["joint"])
    with pytest.raises(InvalidInputError, match="normal_gain"):
        StepSettings(normal_gain=2.0)


@pytest.mark.parametrize("backend", available_solvers())
def test_unconstrained_step_equals_the_law(backend):
    """No limit active: the QP returns the damped least-squares step of the law, per backend."""
    gripper = TwoFingerGripper()
    surface = roll()
    solver = make_solver(backend, fallback=False)
    tolerance = backend_tolerance(backend)
    for q in start_configurations(gripper):
        point, desired = query_and_law(surface, gripper, q)
        limits = default_limits(gripper, surface, table_height=0.0)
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
    point, desired = query_and_law(ellipsoid, hand, q, law="exact")
    problem, metadata = build_step(hand, q, point, desired, [StepLimit(1.0)], settings=StepSettings(damping=0.0))
    outcome = solve_step(problem, metadata, solver)
    assert np.allclose(outcome.dq, metadata.target, atol=tolerance, rtol=0)


def test_free_contacts_qp_reproduces_free_refinement():
    """FreeContacts + the step QP follow the free-contact loop of graspqp.refine on the ellipsoid."""
    surface = gq.Ellipsoid([1.0, 2.0, 3.0])
    initial = surface.sample(6, rng=11).reshape(3, 2, 3)
    free = gq.refine_batch(surface, initial, "exact")
    hand = FreeContacts(2)
    qp = refine_hand_batch(surface, hand, initial.reshape(3, 6), "exact", limits=[],
                           settings=StepSettings(damping=0.0))
    for a, b in zip(free, qp):
        assert b.converged and a.converged
        assert b.steps == a.steps
        assert np.allclose(b.points, a.points, atol=1e-9)
        assert np.allclose(b.history, a.history, atol=1e-9)
        assert b.details["backend"][0] == make_solver().name


# --------------------------------------------------------------------------- limits along trajectories


def test_limits_hold_along_gripper_trajectories():
    gripper = TwoFingerGripper()
    surface = roll()
    limits = default_limits(gripper, surface, table_height=0.0)
    joint, step_limit, collision = limits
    bound = step_limit.bounds(gripper)
    low, high = gripper.aperture_range
    results = refine_hand_batch(surface, gripper, np.stack(start_configurations(gripper)), "approximate",
                                limits=limits, max_steps=400)
    for q in start_configurations(gripper):
        for name, distance in collision.clearances(gripper, q).items():
            assert distance >= collision.safety_distance[name.split("/")[0].rstrip("12")]
    for result in results:
        assert result.status in ("converged", "max_steps")
        configs = result.configuration
        assert np.all(configs[:, 6] >= low - 1e-9) and np.all(configs[:, 6] <= high + 1e-9)
        steps = np.array([gripper.difference(b, a) for a, b in zip(configs[:-1], configs[1:])])
        assert np.all(np.abs(steps) <= bound + 1e-9)
        for config in configs:
            for name, distance in collision.clearances(gripper, config).items():
                kind = name.split("/")[0].rstrip("12")
                margin = collision.safety_distance[kind]
                # Linear rows are met to solver tolerance; the distance itself may drop below
                # the margin by the linearization error of one step (second order), far
                # less than the margin.
                assert distance >= margin - 2e-4, (name, distance)
        assert result.details["max_slack"] == 0.0
    assert any(r.converged for r in results)


def test_collision_limit_is_what_keeps_the_palm_clear():
    """The same start with and without the collision limit: without it a link enters the roll."""
    gripper = TwoFingerGripper()
    surface = roll()
    q = gripper.from_contacts([0.0, 0.02, 0.2 + RHO], [0.0, -ROLL_RADIUS, 0.1], approach=[0.0, -0.2, -1.0])
    watcher = CollisionLimit([ObjectObstacle(surface), TablePlane(0.0)])
    assert min(watcher.clearances(gripper, q).values()) > 0
    free = refine_hand(surface, gripper, q, "approximate", limits=[JointLimit(), StepLimit(0.02)], max_steps=600)
    limited = refine_hand(surface, gripper, q, "approximate", limits=[JointLimit(), StepLimit(0.02), watcher],
                          max_steps=600)

    def worst(result):
        return min(min(v for k, v in watcher.clearances(gripper, c).items()) for c in result.configuration)

    assert worst(free) < 0
    assert worst(limited) > 0


# --------------------------------------------------------------------------- infeasible combinations


def test_aperture_smaller_than_the_object():
    """The fingertips cannot span the sphere: the aperture holds, the grasp reports it and stops converging."""
    sphere = gq.Sphere(0.05)
    hand = FreeContacts(2, aperture_range=(0.0, 0.06))
    start = sphere.project(np.array([[0.04, 0.03, 0.0], [0.04, 0.0, 0.03]]))  # 4.2 cm apart
    assert np.linalg.norm(start[0] - start[1]) < 0.06
    result = refine_hand(sphere, hand, start.ravel(), "exact", limits=default_limits(hand, sphere), max_steps=300)
    assert not result.converged and result.status in ("max_steps", "off_surface")
    apertures = [hand.aperture(c) for c in result.configuration]
    assert max(apertures) <= 0.06 + 1e-9
    assert "aperture:max" in result.details["binding"][-1]
    assert result.details["max_slack"] == 0.0


def test_aperture_violated_at_start_is_softened_and_reported():
    """Starting wider than a_max: the QP stays feasible with a slack and closes the gap."""
    sphere = gq.Sphere(0.05)
    hand = FreeContacts(2, aperture_range=(0.0, 0.06))
    start = sphere.project(np.array([[0.05, 0.0, 0.0], [-0.05, 0.01, 0.0]]))
    surface_point, desired = query_and_law(sphere, hand, start.ravel(), law="exact")
    limits = [StepLimit(0.004), ApertureLimit()]
    problem, metadata = build_step(hand, start.ravel(), surface_point, desired, limits)
    assert metadata.soft_rows == (metadata.constraint.labels.index("aperture:max"),)
    assert problem.n == hand.dof
    relaxation, mapping = build_relaxation(problem, metadata)
    assert relaxation.n == hand.dof + 1 and mapping.labels == ("aperture:max",)
    outcome = solve_step(problem, metadata)
    # The step limits allow closing by at most 2·0.004·√3 per step: not enough for 4 cm.
    assert outcome.slack["aperture:max"] > 0
    # Each contact moves at most 4 mm per coordinate: the gap closes by 8 mm or a little more.
    closed = hand.aperture(start.ravel()) - hand.aperture(hand.integrate(start.ravel(), outcome.dq))
    assert 0.0079 <= closed <= 2 * 0.004 * np.sqrt(3)
    # The reported slack is how far the row had to give: the linearized row is met with it.
    row = metadata.constraint.labels.index("aperture:max")
    excess = metadata.constraint.G[row] @ outcome.dq - metadata.constraint.h[row]
    assert excess == pytest.approx(outcome.slack["aperture:max"], rel=1e-6)
    relaxed = relaxed_step(problem, metadata, [outcome.slack["aperture:max"]])
    assert metadata.constraint.G[row] @ outcome.dq <= relaxed.h[row] + 1e-12


def test_palm_pushed_into_the_table():
    """A palm that starts below the table: no solver exception; slack reported; it rises step by step."""
    gripper = TwoFingerGripper()
    surface = roll()
    # Grasp low from below: the palm is under the table top.
    q = gripper.from_contacts([ROLL_RADIUS, 0.0, 0.03], [ROLL_RADIUS * np.cos(2.5), ROLL_RADIUS * np.sin(2.5), 0.05],
                              approach=[0.0, 0.0, 1.0])
    table = TablePlane(0.0)
    limit = CollisionLimit([table])
    assert limit.clearances(gripper, q)["palm/table"] < -0.1
    result = refine_hand(surface, gripper, q, "approximate",
                         limits=[JointLimit(), StepLimit(length=0.01, angle=0.1), limit], max_steps=60)
    assert result.status in ("converged", "max_steps", "off_surface")
    assert result.details["stepper_status"] == "running"
    assert result.details["slack_steps"] > 0
    assert any(label.startswith("collision:palm/table") for label in result.details["slack"][0])
    heights = [limit.clearances(gripper, c)["palm/table"] for c in result.configuration]
    assert heights[-1] > heights[0] + 0.05


class _BrokenBackend(Backend):
    """Returns a point that fails every re-check."""

    name = "broken"

    def solve(self, problem: QPProblem) -> BackendAnswer:
        return BackendAnswer(x=np.full(problem.n, 1e3), status="solved")

    def reset(self) -> None:
        pass


def test_solver_failure_stops_the_trial_with_a_status():
    from graspqp.solvers import QPSolver

    gripper = TwoFingerGripper()
    surface = roll()
    q = start_configurations(gripper)[0]
    result = refine_hand(surface, gripper, q, "approximate", limits=[JointLimit()], solver=QPSolver([_BrokenBackend()]),
                         max_steps=50)
    assert result.status == "solver_failed" and not result.converged
    assert result.steps == 0 and result.history.shape == (1, 2)
    assert "re-check" in result.details["message"]
    assert np.allclose(result.configuration[-1], q)


def test_stepper_details_and_problems_are_recorded():
    gripper = TwoFingerGripper()
    surface = roll()
    limits = default_limits(gripper, surface, table_height=0.0)
    stepper = QPStepper(gripper, limits, record_problems=True)
    state = stepper.initial_state(start_configurations(gripper)[1])
    result = run_refinement(surface, stepper, state, gq.get_law("approximate"), step=0.05, max_move=0.05, tol=1e-4,
                            max_steps=40, length_scale=surface.characteristic_length)[0]
    details = result.details
    assert len(details["binding"]) == len(details["problems"]) == result.steps
    assert len(details["solve_time"]) == result.steps and all(t > 0 for t in details["solve_time"])
    assert set(details["backend"]) <= set(available_solvers())
    assert all(isinstance(p, QPProblem) for p in details["problems"])


def test_refine_hand_rejects_far_starts_and_batches():
    gripper = TwoFingerGripper()
    surface = roll()
    q = start_configurations(gripper)[0]
    far = q.copy()
    far[0] += 0.5
    with pytest.raises(InvalidInputError, match="from the surface"):
        refine_hand(surface, gripper, far)
    with pytest.raises(InvalidInputError, match="refine_hand_batch"):
        refine_hand(surface, gripper, np.stack([q, q]))
    with pytest.raises(InvalidInputError):
        refine_hand(surface, gripper, q[:5])


# --------------------------------------------------------------------------- recorded problems


def _recorded_problems():
    from graspqp.solvers.compare import load_problems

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
    from graspqp.solvers.compare import polish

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
