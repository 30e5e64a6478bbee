"""Property-based fuzzing of the public library API: every bad argument is an
InvalidInputError (or the package's own error) naming it, no numpy warning escapes, and
values inside the documented valid ranges (README "Valid ranges") give finite, correct
results."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import graspqp as gq
from graspqp._validate import LENGTH_MAX, LENGTH_MIN, MAX_CONTACTS, MAX_EDGES, MU_MAX
from graspqp.errors import InvalidInputError, MeshError
from graspqp.refinement.loop import MAX_STEPS, LoopSettings

FUZZ = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

ANTIPODAL = np.array([[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]])
ENCLOSING = np.array([[1.0, 0.0, 0.0], [-0.5, 0.8, 0.0], [-0.5, -0.8, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
ENCLOSING = ENCLOSING / np.linalg.norm(ENCLOSING, axis=1, keepdims=True) * 0.05


@pytest.fixture(autouse=True)
def _warnings_are_errors():
    """Any numpy (or other) warning reaching the caller fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


def _refused(call, argument: str) -> InvalidInputError:
    with pytest.raises(InvalidInputError) as caught:
        call()
    assert caught.value.argument == argument, (caught.value.argument, str(caught.value))
    assert "\n" not in str(caught.value)
    return caught.value


# Values that are not a number in range, whatever the numeric argument.
NOT_A_NUMBER = st.one_of(
    st.just(math.nan), st.just(math.inf), st.just(-math.inf), st.just(None), st.just("abc"),
    st.just([8]), st.just(1 + 2j), st.just(True), st.floats(min_value=1e305, max_value=1e308),
    st.floats(max_value=-1e-3, min_value=-1e308),
)

CLOSURE_FUNCTIONS = [gq.force_closure, gq.ferrari_canny, gq.primitive_wrench_matrix]


@pytest.mark.parametrize("function", CLOSURE_FUNCTIONS)
@pytest.mark.parametrize("field", ["mu", "edges", "torsion"])
@FUZZ
@given(value=NOT_A_NUMBER)
def test_closure_settings_refuse_bad_numbers(function, field, value):
    if field == "torsion" and value is None:
        return  # None is torsion's default (0.1 μ L)
    _refused(lambda: function(ENCLOSING, ENCLOSING, **{field: value}), field)


@pytest.mark.parametrize("value", [math.nan, math.inf, "abc", None, [8], 2, MAX_EDGES + 1, 1_000_000, 8.5])
def test_edges_refused_outside_three_to_max(value):
    _refused(lambda: gq.ClosureSettings(edges=value), "edges")


@pytest.mark.parametrize("value", [math.nan, math.inf, "x", None, 1j])
def test_phase_refused_unless_finite_real(value):
    _refused(lambda: gq.ClosureSettings(phase=value), "phase")


BAD_ARRAYS = st.one_of(
    st.just(ENCLOSING.astype(complex) + 1j),
    st.just(ENCLOSING.astype(str)),
    st.just(np.array([object()] * 15, dtype=object).reshape(5, 3)),
    st.just(None),
    st.just("abc"),
    st.just(ENCLOSING[:, :2]),
    st.just(ENCLOSING[:1]),
    st.just(np.where(np.eye(5, 3, dtype=bool), np.nan, ENCLOSING)),
    st.just(ENCLOSING * 1e6),
)


@pytest.mark.parametrize("function", CLOSURE_FUNCTIONS)
@FUZZ
@given(bad=BAD_ARRAYS, which=st.sampled_from(["points", "normals"]))
def test_closure_arrays_refused(function, bad, which):
    if which == "normals" and isinstance(bad, np.ndarray) and bad.dtype.kind == "f" and np.isfinite(bad).all():
        return  # a large but finite normal is merely normalised
    arrays = {"points": ENCLOSING, "normals": ENCLOSING, which: bad}
    with pytest.raises(InvalidInputError) as caught:
        function(arrays["points"], arrays["normals"])
    # a shape mismatch is reported against normals (checked against points), the rest by name
    assert caught.value.argument in (which, "normals"), str(caught.value)


@pytest.mark.parametrize("argument,value", [
    ("center", [1e6] * 3), ("center", [1 + 1j] * 3), ("center", "abc"),
    ("characteristic_length", 1e308), ("characteristic_length", 1e-9), ("characteristic_length", "abc"),
    ("characteristic_length", math.nan), ("tangent1", ENCLOSING.astype(complex) + 1j),
])
def test_closure_keywords_refused(argument, value):
    _refused(lambda: gq.force_closure(ENCLOSING, ENCLOSING, **{argument: value}), argument)


def test_too_many_contacts_refused_before_any_work():
    many = np.random.default_rng(0).normal(size=(1000, 3))
    error = _refused(lambda: gq.force_closure(many, many), "points")
    assert str(MAX_CONTACTS) in str(error)
    _refused(lambda: gq.ferrari_canny(many, many), "points")


def test_complex_wrench_refused():
    wrench = np.hstack([np.eye(6), -np.eye(6)]).astype(complex)
    _refused(lambda: gq.force_closure_from_wrench(wrench), "wrench")
    _refused(lambda: gq.ferrari_canny_from_wrench(wrench * 1j), "wrench")


@FUZZ
@given(mu=st.floats(min_value=0.2, max_value=MU_MAX))
def test_antipodal_soft_contacts_stay_force_closure_up_to_mu_max(mu):
    result = gq.force_closure(ANTIPODAL, ANTIPODAL, mu=mu)
    assert result.is_force_closure and np.isfinite(result.margin)


