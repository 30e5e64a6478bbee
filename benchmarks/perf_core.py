"""Speed of the core: one law evaluation, offset-surface queries, and the whole of Experiment 1.

Measures, on this machine, medians of:

1. one law evaluation for two contacts (residuals + Jacobians + law, from a surface
   query already made), per law, unbatched (B = 1) and per grasp in a batch of 100;
2. one warm-started ``OffsetSurface`` query per contact on meshes of 1k to 250k faces
   (:func:`graspqp.bench.measure_offset_scaling`, as ``benchmarks/perf_offset.py`` measures it);
3. the whole of Experiment 1 (100 starts x 3 laws, vectorized), against a plain
   per-point numpy loop of the same maths (run on a few starts and scaled up, said so).

Writes ``benchmarks/results/perf_core.json`` and ``.md``.
Run: ``python benchmarks/perf_core.py`` (about a minute).
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

import graspqp as gq
from graspqp.bench import measure_offset_scaling, median_time, write_results
from graspqp.residuals import residuals_from_surface

LAWS = {
    "force": gq.ForceResidual(),
    "moment": gq.MomentResidual(),
    "exact": gq.ExactNullSpace(),
    "approximate": gq.ApproximateNullSpace(damping=0.01),
    "switching": gq.Switching(beta=0.1),
}


def law_evaluation(repeats: int) -> dict[str, Any]:
    surface = gq.Ellipsoid([1.0, 2.0, 3.0])
    single = surface.query(surface.sample(2, rng=0))
    batch = surface.query(surface.sample(200, rng=1))
    report = {}
    for name, law in LAWS.items():
        one = median_time(lambda: law.velocity(residuals_from_surface(single, 1, 3.0)), repeats, inner=50)
        many = median_time(lambda: law.velocity(residuals_from_surface(batch, 100, 3.0)), repeats // 4, inner=5)
        report[name] = {"single_us": one * 1e6, "per_grasp_in_batch_of_100_us": many / 100 * 1e6}
    report["residuals_only_single_us"] = median_time(lambda: residuals_from_surface(single, 1, 3.0), repeats, 50) * 1e6
    return report


def naive_refine(surface: gq.Ellipsoid, start: np.ndarray, law: str, max_steps: int = 2000) -> int:
    """A plain per-point implementation of the same loop (the reference for the speed-up).

    Same maths as graspqp.refine with default settings, written the obvious way: one
    contact at a time, np.cross, explicit Jacobian matrices and np.linalg.pinv-style solves.
    """
    scale = surface.characteristic_length
    step, cap, tol = 0.05 * scale, 0.05 * scale, 1e-4
    points = [surface.query(point).point[0] for point in start]
    for iteration in range(max_steps + 1):
        queries = [surface.query(point) for point in points]
        points = [query.point[0] for query in queries]
        normals = [query.normal[0] for query in queries]
        tangents = [np.stack([query.tangent1[0], query.tangent2[0]]) for query in queries]
        curvatures = [query.curvature[0] for query in queries]
        centroid = np.mean(points, axis=0)
        force = np.sum(normals, axis=0)
        moment = np.sum([np.cross(p - centroid, n) for p, n in zip(points, normals)], axis=0) / scale
        if np.linalg.norm(force) <= tol and np.linalg.norm(moment) <= tol:
            return iteration
        if iteration == max_steps:
            return iteration
        force_jacobian = np.concatenate([t.T for t in tangents], axis=1)
        moment_jacobian = np.concatenate([np.stack([-t[1], t[0]], axis=1) for t in tangents], axis=1)
        force_term = force_jacobian.T @ force
        moment_term = moment_jacobian.T @ moment
        if law == "exact":
            curvature = np.zeros((4, 4))
            curvature[:2, :2], curvature[2:, 2:] = curvatures
            row = force_term @ curvature
            projector = np.eye(4) - (np.outer(row, row) / (row @ row) if row @ row > 1e-12 else 0.0)
        elif law == "approximate":
            damped = force_jacobian.T @ np.linalg.inv(force_jacobian @ force_jacobian.T + 1e-4 * np.eye(3))
            projector = np.eye(4) - damped @ force_jacobian
        else:
            projector = np.eye(4) * (np.linalg.norm(force) <= 0.1)
        velocity = -force_term - projector @ moment_term
        new_points = []
        for index, point in enumerate(points):
            move = step * (velocity[2 * index] * tangents[index][0] + velocity[2 * index + 1] * tangents[index][1])
            length = np.linalg.norm(move)
            if length > cap:
                move *= cap / length
            new_points.append(point + move)
        points = new_points
    return max_steps


def experiment1(naive_starts: int, repeats: int) -> dict[str, Any]:
    surface = gq.Ellipsoid([1.0, 2.0, 3.0])
    starts = surface.sample(200, rng=0).reshape(100, 2, 3)
    laws = {"exact": gq.ExactNullSpace(), "approximate": gq.ApproximateNullSpace(0.01), "switching": gq.Switching(0.1)}
    walls = []
    for _ in range(repeats):
        begin = time.perf_counter()
        batch_results = {name: gq.refine_batch(surface, starts, law) for name, law in laws.items()}
        walls.append(time.perf_counter() - begin)
    naive_seconds = 0.0
    agree = True
    for name in laws:
        begin = time.perf_counter()
        naive_steps = [naive_refine(surface, starts[index], name) for index in range(naive_starts)]
        naive_seconds += time.perf_counter() - begin
        fast_steps = [result.steps for result in batch_results[name][:naive_starts]]
        agree &= naive_steps == fast_steps
    naive_total = naive_seconds * 100 / naive_starts
    median_wall = float(np.median(walls))
    return {
        "vectorized_wall_seconds_median": median_wall,
        "vectorized_wall_seconds_all": walls,
        "naive_measured_starts_per_law": naive_starts,
        "naive_measured_seconds": naive_seconds,
        "naive_estimated_seconds_for_100_starts": naive_total,
        "speedup": naive_total / median_wall,
        "naive_and_vectorized_step_counts_identical": bool(agree),
    }


def offset_queries() -> dict[str, Any] | None:
    try:
        return measure_offset_scaling(quick=True)
    except ImportError as error:  # trimesh or FCL missing
        return {"unavailable": str(error)}


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=400)
    parser.add_argument("--naive-starts", type=int, default=5)
    args = parser.parse_args(argv)
    data = {
        "law_evaluation": law_evaluation(args.repeats),
        "experiment1": experiment1(args.naive_starts, repeats=3),
        "offset_query": offset_queries(),
    }
    write_results("perf_core", data, _markdown(data))
    return data


def _markdown(data: dict[str, Any]) -> str:
    laws = data["law_evaluation"]
    rows = ["| law | one evaluation, B = 1 (µs) | per grasp, B = 100 (µs) |", "|---|---|---|"]
    for name in LAWS:
        rows.append(f"| {name} | {laws[name]['single_us']:.1f} | {laws[name]['per_grasp_in_batch_of_100_us']:.2f} |")
    experiment = data["experiment1"]
    offset = data["offset_query"]
    if offset and "rows" in offset:
        offset_text = "\n".join(offset["rows"])
    else:
        offset_text = f"not measured: {offset}"
    return f"""# Core speed

