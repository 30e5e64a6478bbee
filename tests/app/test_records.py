"""Report records: the summary over trials and the solver-failure message."""

from __future__ import annotations

from typing import Any

from graspqp.app.records import best_trial, failed_trials, median, summary_record


def _record(index: int, converged: bool, steps: int, closed: bool, epsilon: float, start_closed: bool = False, status: str = "") -> dict[str, Any]:
    return {
        "index": index,
        "converged": converged,
        "status": status or ("converged" if converged else "max_steps"),
        "steps": steps,
        "initial": {"closure": {"is_force_closure": start_closed}},
        "final": {"closure": {"is_force_closure": closed}, "quality": {"epsilon": epsilon}},
        "details": {},
    }


def test_the_summary_counts_trials_and_picks_the_best_converged_force_closure_trial() -> None:
    records = [
        _record(0, True, 90, True, 0.04, start_closed=True),
        _record(1, False, 400, False, 0.0),
        _record(2, True, 110, True, 0.05),
    ]
    summary = summary_record(records, 1.5)
    assert summary == {
        "trials": 3, "converged": 2, "force_closure_initial": 1, "force_closure": 2, "median_steps": 110.0,
        "median_epsilon": 0.04,
        "converged_trials": {"trials": 2, "force_closure": 2, "median_steps": 100.0, "median_epsilon": 0.045},
        "not_converged_trials": {"trials": 1, "force_closure": 0, "median_steps": 400.0, "median_epsilon": 0.0},
        "best_trial": 2, "best_epsilon": 0.05, "wall_time": 1.5,
    }
    none_closed = summary_record([_record(0, False, 400, False, 0.0)], 0.1)
    assert none_closed["best_trial"] is None and none_closed["best_epsilon"] is None
    assert median([]) is None


def test_a_trial_that_did_not_converge_is_never_the_best_grasp() -> None:
    records = [_record(0, False, 400, True, 0.09), _record(1, True, 120, True, 0.03), _record(2, True, 80, False, 0.0)]
    assert best_trial(records)["index"] == 1
    summary = summary_record(records, 0.2)
    assert (summary["best_trial"], summary["best_epsilon"]) == (1, 0.03)
    assert summary["force_closure"] == 2 and summary["not_converged_trials"]["force_closure"] == 1
    assert summary_record(records[:1], 0.1)["best_trial"] is None  # force closure, but not converged
    assert best_trial(records[2:]) is None  # converged, but not force closure


def test_failed_trials_name_the_stopped_trials_and_the_first_message() -> None:
    assert failed_trials([_record(0, True, 90, True, 0.04)]) is None
    stopped = [_record(0, False, 10, False, 0.0, status="solver_failed"), _record(1, False, 4, False, 0.0, status="solver_failed")]
    stopped[0]["details"]["message"] = "every backend's answer failed the re-check"
    assert failed_trials(stopped) == ([0, 1], "every backend's answer failed the re-check")
    assert failed_trials(stopped[1:]) == ([1], "no backend solved a step QP")
