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
from typing import Any

from graspqp.bench import CLOSURE_CONFIGS as CONFIGS
from graspqp.bench import closure_speed, write_results

TARGET_CHECKS_PER_SECOND = 10_000
TARGET_EPSILON_MS = 1.0


def markdown(results: dict[str, Any]) -> str:
    fastest = results["fastest_passing_backend"]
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
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small batches (smoke run)")
    args = parser.parse_args()
    results = closure_speed(quick=args.quick, progress=lambda line: print(line, flush=True))
    json_path, md_path = write_results("perf_closure", results, markdown(results))
    print(f"wrote {json_path} and {md_path}")


if __name__ == "__main__":
    main()
