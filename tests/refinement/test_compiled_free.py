"""The compiled free-contact loop against its numpy twin, on recorded (seeded) inputs, and its fallbacks."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from graspqp.laws import ApproximateNullSpace, ExactNullSpace, ForceResidual, MomentResidual, Switching
from graspqp.refinement import compiled_free, free_contact_starts, refine, refine_batch
from graspqp.residuals import residuals_from_surface
from graspqp.surfaces import Box, Ellipsoid, Sphere

kernels = pytest.importorskip("graspqp.refinement.free_kernels", reason="numba is not installed")

ELLIPSOID = Ellipsoid([1.0, 2.0, 3.0])
LAWS = {"force": ForceResidual(), "moment": MomentResidual(), "exact": ExactNullSpace(),
        "approximate": ApproximateNullSpace(0.01), "switching": Switching(0.1)}


def _numpy(monkeypatch, *args, **kwargs):
    """refine_batch through the numpy loop (the JIT disabled by its environment variable)."""
    with monkeypatch.context() as patch:
        patch.setenv(compiled_free.DISABLE_VARIABLE, "1")
        assert not compiled_free.jit_available()
        return refine_batch(*args, **kwargs)


def _query_kernel(kind, params, point):
    out = [np.empty(3), np.empty(3), np.empty(3), np.empty((2, 3)), np.empty((2, 2)), np.empty((3, 3))]
    kernels.query_point(kind, params, np.array(point, dtype=np.float64), *out)
    return out[:5]


@pytest.mark.parametrize("surface", [Ellipsoid([1.0, 2.0, 3.0], center=[0.1, -0.2, 0.3]),
                                     Sphere(0.5, center=[0.2, 0.0, -0.1], fingertip_radius=0.02)])
def test_query_kernel_matches_the_surface_query(surface):
    rng = np.random.default_rng(3)
    points = surface.sample(200, rng=4) + rng.normal(scale=0.2, size=(200, 3))  # inside and outside
    if isinstance(surface, Ellipsoid):
        kind, params = kernels.SURFACE_ELLIPSOID, np.concatenate([surface.center, surface.semi_axes])
    else:
        kind, params = kernels.SURFACE_SPHERE, np.array([*surface.center, surface.radius, surface.fingertip_radius])
    for x in points:
        query = surface.query(x[None])
        expected = [query.point[0], query.contact[0], query.normal[0],
                    np.stack([query.tangent1[0], query.tangent2[0]]), query.curvature[0]]
        for got, want in zip(_query_kernel(kind, params, x), expected):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


@pytest.mark.parametrize("count", [2, 3])
@pytest.mark.parametrize("name", list(LAWS))
def test_velocity_kernel_matches_the_laws(name, count):
    law = LAWS[name]
    parameter = {"exact": 1e-12, "approximate": 0.01, "switching": 0.1}.get(name, 0.0)  # as LAWS holds them
    for seed in range(40):
        query = ELLIPSOID.query(ELLIPSOID.sample(count, rng=100 + seed))
        residuals = residuals_from_surface(query, 1, 3.0)
        residual, velocity = np.empty(8), np.empty(2 * count)
        kernels.grasp_velocity(query.point.copy(), query.normal.copy(),
                               np.stack([query.tangent1, query.tangent2], axis=1).copy(), query.curvature.copy(),
                               3.0, kernels.LAW_CODES[name], parameter, residual, velocity, np.empty((3, 3 * count + 6)))
        np.testing.assert_allclose(velocity, law.velocity(residuals)[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(residual[:3], residuals.force[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(residual[3:6], residuals.moment[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(residual[6:], [residuals.force_error[0], residuals.moment_error[0]], atol=1e-12)


def _assert_same_runs(fast, slow, atol=1e-12):
    for a, b in zip(fast, slow):
        assert (a.steps, a.status, a.converged) == (b.steps, b.status, b.converged)
        assert a.outcome == b.outcome and a.law == b.law and a.length_scale == b.length_scale
        for field in ("history", "trajectory", "configuration", "points", "contacts", "normals", "force", "moment"):
            np.testing.assert_allclose(getattr(a, field), getattr(b, field), rtol=0, atol=atol, err_msg=field)
        for grasp_a, grasp_b in ((a.final, b.final), (a.best, b.best)):
            assert grasp_a.step == grasp_b.step and grasp_a.in_contact == grasp_b.in_contact
            for field in ("points", "contacts", "normals", "fingertip_distance", "configuration"):
                np.testing.assert_allclose(getattr(grasp_a, field), getattr(grasp_b, field), rtol=0, atol=atol)
        assert a.closure.is_force_closure == b.closure.is_force_closure


@pytest.mark.parametrize("name", ["exact", "approximate", "switching"])
def test_compiled_loop_matches_the_numpy_loop_on_experiment1_starts(monkeypatch, name):
    starts = free_contact_starts(ELLIPSOID, 100, 2, 0)[:25]
    _assert_same_runs(refine_batch(ELLIPSOID, starts, LAWS[name]), _numpy(monkeypatch, ELLIPSOID, starts, LAWS[name]))


def test_compiled_loop_grows_its_rows_and_stops_at_the_budget(monkeypatch):
    # The force law never reaches moment equilibrium: 600 steps, past the first 256 rows.
    starts = free_contact_starts(ELLIPSOID, 4, 3, 5)
    fast = refine_batch(ELLIPSOID, starts, "force", max_steps=600, closure=None)
    assert {result.status for result in fast} == {"max_steps"} and fast[0].history.shape == (601, 2)
    slow = _numpy(monkeypatch, ELLIPSOID, starts, "force", max_steps=600, closure=None)
    for a, b in zip(fast, slow):
        assert a.steps == b.steps and a.status == b.status
        np.testing.assert_allclose(a.history, b.history, rtol=0, atol=1e-12)


def test_compiled_loop_on_a_sphere_with_a_fingertip(monkeypatch):
    sphere = Sphere(0.05, fingertip_radius=0.01)
    starts = free_contact_starts(sphere, 6, 2, 1)
    _assert_same_runs(refine_batch(sphere, starts, "exact"), _numpy(monkeypatch, sphere, starts, "exact"))


def test_one_grasp_is_its_row_of_the_batch():
    starts = free_contact_starts(ELLIPSOID, 5, 2, 0)
    batch = refine_batch(ELLIPSOID, starts, "exact", closure=None)
    for start, row in zip(starts, batch):
        one = refine(ELLIPSOID, start, "exact", closure=None)
        assert one.steps == row.steps and np.array_equal(one.history, row.history)


class _MyLaw(ExactNullSpace):
    pass


@pytest.mark.parametrize("surface, law, rule", [
    (ELLIPSOID, _MyLaw(), "fixed"),  # a law subclass may compute anything
    (ELLIPSOID, ExactNullSpace(), "trust"),  # only the fixed step rule is compiled
    (Box([0.1, 0.1, 0.1], fingertip_radius=0.01), ExactNullSpace(), "fixed"),  # no box kernel
])
def test_runs_the_kernels_do_not_compute_take_the_numpy_loop(surface, law, rule):
    from graspqp.refinement import FreeContactStepper, LoopSettings

    state = free_contact_starts(surface, 2, 2, 0).reshape(2, -1)
    assert compiled_free.compiled_free_refinement(surface, FreeContactStepper(2), state, law,
                                                  LoopSettings(step_rule=rule), 1.0) is None


def test_without_numba_the_numpy_loop_answers_the_same(monkeypatch):
    starts = free_contact_starts(ELLIPSOID, 100, 2, 0)[:3]
    compiled = refine_batch(ELLIPSOID, starts, "switching")
    monkeypatch.setattr(compiled_free, "_kernels", None)
    monkeypatch.setattr(compiled_free, "_missing", False)
    monkeypatch.delitem(sys.modules, "graspqp.refinement.free_kernels")
    monkeypatch.delattr(sys.modules["graspqp.refinement"], "free_kernels")
    monkeypatch.setitem(sys.modules, "numba", None)  # "import numba" now raises ImportError
    assert not compiled_free.jit_available()
    _assert_same_runs(compiled, refine_batch(ELLIPSOID, starts, "switching"))


def test_numba_is_imported_only_for_a_run_the_kernels_compute():
    import subprocess

    code = ("import sys, graspqp as gq\n"
            "mesh = gq.OffsetSurface(__import__('trimesh').creation.icosphere(2, 0.05), 0.01)\n"
            "gq.refine(mesh, mesh.sample(2, rng=0), max_steps=3, closure=None)\n"
            "gq.refine(gq.Box([0.1, 0.1, 0.1], fingertip_radius=0.01), [[0.06, 0, 0], [-0.06, 0, 0]], max_steps=3,"
            " closure=None)\n"
            "assert 'numba' not in sys.modules, 'numba imported'\n"
            "gq.refine(gq.Ellipsoid([1, 2, 3]), [[1, 0, 0], [-1, 0, 0]], max_steps=3, closure=None)\n"
            "assert 'numba' in sys.modules\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_a_numba_that_cannot_compile_gives_the_numpy_loop_with_one_warning(monkeypatch):
    from numba.core.errors import TypingError

    import graspqp as gq

    def fail(*args, **kwargs):
        raise TypingError("no compiler here")

    starts = free_contact_starts(ELLIPSOID, 100, 2, 0)[:2]
    expected = refine_batch(ELLIPSOID, starts, "exact", closure=None)
    monkeypatch.setattr(kernels, "run_grasps", fail)
    monkeypatch.setattr(compiled_free, "_missing", False)
    with pytest.warns(gq.GraspQPWarning, match="numpy loop"):
        got = refine_batch(ELLIPSOID, starts, "exact", closure=None)
    assert not compiled_free.jit_available()
    for a, b in zip(expected, got):
        assert a.steps == b.steps
        np.testing.assert_allclose(a.history, b.history, rtol=0, atol=1e-12)
