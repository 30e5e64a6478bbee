"""The figures: refine and check write valid PNGs, and nothing else is left in the directory."""

from __future__ import annotations

import pytest

from .helpers import assert_valid_png


@pytest.mark.parametrize("fixture", ["towel_roll_run", "ellipsoid_run"])
def test_refine_writes_a_valid_png(fixture: str, request: pytest.FixtureRequest) -> None:
    _, _, directory = request.getfixturevalue(fixture)
    assert_valid_png(directory / "figure.png")
    assert sorted(p.name for p in directory.iterdir()) == ["figure.png", "report.json"]  # no temporary files left
