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
from typing import Any

from graspqp.bench import CORE_LAWS, experiment1_speed, law_evaluation, measure_offset_scaling, write_results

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
        "experiment1": experiment1_speed(args.naive_starts, repeats=3),
        "offset_query": offset_queries(),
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