## One law evaluation, two contacts (residuals + Jacobians + law; target ≤ 30 µs)

{chr(10).join(rows)}

Residuals alone, B = 1: {laws['residuals_only_single_us']:.1f} µs. Each numpy call on arrays this
small costs about a microsecond here, so B = 1 is bound by the call count; batching many
grasps (Experiment 1's 100 starts) amortizes it.

## Experiment 1 (100 starts x 3 laws; target ≤ 2 s)

- vectorized (`refine_batch`, one batch per law): **{experiment['vectorized_wall_seconds_median']:.2f} s** median of
  {len(experiment['vectorized_wall_seconds_all'])} runs
- plain per-point numpy loop of the same maths: {experiment['naive_measured_seconds']:.1f} s measured on
  {experiment['naive_measured_starts_per_law']} starts per law, i.e. about
  {experiment['naive_estimated_seconds_for_100_starts']:.0f} s for 100 starts (scaled up, not run)
- speed-up: **{experiment['speedup']:.0f}x**; identical step counts on the measured starts:
  {experiment['naive_and_vectorized_step_counts_identical']}

## Warm-started offset-surface queries (target ≤ 20 µs per contact at 16k faces; ≤ 2x from 1k to 250k)

{offset_text}
"""


if __name__ == "__main__":
    main()
