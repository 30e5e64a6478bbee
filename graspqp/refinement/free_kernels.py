"""numba kernels of the free-contact loop on a sphere or an ellipsoid (the compiled twin of the numpy loop).

Imported only by :mod:`graspqp.refinement.compiled_free`, and only when numba is installed:
importing this module imports numba (about 0.3 s) and compiles nothing; each kernel compiles
on its first call and is cached on disk (``cache=True``), so a process pays the compile time
(a few seconds) once per install, and later processes only load the cached machine code.

Each kernel is the numpy code path's arithmetic written per point, in the same order of
operations, so the two agree to rounding (tested to 1e-12 in
``tests/refinement/test_compiled_free.py``):

* :func:`query_point` — :meth:`graspqp.surfaces.AnalyticSurface._query` for one point:
  the solid's nearest point (sphere: d = ‖x − c‖ − R; ellipsoid: Newton on
  Σ (aᵢ yᵢ / (aᵢ² + t))² = 1), the tangents of :func:`~graspqp.surfaces.base.tangent_frame`,
  and K = Tᵀ H T;
* :func:`grasp_velocity` — residuals (2, 3) and the laws (5), (7), (8), (21), (22) of
  :mod:`graspqp.laws`;
* :func:`run_grasps` — the fixed-step loop of :func:`~graspqp.refinement.run_refinement` for
  free contacts (record, converged?, Δx* = h·L·u̇ capped at max_move·L, x ← p + Δx*).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry.solids import ellipsoid_newton_step

__all__ = ["LAW_CODES", "SURFACE_ELLIPSOID", "SURFACE_SPHERE", "grasp_velocity", "query_point", "run_grasps"]

SURFACE_SPHERE = 0  # params: cx, cy, cz, R, rho
SURFACE_ELLIPSOID = 1  # params: cx, cy, cz, a1, a2, a3
#: Law codes (the kernels' switch), by law name.
LAW_CODES = {"force": 0, "moment": 1, "exact": 2, "approximate": 3, "switching": 4}

_NEWTON_ITERATIONS = 60  # as EllipsoidSolid._NEWTON_ITERATIONS
#: The numpy path's Newton step, compiled (one definition for both).
_newton_step = njit(cache=True)(ellipsoid_newton_step)
_ON_SURFACE = 1e-12
_STATUS_RUNNING, _STATUS_CONVERGED, _STATUS_BUDGET = 0, 1, 2


@njit(cache=True)
def _ellipsoid_nearest(params, x, contact, normal):  # pragma: no cover - compiled
    """EllipsoidSolid.nearest_points for one point: ``contact`` = c + p, ``normal`` = ∇/‖∇‖ (scalars: no allocation)."""
    a0, a1, a2 = params[3], params[4], params[5]
    scale = max(a0, max(a1, a2))
    b0, b1, b2 = a0 / scale, a1 / scale, a2 / scale
    o0, o1, o2 = x[0] - params[0], x[1] - params[1], x[2] - params[2]
    y0, y1, y2 = max(abs(o0) / scale, 1e-12), max(abs(o1) / scale, 1e-12), max(abs(o2) / scale, 1e-12)
    s0, s1, s2 = b0 * b0, b1 * b1, b2 * b2
    lower = max(b0 * y0 - s0, max(b1 * y1 - s1, b2 * y2 - s2))
    t = 0.0
    for iteration in range(_NEWTON_ITERATIONS):
        step = _newton_step(t, b0, b1, b2, s0, s1, s2, y0, y1, y2)
        t = t - step
        if iteration == 0:
            t = max(t, lower)
        elif abs(step) <= 1e-14 * (1.0 + abs(t)):
            break
    p0 = (1.0 if o0 >= 0 else -1.0) * (s0 * y0 / (s0 + t)) * scale
    p1 = (1.0 if o1 >= 0 else -1.0) * (s1 * y1 / (s1 + t)) * scale
    p2 = (1.0 if o2 >= 0 else -1.0) * (s2 * y2 / (s2 + t)) * scale
    contact[0], contact[1], contact[2] = params[0] + p0, params[1] + p1, params[2] + p2
    g0, g1, g2 = p0 * (1.0 / (a0 * a0)), p1 * (1.0 / (a1 * a1)), p2 * (1.0 / (a2 * a2))
    length = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
    normal[0], normal[1], normal[2] = g0 / length, g1 / length, g2 / length


@njit(cache=True)
def _ellipsoid_hessian(params, contact, normal, hessian):  # pragma: no cover - compiled
    """EllipsoidSolid.hessian_points at distance 0: S = (D − n (Dn)ᵀ − (Dn) nᵀ + (nᵀDn) n nᵀ) / ‖g‖."""
    i0, i1, i2 = 1.0 / (params[3] * params[3]), 1.0 / (params[4] * params[4]), 1.0 / (params[5] * params[5])
    g0, g1, g2 = (contact[0] - params[0]) * i0, (contact[1] - params[1]) * i1, (contact[2] - params[2]) * i2
    gradient_norm = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
    inverse = (i0, i1, i2)
    n0, n1, n2 = normal[0], normal[1], normal[2]
    scaled = (n0 * i0, n1 * i1, n2 * i2)
    along = scaled[0] * n0 + scaled[1] * n1 + scaled[2] * n2
    for i in range(3):
        for j in range(3):
            value = along * (normal[i] * normal[j])
            value -= normal[i] * scaled[j]
            value -= normal[j] * scaled[i]
            if i == j:
                value += inverse[i]
            hessian[i, j] = value / gradient_norm


@njit(cache=True)
def _sphere_query(params, x, contact, normal, hessian):  # pragma: no cover - compiled
    """SphereSolid.nearest and hessian_at (at d = ρ): H = (I − n̂n̂ᵀ) / (ρ + R)."""
    o0, o1, o2 = x[0] - params[0], x[1] - params[1], x[2] - params[2]
    length = math.sqrt(o0 * o0 + o1 * o1 + o2 * o2)
    radius = params[3]
    if length < _ON_SURFACE * radius:
        normal[0], normal[1], normal[2] = 0.0, 0.0, 1.0
    else:
        normal[0], normal[1], normal[2] = o0 / length, o1 / length, o2 / length
    for i in range(3):
        contact[i] = params[i] + radius * normal[i]
    k = 1.0 / (params[4] + radius)
    for i in range(3):
        for j in range(3):
            hessian[i, j] = ((1.0 if i == j else 0.0) - normal[i] * normal[j]) * k


@njit(cache=True)
def query_point(kind, params, x, point, contact, normal, tangents, curvature, hessian):  # pragma: no cover
    """One point of AnalyticSurface._query: point = p + ρ n̂, contact = p, (t₁, t₂) rows of ``tangents``, K = Tᵀ H T."""
    if kind == SURFACE_SPHERE:
        _sphere_query(params, x, contact, normal, hessian)
        rho = params[4]
    else:
        _ellipsoid_nearest(params, x, contact, normal)
        _ellipsoid_hessian(params, contact, normal, hessian)
        rho = 0.0
    for i in range(3):
        point[i] = contact[i] + rho * normal[i]
    axis = 0  # the axis least aligned with n̂ (the first of equals, as np.argmin)
    if abs(normal[1]) < abs(normal[axis]):
        axis = 1
    if abs(normal[2]) < abs(normal[axis]):
        axis = 2
    along = normal[axis]
    length = math.sqrt(1.0 - along * along)
    n0, n1, n2 = normal[0], normal[1], normal[2]
    if axis == 0:  # e × n̂
        tangents[0, 0], tangents[0, 1], tangents[0, 2] = 0.0, -n2, n1
    elif axis == 1:
        tangents[0, 0], tangents[0, 1], tangents[0, 2] = n2, 0.0, -n0
    else:
        tangents[0, 0], tangents[0, 1], tangents[0, 2] = -n1, n0, 0.0
    for i in range(3):
        tangents[0, i] = tangents[0, i] / length
        tangents[1, i] = ((1.0 if i == axis else 0.0) - normal[i] * along) / length
    for a in range(2):
        for b in range(2):
            total = 0.0
            for j in range(3):
                row = tangents[a, 0] * hessian[0, j] + tangents[a, 1] * hessian[1, j] + tangents[a, 2] * hessian[2, j]
                total += row * tangents[b, j]
            curvature[a, b] = total


@njit(cache=True)
def _solve3(matrix, rhs, solution):  # pragma: no cover - compiled
    """Gaussian elimination with partial pivoting of a 3 x 3 system (the damped Gram matrix, ≥ λ² I)."""
    a, b = matrix, rhs  # eliminated in place (the caller's scratch)
    for column in range(3):
        pivot = column
        for row in range(column + 1, 3):
            if abs(a[row, column]) > abs(a[pivot, column]):
                pivot = row
        if pivot != column:
            for j in range(3):
                a[column, j], a[pivot, j] = a[pivot, j], a[column, j]
            b[column], b[pivot] = b[pivot], b[column]
        for row in range(column + 1, 3):
            factor = a[row, column] / a[column, column]
            for j in range(column, 3):
                a[row, j] -= factor * a[column, j]
            b[row] -= factor * b[column]
    for row in range(2, -1, -1):
        total = b[row]
        for j in range(row + 1, 3):
            total -= a[row, j] * solution[j]
        solution[row] = total / a[row, row]


@njit(cache=True)
def grasp_velocity(points, normals, tangents, curvature, length_scale, law, parameter, residual, velocity,
                   work):  # pragma: no cover - compiled
    """Residuals of one grasp into ``residual`` = (f, m, ‖f‖, ‖m‖/L) and the law's u̇ (2k,) into ``velocity``.

    f = Σ n̂ᵢ, m = Σ rᵢ × n̂ᵢ about the centroid; Ĵ_fᵀ f = (tⱼⁱ·f), Ĵ_mᵀ m/L = (−t₂ⁱ·m/L, t₁ⁱ·m/L).
    ``work`` is a (3, 3k + 6) scratch array (no allocation per call). Long because the residuals
    and the five laws share one pass over the contacts and one scratch array: split into
    functions, each would allocate or re-read the tangents per step.
    """
    count = points.shape[0]
    c0 = c1 = c2 = f0 = f1 = f2 = 0.0
    for i in range(count):
        c0 += points[i, 0]
        c1 += points[i, 1]
        c2 += points[i, 2]
        f0 += normals[i, 0]
        f1 += normals[i, 1]
        f2 += normals[i, 2]
    c0, c1, c2 = c0 / count, c1 / count, c2 / count
    m01 = m02 = m10 = m12 = m20 = m21 = 0.0  # M = Σ rᵢ n̂ᵢᵀ (off-diagonal entries)
    for i in range(count):
        r0, r1, r2 = points[i, 0] - c0, points[i, 1] - c1, points[i, 2] - c2
        m01 += r0 * normals[i, 1]
        m02 += r0 * normals[i, 2]
        m10 += r1 * normals[i, 0]
        m12 += r1 * normals[i, 2]
        m20 += r2 * normals[i, 0]
        m21 += r2 * normals[i, 1]
    w0, w1, w2 = m12 - m21, m20 - m02, m01 - m10
    force_error = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
    moment_error = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2) / length_scale
    residual[0], residual[1], residual[2], residual[3], residual[4], residual[5] = f0, f1, f2, w0, w1, w2
    residual[6], residual[7] = force_error, moment_error
    e0, e1, e2 = w0 / length_scale, w1 / length_scale, w2 / length_scale
    force_term, moment_term, row = work[0], work[1], work[2]
    for i in range(count):
        for j in range(2):
            force_term[2 * i + j] = tangents[i, j, 0] * f0 + tangents[i, j, 1] * f1 + tangents[i, j, 2] * f2
        moment_term[2 * i] = -(tangents[i, 1, 0] * e0 + tangents[i, 1, 1] * e1 + tangents[i, 1, 2] * e2)
        moment_term[2 * i + 1] = tangents[i, 0, 0] * e0 + tangents[i, 0, 1] * e1 + tangents[i, 0, 2] * e2
    if law == 0:  # force (5)
        for c in range(2 * count):
            velocity[c] = -force_term[c]
    elif law == 1:  # moment (7)
        for c in range(2 * count):
            velocity[c] = -moment_term[c]
    elif law == 2:  # exact null space (8): a = (fᵀĴ_f) K, 𝒩(a) = I − aᵀa / (a·a)
        for i in range(count):
            for c in range(2):
                row[2 * i + c] = force_term[2 * i] * curvature[i, 0, c] + force_term[2 * i + 1] * curvature[i, 1, c]
        square = 0.0
        overlap = 0.0
        for c in range(2 * count):
            square += row[c] * row[c]
            overlap += row[c] * moment_term[c]
        safe = 1.0 if square > parameter else 0.0
        overlap = overlap / (square if safe else 1.0)
        for c in range(2 * count):
            velocity[c] = -force_term[c] - moment_term[c] + (overlap * safe) * row[c]
    elif law == 3:  # approximate null space (21): (k + λ²) I − Σ n̂ᵢn̂ᵢᵀ, one 3 x 3 solve
        gram = work[:, 3 * count: 3 * count + 3]  # Σ n̂ᵢn̂ᵢᵀ first, then (k + λ²) I minus it (numpy's order)
        image, solution = row[:3], row[3:6]
        gram[:, :] = 0.0
        image[:] = 0.0
        for i in range(count):
            for a in range(3):
                for b in range(3):
                    gram[a, b] += normals[i, a] * normals[i, b]
                image[a] += moment_term[2 * i] * tangents[i, 0, a]
                image[a] += moment_term[2 * i + 1] * tangents[i, 1, a]
        diagonal = count + parameter * parameter
        for a in range(3):
            for b in range(3):
                gram[a, b] = (diagonal if a == b else 0.0) - gram[a, b]
        _solve3(gram, image, solution)
        for i in range(count):
            for j in range(2):
                t = tangents[i, j]
                correction = t[0] * solution[0] + t[1] * solution[1] + t[2] * solution[2]
                velocity[2 * i + j] = -force_term[2 * i + j] - moment_term[2 * i + j] + correction
    else:  # switching (22)
        active = 1.0 if force_error <= parameter else 0.0
        for c in range(2 * count):
            velocity[c] = -force_term[c] - active * moment_term[c]


@njit(cache=True)
def run_grasps(kind, params, law, parameter, states, iterations, status, move, cap, tol, length_scale, max_steps,
               history, trajectory, configurations, best_merit, best_step, best_normals, best_contacts,
               final_normals, final_contacts, final_residual):  # pragma: no cover - compiled
    """The fixed-step free-contact loop for every grasp g with ``status[g]`` running (0), from ``iterations[g]``.

    Per iteration: query at the (k·3,) state, residuals and u̇, record (‖f‖, ‖m‖/L), the
    projections and the state in row ``iteration``, offer the best (lowest Φ = max(‖f‖, ‖m‖/L),
    first of equals); stop converged (1) when ‖f‖ ≤ tol and ‖m‖/L ≤ tol, or at the budget (2);
    else Δx* = ``move`` · u̇ per contact, capped at ``cap``, and the next state is p + Δx*.
    A grasp that runs out of rows keeps status 0 with ``iterations[g]`` and ``states[g]`` set
    to where it stopped: the caller grows the arrays and calls again (the query is repeated,
    so the resumed run is the same run). One function for the loop, as
    :func:`~graspqp.refinement.run_refinement` is, so the per-step state stays in registers.
    """
    batch, count = states.shape[0], states.shape[1] // 3
    rows = history.shape[1]
    point = np.empty((count, 3))
    contact = np.empty((count, 3))
    normal = np.empty((count, 3))
    tangents = np.empty((count, 2, 3))
    curvature = np.empty((count, 2, 2))
    hessian = np.empty((3, 3))
    residual = np.empty(8)
    velocity = np.empty(2 * count)
    work = np.empty((3, 3 * count + 6))
    for g in range(batch):
        if status[g] != _STATUS_RUNNING:
            continue
        iteration = iterations[g]
        state = states[g].copy()
        while iteration < rows:
            for i in range(count):
                query_point(kind, params, state[3 * i: 3 * i + 3], point[i], contact[i], normal[i], tangents[i],
                            curvature[i], hessian)
            grasp_velocity(point, normal, tangents, curvature, length_scale, law, parameter, residual, velocity,
                           work)
            force_error, moment_error = residual[6], residual[7]
            history[g, iteration, 0], history[g, iteration, 1] = force_error, moment_error
            trajectory[g, iteration] = point
            configurations[g, iteration] = state
            merit = max(force_error, moment_error)
            if merit < best_merit[g]:
                best_merit[g], best_step[g] = merit, iteration
                best_normals[g] = normal
                best_contacts[g] = contact
            converged = force_error <= tol and moment_error <= tol
            if converged or iteration == max_steps:
                status[g] = _STATUS_CONVERGED if converged else _STATUS_BUDGET
                final_normals[g] = normal
                final_contacts[g] = contact
                final_residual[g] = residual
                break
            for i in range(count):
                u1, u2 = velocity[2 * i], velocity[2 * i + 1]
                d0 = move * (u1 * tangents[i, 0, 0] + u2 * tangents[i, 1, 0])
                d1 = move * (u1 * tangents[i, 0, 1] + u2 * tangents[i, 1, 1])
                d2 = move * (u1 * tangents[i, 0, 2] + u2 * tangents[i, 1, 2])
                factor = min(1.0, cap / max(math.sqrt(d0 * d0 + d1 * d1 + d2 * d2), 1e-300))
                state[3 * i] = point[i, 0] + d0 * factor
                state[3 * i + 1] = point[i, 1] + d1 * factor
                state[3 * i + 2] = point[i, 2] + d2 * factor
            iteration += 1
        iterations[g] = iteration
        states[g] = state
