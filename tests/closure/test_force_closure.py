"""The force-closure test: known verdicts and margins, the re-check and the fallback, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspqp.closure import (
    MARGIN_TOL,
    force_closure,
    force_closure_batch,
    force_closure_from_wrench,
)
from graspqp.closure.lp import equilibrium_feasible, wrench_rank
from graspqp.errors import InvalidInputError, NoSolutionFound, SolverNotAvailable, UnknownNameError
from graspqp.solvers import Backend, BackendAnswer, register_backend, unregister_backend
from graspqp.surfaces.base import tangent_frame

from .grasps import CROSS_POLYTOPE, equator, random_sphere_grasps, tilted_pair, unit


def test_rank_and_feasibility_helpers():
    assert wrench_rank(CROSS_POLYTOPE) == 6
    assert wrench_rank(CROSS_POLYTOPE[:, :6]) == 6
    assert wrench_rank(np.vstack([CROSS_POLYTOPE[:5], np.zeros((1, 12))])) == 5
    assert equilibrium_feasible(CROSS_POLYTOPE)
    # All columns on the hyperplane w₀ = 1: no λ with Wλ = 0 and Σλ = 1.
    shifted = np.vstack([np.ones((1, 12)), CROSS_POLYTOPE[1:]])
    assert not equilibrium_feasible(shifted)
    result = force_closure_from_wrench(shifted)
    assert result.status == "lp_infeasible" and not result.is_force_closure
    assert result.margin == -np.inf and result.solver is None


@pytest.mark.parametrize("mu", [0.0, 0.05, 0.5, 2.0, 10.0])
def test_two_hard_contacts_are_never_force_closure(mu):
    points, normals = random_sphere_grasps(50, 2, 0.3, seed=int(mu * 100))
    antipodal = np.array([[[0, 0, 1.0], [0, 0, -1.0]]])
    batch = force_closure_batch(
        np.concatenate([points, antipodal]), np.concatenate([normals, antipodal]), mu=mu, contact="hard"
    )
    assert not batch.is_force_closure.any()
    # Every wrench has zero moment about the line through the contacts: rank 5 at most
    # (exactly 5 with friction; two normals span only 2 dimensions without it).
    np.testing.assert_array_equal(batch.rank, 5 if mu > 0 else np.minimum(batch.rank, 2))
    assert set(batch.status) == {"rank_deficient"}
    # The antipodal pair squeezes (t* > 0) but cannot resist torque about its axis.
    if mu > 0:
        assert batch.margin[-1] > 0.01


@pytest.mark.parametrize("mu", [0.05, 0.2, 0.5])
def test_soft_antipodal_pair_is_force_closure(mu):
    points = np.array([[0.0, 0.0, 0.03], [0.0, 0.0, -0.03]])
    result = force_closure(points, points, mu=mu, contact="soft")
    assert result.is_force_closure and result.rank == 6
    assert result.margin > 1e-3


@pytest.mark.parametrize("phase", [0.0, np.pi / 8])
@pytest.mark.parametrize("relative", [1e-3, 1e-4])
def test_soft_pair_boundary_is_the_linearised_cone(phase, relative):
    mu = 0.5
    reach = mu if phase == 0.0 else mu * np.cos(np.pi / 8)  # edge on t₁ / face middle on t₁
    boundary = np.arctan(reach)
    points, normals, tangents = tilted_pair(boundary * (1 - relative))
    inside = force_closure(points, normals, mu=mu, contact="soft", tangent1=tangents, phase=phase)
    assert inside.is_force_closure, inside
    points, normals, tangents = tilted_pair(boundary * (1 + relative))
    outside = force_closure(points, normals, mu=mu, contact="soft", tangent1=tangents, phase=phase)
    assert not outside.is_force_closure and outside.status == "margin_not_positive"
    assert outside.margin < 0
    # The true (circular) cone boundary atan(mu) is outside the face-middle linearisation.
    if phase != 0.0:
        points, normals, tangents = tilted_pair(0.5 * (boundary + np.arctan(mu)))
        assert not force_closure(points, normals, mu=mu, contact="soft", tangent1=tangents, phase=phase)


@pytest.mark.parametrize("contacts", [2, 3, 4, 6])
@pytest.mark.parametrize("contact", ["hard", "soft"])
def test_frictionless_contacts_on_a_sphere_are_never_force_closure(contacts, contact):
    rng = np.random.default_rng(contacts)
    center = np.array([0.1, -0.2, 0.05])
    points = center + 0.04 * unit(rng.normal(size=(40, contacts, 3)))
    normals = points - center
    batch = force_closure_batch(points, normals, mu=0.0, contact=contact)
    assert not batch.is_force_closure.any()
    assert (batch.rank <= 3).all()  # every normal passes through the centre


def test_three_contacts_at_120_degrees_are_force_closure():
    points = equator(3)
    result = force_closure(points, points, mu=0.5, contact="hard")
    assert result.is_force_closure and result.rank == 6
    # By symmetry the optimum spreads λ evenly: t* = 1/M.
    assert result.margin == pytest.approx(1 / 24, abs=1e-9)


@pytest.mark.parametrize("scale", [0.01, 100.0])
@pytest.mark.parametrize("contact", ["hard", "soft"])
def test_verdict_and_margin_unchanged_by_scaling(scale, contact):
    points, normals = random_sphere_grasps(60, 3 if contact == "hard" else 2, 0.3, seed=11)
    base = force_closure_batch(points, normals, mu=0.5, contact=contact)
    scaled = force_closure_batch(scale * points, normals, mu=0.5, contact=contact)
    np.testing.assert_array_equal(base.is_force_closure, scaled.is_force_closure)
    np.testing.assert_allclose(base.margin, scaled.margin, atol=1e-9)
    assert base.is_force_closure.any() and not base.is_force_closure.all()


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(-np.pi, np.pi))
def test_verdict_does_not_depend_on_center_or_length(seed, angle):
    points, normals = random_sphere_grasps(1, 3, 0.3, seed)
    reference = force_closure(points[0], normals[0], mu=0.6, contact="hard")
    moved = force_closure(points[0], normals[0], mu=0.6, contact="hard", center=[0.3, np.cos(angle), 0.0],
                          characteristic_length=0.2)
    assert moved.is_force_closure == reference.is_force_closure
    assert moved.margin == pytest.approx(reference.margin, abs=1e-8)


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from([(2, "soft"), (3, "hard"), (4, "hard")]))
def test_verdict_and_margin_invariant_under_rigid_motion(seed, shape):
    contacts, contact = shape
    rng = np.random.default_rng(seed)
    points, normals = random_sphere_grasps(1, contacts, 0.3, seed)
    rotation, shift = _random_rotation(rng), rng.normal(size=3)
    # The default tangent frames are tied to the coordinate axes, so rotate them along
    # (otherwise the cone phase changes and so, slightly, does the linearised cone).
    tangents = tangent_frame(unit(normals[0]))[0]
    reference = force_closure(points[0], normals[0], mu=0.5, contact=contact, tangent1=tangents)
    moved = force_closure(points[0] @ rotation.T + shift, normals[0] @ rotation.T, mu=0.5,
                          contact=contact, tangent1=tangents @ rotation.T)
    assert moved.rank == reference.rank
    assert moved.margin == pytest.approx(reference.margin, abs=1e-8)
    if abs(reference.margin) > 1e-6:
        assert moved.is_force_closure == reference.is_force_closure


def test_single_calls_equal_the_batch():
    points, normals = random_sphere_grasps(20, 3, 0.3, seed=4)
    batch = force_closure_batch(points, normals, mu=0.4, contact="hard")
    for i in range(20):
        single = force_closure(points[i], normals[i], mu=0.4, contact="hard")
        assert single == batch[i]
    assert batch.fraction == pytest.approx(np.mean([batch[i].is_force_closure for i in range(20)]))


class _LyingBackend(Backend):
    """Claims "optimal" for λ uniform and t = 1/M: right only for symmetric grasps."""

    kind = "lp"
    requires = ("numpy",)
    name = "liar"

    def solve(self, lp):
        m = lp.num_wrenches
        x = np.append(np.full(m, 1.0 / m), 1.0 / m)
        return BackendAnswer(x=x, status="optimal", duals=np.full(m, 1.0 / m), optimal=True)


class _CrashingBackend(Backend):
    kind = "lp"
    requires = ("numpy",)
    name = "crash"

    def solve(self, lp):
        raise RuntimeError("boom")


@pytest.fixture
def fake_backends():
    """The liar, then the crash, at the head of the LP fallback order (removed afterwards)."""
    register_backend("liar", _LyingBackend, kind="lp", fallback=0)
    register_backend("crash", _CrashingBackend, kind="lp", fallback=1)
    yield
    unregister_backend("liar", "lp")
    unregister_backend("crash", "lp")


def test_wrong_optimal_answer_gives_no_verdict_and_falls_back(fake_backends):
    points, normals = random_sphere_grasps(30, 3, 0.4, seed=7)
    honest = force_closure_batch(points, normals, backend="scipy", fallback=False, contact="hard")
    result = force_closure_batch(points, normals, backend="liar", contact="hard")
    # The lie (Wλ ≠ 0 for a generic grasp) never reaches a verdict: every grasp went on.
    assert "liar" not in result.solver and "crash" not in result.solver
    np.testing.assert_array_equal(result.is_force_closure, honest.is_force_closure)
    np.testing.assert_allclose(result.margin, honest.margin, atol=1e-7)
    # For the symmetric grasp the "lie" is the truth and passes the re-check.
    symmetric = force_closure(equator(3), equator(3), backend="liar", contact="hard")
    assert symmetric.solver == "liar" and symmetric.margin == pytest.approx(1 / 24)


def test_all_backends_failing_raises_with_every_answer(fake_backends):
    points, normals = random_sphere_grasps(1, 3, 0.4, seed=7)
    with pytest.raises(NoSolutionFound) as error:
        force_closure(points[0], normals[0], backend="liar", fallback=False, contact="hard")
    assert error.value.problem.num_wrenches == 24
    assert [attempt.backend for attempt in error.value.results] == ["liar"]
    assert not error.value.results[0].check.residuals.passed()
    assert "liar: optimal" in str(error.value)
    with pytest.raises(NoSolutionFound, match="crash: error: RuntimeError: boom"):
        force_closure(points[0], normals[0], backend="crash", fallback=False, contact="hard")


def test_bad_input_raises_package_errors():
    p = equator(3)
    with pytest.raises(InvalidInputError, match="NaN"):
        force_closure(np.where(p > 0.5, np.nan, p), p)
    with pytest.raises(InvalidInputError, match="non-zero"):
        force_closure(p, np.zeros((3, 3)))
    with pytest.raises(InvalidInputError, match="same shape"):
        force_closure(p, p[:2])
    with pytest.raises(InvalidInputError, match="mu"):
        force_closure(p, p, mu=-0.5)
    with pytest.raises(InvalidInputError, match="at least two contacts"):
        force_closure(p[:1], p[:1])
    with pytest.raises(UnknownNameError, match="contact model"):
        force_closure(p, p, contact="velcro")
    with pytest.raises(UnknownNameError, match="closure backend"):
        force_closure(p, p, backend="gurobi")
    with pytest.raises(InvalidInputError, match="wrench"):
        force_closure_from_wrench(np.ones(6))
    with pytest.raises(InvalidInputError, match=r"\(B, k, 3\)"):
        force_closure_batch(p, p)


def test_missing_backend_package_raises_solver_not_available():
    class _Absent(_LyingBackend):
        name = "absent"
        requires = ("no_such_package_graspqp",)

    register_backend("absent", _Absent, kind="lp")
    try:
        with pytest.raises(SolverNotAvailable, match="no_such_package_graspqp"):
            force_closure(equator(3), equator(3), backend="absent")
    finally:
        unregister_backend("absent", "lp")


def test_margin_tolerance_is_documented_value():
    assert MARGIN_TOL == 1e-7


def test_nearly_rank_deficient_grasp_gets_a_certified_verdict_not_an_error() -> None:
    """Two contacts on one face, normals 1e-3 rad apart: the LP needs weights ~10², its gap
    stays above 1e-7 on every backend, but the dual bound certifies t* < 0 (not closure).
    (Found on refined grasps of the cracker-box scan; it used to raise NoSolutionFound.)"""
    points = np.array([[0.0, 0.0, 0.1], [0.03, 0.02, 0.1]])
    normals = np.array([[0.0, 0.0, 1.0], [1e-3, 0.0, 1.0]])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    result = force_closure(points, normals, mu=0.5, contact="soft", center=(0.0, 0.0, 0.0), characteristic_length=0.15)
    assert result.rank == 6 and not result.is_force_closure
    assert result.status == "margin_not_positive"
    assert result.residuals.gap > 1e-7  # not closed to the absolute tolerance...
    assert result.margin + result.residuals.gap < 0  # ...but the dual bound decides it
