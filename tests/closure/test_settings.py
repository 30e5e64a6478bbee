"""ClosureSettings: the one friction-model bundle, its one default, keyword overrides through it."""

from __future__ import annotations

import numpy as np
import pytest

import graspqp as gq
from graspqp.closure import (
    DEFAULT_CLOSURE,
    ClosureSettings,
    HardFinger,
    SoftFinger,
    contact_model,
    ferrari_canny,
    force_closure,
    force_closure_batch,
    primitive_wrench_matrix,
)
from graspqp.errors import InvalidInputError, UnknownNameError

from .grasps import equator


def test_the_one_default_is_soft_contacts_mu_half_eight_edges():
    assert DEFAULT_CLOSURE == ClosureSettings() == ClosureSettings(mu=0.5, contact="soft", edges=8, torsion=None, phase=0.0)
    assert isinstance(DEFAULT_CLOSURE.model, SoftFinger) and DEFAULT_CLOSURE.model.edges == 8
    assert gq.ClosureSettings is ClosureSettings
    # Two antipodal contacts: force closure under the default (soft), not with hard contacts.
    pair = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    assert force_closure(pair, pair).is_force_closure
    assert not force_closure(pair, pair, contact="hard").is_force_closure


def test_settings_and_keyword_overrides_give_the_same_wrench_matrix():
    points = equator(3)
    hard = ClosureSettings(mu=0.3, contact="hard", edges=6, phase=0.1)
    by_settings = primitive_wrench_matrix(points, points, hard)
    by_keywords = primitive_wrench_matrix(points, points, mu=0.3, contact="hard", edges=6, phase=0.1)
    np.testing.assert_array_equal(by_settings, by_keywords)
    # An override replaces one field of the given settings and keeps the others.
    np.testing.assert_array_equal(primitive_wrench_matrix(points, points, hard.replace(mu=0.5)),
                                  primitive_wrench_matrix(points, points, hard, mu=0.5))
    assert force_closure(points, points, hard) == force_closure(points, points, **{
        "mu": 0.3, "contact": "hard", "edges": 6, "phase": 0.1})
    assert ferrari_canny(points, points, hard).epsilon == ferrari_canny(points, points, hard, mu=0.3).epsilon
    batch = force_closure_batch(points[None], points[None], hard)
    assert batch[0] == force_closure(points, points, hard)


def test_contact_model_goes_through_the_settings():
    assert isinstance(contact_model("hard"), HardFinger)
    assert contact_model() == DEFAULT_CLOSURE.model
    assert contact_model(settings=ClosureSettings(mu=0.2)).mu == 0.2
    model = HardFinger(mu=0.1, edges=4)
    assert contact_model(model) is model and ClosureSettings(contact=model).model is model


def test_bad_settings_raise_on_construction_and_unknown_keywords_are_type_errors():
    with pytest.raises(InvalidInputError, match="mu"):
        ClosureSettings(mu=-1.0)
    with pytest.raises(InvalidInputError, match="edges"):
        ClosureSettings(edges=2)
    with pytest.raises(InvalidInputError, match="soft"):
        ClosureSettings(contact="hard", torsion=0.01)
    with pytest.raises(UnknownNameError, match="contact model"):
        ClosureSettings(contact="velcro")
    with pytest.raises(TypeError, match="friction"):
        force_closure(equator(3), equator(3), friction=0.5)
    with pytest.raises(InvalidInputError, match="settings"):
        force_closure(equator(3), equator(3), "soft")


def test_refinement_and_closure_functions_share_the_default():
    result = gq.refine(gq.Sphere(0.05), initial=np.array([[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]]), law="exact")
    verdict = force_closure(result.contacts, result.normals, center=np.zeros(3), characteristic_length=0.05)
    assert result.closure == verdict
