"""Speed of the force-closure test and of Ferrari–Canny ε, per LP backend.

Measures, on this machine, medians of:

1. force-closure checks per second for 2 contacts (soft) and 3 contacts (hard), 8 cone
   edges, per installed LP backend: batched (``force_closure_batch`` on a batch of grasps,
   time per grasp) and single (one ``force_closure`` call per grasp), plus the backend's
   own ``solve`` on a prebuilt LP (what the wrapper adds is the difference);
2. how many answers each backend had rejected by graspqp's re-check on the benchmark
   grasps (a backend with rejections is not eligible as the default);
3. ε per grasp (``ferrari_canny_batch`` and single ``ferrari_canny``).

Grasps: contacts uniformly random on the unit sphere (2-contact ones near-antipodal),
outward normals perturbed by Gaussian noise (σ = 0.3), μ = 0.5, fixed seed. About a fifth
are force closure.

Writes ``benchmarks/results/perf_closure.json`` and ``.md``.
Run: ``python benchmarks/perf_closure.py`` (about two minutes; ``--quick`` for a smoke run).
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any

import numpy as np

from graspqp.bench import random_grasp_arrays, write_results
from graspqp.closure import (
    closure_backends,
    default_closure_backend,
    ferrari_canny,
    ferrari_canny_batch,
    force_closure,
    force_closure_batch,
    primitive_wrench_matrix_batch,
)
from graspqp.closure.backends import FALLBACK_ORDER, get_backend
from graspqp.closure.lp import build_closure_lp

CONFIGS = (("2 contacts, soft", 2, "soft"), ("3 contacts, hard", 3, "hard"))
TARGET_CHECKS_PER_SECOND = 10_000
TARGET_EPSILON_MS = 1.0
# Slow backends get smaller batches so the run stays short; medians still over repeats.
BATCH = {"scipy": 30, "cvxpy": 30}
DEFAULT_BATCH = 200


def grasps(count: int, contacts: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Random grasps on the unit sphere; the normals are left unnormalised (force closure normalises them)."""
    return random_grasp_arrays(count, contacts, seed, noise=0.3, unit_normals=False)


def median(samples: list[float]) -> float:
    return float(np.median(samples))


class Clock:
    """Wall-clock and CPU-time samples (CPU time excludes waiting for a shared core)."""

    def __init__(self) -> None:
        self.wall: list[float] = []
        self.cpu: list[float] = []

    def __enter__(self) -> "Clock":
        self._wall, self._cpu = time.perf_counter(), time.process_time()
        return self

    def __exit__(self, *exc: object) -> None:
        self.wall.append(time.perf_counter() - self._wall)
        self.cpu.append(time.process_time() - self._cpu)

    def per(self, count: int) -> tuple[float, float]:
        """Median (wall, cpu) seconds per item over the samples of ``count`` items."""
        return median(self.wall) / count, median(self.cpu) / count


def time_backend(name: str, points, normals, contact: str, repeats: int, quick: bool) -> dict[str, Any]:
    batch = BATCH.get(name, DEFAULT_BATCH) // (4 if quick else 1)
    rejected = 0
    batched = Clock()
    for r in range(repeats):
        start = r * batch % (len(points) - batch + 1)
        p, n = points[start : start + batch], normals[start : start + batch]
        with batched:
            result = force_closure_batch(p, n, mu=0.5, contact=contact, backend=name)
        rejected += sum(solver not in (name, None) for solver in result.solver)
    single = Clock()
    for i in range(min(batch, 200)):
        with single:
            force_closure(points[i], normals[i], mu=0.5, contact=contact, backend=name)
    # The backend alone, on prebuilt LPs (no validation, W, rank or re-check).
    w = primitive_wrench_matrix_batch(points[:batch], normals[:batch], mu=0.5, contact=contact)
    lps = [build_closure_lp(matrix) for matrix in w]
    backend = get_backend(name)
    raw = Clock()
    for lp in lps:
        with raw:
            backend.solve(lp)
    batched_wall, batched_cpu = batched.per(batch)
    single_wall, single_cpu = single.per(1)
    return {
        "batch_size": batch,
        "repeats": repeats,
        "batched_us_per_check": 1e6 * batched_wall,
        "batched_checks_per_s": 1.0 / batched_wall,
        "batched_cpu_checks_per_s": 1.0 / batched_cpu if batched_cpu > 0 else float("nan"),
        "single_us_per_check": 1e6 * single_wall,
        "single_checks_per_s": 1.0 / single_wall,
        "solver_only_us": 1e6 * raw.per(1)[0],
        "rejected_answers": int(rejected),
        "checked": int(batch * repeats),
    }


