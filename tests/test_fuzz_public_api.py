"""Every public callable of ``graspqp.__all__`` and of each public subpackage's and module's ``__all__`` x hostile argument values.

Read from the ``__all__`` lists themselves (subpackages and modules found with pkgutil), so a new public function is fuzzed without a change here:
each required positional argument gets the same hostile value (None, a string, NaN, a
complex array, a negative or an 85-digit number, a ragged list, an arbitrary object), and
the call must raise the package's own error (a GraspQPError) — never a bare numpy/Python
exception and never a warning. Result records (the package builds them; plain containers,
not validated) are left out by name, and so is what a hostile value may legitimately be.
"""

from __future__ import annotations

import importlib
import inspect
import math
import pkgutil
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
#: Records of the subpackages (same reason), named by their dotted path.
SUBPACKAGE_RECORDS = {
    "graspqp.bench.BackendRow", "graspqp.bench.BenchReport", "graspqp.bench.ClosureLPs", "graspqp.bench.Failure",
    "graspqp.bench.GraspSet", "graspqp.bench.LPAnswers", "graspqp.bench.Outcome", "graspqp.bench.ProblemSet",
    "graspqp.closure.ClosureLP", "graspqp.closure.LPProblem", "graspqp.closure.LPResiduals",
    "graspqp.dataset.ObjectSpec", "graspqp.dataset.RunReport", "graspqp.limits.Box", "graspqp.limits.Proximity",
    "graspqp.optim.Attempt", "graspqp.optim.LPCheck", "graspqp.optim.LPProblem", "graspqp.optim.LPResiduals",
    "graspqp.optim.LPSolution", "graspqp.optim.SoftRowViolation", "graspqp.optim.Solution", "graspqp.optim.StackedRows",
    "graspqp.physics.ConvexParts", "graspqp.physics.Timings", "graspqp.solvers.BackendAnswer", "graspqp.solvers.BatchResult",
    "graspqp.step.StepMetadata", "graspqp.step.StepOutcome",
}
#: Fast paths documented to take arrays their caller has validated (the checked entry point named beside each).
UNCHECKED_BY_DESIGN = {
    "graspqp.step.build_step_unchecked",  # graspqp.build_step checks, then calls it
    "graspqp.residuals.residuals_from_surface",  # the loop's per-step call on its own query; compute_residuals checks
}
#: Not part of this fuzz: the command-line layer (fuzzed through its own CLI tests) and deprecated shims.
SKIPPED_SUBPACKAGES = {"graspqp.app", "graspqp.cli", "graspqp.report", "graspqp.plots", "graspqp.objects", "graspqp.qp"}
#: Accepted on purpose: a (1, 2) list is a valid one-row wrench matrix (its LP, its rank 1),
#: unregistering a name that is not registered is documented as doing nothing, a preset of
#: None is the default preset, a table cell shows NaN (nothing measured) as "-", and a
#: residual may be any finite size (a diverged solver's is huge); "abc" is a valid file name
#: (the atomic writer writes text "abc" to it, which the fuzz does not run); 10^85 is positive
#: (as_positive's bound is its ``high``, which the fuzz leaves at infinity).
ACCEPTED = {("graspqp.closure.build_closure_lp", "ragged"), ("graspqp.closure.wrench_rank", "ragged"),
            ("graspqp.solvers.unregister_backend", "str"), ("graspqp.physics.get_preset", "None"),
            ("graspqp.bench.format_us", "nan"), ("graspqp.bench.format_sci", "nan"), ("graspqp.bench.format_sci", "huge"),
            ("graspqp.atomic.atomic_write", "str"), ("graspqp.atomic.resolved_destination", "str"),
            ("graspqp.atomic.is_special_file", "str"), ("graspqp.ranges.as_positive", "huge")}


def _subpackages() -> list[str]:
    """The public subpackages and top-level modules (graspqp.atomic, graspqp.residuals...), skipped ones left out."""
    return sorted(info.name for info in pkgutil.iter_modules(graspqp.__path__, "graspqp.")
                  if not info.name.rpartition(".")[2].startswith("_") and info.name not in SKIPPED_SUBPACKAGES)


