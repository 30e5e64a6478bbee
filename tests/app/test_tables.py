"""The printed tables and lines: one row per trial, the summary line, ε's format."""

from __future__ import annotations

from graspqp.app.tables import format_epsilon, summary_line


def test_refine_prints_one_row_per_trial_and_a_summary_without_a_progress_bar_off_a_terminal(towel_roll_run) -> None:
    result, report, _ = towel_roll_run
    lines = result.stdout.splitlines()
    header = next(i for i, line in enumerate(lines) if line.lstrip().startswith("trial"))
    rows = lines[header + 1 : header + 1 + len(report["trials"])]
    for trial, row in zip(report["trials"], rows):
        fields = row.split()
        assert int(fields[0]) == trial["index"] and int(fields[2]) == trial["steps"]
        assert fields[1] == ("yes" if trial["converged"] else "no")
    summary = report["summary"]
    assert any(line.startswith(f"{summary['converged']}/3 converged") for line in lines)
    assert "\r" not in result.stderr  # stderr is a pipe here: no progress bar


def test_epsilon_has_four_decimals_or_an_exponent() -> None:
    assert [format_epsilon(v) for v in (0.0, 0.04971, 1e-4, 3.2e-6)] == ["0", "0.0497", "0.0001", "3.2e-06"]


def test_the_summary_line_counts_converged_trials_apart_and_names_the_best_grasp_or_why_there_is_none() -> None:
    summary = {"trials": 4, "converged": 3, "median_steps": 97.5, "force_closure": 2, "force_closure_initial": 1,
               "converged_trials": {"trials": 3, "force_closure": 2, "median_steps": 90.0, "median_epsilon": 0.04},
               "not_converged_trials": {"trials": 1, "force_closure": 0, "median_steps": 2000.0, "median_epsilon": 0.0},
               "best_trial": 2, "best_epsilon": 0.0484, "wall_time": 1.234}
    assert summary_line(summary, "soft", 0.5) == (
        "3/4 converged (median 90 steps; 1 not converged, median 2000 steps); force closure (soft, mu=0.5): 2/4 "
        "(2 converged, 0 not converged), 1/4 at the start; best eps 0.0484 (trial 2)  [1.23 s]"
    )
    summary.update(best_trial=None, best_epsilon=None, force_closure=0)
    summary["converged_trials"]["force_closure"] = 0
    line = summary_line(summary, "hard", 0.3)
    assert "best eps" not in line and "(hard, mu=0.3): 0/4" in line
    assert "; no best grasp: none of the 3 converged trials is force closure  [" in line
    summary.update(converged=0, converged_trials={"trials": 0, "force_closure": 0, "median_steps": None, "median_epsilon": None},
                   not_converged_trials={"trials": 4, "force_closure": 1, "median_steps": 2000.0, "median_epsilon": 0.0},
                   force_closure=1)
    assert summary_line(summary, "soft", 0.5) == (
        "0/4 converged (4 not converged, median 2000 steps); force closure (soft, mu=0.5): 1/4 "
        "(0 converged, 1 not converged), 1/4 at the start; no best grasp: none of the 4 trials converged  [1.23 s]"
    )
