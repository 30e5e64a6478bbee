"""refine / refine_batch, the one entry point: free contacts on the ellipsoid, the step QP, closure, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import graspqp as gq
from graspqp.hands import FreeContacts, TwoFingerGripper
from graspqp.refinement import ClosureSettings
from graspqp.residuals import residuals_from_surface

ELLIPSOID = gq.Ellipsoid([1.0, 2.0, 3.0])
STARTS = ELLIPSOID.sample(40 * 2, rng=2024).reshape(40, 2, 3)


def _principal_axis(points: np.ndarray) -> int:
    """The coordinate axis along which both contacts lie (tips of one principal axis)."""
    return int(np.argmax(np.abs(points[0] - points[1])))


@pytest.mark.parametrize("law", ["exact", "approximate", "switching"])
def test_null_space_laws_end_at_the_shortest_principal_axis_pair(law: str) -> None:
    results = gq.refine_batch(ELLIPSOID, STARTS, law)
    assert all(result.converged for result in results)
    for result in results:
        assert _principal_axis(result.points) == 0
        # the contacts are the tips of the shortest axis: (±1, 0, 0)
        assert np.allclose(np.sort(result.points[:, 0]), [-1.0, 1.0], atol=1e-3)
        assert np.allclose(result.points[:, 1:], 0.0, atol=1e-2)
        assert result.force_error <= 1e-4 and result.moment_error <= 1e-4


@pytest.mark.parametrize("law", ["exact", "approximate", "switching", "force"])
@pytest.mark.parametrize("axis", [0, 1, 2])
def test_every_principal_axis_pair_is_an_equilibrium(law: str, axis: int) -> None:
    tip = np.zeros(3)
    tip[axis] = ELLIPSOID.semi_axes[axis]
    start = np.stack([tip, -tip])
    result = gq.refine(ELLIPSOID, start, law)
    assert result.converged and result.steps == 0
    assert np.allclose(result.points, start)
    residuals = residuals_from_surface(ELLIPSOID.query(start), 1)
    assert np.allclose(gq.get_law(law).velocity(residuals), 0.0)


def test_force_law_alone_reaches_force_equilibrium_not_the_moment_one() -> None:
    # A property of the law (5) itself, so with the paper's fixed step: the trust rule would
    # count the moment residual it never reduces as a stall and escape.
    results = gq.refine_batch(ELLIPSOID, STARTS, "force", max_steps=1500, step_rule="fixed")
    force_errors = np.array([result.force_error for result in results])
    moment_errors = np.array([result.moment_error for result in results])
    assert np.all(force_errors < 1e-3)  # antipodal normals: f = 0
    # ...but without the moment term most grasps keep a couple: not at a principal pair
    assert np.mean(moment_errors > 1e-2) > 0.5
    assert not all(result.converged for result in results)


def test_three_contacts_end_with_coplanar_concurrent_normals() -> None:
    starts = ELLIPSOID.sample(10 * 3, rng=7).reshape(10, 3, 3)
    for result in gq.refine_batch(ELLIPSOID, starts, "exact"):
        assert result.converged
        normals, points = result.normals, result.points
        assert abs(np.linalg.det(normals)) < 1e-3  # coplanar
        # concurrent: the three normal lines meet at (nearly) one point
        lines = [(points[i], normals[i]) for i in range(3)]
        system = sum(np.eye(3) - np.outer(n, n) for _, n in lines)
        rhs = sum((np.eye(3) - np.outer(n, n)) @ p for p, n in lines)
        meet = np.linalg.lstsq(system, rhs, rcond=None)[0]
        for point, normal in lines:
            offset = meet - point
            assert np.linalg.norm(offset - normal * (offset @ normal)) < 5e-3


def test_refinement_is_scale_covariant() -> None:
    small = gq.Ellipsoid([0.01, 0.02, 0.03])
    start = STARTS[3]
    big_result = gq.refine(ELLIPSOID, start, "approximate")
    small_result = gq.refine(small, start * 0.01, "approximate")
    assert big_result.steps == small_result.steps
    assert np.allclose(big_result.points * 0.01, small_result.points, atol=1e-9)
    assert np.allclose(big_result.history, small_result.history, atol=1e-9)


def test_result_records_the_whole_run() -> None:
    result = gq.refine(ELLIPSOID, STARTS[0], gq.Switching(beta=0.1))
    assert result.history.shape == (result.steps + 1, 2)
    assert result.trajectory.shape == (result.steps + 1, 2, 3)
    assert np.allclose(result.trajectory[-1], result.points)
    assert np.allclose(np.linalg.norm(result.normals, axis=1), 1.0)
    assert result.status == "converged"
    assert result.law == "Switching(beta=0.1)"


def test_budget_exhausted_is_reported_not_hidden() -> None:
    result = gq.refine(ELLIPSOID, STARTS[0], "exact", max_steps=5)
    assert not result.converged and result.status == "max_steps" and result.steps == 5
    assert result.history.shape == (6, 2)


def test_initial_points_near_the_surface_are_put_on_it() -> None:
    start = STARTS[1] * 1.01
    result = gq.refine(ELLIPSOID, start, "exact", max_steps=0)
    assert np.allclose(ELLIPSOID.signed_distance(result.points), 0.0, atol=1e-12)


@pytest.mark.parametrize(
    "initial, kwargs, error, fragment",
    [
        (np.full((2, 3), np.nan), {}, gq.InvalidInputError, "NaN"),
        (np.zeros((2, 2)), {}, gq.InvalidInputError, "shape"),
        (np.array([[1.0, 0.0, 0.0]]), {}, gq.InvalidInputError, "at least two"),
        (np.array([[5.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]), {}, gq.InvalidInputError, "from the surface"),
        (STARTS[0], {"law": "newton"}, gq.UnknownNameError, "unknown law"),
        (STARTS[0], {"step": -0.1}, gq.InvalidInputError, "step"),
        (STARTS[0], {"max_steps": 2.5}, gq.InvalidInputError, "max_steps"),
        (STARTS[:2], {}, gq.InvalidInputError, "refine_batch"),
    ],
)
def test_bad_input_raises_package_errors(initial, kwargs, error, fragment) -> None:
    with pytest.raises(error, match=fragment):
        gq.refine(ELLIPSOID, initial, **kwargs)


@pytest.mark.parametrize("mu", [0.05, 0.2, 0.5])
def test_every_converged_experiment1_grasp_is_force_closure_with_soft_contacts(mu: float) -> None:
    """Lemma 1, checked numerically: unit frictionless equilibrium is force closure for any μ > 0."""
    settings = ClosureSettings(mu=mu, contact="soft")
    for law in ("exact", "approximate", "switching"):
        results = gq.refine_batch(ELLIPSOID, STARTS, law, closure=settings)
        assert all(result.converged for result in results)
        assert all(result.closure.is_force_closure and result.closure.rank == 6 for result in results)
        assert all(result.quality.epsilon > 0 and result.quality.status == "ok" for result in results)
    # Not vacuous: the random starts themselves mostly are not force closure at small μ.
    starts = gq.refine_batch(ELLIPSOID, STARTS, "exact", max_steps=0, closure=settings)
    if mu <= 0.2:
        assert np.mean([result.closure.is_force_closure for result in starts]) < 0.5


def test_hard_two_finger_grasps_are_never_force_closure_even_at_equilibrium() -> None:
    results = gq.refine_batch(ELLIPSOID, STARTS[:5], "exact", closure=ClosureSettings(mu=0.5, contact="hard"))
    assert all(result.converged for result in results)
    assert not any(result.closure.is_force_closure for result in results)
    assert all(result.closure.rank == 5 for result in results)


def test_closure_can_be_skipped() -> None:
    result = gq.refine(ELLIPSOID, STARTS[0], "exact", closure=None)
    assert result.closure is None and result.quality is None


def test_refine_with_a_solver_runs_the_step_qp_and_reproduces_the_free_loop() -> None:
    start = STARTS[5]
    free = gq.refine(ELLIPSOID, start, "exact")
    qp = gq.refine(ELLIPSOID, start, "exact", solver="daqp")
    assert qp.converged and qp.steps == free.steps
    assert np.allclose(qp.points, free.points, atol=1e-5)
    assert qp.step_records is not None and qp.step_records.solver_chain and free.step_records is None


def test_refine_with_a_gripper_converges_to_a_force_closure_grasp_of_a_cylinder() -> None:
    gripper = TwoFingerGripper()
    roll = gq.Cylinder(0.05, 0.2, fingertip_radius=gripper.fingertip_radius, center=(0.0, 0.0, 0.1))
    start = gripper.from_contacts([0.0625, 0.0, 0.12], [-0.03, 0.05, 0.08], approach=(0.0, 0.0, -1.0))
    result = gq.refine(roll, start, "approximate", hand=gripper)
    assert result.converged and result.closure.is_force_closure
    assert result.configuration.shape == (result.steps + 1, gripper.dof)
    # antipodal across the roll: the fingertip line is horizontal (perpendicular to the axis)
    line = result.points[0] - result.points[1]
    assert abs(line[2]) / np.linalg.norm(line) < 1e-2
    with pytest.raises(gq.InvalidInputError, match="configuration"):
        gq.refine(roll, np.stack([start, start]), "approximate", hand=gripper)


def test_free_contacts_qp_reproduces_free_refinement():
    """FreeContacts + the step QP follow the free-contact loop of graspqp.refine on the ellipsoid."""
    from graspqp.solvers import make_solver
    from graspqp.step import StepSettings

    surface = gq.Ellipsoid([1.0, 2.0, 3.0])
    initial = surface.sample(6, rng=11).reshape(3, 2, 3)
    free = gq.refine_batch(surface, initial, "exact")
    hand = FreeContacts(2)
    qp = gq.refine_batch(surface, initial.reshape(3, 6), "exact", hand=hand, limits=[],
                         step_settings=StepSettings(damping=0.0), closure=None)
    for a, b in zip(free, qp):
        assert b.converged and a.converged
        assert b.steps == a.steps
        assert np.allclose(b.points, a.points, atol=1e-9)
        assert np.allclose(b.history, a.history, atol=1e-9)
        assert b.step_records.backend[0] == make_solver().name


def test_refine_with_a_hand_rejects_far_starts_and_batches(roll, roll_starts):
    gripper = TwoFingerGripper()
    q = roll_starts(gripper)[0]
    far = q.copy()
    far[0] += 0.5
    with pytest.raises(gq.InvalidInputError, match="from the surface"):
        gq.refine(roll, far, hand=gripper)
    with pytest.raises(gq.InvalidInputError, match="refine_batch"):
        gq.refine(roll, np.stack([q, q]), hand=gripper)
    with pytest.raises(gq.InvalidInputError):
        gq.refine(roll, q[:5], hand=gripper)
    with pytest.raises(gq.InvalidInputError, match="hand must be a Hand"):
        gq.refine(roll, q, hand="gripper")


def test_a_gripper_restarts_by_default_as_the_cli_does(monkeypatch) -> None:
    from graspqp.limits import default_limits
    from graspqp.refinement import hand_escapes
    from graspqp.refinement.hand_escapes import DEFAULT_HAND_RESTARTS, refine_hand_with_restarts
    from graspqp.refinement.starts import clear_gripper_starts

    gripper = TwoFingerGripper()
    sphere = gq.Sphere(0.04, center=(0.0, 0.0, 0.04), fingertip_radius=gripper.fingertip_radius)
    limits = default_limits(gripper, sphere, table_height=0.0)
    starts = clear_gripper_starts(sphere, gripper, 2, seed=4, table_height=0.0)
    calls = []

    def spy(*args, **kwargs):
        calls.append(kwargs)
        return refine_hand_with_restarts(*args, **kwargs)

    monkeypatch.setattr(hand_escapes, "refine_hand_with_restarts", spy)
    library = gq.refine_batch(sphere, starts, "approximate", hand=gripper, limits=limits, max_steps=60, restart_seed=7)
    assert len(calls) == 1 and calls[0]["restarts"] == DEFAULT_HAND_RESTARTS and calls[0]["seed"] == 7
    assert calls[0]["table_height"] == 0.0  # read off the limits' table
    direct = refine_hand_with_restarts(sphere, starts, "approximate", hand=gripper, limits=limits, table_height=0.0,
                                       max_steps=60, seed=7)
    for a, b in zip(library, direct):
        assert a.status == b.status and a.steps == b.steps and np.array_equal(a.history, b.history)
    one = gq.refine(sphere, starts[0], "approximate", hand=gripper, limits=limits, max_steps=60, restart_seed=7)
    assert one.steps == library[0].steps and np.allclose(one.history, library[0].history, atol=1e-12) and len(calls) == 2


def test_restarts_zero_is_the_plain_loop_and_free_contacts_refuse_restarts() -> None:
    from graspqp.refinement.api import hand_restarts, table_height_of

    gripper = TwoFingerGripper()
    roll = gq.Cylinder(0.05, 0.2, center=(0.0, 0.0, 0.1), fingertip_radius=gripper.fingertip_radius)
    start = gripper.from_contacts([-0.0625, 0.0, 0.1], [0.0625, 0.0, 0.1])
    plain = gq.refine(roll, start, "approximate", hand=gripper, max_steps=20, restarts=0)
    assert plain.outcome.escapes == 0 and plain.steps <= 20
    assert hand_restarts(gripper, None) == 3 and hand_restarts(FreeContacts(2), None) == 0 and hand_restarts(None, 0) == 0
    assert table_height_of(None) is None
    with pytest.raises(gq.InvalidInputError, match="restarts"):
        gq.refine(roll, roll.sample(2, rng=0), "exact", restarts=2)
    with pytest.raises(gq.InvalidInputError, match="restarts"):
        gq.refine(roll, start, "approximate", hand=gripper, restarts=-1)


def test_explicit_restarts_reach_a_hand_from_a_model_and_free_contacts_refuse() -> None:
    from graspqp.refinement.api import hand_restarts

    barrett = pytest.importorskip("graspqp.hands.barrett")
    for hand in (barrett.barrett_hand(), barrett.barrett_hand(contacts=3)):  # the CLI's default: gripper only
        assert hand_restarts(hand, None) == 0 and hand_restarts(hand, 2) == 2
    with pytest.raises(gq.InvalidInputError, match="free contacts|FreeContacts"):
        hand_restarts(FreeContacts(2), 1)
