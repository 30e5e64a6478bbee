"""Every installed LP backend on the force-closure LP: known margins, the same verdicts, regressions.

Tests marked with a backend name are generated once per installed LP backend
(``closure_backends()``).
"""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.closure import build_closure_lp, force_closure_from_wrench, force_closure_from_wrenches, primitive_wrench_matrix_batch
from graspqp.solvers import closure_backends

from ..closure.grasps import CROSS_POLYTOPE, random_sphere_grasps

BACKENDS = closure_backends()


@pytest.mark.parametrize("backend", BACKENDS)
def test_cross_polytope_margin_is_one_twelfth(backend):
    result = force_closure_from_wrench(CROSS_POLYTOPE, backend=backend, fallback=False)
    assert result.is_force_closure and result.status == "force_closure"
    assert result.solver == backend
    assert result.rank == 6
    assert result.margin == pytest.approx(1 / 12, abs=1e-8)
    assert result.residuals.passed()


def _backend_test_set():
    """Grasps of 2 (soft) and 3, 4 (hard) contacts, half of them force closure, none marginal."""
    sets = []
    for contacts, contact, seed in ((2, "soft", 1), (3, "hard", 2), (4, "hard", 3)):
        points, normals = random_sphere_grasps(60, contacts, 0.4, seed)
        w = primitive_wrench_matrix_batch(points, normals, mu=0.5, contact=contact)
        reference = force_closure_from_wrenches(w, backend="scipy", fallback=False)
        keep = np.abs(reference.margin) > 1e-4
        closure, other = np.nonzero(keep & reference.is_force_closure)[0], np.nonzero(keep & ~reference.is_force_closure)[0]
        chosen = np.concatenate([closure[:6], other[:6]])
        sets.append((w[chosen], reference.is_force_closure[chosen], reference.margin[chosen]))
    return sets


BACKEND_SET = _backend_test_set()


def test_backend_test_set_has_both_verdicts():
    for _, verdicts, _ in BACKEND_SET:
        assert verdicts.any() and not verdicts.all()


@pytest.mark.parametrize("backend", BACKENDS)
def test_every_backend_gives_the_same_verdict_and_margin(backend):
    for w, verdicts, margins in BACKEND_SET:
        result = force_closure_from_wrenches(w, backend=backend, fallback=False)
        assert set(result.solver) == {backend}
        np.testing.assert_array_equal(result.is_force_closure, verdicts)
        np.testing.assert_allclose(result.margin, margins, atol=1e-6)
        assert np.nanmax(result.residuals) <= 1e-7


def test_highspy_backend_still_solves_after_another_highs_instance_ran() -> None:
    """Regression: HiGHS keeps one thread pool per process; an instance that asked for a
    different thread count than a pool already started returned "Not Set" from every run."""
    pytest.importorskip("highspy")
    qpsolvers = pytest.importorskip("qpsolvers")
    if "highs" not in qpsolvers.available_solvers:
        pytest.skip("qpsolvers has no highs backend here")
    from scipy import sparse

    from graspqp.solvers.lp.highspy import HighspyLPBackend

    qpsolvers.solve_qp(sparse.csc_matrix(np.eye(3)), np.ones(3), sparse.csc_matrix(np.ones((1, 3))), np.ones(1),
                       solver="highs")
    fresh = HighspyLPBackend()  # a new instance after HiGHS has run
    wrench = np.hstack([np.eye(6), -np.eye(6)])
    answer = fresh.solve(build_closure_lp(wrench))
    assert answer.optimal, answer.status
    assert np.isclose(answer.x[-1], 1 / 12, atol=1e-9)  # t* of W = [I, -I]
