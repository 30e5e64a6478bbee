"""Experiment 1 of the paper, reproduced: free-floating contacts on an ellipsoid.

Platt, Fagg, Grupen (2010), Section VII-A: "a spatial ellipsoid with principle axis lengths
1, 2, and 3 using two contacts", 100 random starts, the exact, approximate (damping 0.01)
and switching (β = 0.1) null-space laws; Fig. 5 (a, b) a representative run of the three,
Fig. 5 (c) switching with β = 0.5, 0.1, 0.01 from one start.

We read 1, 2, 3 as the *semi*-axes. With graspqp's default length scale (L = the largest
semi-axis) the laws are scale free, so reading them as full axis lengths gives the same
runs scaled by 1/2 (same steps, same verdicts); ``--paper-units`` instead uses L = 1, the
paper's raw units, and is reported too.

Writes ``benchmarks/results/experiment1.json``, ``experiment1.md`` and the figures
``experiment1_fig5a.png``, ``experiment1_fig5b.png``, ``experiment1_fig5c.png``.

Run: ``python benchmarks/paper_experiment1.py`` (about 5 s on 2 cores).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from graspqp.bench import AXIS_NAMES, MOMENT_THRESHOLDS, RESULTS_DIRECTORY, closure_markdown, run_experiment1, write_results


def _figure(histories: dict[str, np.ndarray], column: int, ylabel: str, title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    styles = ["-", ":", "--", "-."]
    figure, axes = plt.subplots(figsize=(6.0, 3.6))
    for (label, history), style in zip(histories.items(), styles):
        axes.semilogy(np.maximum(history[:, column], 1e-12), style, label=label, linewidth=1.6)
    axes.set_xlabel("controller iteration")
    axes.set_ylabel(ylabel)
    axes.set_title(title)
    axes.grid(True, which="both", alpha=0.3)
    axes.legend()
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def write_figures(histories: dict[str, dict[str, np.ndarray]]) -> dict[str, str]:
    """Fig. 5 (a, b, c) as PNG files; their paths relative to the repository."""
    paths = {key: RESULTS_DIRECTORY / f"experiment1_fig5{key}.png" for key in "abc"}
    RESULTS_DIRECTORY.mkdir(parents=True, exist_ok=True)
    _figure(histories["5ab"], 0, "force residual ‖f‖", "Fig. 5(a): force residual, one run", paths["a"])
    _figure(histories["5ab"], 1, "moment residual ‖m‖ / L", "Fig. 5(b): moment residual, one run", paths["b"])
    _figure(histories["5c"], 1, "moment residual ‖m‖ / L", "Fig. 5(c): switching law, three β", paths["c"])
    return {key: str(path.relative_to(RESULTS_DIRECTORY.parent.parent)) for key, path in paths.items()}


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--paper-units", action="store_true", help="L = 1 (the paper's raw units) as the main run")
    parser.add_argument("--no-figures", action="store_true")
    args = parser.parse_args(argv)

    data, histories = run_experiment1(args.trials, args.seed, args.paper_units)
    if not args.no_figures:
        data["figures"] = write_figures(histories)
    write_results("experiment1", data, _markdown(data))
    return data


def _claims(data: dict[str, Any]) -> list[str]:
    two = data["two_contacts"]
    lines = []
    all_converged = all(summary["converged_fraction"] == 1.0 for summary in two.values())
    lines.append(
        f"- *All three controllers converge from all 100 starts*: "
        f"{'agrees' if all_converged else 'DISAGREES'} "
        f"({', '.join(name + ' ' + str(summary['converged']) + '/' + str(summary['trials']) for name, summary in two.items())})."
    )
    key = "steps_to_moment_0.01_median"
    order = sorted(two, key=lambda name: two[name][key])
    lines.append(
        f"- *Exact fastest, then approximate, then switching on the moment residual*: measured order by the "
        f"median iterations to ‖m‖/L ≤ 1e-2 is {' < '.join(f'{n} ({two[n][key]:g})' for n in order)}: "
        + ("agrees." if order == ["exact", "approximate", "switching"] else
           ("partly agrees: exact is fastest, but " + f"{order[1]} beats {order[2]} here." if order[0] == "exact"
            else "disagrees."))
    )
    force_key = "steps_to_force_0.01_median"
    force_steps = [two[name][force_key] for name in two]
    lines.append(
        f"- *Essentially the same force-residual performance*: median iterations to ‖f‖ ≤ 1e-2 are "
        f"{', '.join(f'{n} {two[n][force_key]:g}' for n in two)} "
        f"({'agrees' if max(force_steps) <= 1.3 * min(force_steps) else 'differs'})."
    )
    ends = {name: summary["end_axis_counts"][AXIS_NAMES[0]] for name, summary in two.items()}
    lines.append(
        f"- Every converged run ends on the shortest principal axis pair (the minimum of the grasp "
        f"width W): {', '.join(n + ' ' + str(c) + '/' + str(two[n]['trials']) for n, c in ends.items())}."
    )
    return lines


def _markdown(data: dict[str, Any]) -> str:
    two = data["two_contacts"]
    rows = [
        "| law | converged | steps median | steps p90 | iters to ‖m‖/L ≤ 1e-1 / 1e-2 / 1e-3 | iters to ‖f‖ ≤ 1e-2 | ended on a1 / a2 / a3 / other | wall (s) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, summary in two.items():
        counts = summary["end_axis_counts"]
        rows.append(
            f"| {name} | {summary['converged']}/{summary['trials']} | {summary['steps_median']:g} | "
            f"{summary['steps_p90']:g} | "
            + " / ".join(f"{summary[f'steps_to_moment_{t:g}_median']:g}" for t in MOMENT_THRESHOLDS)
            + f" | {summary['steps_to_force_0.01_median']:g} | "
            + " / ".join(str(counts[n]) for n in AXIS_NAMES)
            + f" / {summary['end_axis_other']} | {summary['wall_seconds']:.2f} |"
        )
    other = data["two_contacts_other_units"]
    other_rows = ["| law | converged | steps median | steps p90 | iters to ‖m‖ ≤ 1e-2 |", "|---|---|---|---|---|"]
    for name, summary in other.items():
        other_rows.append(
            f"| {name} | {summary['converged']}/{summary['trials']} | {summary['steps_median']} | "
            f"{summary['steps_p90']} | {summary['steps_to_moment_0.01_median']:g} |"
        )
    sensitivity_rows = ["| variant | converged | steps median | iters to ‖m‖/L ≤ 1e-2 |", "|---|---|---|---|"]
    for name, summary in data["sensitivity"].items():
        sensitivity_rows.append(
            f"| {name} | {summary['converged']}/{summary['trials']} | {summary['steps_median']:g} | "
            f"{summary['steps_to_moment_0.01_median']:g} |"
        )
    three_rows = ["| law | converged | steps median | max abs det(normals) | max distance of a normal line to the common point |",
                  "|---|---|---|---|---|"]
    for name, summary in data["three_contacts"].items():
        three_rows.append(
            f"| {name} | {summary['converged']}/{summary['trials']} | {summary['steps_median']} | "
            f"{summary['max_abs_det_normals']:.2e} | {summary['max_line_distance_to_common_point']:.2e} |"
        )
    closure_lines = [f"- {name}: {closure_markdown(report, data['setup']['trials'])}"
                     for name, report in data["force_closure_soft"].items()]
    setup = data["setup"]
    force_alone = data["force_law_alone"]
    figures = "\n".join(f"![Fig. 5({key})]({Path(path).name})" for key, path in data["figures"].items())
    return f"""# Experiment 1: two free contacts on an ellipsoid (paper Section VII-A)

