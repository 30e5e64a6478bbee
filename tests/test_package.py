"""The package surface: every exported name resolves, and importing graspqp stays light."""

from __future__ import annotations

import subprocess
import sys

import graspqp as gq


def test_every_exported_name_resolves() -> None:
    for name in gq.__all__:
        assert getattr(gq, name) is not None, name
    assert set(gq.__all__) <= set(dir(gq))


def test_import_does_not_load_heavy_backends() -> None:
    code = (
        "import sys, graspqp; "
        "heavy = [m for m in ('cvxpy', 'qpsolvers', 'scipy.spatial', 'matplotlib', 'highspy') if m in sys.modules]; "
        "print(','.join(heavy))"
    )
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert loaded == ""


def test_unknown_attribute_is_an_attribute_error() -> None:
    try:
        gq.no_such_thing  # noqa: B018
    except AttributeError as error:
        assert "no_such_thing" in str(error)
    else:  # pragma: no cover
        raise AssertionError("expected AttributeError")