def time_epsilon(points, normals, contact: str, count: int) -> dict[str, Any]:
    batched = Clock()
    for start in range(0, count, 20):
        with batched:
            ferrari_canny_batch(points[start : start + 20], normals[start : start + 20], mu=0.5, contact=contact)
    single = Clock()
    statuses: dict[str, int] = {}
    for i in range(count):
        with single:
            q = ferrari_canny(points[i], normals[i], mu=0.5, contact=contact)
        statuses[q.status] = statuses.get(q.status, 0) + 1
    return {
        "batched_ms_per_grasp": 1e3 * batched.per(20)[0],
        "batched_cpu_ms_per_grasp": 1e3 * batched.per(20)[1],
        "single_ms_per_grasp": 1e3 * single.per(1)[0],
        "single_ms_p90": 1e3 * float(np.percentile(single.wall, 90)),
        "statuses": statuses,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small batches (smoke run)")
    args = parser.parse_args()
    repeats = 3 if args.quick else 25
    installed = closure_backends()
    results: dict[str, Any] = {"configs": {}, "backends": list(installed), "load_average_before": os.getloadavg()}
    for label, contacts, contact in CONFIGS:
        points, normals = grasps(4000, contacts, seed=contacts)
        fraction = force_closure_batch(points[:1000], normals[:1000], mu=0.5, contact=contact).fraction
        entry: dict[str, Any] = {"force_closure_fraction": fraction, "backends": {}}
        for name in installed:
            get_backend(name)  # import and set-up cost kept out of the timings
            force_closure_batch(points[:5], normals[:5], mu=0.5, contact=contact, backend=name)
            entry["backends"][name] = time_backend(name, points, normals, contact, repeats, args.quick)
            row = entry["backends"][name]
            print(f"{label:18s} {name:9s} batched {row['batched_checks_per_s']:9.0f}/s "
                  f"single {row['single_checks_per_s']:8.0f}/s solver {row['solver_only_us']:7.1f} µs "
                  f"rejected {row['rejected_answers']}", flush=True)
        entry["epsilon"] = time_epsilon(points, normals, contact, 100 if args.quick else 400)
        print(f"{label:18s} epsilon batched {entry['epsilon']['batched_ms_per_grasp']:.3f} ms, "
              f"single {entry['epsilon']['single_ms_per_grasp']:.3f} ms", flush=True)
        results["configs"][label] = entry

    eligible = [
        name for name in installed
        if all(results["configs"][label]["backends"][name]["rejected_answers"] == 0 for label, _, _ in CONFIGS)
    ]
    slowest_batched = {
        name: max(results["configs"][label]["backends"][name]["batched_us_per_check"] for label, _, _ in CONFIGS)
        for name in eligible
    }
    fastest = min(slowest_batched, key=slowest_batched.get) if slowest_batched else None
    results["fastest_passing_backend"] = fastest
    results["default_backend"] = default_closure_backend()
    results["fallback_order"] = list(FALLBACK_ORDER)
    results["default_is_fastest"] = fastest == results["default_backend"]
    results["load_average_after"] = os.getloadavg()

    lines = [
        "# Force-closure and ε speed",
        "",
        "Medians on this machine (2 cores shared with other jobs: timings are noisy). "
        "Grasps: random contacts on the unit sphere (2-contact ones near-antipodal), outward "
        "normals with Gaussian noise σ = 0.3, μ = 0.5, 8 cone edges. *Batched* = "
        "`force_closure_batch` time per grasp (validation, W, ranks, LPs, re-check); *single* "
        "= one `force_closure` call; *solver only* = the backend's `solve` on a prebuilt LP. "
        "*Rejected* = answers that failed graspqp's re-check (the grasp then went to the next "
        "backend). Load average (1, 5, 15 min) before the run "
        f"{', '.join(f'{v:.1f}' for v in results['load_average_before'])}, after "
        f"{', '.join(f'{v:.1f}' for v in results['load_average_after'])}: above 2 means other "
        "jobs shared the cores and the numbers are pessimistic.",
        "",
    ]
    for label, _, _ in CONFIGS:
        entry = results["configs"][label]
        lines += [
            f"## {label} ({100 * entry['force_closure_fraction']:.0f}% force closure)",
            "",
            "| backend | batched checks/s | batched µs/check | batched checks/s (CPU time) | single checks/s | solver only µs | rejected / checked |",
            "|---|---:|---:|---:|---:|---:|---:|",
        ]
        for name, row in entry["backends"].items():
            lines.append(
                f"| {name} | {row['batched_checks_per_s']:,.0f} | {row['batched_us_per_check']:.1f} | "
                f"{row['batched_cpu_checks_per_s']:,.0f} | "
                f"{row['single_checks_per_s']:,.0f} | {row['solver_only_us']:.1f} | "
                f"{row['rejected_answers']} / {row['checked']} |"
            )
        eps = entry["epsilon"]
        lines += [
            "",
            f"ε (qhull): batched {eps['batched_ms_per_grasp']:.3f} ms/grasp "
            f"({eps['batched_cpu_ms_per_grasp']:.3f} ms CPU time), single "
            f"{eps['single_ms_per_grasp']:.3f} ms (p90 {eps['single_ms_p90']:.3f} ms); statuses {eps['statuses']}.",
            "",
        ]
    default = results["default_backend"]
    default_rates = [results["configs"][label]["backends"][default]["batched_checks_per_s"] for label, _, _ in CONFIGS]
    default_cpu = [results["configs"][label]["backends"][default]["batched_cpu_checks_per_s"] for label, _, _ in CONFIGS]
    eps_ms = [results["configs"][label]["epsilon"]["batched_ms_per_grasp"] for label, _, _ in CONFIGS]
    eps_cpu = [results["configs"][label]["epsilon"]["batched_cpu_ms_per_grasp"] for label, _, _ in CONFIGS]
    lines += [
        "## Verdict",
        "",
        f"- Fastest backend with no rejected answer: **{fastest}**; coded default "
        f"(`default_closure_backend()`): **{default}** "
        f"({'the same' if results['default_is_fastest'] else 'DIFFERENT: update FALLBACK_ORDER'}).",
        f"- Default backend, batched: {min(default_rates):,.0f}–{max(default_rates):,.0f} checks/s "
        f"wall clock, {min(default_cpu):,.0f}–{max(default_cpu):,.0f} by CPU time "
        f"(target ≥ {TARGET_CHECKS_PER_SECOND:,} on one core: wall clock "
        f"{'met' if min(default_rates) >= TARGET_CHECKS_PER_SECOND else 'NOT met'}, CPU time "
        f"{'met' if min(default_cpu) >= TARGET_CHECKS_PER_SECOND else 'NOT met'}).",
        f"- ε: {min(eps_ms):.3f}–{max(eps_ms):.3f} ms per grasp wall clock, "
        f"{min(eps_cpu):.3f}–{max(eps_cpu):.3f} ms CPU time (target ≤ {TARGET_EPSILON_MS} ms: wall clock "
        f"{'met' if max(eps_ms) <= TARGET_EPSILON_MS else 'NOT met'}, CPU time "
        f"{'met' if max(eps_cpu) <= TARGET_EPSILON_MS else 'NOT met'}). Nearly all of it is qhull "
        "building the 6-D hull (for 3 hard contacts about 490 facets at ~2.5 µs each); graspqp "
        "already asks qhull for no pre-merging (`Q0`, with the defaults as a retry), which is "
        "about 3x faster than qhull's default here with the same ε to 1e-13. Calling qhull's "
        "private `_Qhull` directly saved only ~15%, so it is not done.",
        "- *Single* calls pay numpy's per-call overhead (validation, two Gram eigenvalue "
        "ranks, the re-check: ~30 small numpy calls of a few µs each on this machine); "
        "evaluate many grasps with the batch API.",
    ]
    json_path, md_path = write_results("perf_closure", results, "\n".join(lines))
    print(f"wrote {json_path} and {md_path}")


if __name__ == "__main__":
    main()
