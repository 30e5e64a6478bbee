"""The five control laws: their defining identities, Lyapunov decrease, invariances, names."""

from __future__ import annotations

import numpy as np
import pytest

import graspqp as gq
from graspqp.residuals import residuals_from_surface

CONVEX = [
    gq.Sphere(0.5),
    gq.Ellipsoid([1.0, 2.0, 3.0]),
    gq.Box([0.1, 0.2, 0.3], fingertip_radius=0.01),
    gq.Cylinder(0.05, 0.2, fingertip_radius=0.01),
]
ALL_LAWS = [gq.ForceResidual(), gq.MomentResidual(), gq.ExactNullSpace(), gq.ApproximateNullSpace(), gq.Switching()]


def _random_residuals(surface: gq.Surface, batch: int, contacts: int, seed: int) -> gq.Residuals:
    query = surface.query(surface.sample(batch * contacts, rng=seed))
    return residuals_from_surface(query, batch, surface.characteristic_length)


def _assert_lyapunov_non_increasing(surface: gq.Surface, law: str) -> None:
    initial = surface.sample(60 * 2, rng=11).reshape(60, 2, 3)
    results = gq.refine_batch(surface, initial, law, step=0.005, max_move=0.005, max_steps=300, tol=1e-9)
    first, last = [], []
    for result in results:
        lyapunov = 0.5 * result.history[:, 0] ** 2
        # second-order effects of a finite step stay tiny relative to V; under the default step
        # rule a stalled grasp escapes (a jump, not a step of the law): V is monotone within
        # each attempt.
        rises = np.diff(lyapunov) > 1e-6 * (lyapunov[:-1] + 1e-6)
        jumps = np.array(result.outcome.escape_steps, dtype=int) - 1
        rises[jumps[jumps >= 0]] = False
        assert not np.any(rises), np.diff(lyapunov).max()
        first.append(lyapunov[0])
        last.append(lyapunov[-1])
    # Not vacuous: V really goes down (same-face starts on a box may stay put, Thm 1).
    assert np.median(last) < 0.5 * np.median(first)


@pytest.mark.parametrize("surface", CONVEX, ids=["sphere", "ellipsoid", "box", "cylinder"])
def test_force_law_lyapunov_function_never_increases(surface: gq.Surface) -> None:
    """V = ½‖f‖² is non-increasing under the force law on convex objects (Theorem 1)."""
    _assert_lyapunov_non_increasing(surface, "force")


@pytest.mark.parametrize("surface", CONVEX[:2], ids=["sphere", "ellipsoid"])
def test_exact_law_lyapunov_function_never_increases_on_smooth_objects(surface: gq.Surface) -> None:
    """Eq. (9): the exact law's moment term leaves V non-increasing. The theorem needs a
    second-order continuous surface: on offset boxes/cylinders, K jumps at face/edge seams
    and a step across one can raise V slightly, so only smooth objects are asserted here."""
    _assert_lyapunov_non_increasing(surface, "exact")


def test_exact_moment_term_is_in_the_null_space_of_the_force_gradient() -> None:
    """(fᵀĴ_f K) · (u̇ − u̇_f) = 0: the moment term does not change ε_f to first order (eq. 9)."""
    residuals = _random_residuals(gq.Ellipsoid([1.0, 2.0, 3.0]), 200, 2, seed=1)
    exact = gq.ExactNullSpace().velocity(residuals)
    force_only = gq.ForceResidual().velocity(residuals)
    gradient = (residuals.force[:, None, :] @ residuals.force_jacobian @ residuals.curvature_matrix)[:, 0]
    moment_part = exact - force_only
    assert np.allclose(np.sum(gradient * moment_part, axis=1), 0.0, atol=1e-12)
    # and it is not trivially zero
    assert np.median(np.linalg.norm(moment_part, axis=1)) > 1e-3


def test_approximate_moment_term_leaves_the_unit_curvature_force_unchanged() -> None:
    """With small damping, Ĵ_f 𝒩(Ĵ_f) ≈ 0 while f ≠ 0 (rank Ĵ_f = 3 for two contacts)."""
    residuals = _random_residuals(gq.Sphere(1.0), 200, 2, seed=2)
    law = gq.ApproximateNullSpace(damping=1e-6)
    moment_part = law.velocity(residuals) - gq.ForceResidual().velocity(residuals)
    assert np.max(np.abs(residuals.force_jacobian @ moment_part[..., None])) < 1e-6
    # Matches the explicit formula I - J⁺J with a numpy pseudo-inverse.
    jacobian = residuals.force_jacobian
    moment_term = -gq.MomentResidual().velocity(residuals)
    explicit = moment_term - np.einsum("bij,bj->bi", np.linalg.pinv(jacobian) @ jacobian, moment_term)
    assert np.allclose(moment_part, -explicit, atol=1e-6)


