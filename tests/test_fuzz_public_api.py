"""Every public callable of ``graspqp.__all__`` x hostile argument values.

Read from ``__all__`` itself, so a new public function is fuzzed without a change here:
each required positional argument gets the same hostile value (None, a string, NaN, a
complex array, a negative or an 85-digit number, a ragged list, an arbitrary object), and
the call must raise the package's own error (a GraspQPError) — never a bare numpy/Python
exception and never a warning. Result records (the package builds them; plain containers,
not validated) are left out by name, and so is what a hostile value may legitimately be.
"""

from __future__ import annotations

import inspect
import math
import warnings

import numpy as np
import pytest

import graspqp
from graspqp.errors import GraspQPError

HOSTILE = {
    "None": None, "str": "abc", "nan": math.nan, "complex": np.zeros((2, 3), complex), "negative": -1,
    "huge": 10**85, "ragged": [[1, 2]], "object": object(),
}
#: Output records the package fills in (results, batches, per-step records): containers, not entry points.
RECORDS = {
    "Body", "DisturbanceOutcome", "ForceClosureBatch", "ForceClosureResult", "QPCheck", "QPDuals", "QPSolution",
    "QualityBatch", "QualityResult", "RefineResult", "Residuals", "RobustnessResult", "SettleOutcome", "SlackMap",
    "StepRecords", "SurfacePoint", "ValidationResult",
}
#: Accepted on purpose: a backend name is looked up when the chain first solves (NoSolutionFound names it).
ACCEPTED = {("QPSolver", "str")}


def _entry_points() -> list[tuple[str, object, int]]:
    found = []
    for name in graspqp.__all__:
        value = getattr(graspqp, name)
        if name in RECORDS or not callable(value) or (inspect.isclass(value) and issubclass(value, BaseException)):
            continue
        try:
            signature = inspect.signature(value)
        except (TypeError, ValueError):
            continue
        required = [p for p in signature.parameters.values()
                    if p.default is p.empty and p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
        if required:
            found.append((name, value, len(required)))
    return found


ENTRY_POINTS = _entry_points()


def test_the_public_face_is_covered() -> None:
    names = {name for name, _, _ in ENTRY_POINTS}
    assert {"refine", "refine_batch", "force_closure_from_wrench", "ferrari_canny_from_wrench", "load_mesh", "parse_spec", "Sphere",
            "default_limits", "build_step", "solve_step", "compute_residuals"} <= names
    assert RECORDS <= set(graspqp.__all__)  # a record renamed away is not silently a new exclusion


@pytest.mark.parametrize("name,function,count", ENTRY_POINTS, ids=[name for name, _, _ in ENTRY_POINTS])
def test_hostile_values_raise_the_packages_own_error(name: str, function, count: int) -> None:
    for label, value in HOSTILE.items():
        if (name, label) in ACCEPTED:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            warnings.simplefilter("ignore", DeprecationWarning)  # the deprecated names say so, then fail as below
            with pytest.raises(GraspQPError) as caught:
                function(*[value] * count)
        assert str(caught.value), (name, label)  # a message that says what is wrong
