"""Shared grasps of the closure tests: contacts on the unit equator, random sphere grasps, tilted pairs."""

from __future__ import annotations

import numpy as np

CROSS_POLYTOPE = np.hstack([np.eye(6), -np.eye(6)])
"""W = [I₆, −I₆]: t* = 1/12 and ε = 1/√6."""


def equator(count: int = 3, radius: float = 1.0) -> np.ndarray:
    angles = 2 * np.pi * np.arange(count) / count
    return radius * np.stack([np.cos(angles), np.sin(angles), np.zeros(count)], axis=1)


def unit(vectors: np.ndarray) -> np.ndarray:
    return vectors / np.linalg.norm(vectors, axis=-1, keepdims=True)


def tilted_pair(alpha: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Contacts at ±z whose outward normals lean by alpha towards +x, mirror-symmetric.

    The line between the contacts is at angle alpha from each −n̂, in the direction of
    t₁ = e (returned), so it lies inside the linearised cone iff tan(alpha) is below the
    cone's reach along t₁: μ with an edge on t₁ (phase 0), μ cos(π/m) with a face middle
    there (phase π/m). Torsion cannot help: torsional moments lie in the xz plane, the
    moment of a couple off the line is along y.
    """
    s, c = np.sin(alpha), np.cos(alpha)
    points = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    normals = np.array([[s, 0.0, c], [s, 0.0, -c]])
    tangents = np.array([[c, 0.0, -s], [c, 0.0, s]])
    return points, normals, tangents


def random_sphere_grasps(count, contacts, noise, seed):
    rng = np.random.default_rng(seed)
    points = unit(rng.normal(size=(count, contacts, 3)))
    normals = points + noise * rng.normal(size=(count, contacts, 3))
    return points, normals
