"""Speed of OffsetSurface queries: warm and cold, 1k to 250k+ faces, against trimesh.

Meshes: icospheres of radius 0.05 m (convex: warm starts used) with 1,280 to 327,680
faces, and the bundled mustard bottle scan (non-convex: every query goes through FCL's
BVH) at 16k faces and subdivided to 65k and 262k faces. Fingertip radius rho = 0.01 m.

Per mesh, median microseconds **per contact** of:

* warm queries along random walks on S_rho (each query hinted with the previous answer's
  triangle), with walk steps of 0.1 %, 1 % and 5 % of the object's characteristic length
  L (the refinement loop's default moves a contact by at most 5 % of L per step, and by far
  less near convergence), for batches of 1 and 2 contacts (a gripper) and 100;
* cold queries (no hint) of the same points;
* ``trimesh.proximity.closest_point`` on single points (closest point only: no normal,
  frame, curvature or sign).

Also: the fraction of warm queries the Voronoi walk answered itself and its mean number
of triangle moves, and those statistics over real ``graspqp.refine`` runs.

Writes ``benchmarks/results/perf_offset.json`` and ``.md``.
Run: ``python benchmarks/perf_offset.py`` (a few minutes; ``--quick`` for a short run).
The measurement is :func:`graspqp.bench.measure_offset_scaling` (``quick=True`` is what
``benchmarks/perf_core.py`` runs); this script writes the report.
"""

from __future__ import annotations

import argparse
from typing import Any

from graspqp.bench import HEADLINE_STEP, SPHERE_RADIUS as RADIUS, measure_offset_scaling, write_results


def targets(results: list[dict[str, Any]]) -> list[str]:
    """Lines comparing the measurements with the issue's targets (computed, not typed in)."""
    lines = []
    near_16k = min(results, key=lambda row: (not row["convex"], abs(row["faces"] - 16384)))
    scan = next(row for row in results if not row["convex"])
    for row, label in ((near_16k, "convex"), (scan, "non-convex, every query through FCL")):
        for contacts in (1, 2):
            value = row["warm"][f"step {HEADLINE_STEP:g} L, {contacts} contacts"]["median_us"]
            verdict = "met" if value <= 20.0 else "NOT met"
            lines.append(
                f"- warm query per contact <= 20 µs at ~16k faces ({row['mesh']}, {row['faces']} faces, {label}, "
                f"{contacts} contact{'s' if contacts > 1 else ''} per query): {value:.1f} µs, {verdict}"
            )
    convex = [row for row in results if row["convex"]]
    steps = sorted({key.split(",")[0] for key in convex[0]["warm"]})
    for step in steps:
        key = f"{step}, 2 contacts"
        ratio = convex[-1]["warm"][key]["median_us"] / convex[0]["warm"][key]["median_us"]
        verdict = "met" if ratio <= 2.0 else "NOT met"
        lines.append(
            f"- at most 2x slower at {convex[-1]['faces']} than at {convex[0]['faces']} faces, warm, walk {step.replace('step ', '')}: "
            f"{ratio:.2f}x, {verdict}"
        )
    return lines


def markdown(data: dict[str, Any]) -> str:
    results = data["meshes"]
    ratio = data["ratios"]
    detail = ["| mesh | faces | walk step | contacts per query | warm median (mean) µs/contact | walk answered | moves |", "|---|---|---|---|---|---|---|"]
    for row in results:
        for key, value in row["warm"].items():
            step, contacts = key.split(", ")
            detail.append(
                f"| {row['mesh']} | {row['faces']} | {step.replace('step ', '')} | {contacts.split()[0]} | "
                f"{value['median_us']:.1f} ({value['mean_us']:.1f}) | {100 * value['walk_answered']:.0f} % | {value['walk_moves_mean']:.2f} |"
            )
    refine_rows = ["| mesh | faces | refine steps (5 runs) | queries | walk answered | moves per answer |", "|---|---|---|---|---|---|"]
    for row in results:
        stats = row.get("refine")
        if stats:
            refine_rows.append(
                f"| {row['mesh']} | {row['faces']} | {stats['steps']} | {stats['queries']} | "
                f"{100 * stats['walk_answered']:.0f} % | {stats['walk_moves_mean']:.2f} |"
            )
    builds = ", ".join(f"{row['faces']} faces {row['build_seconds']:.2f} s" for row in results)
    return f"""# OffsetSurface query speed

Median microseconds **per contact** (the smallest of {data['repeats']} passes' medians, passes interleaved over all meshes) of one `OffsetSurface.query` (validation, closest
triangle, normal, frame, curvature, signed distance, SurfacePoint), rho = {data['rho']} m,
icospheres of radius {RADIUS} m and the bundled mustard-bottle scan (subdivided for the
larger sizes). Warm = hinted with the previous answer's triangles along a random walk on
S_rho with steps of {HEADLINE_STEP:g} L (L = characteristic length); cold = no hint.
"walk answered" is the share of warm queries the convex-mesh Voronoi walk certified
itself (the rest went to FCL), with its mean triangle moves. Non-convex meshes never use
the hint (see `graspqp/surfaces/offset.py`), so their warm and cold times are the same path.

{chr(10).join(data['rows'])}

Scaling, convex meshes {ratio['convex_faces'][0]} -> {ratio['convex_faces'][1]} faces, 2 contacts per query:
warm {ratio['warm_2_contacts_ratio']:.2f}x, cold {ratio['cold_2_contacts_ratio']:.2f}x.

## Against the targets

{chr(10).join(targets(results))}

## Warm queries by walk step and batch size

{chr(10).join(detail)}

## Warm starts inside real refinement runs (`graspqp.refine`, 2 free contacts, exact law)

{chr(10).join(refine_rows) if len(refine_rows) > 2 else 'not measured (quick run)'}

Build time of the OffsetSurface (tables + FCL BVH): {builds}.

The machine is shared (2 cores): 1-minute load average {data['load_average_before_after'][0][0]:.1f} before and
{data['load_average_before_after'][1][0]:.1f} after the run. Medians of per-call times are robust to
preemption (a preempted call is an outlier) but not to slower shared cores.
"""


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps and sizes (about a minute)")
    args = parser.parse_args(argv)
    data = measure_offset_scaling(quick=args.quick)
    write_results("perf_offset", data, markdown(data))
    print(markdown(data))
    return data


if __name__ == "__main__":
    main()