def test_damped_inverse_matches_the_textbook_formula() -> None:
    residuals = _random_residuals(gq.Ellipsoid([1.0, 2.0, 3.0]), 50, 3, seed=3)
    damping = 0.3
    law = gq.ApproximateNullSpace(damping=damping)
    jacobian = residuals.force_jacobian
    moment_term = -gq.MomentResidual().velocity(residuals)
    damped = np.swapaxes(jacobian, 1, 2) @ np.linalg.inv(jacobian @ np.swapaxes(jacobian, 1, 2) + damping**2 * np.eye(3))
    projector = np.eye(jacobian.shape[2]) - damped @ jacobian
    expected = gq.ForceResidual().velocity(residuals) - np.einsum("bij,bj->bi", projector, moment_term)
    assert np.allclose(law.velocity(residuals), expected, atol=1e-12)


def test_switching_adds_the_moment_term_only_below_beta() -> None:
    residuals = _random_residuals(gq.Ellipsoid([1.0, 2.0, 3.0]), 400, 2, seed=4)
    beta = 0.8
    law = gq.Switching(beta=beta)
    force_only = gq.ForceResidual().velocity(residuals)
    both = force_only + gq.MomentResidual().velocity(residuals)
    below = residuals.force_error <= beta
    assert 0 < below.sum() < below.size
    velocity = law.velocity(residuals)
    assert np.allclose(velocity[below], both[below])
    assert np.allclose(velocity[~below], force_only[~below])


def test_force_law_is_the_tangential_projection_of_minus_f() -> None:
    residuals = _random_residuals(gq.Sphere(1.0), 20, 3, seed=5)
    displacement = gq.ForceResidual().displacement(residuals)
    force = residuals.force[:, None, :]
    normals = residuals.normals
    expected = -(force - normals * np.sum(normals * force, axis=-1, keepdims=True))
    assert np.allclose(displacement, expected)


@pytest.mark.parametrize("law", ALL_LAWS, ids=lambda law: law.name)
def test_laws_do_not_depend_on_the_choice_of_tangent_frames(law: gq.Law) -> None:
    residuals = _random_residuals(gq.Ellipsoid([1.0, 2.0, 3.0]), 100, 3, seed=6)
    rng = np.random.default_rng(7)
    angle = rng.uniform(0, 2 * np.pi, residuals.points.shape[:2])[..., None]
    cos, sin = np.cos(angle), np.sin(angle)
    tangent1 = cos * residuals.tangent1 + sin * residuals.tangent2
    tangent2 = -sin * residuals.tangent1 + cos * residuals.tangent2
    # K transforms as Rᵀ K R under the frame rotation R
    rotation = np.stack([np.concatenate([cos, sin], -1), np.concatenate([-sin, cos], -1)], axis=-1)
    curvature = np.swapaxes(rotation, -1, -2) @ residuals.curvature @ rotation
    rotated = gq.compute_residuals(residuals.points, residuals.normals, tangent1, tangent2, curvature, residuals.length_scale)
    assert np.allclose(law.displacement(rotated), law.displacement(residuals), atol=1e-10)


@pytest.mark.parametrize("law", ALL_LAWS, ids=lambda law: law.name)
def test_laws_are_scale_free_with_the_length_scale(law: gq.Law) -> None:
    big = gq.Ellipsoid([1.0, 2.0, 3.0])
    small = gq.Ellipsoid([0.01, 0.02, 0.03])
    points = big.sample(40, rng=8)
    big_residuals = residuals_from_surface(big.query(points), 20, big.characteristic_length)
    small_residuals = residuals_from_surface(small.query(points * 0.01), 20, small.characteristic_length)
    assert np.allclose(law.displacement(big_residuals), law.displacement(small_residuals), atol=1e-9)


def test_get_law_by_name_and_errors() -> None:
    assert isinstance(gq.get_law("exact"), gq.ExactNullSpace)
    assert gq.get_law("Approximate", damping=0.1).damping == 0.1
    assert gq.get_law("switching", beta=0.5).beta == 0.5
    law = gq.ForceResidual()
    assert gq.get_law(law) is law
    with pytest.raises(gq.UnknownNameError, match="exact, approximate"):
        gq.get_law("newton")
    with pytest.raises(gq.InvalidInputError, match="does not take"):
        gq.get_law("force", beta=0.1)
    with pytest.raises(gq.InvalidInputError):
        gq.ApproximateNullSpace(damping=-1.0)
    with pytest.raises(gq.InvalidInputError):
        gq.Switching(beta=0.0)
