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


def test_the_summary_line_names_the_best_trial_only_when_one_is_force_closure() -> None:
    summary = {"trials": 4, "converged": 3, "median_steps": 97.5, "force_closure": 2, "force_closure_initial": 1,
               "best_trial": 2, "best_epsilon": 0.0484, "wall_time": 1.234}
    assert summary_line(summary, "soft", 0.5) == (
        "3/4 converged (median 97.5 steps); force closure (soft, mu=0.5): 2/4, 1/4 at the start; "
        "best eps 0.0484 (trial 2)  [1.23 s]"
    )
    summary.update(best_trial=None, best_epsilon=None, force_closure=0)
    assert "best eps" not in summary_line(summary, "hard", 0.3) and "(hard, mu=0.3): 0/4" in summary_line(summary, "hard", 0.3)