def _required_count(value: object) -> int:
    try:
        signature = inspect.signature(value)
    except (TypeError, ValueError):
        return 0
    return len([p for p in signature.parameters.values()
                if p.default is p.empty and p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)])


def _is_entry_point(value: object) -> bool:
    """Callable, and neither an exception type nor an abstract base class (which no one can instantiate)."""
    return callable(value) and not (inspect.isclass(value) and (issubclass(value, BaseException) or inspect.isabstract(value)))


def _entry_points() -> list[tuple[str, object, int]]:
    """(name, callable, required positional count): the top level by bare name, then each
    subpackage's names by dotted path, skipping a callable already reached at the top level."""
    found, seen = [], set()
    for name in graspqp.__all__:
        value = getattr(graspqp, name)
        seen.add(id(value))
        count = _required_count(value) if name not in RECORDS and _is_entry_point(value) else 0
        if count:
            found.append((name, value, count))
    for package_name in _subpackages():
        package = importlib.import_module(package_name)
        for name in getattr(package, "__all__", ()):
            value, dotted = getattr(package, name), f"{package_name}.{name}"
            if id(value) in seen or dotted in SUBPACKAGE_RECORDS | UNCHECKED_BY_DESIGN or not _is_entry_point(value):
                continue
            seen.add(id(value))
            count = _required_count(value)
            if count:
                found.append((dotted, value, count))
    return found


ENTRY_POINTS = _entry_points()


def test_the_public_face_is_covered() -> None:
    names = {name for name, _, _ in ENTRY_POINTS}
    assert {"refine", "refine_batch", "force_closure_from_wrench", "ferrari_canny_from_wrench", "load_mesh", "parse_spec", "Sphere",
            "default_limits", "build_step", "solve_step", "compute_residuals"} <= names
    assert RECORDS <= set(graspqp.__all__)  # a record renamed away is not silently a new exclusion
    for dotted in SUBPACKAGE_RECORDS | UNCHECKED_BY_DESIGN:
        package_name, _, name = dotted.rpartition(".")
        assert name in importlib.import_module(package_name).__all__, dotted
    assert {"graspqp.optim.check_qp", "graspqp.dataset.run_dataset", "graspqp.bench.run_scans",
            "graspqp.bench.law_evaluation", "graspqp.bench.record_bottles", "graspqp.bench.speed_problem_sets",
            "graspqp.bench.format_us", "graspqp.atomic.atomic_write", "graspqp.residuals.exact_moment_jacobian"} <= names
    assert {name for name, _ in ACCEPTED} <= names  # an exception for a name no longer fuzzed is removed


def _raises_the_packages_own_error(name: str, function, count: int) -> None:
    for label, value in HOSTILE.items():
        if (name, label) in ACCEPTED:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            warnings.simplefilter("ignore", DeprecationWarning)  # the deprecated names say so, then fail as below
            with pytest.raises(GraspQPError) as caught:
                function(*[value] * count)
        assert str(caught.value), (name, label)  # a message that says what is wrong


@pytest.mark.parametrize("name,function,count", ENTRY_POINTS, ids=[name for name, _, _ in ENTRY_POINTS])
def test_hostile_values_raise_the_packages_own_error(name: str, function, count: int, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # whatever a bad call might write lands here, and must not
    _raises_the_packages_own_error(name, function, count)
    assert not any(tmp_path.iterdir()), f"{name} wrote {sorted(p.name for p in tmp_path.iterdir())} for bad input"


def test_an_unknown_backend_fails_when_the_chain_is_made() -> None:
    from graspqp.errors import UnknownNameError

    with pytest.raises(UnknownNameError):
        graspqp.QPSolver("unknown")


def test_a_dataset_run_with_bad_inputs_creates_nothing(tmp_path, monkeypatch) -> None:
    from graspqp.dataset import run_dataset
    from graspqp.errors import InvalidInputError

    monkeypatch.chdir(tmp_path)
    with pytest.raises(InvalidInputError) as caught:
        run_dataset("abc", "abc")  # one string: it would be read as the inputs "a", "b", "c"
    assert caught.value.argument == "inputs"
    assert not any(tmp_path.iterdir())
