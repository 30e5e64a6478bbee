"""Contact models: hard-finger cone edges, soft-finger torsion generators, names and errors."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.closure import HardFinger, SoftFinger, contact_model
from graspqp.closure.contacts import DEFAULT_TORSION_FACTOR
from graspqp.errors import InvalidInputError, UnknownNameError


def test_hard_finger_edges_follow_the_documented_formula():
    normal = np.array([[0.0, 0.0, 1.0]])
    t1, t2 = np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]])
    model = HardFinger(mu=0.3, edges=6, phase=0.2)
    forces = model.forces(normal, t1, t2)[0]
    theta = 0.2 + 2 * np.pi * np.arange(6) / 6
    expected = np.stack([0.3 * np.cos(theta), 0.3 * np.sin(theta), -np.ones(6)], axis=1)
    np.testing.assert_allclose(forces, expected, atol=1e-15)
    # Not normalised: unit normal force, tangential part of length mu.
    np.testing.assert_allclose(forces @ -normal[0], 1.0)
    np.testing.assert_allclose(np.linalg.norm(forces[:, :2], axis=1), 0.3)


def test_soft_finger_adds_two_normal_generators_with_opposite_torsion():
    model = SoftFinger(mu=0.4, edges=8)
    assert model.generators_per_contact == 10
    lengths = np.array([2.0, 0.5])
    torsions = model.torsions(lengths)
    np.testing.assert_allclose(torsions[:, :8], 0.0)
    np.testing.assert_allclose(torsions[:, 8], DEFAULT_TORSION_FACTOR * 0.4 * lengths)
    np.testing.assert_allclose(torsions[:, 9], -DEFAULT_TORSION_FACTOR * 0.4 * lengths)
    explicit = SoftFinger(mu=0.4, torsion=0.003).torsions(lengths)
    np.testing.assert_allclose(explicit[:, 8], 0.003)


def test_contact_model_names_and_errors():
    assert isinstance(contact_model("hard", mu=0.2), HardFinger)
    assert isinstance(contact_model("soft", mu=0.2), SoftFinger)
    with pytest.raises(UnknownNameError, match="hard, soft"):
        contact_model("sticky")
    with pytest.raises(InvalidInputError, match="mu"):
        contact_model("hard", mu=-0.1)
    with pytest.raises(InvalidInputError, match="mu"):
        contact_model("hard", mu=float("nan"))
    with pytest.raises(InvalidInputError, match="edges"):
        contact_model("hard", edges=2)
    with pytest.raises(InvalidInputError, match="edges"):
        contact_model("hard", edges=4.5)
    with pytest.raises(InvalidInputError, match="torsion"):
        contact_model("soft", torsion=-1.0)
    with pytest.raises(InvalidInputError, match="soft"):
        contact_model("hard", torsion=0.01)
