"""Ferrari–Canny ε: known values, frames, scaling, statuses, and agreement with the LP verdict."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.closure import (
    ferrari_canny,
    ferrari_canny_batch,
    ferrari_canny_from_wrench,
    force_closure_from_wrenches,
    primitive_wrench_matrix,
    primitive_wrench_matrix_batch,
)
from graspqp.closure.quality import QUALITY_TOL
from graspqp.errors import InvalidInputError, UnknownNameError
from graspqp.surfaces.base import tangent_frame

from .grasps import CROSS_POLYTOPE, equator, unit


def support_minimum(w: np.ndarray, directions: np.ndarray) -> float:
    """min over the given unit directions u of max_j uᵀw_j: an upper bound on ε."""
    return float((directions @ w).max(axis=1).min())


def test_cross_polytope_epsilon_is_one_over_sqrt_six():
    result = ferrari_canny_from_wrench(CROSS_POLYTOPE)
    assert result.status == "ok" and result.rank == 6
    assert result.epsilon == pytest.approx(1 / np.sqrt(6), abs=1e-12)
    assert result.facets == 64  # 2⁶ facets of the 6-D cross-polytope


@pytest.mark.parametrize("phase", np.linspace(0.0, np.pi / 4, 7))
def test_three_contacts_on_the_equator_eight_edges(phase):
    points = equator(3)
    result = ferrari_canny(points, points, mu=0.5, edges=8, phase=phase, contact="hard")
    assert result.status == "ok"
    assert 0.266 <= result.epsilon <= 0.2765
    # ε is a min over facets; sampled directions can only find values at or above it.
    w = primitive_wrench_matrix(points, points, mu=0.5, edges=8, phase=phase, contact="hard")
    rng = np.random.default_rng(0)
    assert support_minimum(w, unit(rng.normal(size=(20000, 6)))) >= result.epsilon - 1e-12


def test_three_contacts_epsilon_extremes_over_phase_and_convergence():
    points = equator(3)
    edge_on_plane = ferrari_canny(points, points, mu=0.5, edges=8, phase=0.0, contact="hard").epsilon
    face_on_plane = ferrari_canny(points, points, mu=0.5, edges=8, phase=np.pi / 8, contact="hard").epsilon
    assert edge_on_plane == pytest.approx(0.2759, abs=5e-4)
    assert face_on_plane == pytest.approx(0.2667, abs=5e-4)
    values = [ferrari_canny(points, points, mu=0.5, edges=m, contact="hard").epsilon for m in (8, 16, 32, 64)]
    fine = values[-1]
    assert fine == pytest.approx(0.2875, abs=1e-3)
    # Converging from below: the inscribed cones grow with m.
    gaps = [fine - value for value in values[:-1]]
    assert all(gap >= -1e-9 for gap in gaps) and gaps[0] > gaps[-1]


def test_rotating_tangent_frames_only_changes_the_phase():
    points = equator(3)
    t1, t2 = tangent_frame(points)
    for angle in (0.1, 0.3, -1.2):
        rotated = np.cos(angle) * t1 + np.sin(angle) * t2
        by_frame = ferrari_canny(points, points, mu=0.5, tangent1=rotated, contact="hard").epsilon
        by_phase = ferrari_canny(points, points, mu=0.5, phase=angle, contact="hard").epsilon
        assert by_frame == pytest.approx(by_phase, abs=1e-12)
    # A frame rotated by a whole edge spacing is the same cone.
    rotated = np.cos(np.pi / 4) * t1 + np.sin(np.pi / 4) * t2
    assert ferrari_canny(points, points, mu=0.5, tangent1=rotated, contact="hard").epsilon == pytest.approx(
        ferrari_canny(points, points, mu=0.5, contact="hard").epsilon, abs=1e-12
    )


@pytest.mark.parametrize("scale", [0.01, 100.0])
@pytest.mark.parametrize(("contacts", "contact"), [(2, "soft"), (3, "hard")])
def test_epsilon_unchanged_when_object_and_contacts_are_scaled(scale, contacts, contact):
    rng = np.random.default_rng(21)
    first = unit(rng.normal(size=(25, 1, 3)))
    others = unit(rng.normal(size=(25, contacts - 1, 3)))
    points = np.concatenate([first, others if contacts > 2 else -first], axis=1)
    normals = points + 0.3 * rng.normal(size=points.shape)
    base = ferrari_canny_batch(points, normals, mu=0.5, contact=contact)
    scaled = ferrari_canny_batch(scale * points, normals, mu=0.5, contact=contact)
    assert base.status == scaled.status
    np.testing.assert_allclose(base.epsilon, scaled.epsilon, atol=1e-10)
    # With the object's own radius as L, scaled along.
    own = ferrari_canny_batch(points, normals, mu=0.5, contact=contact, characteristic_length=1.0)
    own_scaled = ferrari_canny_batch(scale * points, normals, mu=0.5, contact=contact,
                                     characteristic_length=scale)
    np.testing.assert_allclose(own.epsilon, own_scaled.epsilon, atol=1e-10)
    assert "ok" in base.status and "not_force_closure" in base.status


def test_statuses_for_degenerate_and_open_hulls():
    antipodal = np.array([[0, 0, 1.0], [0, 0, -1.0]])
    hard_pair = ferrari_canny(antipodal, antipodal, mu=0.5, contact="hard")
    assert hard_pair.status == "degenerate_hull" and hard_pair.epsilon == 0.0 and hard_pair.rank == 5
    soft_pair = ferrari_canny(antipodal, antipodal, mu=0.5, contact="soft")
    assert soft_pair.status == "ok" and soft_pair.epsilon > 0.01
    # Equal normals: every column has f_z = −1, so conv W lies in a hyperplane (flat)
    # although rank W = 6.
    same_side = np.array([[0, 0, 1.0], [0.1, 0, 1.0], [0, 0.1, 1.0]])
    one_face = ferrari_canny(same_side, np.tile([0, 0, 1.0], (3, 1)), mu=0.5, contact="hard")
    assert one_face.status == "degenerate_hull" and one_face.epsilon == 0.0 and one_face.rank == 6
    assert "qhull" in one_face.message
    # Three contacts within a half equator: a full-dimensional hull missing the origin.
    angles = np.deg2rad([0.0, 50.0, 100.0])
    half = np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], axis=1)
    open_hull = ferrari_canny(half, half, mu=0.2, contact="hard")
    assert open_hull.status == "not_force_closure" and open_hull.epsilon == 0.0
    assert open_hull.facets > 0


def test_lp_verdict_and_hull_verdict_agree_on_thousands_of_random_grasps():
    rng = np.random.default_rng(2024)
    checked = 0
    for contacts, contact, count in ((2, "soft", 700), (3, "hard", 800), (4, "hard", 500)):
        mu = rng.uniform(0.1, 1.0)
        points = unit(rng.normal(size=(count, contacts, 3))) * rng.uniform(0.5, 2.0, size=(count, 1, 1))
        normals = unit(points) + 0.4 * rng.normal(size=(count, contacts, 3))
        w = primitive_wrench_matrix_batch(points, normals, mu=mu, contact=contact)
        lp = force_closure_from_wrenches(w)
        hull = ferrari_canny_batch(points, normals, mu=mu, contact=contact)
        inside = np.array([status == "ok" for status in hull.status])
        disagree = lp.is_force_closure != inside
        # Only grasps within the tolerances of the boundary may disagree.
        marginal = (np.abs(lp.margin) < 1e-6) & (hull.epsilon < 1e-6)
        assert not (disagree & ~marginal).any(), np.nonzero(disagree)[0]
        assert disagree.sum() <= 2
        assert 0.03 < inside.mean() < 0.97  # both verdicts well represented
        checked += count
    assert checked >= 2000


def test_quality_tolerance_matches_margin_tolerance():
    from graspqp.closure import MARGIN_TOL

    assert QUALITY_TOL == MARGIN_TOL


def test_bad_input_raises_package_errors():
    p = equator(3)
    with pytest.raises(InvalidInputError, match="NaN"):
        ferrari_canny(p * np.nan, p)
    with pytest.raises(InvalidInputError, match="non-zero"):
        ferrari_canny(p, 0 * p)
    with pytest.raises(InvalidInputError, match="mu"):
        ferrari_canny(p, p, mu=-1)
    with pytest.raises(InvalidInputError, match="at least two"):
        ferrari_canny(p[:1], p[:1])
    with pytest.raises(UnknownNameError):
        ferrari_canny(p, p, contact="glue")
    with pytest.raises(InvalidInputError, match="wrench"):
        ferrari_canny_from_wrench(np.ones((2, 3, 4)))
