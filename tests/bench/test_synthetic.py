"""Synthetic problems: random grasps (random QPs and drifting trajectories: tests/test_solvers.py)."""

from __future__ import annotations

import numpy as np

from graspqp.bench import random_grasp_arrays, random_grasps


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