@FUZZ
@given(
    scale=st.floats(min_value=1e-4, max_value=1e4),
    phase=st.floats(min_value=-1e308, max_value=1e308),
    mu=st.floats(min_value=0.3, max_value=MU_MAX),
)
def test_scaled_enclosing_grasp_keeps_its_verdict(scale, phase, mu):
    points = ENCLOSING * scale  # 5e-6 .. 5e2 m: inside the documented lengths
    verdict = gq.force_closure(points, points, mu=mu, phase=phase, contact="hard")
    assert verdict.is_force_closure and np.isfinite(verdict.margin)
    quality = gq.ferrari_canny(points, points, mu=mu, phase=phase, contact="hard")
    assert np.isfinite(quality.epsilon) and quality.epsilon > 0


@pytest.mark.parametrize("keyword", [{"mu": MU_MAX}, {"torsion": LENGTH_MAX}, {"center": [LENGTH_MAX] * 3},
                                     {"characteristic_length": LENGTH_MAX}, {"characteristic_length": LENGTH_MIN}])
def test_range_edges_give_finite_results(keyword):
    result = gq.force_closure(ENCLOSING, ENCLOSING, **keyword)
    assert np.isfinite(result.margin)


@pytest.mark.parametrize("keyword,argument", [({"mu": 1e308}, "mu"), ({"torsion": 1e308}, "torsion"),
                                              ({"mu": 1e21}, "mu")])
def test_huge_friction_is_refused_not_a_linalg_error(keyword, argument):
    _refused(lambda: gq.force_closure(ENCLOSING, ENCLOSING, **keyword), argument)


SHAPES = [
    ("radius", lambda v: gq.Sphere(v)),
    ("semi_axes", lambda v: gq.Ellipsoid((v, 0.05, 0.05))),
    ("extents", lambda v: gq.Box((v, 0.05, 0.05), 0.01)),
    ("height", lambda v: gq.Cylinder(0.05, v, 0.01)),
    ("fingertip_radius", lambda v: gq.Sphere(0.05, fingertip_radius=v)),
    ("center", lambda v: gq.Sphere(0.05, center=(v, 0.0, 0.0))),
]


@pytest.mark.parametrize("argument,make", SHAPES)
@FUZZ
@given(value=NOT_A_NUMBER)
def test_shapes_refuse_bad_dimensions(argument, make, value):
    if argument == "center" and isinstance(value, float) and -LENGTH_MAX <= value <= LENGTH_MAX:
        return  # a negative centre coordinate is fine
    if argument in ("semi_axes", "extents", "center") and value is True:
        return  # inside a tuple, True is the number 1.0
    with pytest.raises(InvalidInputError) as caught:
        make(value)
    assert caught.value.argument in (argument, "spec")


@pytest.mark.parametrize("count,argument", [(-1, "count"), (1.5, "count"), ("3", "count"), (None, "count"),
                                            (10**12, "count")])
def test_sample_count_checked(count, argument):
    _refused(lambda: gq.Sphere(0.05).sample(count), argument)


@pytest.mark.parametrize("rng", ["x", -1, 1.5, [1]])
def test_sample_rng_checked(rng):
    _refused(lambda: gq.Sphere(0.05).sample(3, rng=rng), "rng")


def test_sample_zero_and_extreme_shapes_are_finite():
    assert gq.Sphere(0.05).sample(0).shape == (0, 3)
    for surface in (gq.Ellipsoid((LENGTH_MAX, LENGTH_MIN, LENGTH_MIN)), gq.Sphere(LENGTH_MAX), gq.Sphere(LENGTH_MIN)):
        points = surface.sample(50, rng=0)
        assert np.isfinite(points).all()
        assert np.isfinite(surface.query(points * 3).curvature).all()


@pytest.mark.parametrize("spec", ["spherE :0.05", "sphere:", "sphere:1,2", "sphere:abc", "sphere:nan",
                                  "sphere:1e308", "ellipsoid:1e300,1,1", "cube:1", ":1", "sph ere:1",
                                  "box:1,1", "cylinder:0.05,-1"])
def test_bad_specs_refused(spec):
    with pytest.raises(InvalidInputError):
        gq.parse_spec(spec, 0.01)


@pytest.mark.parametrize("spec", ["SPHERE:0.05", " Sphere: 0.05 ", "ellipsoid: 0.03 ,0.06, 0.09"])
def test_specs_are_case_insensitive(spec):
    assert isinstance(gq.parse_spec(spec), gq.Surface)


@pytest.mark.parametrize("value", [None, "10", -1, 1.5, math.nan, MAX_STEPS + 1, 10**85])
def test_max_steps_checked(value):
    _refused(lambda: LoopSettings(max_steps=value), "max_steps")


def test_refine_checks_its_arguments():
    sphere = gq.Sphere(0.05)
    _refused(lambda: gq.refine("sphere", ANTIPODAL), "surface")
    _refused(lambda: gq.refine(sphere, ANTIPODAL, max_steps=None), "max_steps")
    _refused(lambda: gq.refine(sphere, ANTIPODAL, length_scale=1e308), "length_scale")
    _refused(lambda: gq.refine(sphere, ANTIPODAL.astype(complex)), "initial")


def test_large_step_budget_allocates_only_what_is_used():
    result = gq.refine(gq.Sphere(0.05), ANTIPODAL * 1.01, max_steps=MAX_STEPS)
    assert result.converged and result.history.shape[0] == result.steps + 1


def test_mesh_with_nan_vertex_refused(tmp_path):
    path = tmp_path / "nan.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 nan\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    with pytest.raises(MeshError, match="NaN or infinite"):
        gq.load_mesh(path)
