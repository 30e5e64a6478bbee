"""Synthetic problems: random grasps and drifting trajectories of QPs (random QPs: tests/solvers/)."""

from __future__ import annotations

import numpy as np

from graspqp.bench import drifting_problems, random_grasp_arrays, random_grasps
from graspqp.solvers import make_solver


def test_random_grasps_are_on_the_unit_sphere_with_outward_normals():
    grasps = random_grasps(50, 2, seed=3)
    assert grasps.contact == "soft" and len(grasps) == 50
    assert np.allclose(np.linalg.norm(grasps.points, axis=-1), 1.0)
    assert np.allclose(np.linalg.norm(grasps.normals, axis=-1), 1.0)
    assert np.mean(np.sum(grasps.points * grasps.normals, axis=-1)) > 0.8
    assert np.mean(np.sum(grasps.points[:, 0] * grasps.points[:, 1], axis=-1)) < -0.8  # near-antipodal
    points, normals = random_grasp_arrays(50, 2, seed=3, unit_normals=False)
    assert np.array_equal(points, grasps.points)
    assert np.allclose(normals / np.linalg.norm(normals, axis=-1, keepdims=True), grasps.normals)
    assert random_grasps(5, 3, seed=0).contact == "hard"


def test_drifting_problems_keep_their_shape_and_move_a_little():
    problems = drifting_problems(np.random.default_rng(2), 7, 10, 8)
    assert len(problems) == 8
    assert {(p.n, p.n_ineq, p.stacked.n_box) for p in problems} == {(7, 10, 7)}
    steps = [np.max(np.abs(b.G - a.G)) for a, b in zip(problems, problems[1:])]
    assert 0 < max(steps) < 0.2
    solver = make_solver("daqp", fallback=False)
    assert all(solver.solve(p).backend == "daqp" for p in problems)
