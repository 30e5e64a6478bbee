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
``measure_scaling(quick=True)`` is what ``benchmarks/perf_core.py`` imports.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from pathlib import Path
from typing import Any, Callable

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import write_results  # noqa: E402

from graspqp.surfaces import OffsetSurface  # noqa: E402

RHO = 0.01
RADIUS = 0.05
MESHES = Path(__file__).resolve().parent.parent / "meshes"
STEP_FRACTIONS = (0.001, 0.01, 0.05)
HEADLINE_STEP = 0.01


def icosphere(subdivisions: int) -> trimesh.Trimesh:
    return trimesh.creation.icosphere(subdivisions=subdivisions, radius=RADIUS)


def mustard(subdivisions: int) -> trimesh.Trimesh:
    mesh = trimesh.load(MESHES / "mustard_bottle.stl")
    for _ in range(subdivisions):
        mesh = mesh.subdivide()
    return mesh


def random_walk(surface: OffsetSurface, contacts: int, steps: int, step: float, seed: int) -> np.ndarray:
    """(steps, contacts, 3) query points of a random walk on S_rho: each is the previous
    point on S_rho moved by ``step`` in a random tangent direction (off S_rho, as the next
    control step's query would be)."""
    rng = np.random.default_rng(seed)
    on_surface = surface.sample(contacts, rng=rng)
    walk = np.empty((steps, contacts, 3))
    for k in range(steps):
        result = surface.query(on_surface)
        angle = rng.uniform(0.0, 2.0 * np.pi, contacts)[:, None]
        direction = np.cos(angle) * result.tangent1 + np.sin(angle) * result.tangent2
        walk[k] = result.point + step * direction
        on_surface = surface.query(walk[k]).point
    return walk


def per_call_times(calls: Callable[[int], Any], count: int) -> np.ndarray:
    """Seconds of each of ``count`` sequential calls ``calls(k)``."""
    times = np.empty(count)
    for k in range(count):
        start = time.perf_counter()
        calls(k)
        times[k] = time.perf_counter() - start
    return times


def time_pass(surface: OffsetSurface, walk: np.ndarray, warm: bool) -> tuple[np.ndarray, dict[str, int]]:
    """Per-contact µs of each call when querying the walk in order (hinted if ``warm``), and
    the surface's counters over those calls."""
    contacts = walk.shape[1]
    state = {"hint": surface.query(walk[0]).feature if warm else None}

    def call(k: int) -> None:
        result = surface.query(walk[k], hint=state["hint"])
        if warm:
            state["hint"] = result.feature

    before = dict(surface.stats)
    times = per_call_times(call, walk.shape[0]) / contacts * 1e6
    return times, {key: surface.stats[key] - before[key] for key in before}


def summarize(passes: list[np.ndarray], counters: list[dict[str, int]]) -> dict[str, Any]:
    """The smallest of the passes' medians (the machine is shared, so a whole pass can be
    slowed), the mean of that pass, and the walk statistics over all passes."""
    medians = [float(np.median(times)) for times in passes]
    fastest = int(np.argmin(medians))
    queries = sum(counter["queries"] for counter in counters)
    answered = sum(counter["warm"] for counter in counters)
    moves = sum(counter["walk_moves"] for counter in counters)
    return {
        "median_us": medians[fastest],
        "mean_us": float(np.mean(passes[fastest])),
        "pass_medians_us": medians,
        "walk_answered": answered / queries if queries else 0.0,
        "walk_moves_mean": moves / answered if answered else 0.0,
    }


def time_trimesh(mesh: trimesh.Trimesh, points: np.ndarray) -> float:
    """Median µs of trimesh.proximity.closest_point on one point."""
    trimesh.proximity.closest_point(mesh, points[:1])  # builds the rtree once
    times = per_call_times(lambda k: trimesh.proximity.closest_point(mesh, points[k : k + 1]), points.shape[0])
    return float(np.median(times) * 1e6)


def refine_statistics(surface: OffsetSurface, runs: int) -> dict[str, float] | None:
    """Warm-start statistics over real refinement runs (two free contacts, exact law)."""
    try:
        import graspqp as gq
    except ImportError:  # pragma: no cover
        return None
    if not hasattr(gq, "refine"):
        return None
    before = dict(surface.stats)
    rng = np.random.default_rng(5)
    steps = 0
    for _ in range(runs):
        result = gq.refine(surface, initial=surface.sample(2, rng=rng), law="exact", closure=None)
        steps += result.steps
    queries = surface.stats["queries"] - before["queries"]
    answered = surface.stats["warm"] - before["warm"]
    return {
        "runs": runs,
        "steps": steps,
        "queries": queries,
        "walk_answered": answered / queries if queries else 0.0,
        "walk_moves_mean": (surface.stats["walk_moves"] - before["walk_moves"]) / answered if answered else 0.0,
    }


