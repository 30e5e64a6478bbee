"""What every surface shares: the tangent frame rule and query input checks."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspqp as gq
from graspqp.surfaces import tangent_frame


@given(st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 1e-3))
@settings(max_examples=200, deadline=None)
def test_tangent_frame_property(vector: list[float]) -> None:
    normal = np.asarray(vector) / np.linalg.norm(vector)
    tangent1, tangent2 = tangent_frame(normal[None])
    frame = np.stack([tangent1[0], tangent2[0], normal], axis=1)
    assert np.allclose(frame.T @ frame, np.eye(3), atol=1e-12)
    assert np.isclose(np.linalg.det(frame), 1.0)


@pytest.mark.parametrize(
    "points, fragment",
    [
        ([[np.nan, 0.0, 0.0]], "NaN"),
        ([[0.0, 0.0]], "shape"),
        (np.zeros((2, 2, 3)), "shape"),
        ("abc", "numeric"),
    ],
)
def test_bad_query_points(points, fragment: str) -> None:
    with pytest.raises(gq.InvalidInputError, match=fragment):
        gq.Ellipsoid([1.0, 2.0, 3.0]).query(points)
