"""Speed of the core: one law evaluation, offset-surface queries, and the whole of Experiment 1.

Measures, on this machine, medians of:

1. one law evaluation for two contacts (residuals + Jacobians + law, from a surface
   query already made), per law, unbatched (B = 1) and per grasp in a batch of 100;
1b. one whole free-contact refinement step on Experiment 1's ellipsoid (``gq.refine`` at B = 1,
   ``refine_batch`` at B = 100), through the compiled loop and the numpy loop in one run
   (:func:`graspqp.bench.free_step_speed`), and the compiled loop's one-off costs;
2. one warm-started ``OffsetSurface`` query per contact on meshes of 1k to 250k faces
   (:func:`graspqp.bench.measure_offset_scaling`, as ``benchmarks/perf_offset.py`` measures it);
3. the whole of Experiment 1 (100 starts x 3 laws, vectorized), against a plain
   per-point numpy loop of the same maths (run on a few starts and scaled up, said so);
4. cold start: ``mesh-grasp --help`` and the time to the first step on the bundled mustard
   bottle, with the disk cache of offset tables off, empty and warm (:func:`graspqp.bench.cold_start`).

Writes ``benchmarks/results/perf_core.json`` and ``.md``.
Run: ``python benchmarks/perf_core.py`` (about two minutes on 2 idle cores; ``--quick`` for a smoke run).
"""

from __future__ import annotations

import argparse
from typing import Any

from graspqp.bench import (
    COLD_START_TARGETS,
    CORE_LAWS,
    FREE_STEP_TARGETS,
    cold_start,
    experiment1_speed,
    first_use_costs,
    free_step_speed,
    law_evaluation,
    measure_offset_scaling,
    write_results,
)


def offset_queries() -> dict[str, Any] | None:
    try:
        return measure_offset_scaling(quick=True)
    except ImportError as error:  # trimesh or FCL missing
        return {"unavailable": str(error)}


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=400)
    parser.add_argument("--naive-starts", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="fewer repeats (a smoke run)")
    args = parser.parse_args(argv)
    if args.quick:
        args.repeats, args.naive_starts = 40, 1
    data = {
        "law_evaluation": law_evaluation(args.repeats),
        "free_step": free_step_speed(5 if args.quick else 20, rounds=1 if args.quick else 3),
        "free_step_first_use": first_use_costs(),
        "experiment1": experiment1_speed(args.naive_starts, repeats=1 if args.quick else 3),
        "offset_query": offset_queries(),
        "cold_start": cold_start(1 if args.quick else 5),
    }
    write_results("perf_core", data, _markdown(data))
    return data


def _markdown(data: dict[str, Any]) -> str:
    laws = data["law_evaluation"]
    rows = ["| law | one evaluation, B = 1 (µs) | per grasp, B = 100 (µs) |", "|---|---|---|"]
    for name in CORE_LAWS:
        rows.append(f"| {name} | {laws[name]['single_us']:.1f} | {laws[name]['per_grasp_in_batch_of_100_us']:.2f} |")
    experiment = data["experiment1"]
    offset = data["offset_query"]
    if offset and "rows" in offset:
        offset_text = "\n".join(offset["rows"])
    else:
        offset_text = f"not measured: {offset}"
    return f"""# Core speed

{_free_step_markdown(data)}

{_cold_start_markdown(data["cold_start"])}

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


def _free_step_markdown(data: dict[str, Any]) -> str:
    step, first = data["free_step"], data["free_step_first_use"]
    single, batch = FREE_STEP_TARGETS["single"], FREE_STEP_TARGETS["batch"]
    rows = ["| law | path | B = 1, µs/step (CPU / wall) | B = 100, µs/trial-step (CPU / wall) | steps B = 1 / B = 100 |",
            "|---|---|---|---|---|"]
    for law, row in step["laws"].items():
        for path in ("compiled", "numpy"):
            rows.append(f"| {law} | {path} | {row[f'{path}_single_cpu_us']:.2f} / {row[f'{path}_single_wall_us']:.2f} | "
                        f"{row[f'{path}_batch_cpu_us']:.3f} / {row[f'{path}_batch_wall_us']:.3f} | "
                        f"{row[f'{path}_single_steps']} / {row[f'{path}_batch_steps']} |")
        rows.append(f"| {law} | numpy / compiled (CPU) | {row['single_speedup_cpu']:.0f}x | {row['batch_speedup_cpu']:.0f}x | |")
    closure = ", ".join(f"{law} {row['compiled_single_with_closure_cpu_us']:.1f}" for law, row in step["laws"].items())
    cached, empty, plain = first["cached_kernels"], first["empty_kernel_cache"], first["numpy_loop"]
    return f"""## One free-contact step on Experiment 1's ellipsoid (targets: ≤ {single:g} µs/step at B = 1, ≤ {batch:g} µs/trial-step at B = 100)

`gq.refine` of {step['single_starts']} starts one by one (B = 1; total time / total steps) and `refine_batch` of
all 100 (B = 100), `closure=None`, compiled loop (numba, `graspqp.refinement.compiled_free`) and the numpy loop
(`GRASPQP_NO_JIT=1`) alternating in one run; medians of the rounds. JIT available: {step['jit_available']}.

{chr(10).join(rows)}

With the default closure verdict at the end of each refine (B = 1, compiled, CPU µs per step): {closure}.

One-off costs in a fresh process (s): with the kernels cached, import {cached['import_seconds']:.2f}, first refine
{cached['first_refine_seconds']:.2f} (numba import and kernel load), second {cached['second_refine_seconds']:.3f};
into an empty kernel cache (compiling, once per install) first refine {empty['first_refine_seconds']:.1f};
numpy loop (`GRASPQP_NO_JIT=1`) first refine {plain['first_refine_seconds']:.2f}, second {plain['second_refine_seconds']:.3f}."""


def _cold_start_markdown(cold: dict[str, Any]) -> str:
    rows = ["| table cache | imports (s) | load_surface (s) | first step (s) | time to first step (s) |", "|---|---|---|---|---|"]
    for label, key in (("off", "cache_off"), ("empty (built, written)", "cache_empty"), ("warm (read)", "cache_warm")):
        row = cold["mustard_bottle"][key]
        cells = [f"{row[f'{part}_cpu_seconds']:.3f} / {row[f'{part}_seconds']:.3f}"
                 for part in ("import", "load", "first_step", "time_to_first_step")]
        rows.append(f"| {label} | {cells[0]} | {cells[1]} | {cells[2]} | **{cells[3]}** |")
    return f"""## Cold start (targets: `mesh-grasp --help` ≤ {COLD_START_TARGETS['help']:g} s; time to first step ≤ {COLD_START_TARGETS['first_step']:g} s)

`mesh-grasp --help`: **{cold['help_seconds_median']:.2f} s** wall, {cold['help_cpu_seconds_median']:.2f} s CPU
(medians of {cold['repeats']} fresh processes of `{cold.get('help_command', 'python -m graspqp.app.cli --help')}`).

Bundled mustard bottle (16,380 faces), fresh processes, medians of {cold['repeats']}, CPU / wall seconds: time to
first step = `load_surface` (load, repair check, offset tables, BVH) + the first refinement step.

{chr(10).join(rows)}"""


if __name__ == "__main__":
    main()
