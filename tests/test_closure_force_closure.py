"""The force-closure test: known verdicts and margins, every backend, re-check and fallback."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspqp.closure.backends as backends_module
from graspqp.closure import (
    MARGIN_TOL,
    build_closure_lp,
    closure_backends,
    default_closure_backend,
    force_closure,
    force_closure_batch,
    force_closure_from_wrench,
    force_closure_from_wrenches,
    primitive_wrench_matrix_batch,
)
from graspqp.closure.backends import ClosureBackend, LPAnswer
from graspqp.closure.lp import equilibrium_feasible, wrench_rank
from graspqp.errors import InvalidInputError, NoSolutionFound, SolverNotAvailable, UnknownNameError
from graspqp.surfaces.base import tangent_frame

BACKENDS = closure_backends()
CROSS_POLYTOPE = np.hstack([np.eye(6), -np.eye(6)])


def equator(count: int = 3, radius: float = 1.0) -> np.ndarray:
    angles = 2 * np.pi * np.arange(count) / count
    return radius * np.stack([np.cos(angles), np.sin(angles), np.zeros(count)], axis=1)


def unit(vectors: np.ndarray) -> np.ndarray:
    return vectors / np.linalg.norm(vectors, axis=-1, keepdims=True)


def tilted_pair(alpha: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Contacts at ±z whose outward normals lean by alpha towards +x, mirror-symmetric.

    The line between the contacts is at angle alpha from each −n̂, in the direction of
    t₁ = e (returned), so it lies inside the linearised cone iff tan(alpha) is below the
    cone's reach along t₁: μ with an edge on t₁ (phase 0), μ cos(π/m) with a face middle
    there (phase π/m). Torsion cannot help: torsional moments lie in the xz plane, the
    moment of a couple off the line is along y.
    """
    s, c = np.sin(alpha), np.cos(alpha)
    points = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    normals = np.array([[s, 0.0, c], [s, 0.0, -c]])
    tangents = np.array([[c, 0.0, -s], [c, 0.0, s]])
    return points, normals, tangents


def random_sphere_grasps(count, contacts, noise, seed):
    rng = np.random.default_rng(seed)
    points = unit(rng.normal(size=(count, contacts, 3)))
    normals = points + noise * rng.normal(size=(count, contacts, 3))
    return points, normals


# --------------------------------------------------------------------------- the LP itself


def test_lp_arrays_are_the_documented_ones():
    w = np.arange(12.0).reshape(2, 6)
    lp = build_closure_lp(w)
    assert lp.num_wrenches == 6 and lp.num_variables == 7
    np.testing.assert_array_equal(lp.c, [0, 0, 0, 0, 0, 0, -1])
    np.testing.assert_array_equal(lp.A_eq[:2, :6], w)
    np.testing.assert_array_equal(lp.A_eq[:2, 6], 0)
    np.testing.assert_array_equal(lp.A_eq[2], [1, 1, 1, 1, 1, 1, 0])
    np.testing.assert_array_equal(lp.b_eq, [0, 0, 1])
    np.testing.assert_array_equal(lp.A_ub, np.hstack([-np.eye(6), np.ones((6, 1))]))
    np.testing.assert_array_equal(lp.b_ub, 0)
    with pytest.raises(InvalidInputError, match="NaN"):
        build_closure_lp(np.full((6, 3), np.nan))


@pytest.mark.parametrize("backend", BACKENDS)
def test_cross_polytope_margin_is_one_twelfth(backend):
    result = force_closure_from_wrench(CROSS_POLYTOPE, backend=backend, fallback=False)
    assert result.is_force_closure and result.status == "force_closure"
    assert result.solver == backend
    assert result.rank == 6
    assert result.margin == pytest.approx(1 / 12, abs=1e-8)
    assert result.residuals.passed()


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


# --------------------------------------------------------------------------- known grasps