{setup['surface']}: semi-axes 1, 2, 3 (we read the paper's "principle axis lengths" as semi-axes;
with the default length scale the laws are scale free, so full lengths would give the same runs scaled),
{setup['trials']} random starts (area-uniform, seed {setup['seed']}), {setup['length_scale']},
default step h = 0.05 (move h·L·u̇, capped at 0.05·L per contact), converged when {setup['tolerance']}.
Laws: {', '.join(setup['laws'].values())}.

## Two contacts

{chr(10).join(rows)}

Whole experiment (100 starts x 3 laws, one vectorized batch per law): **{data['total_wall_seconds_three_laws']:.2f} s** wall.

### Against the paper's claims

{chr(10).join(_claims(data))}

The force law alone (5) reaches force equilibrium (max final ‖f‖ = {force_alone['final_force_error_max']:.1e})
but not moment equilibrium (median final ‖m‖/L = {force_alone['final_moment_error_median']:.2f};
{force_alone['ended_at_a_principal_axis_pair']}/{setup['trials']} runs happen to end at a principal-axis pair).

### The other reading of the units

Same starts with the length scale switched ({'default L' if 'paper' in setup['length_scale'] else 'L = 1, the paper units'}):

{chr(10).join(other_rows)}

### Sensitivity (the paper: damping and β change the approximate/switching order)

{chr(10).join(sensitivity_rows)}

## Three contacts

At unit frictionless equilibrium three normals must be coplanar and concurrent:

{chr(10).join(three_rows)}

## Force closure of the final grasps (soft contacts, Lemma 1)

{chr(10).join(closure_lines)}

## Figures (representative run: trial {data['representative_trial']}, the median exact-law run)

{figures}

Fig. 5(c) steps to converge: {', '.join(f'{k}: {v}' for k, v in data['fig5c_steps'].items())}.
"""


if __name__ == "__main__":
    main()