def prepare_mesh(name: str, mesh: trimesh.Trimesh, quick: bool) -> dict[str, Any]:
    """Build the surface and the walks to time on it."""
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        surface = OffsetSurface(mesh, RHO)
    build = time.perf_counter() - start
    length = surface.characteristic_length
    steps = 150 if quick else 200
    configs = []
    for fraction in (HEADLINE_STEP,) if quick else STEP_FRACTIONS:
        for contacts in (1, 2) if quick else (1, 2, 100):
            count = steps if contacts < 100 else max(steps // 20, 10)
            walk = random_walk(surface, contacts, count, fraction * length, seed=contacts)
            configs.append(("warm", f"step {fraction:g} L, {contacts} contacts", walk, True))
            if fraction == HEADLINE_STEP:
                configs.append(("cold", f"{contacts} contacts", walk, False))
    return {"name": name, "mesh": mesh, "surface": surface, "build_seconds": build, "configs": configs}


def measure_scaling(quick: bool = False) -> dict[str, Any]:
    """Measure every mesh; returns the data and markdown table rows (``rows``).

    Every mesh is built first; then each timing pass runs over all meshes in turn, so that
    a burst of load on the shared machine slows all sizes of one pass alike.
    """
    builders: list[tuple[str, Callable[[], trimesh.Trimesh]]] = [
        (f"icosphere {s}", lambda s=s: icosphere(s)) for s in (3, 4, 5, 6, 7)
    ]
    builders += [(f"mustard bottle x{4 ** s}", lambda s=s: mustard(s)) for s in (0, 1, 2)]
    load_before = os.getloadavg()
    prepared = [prepare_mesh(name, build(), quick) for name, build in builders]
    repeats = 2 if quick else 10
    timings: dict[tuple[int, int], tuple[list[np.ndarray], list[dict[str, int]]]] = {}
    order = list(enumerate(prepared))
    for _ in range(repeats):
        order.reverse()  # alternate the order so no size always runs first or last
        for m, item in order:
            for c, (_, _, walk, warm) in enumerate(item["configs"]):
                times, counters = time_pass(item["surface"], walk, warm)
                entry = timings.setdefault((m, c), ([], []))
                entry[0].append(times)
                entry[1].append(counters)
    results = []
    for m, item in enumerate(prepared):
        surface, mesh = item["surface"], item["mesh"]
        row: dict[str, Any] = {
            "mesh": item["name"],
            "faces": len(mesh.faces),
            "convex": surface.is_convex,
            "build_seconds": item["build_seconds"],
            "warm": {},
            "cold": {},
        }
        for c, (kind, key, _, _) in enumerate(item["configs"]):
            row[kind][key] = summarize(*timings[(m, c)])
        length = surface.characteristic_length
        points = random_walk(surface, 1, 20 if (quick or len(mesh.faces) > 100_000) else 60, 0.01 * length, seed=9)[:, 0]
        row["trimesh_closest_point_us"] = time_trimesh(mesh, points)
        if not quick and surface.is_convex:
            row["refine"] = refine_statistics(surface, runs=5)
        results.append(row)
    return {
        "quick": quick,
        "rho": RHO,
        "repeats": repeats,
        "load_average_before_after": [load_before, os.getloadavg()],
        "meshes": results,
        "rows": table_rows(results),
        "ratios": ratios(results),
    }


def ratios(results: list[dict[str, Any]]) -> dict[str, float]:
    """Largest / smallest convex mesh, warm 2-contact headline per-contact medians."""
    convex = [row for row in results if row["convex"]]
    key = f"step {HEADLINE_STEP:g} L, 2 contacts"
    small, large = convex[0], convex[-1]
    return {
        "convex_faces": [small["faces"], large["faces"]],
        "warm_2_contacts_ratio": large["warm"][key]["median_us"] / small["warm"][key]["median_us"],
        "cold_2_contacts_ratio": large["cold"]["2 contacts"]["median_us"] / small["cold"]["2 contacts"]["median_us"],
    }


def table_rows(results: list[dict[str, Any]]) -> list[str]:
    key = f"step {HEADLINE_STEP:g} L"
    rows = [
        f"| mesh | faces | convex | warm, 1 contact | warm, 2 contacts | walk answered (moves) | cold, 1 contact | cold, 2 contacts | trimesh closest_point |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for row in results:
        warm1, warm2 = row["warm"][f"{key}, 1 contacts"], row["warm"][f"{key}, 2 contacts"]
        cold1, cold2 = row["cold"]["1 contacts"], row["cold"]["2 contacts"]
        rows.append(
            f"| {row['mesh']} | {row['faces']} | {'yes' if row['convex'] else 'no'} | {warm1['median_us']:.1f} | "
            f"{warm2['median_us']:.1f} | {100 * warm2['walk_answered']:.0f} % ({warm2['walk_moves_mean']:.2f}) | "
            f"{cold1['median_us']:.1f} | {cold2['median_us']:.1f} | {row['trimesh_closest_point_us']:.0f} |"
        )
    return rows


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
    data = measure_scaling(quick=args.quick)
    write_results("perf_offset", data, markdown(data))
    print(markdown(data))
    return data


if __name__ == "__main__":
    main()