@pytest.mark.parametrize("mu", [0.0, 0.05, 0.5, 2.0, 10.0])
def test_two_hard_contacts_are_never_force_closure(mu):
    points, normals = random_sphere_grasps(50, 2, 0.3, seed=int(mu * 100))
    antipodal = np.array([[[0, 0, 1.0], [0, 0, -1.0]]])
    batch = force_closure_batch(
        np.concatenate([points, antipodal]), np.concatenate([normals, antipodal]), mu=mu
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
    result = force_closure(points, points, mu=0.5)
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
    reference = force_closure(points[0], normals[0], mu=0.6)
    moved = force_closure(points[0], normals[0], mu=0.6, center=[0.3, np.cos(angle), 0.0],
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
    batch = force_closure_batch(points, normals, mu=0.4)
    for i in range(20):
        single = force_closure(points[i], normals[i], mu=0.4)
        assert single == batch[i]
    assert batch.fraction == pytest.approx(np.mean([batch[i].is_force_closure for i in range(20)]))


# --------------------------------------------------------------------------- backends


def test_runtime_dependency_backends_are_listed():
    assert {"daqp", "clarabel", "highspy", "scipy"} <= set(BACKENDS)


def _backend_test_set():
    """Grasps of 2 (soft) and 3, 4 (hard) contacts, half of them force closure, none marginal."""
    sets = []
    for contacts, contact, seed in ((2, "soft", 1), (3, "hard", 2), (4, "hard", 3)):
        points, normals = random_sphere_grasps(60, contacts, 0.4, seed)
        w = primitive_wrench_matrix_batch(points, normals, mu=0.5, contact=contact)
        reference = force_closure_from_wrenches(w, backend="scipy", fallback=False)
        keep = np.abs(reference.margin) > 1e-4
        closure, other = np.nonzero(keep & reference.is_force_closure)[0], np.nonzero(keep & ~reference.is_force_closure)[0]
        chosen = np.concatenate([closure[:6], other[:6]])
        sets.append((w[chosen], reference.is_force_closure[chosen], reference.margin[chosen]))
    return sets


BACKEND_SET = _backend_test_set()


def test_backend_test_set_has_both_verdicts():
    for _, verdicts, _ in BACKEND_SET:
        assert verdicts.any() and not verdicts.all()


@pytest.mark.parametrize("backend", BACKENDS)
def test_every_backend_gives_the_same_verdict_and_margin(backend):
    for w, verdicts, margins in BACKEND_SET:
        result = force_closure_from_wrenches(w, backend=backend, fallback=False)
        assert set(result.solver) == {backend}
        np.testing.assert_array_equal(result.is_force_closure, verdicts)
        np.testing.assert_allclose(result.margin, margins, atol=1e-6)
        assert np.nanmax(result.residuals) <= 1e-7


def test_default_backend_is_installed_and_first():
    assert default_closure_backend() == BACKENDS[0]
    assert force_closure(equator(3), equator(3)).solver == default_closure_backend()


class _LyingBackend(ClosureBackend):
    """Claims "optimal" for λ uniform and t = 1/M: right only for symmetric grasps."""

    name = "liar"
    package = "numpy"

    def solve(self, lp):
        m = lp.num_wrenches
        x = np.append(np.full(m, 1.0 / m), 1.0 / m)
        return LPAnswer(backend=self.name, status="optimal", optimal=True, x=x, bound_duals=np.full(m, 1.0 / m))


class _CrashingBackend(ClosureBackend):
    name = "crash"
    package = "numpy"

    def solve(self, lp):
        raise RuntimeError("boom")


@pytest.fixture
def fake_backends(monkeypatch):
    monkeypatch.setitem(backends_module._REGISTRY, "liar", _LyingBackend)
    monkeypatch.setitem(backends_module._REGISTRY, "crash", _CrashingBackend)
    monkeypatch.setattr(backends_module, "FALLBACK_ORDER", ["liar", "crash", *backends_module.FALLBACK_ORDER])
    monkeypatch.setattr(backends_module, "_AVAILABLE", {})
    monkeypatch.setattr(backends_module, "_INSTANCES", {})


def test_wrong_optimal_answer_gives_no_verdict_and_falls_back(fake_backends):
    points, normals = random_sphere_grasps(30, 3, 0.4, seed=7)
    honest = force_closure_batch(points, normals, backend="scipy", fallback=False)
    result = force_closure_batch(points, normals, backend="liar")
    # The lie (Wλ ≠ 0 for a generic grasp) never reaches a verdict: every grasp went on.
    assert "liar" not in result.solver and "crash" not in result.solver
    np.testing.assert_array_equal(result.is_force_closure, honest.is_force_closure)
    np.testing.assert_allclose(result.margin, honest.margin, atol=1e-7)
    # For the symmetric grasp the "lie" is the truth and passes the re-check.
    symmetric = force_closure(equator(3), equator(3), backend="liar")
    assert symmetric.solver == "liar" and symmetric.margin == pytest.approx(1 / 24)


def test_all_backends_failing_raises_with_every_answer(fake_backends):
    points, normals = random_sphere_grasps(1, 3, 0.4, seed=7)
    with pytest.raises(NoSolutionFound) as error:
        force_closure(points[0], normals[0], backend="liar", fallback=False)
    assert error.value.problem.num_wrenches == 24
    assert [entry["backend"] for entry in error.value.results] == ["liar"]
    assert not error.value.results[0]["residuals"].passed()
    assert "liar: optimal" in str(error.value)
    with pytest.raises(NoSolutionFound, match="crash: error: RuntimeError: boom"):
        force_closure(points[0], normals[0], backend="crash", fallback=False)


# --------------------------------------------------------------------------- bad input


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


def test_missing_backend_package_raises_solver_not_available(monkeypatch):
    class _Absent(_LyingBackend):
        name = "absent"
        package = "no_such_package_graspqp"

    monkeypatch.setitem(backends_module._REGISTRY, "absent", _Absent)
    monkeypatch.setattr(backends_module, "_AVAILABLE", {})
    with pytest.raises(SolverNotAvailable, match="no_such_package_graspqp"):
        force_closure(equator(3), equator(3), backend="absent")


def test_margin_tolerance_is_documented_value():
    assert MARGIN_TOL == 1e-7


def test_highspy_backend_still_solves_after_another_highs_instance_ran() -> None:
    """Regression: HiGHS keeps one thread pool per process; an instance that asked for a
    different thread count than a pool already started returned "Not Set" from every run."""
    pytest.importorskip("highspy")
    qpsolvers = pytest.importorskip("qpsolvers")
    if "highs" not in qpsolvers.available_solvers:
        pytest.skip("qpsolvers has no highs backend here")
    from graspqp.closure.backends import highspy_backend

    from scipy import sparse

    qpsolvers.solve_qp(sparse.csc_matrix(np.eye(3)), np.ones(3), sparse.csc_matrix(np.ones((1, 3))), np.ones(1),
                       solver="highs")
    fresh = highspy_backend.HighspyBackend()  # a new instance after HiGHS has run
    wrench = np.hstack([np.eye(6), -np.eye(6)])
    from graspqp.closure import build_closure_lp

    answer = fresh.solve(build_closure_lp(wrench))
    assert answer.optimal, answer.status
    assert np.isclose(answer.x[-1], 1 / 12, atol=1e-9)  # t* of W = [I, -I]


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
