"""The scans benchmark's runner on one bundled mesh: row fields, summaries, held-out objects refused."""

from __future__ import annotations

import pytest

from graspqp.bench import HELD_OUT_SCANS, run_scans, scan_surface, scans_markdown
from graspqp.errors import InvalidInputError

ROW_FIELDS = {"trials", "statuses", "converged", "converged_fraction", "steps_median_converged", "best_force_median",
              "best_moment_median", "in_contact", "force_closure_fraction", "epsilon_median", "seconds_per_trial"}
GRIPPER_FIELDS = ROW_FIELDS | {"table_height", "penetrations", "penetrations_object", "penetrations_table",
                               "offenders", "deepest_fingertip", "held_by", "restarts", "converged_after_restart",
                               "reachable_equilibrium", "equilibrium_search", "equilibrium_census", "outcome",
                               "no_reachable_reason"}


@pytest.fixture(scope="module")
def towel_roll_run():
    written = []
    data = run_scans(["towel_roll"], trials=2, gripper_trials=2, max_steps=30, on_object=written.append)
    return data, written


def test_rows_have_every_field(towel_roll_run):
    data, written = towel_roll_run
    entry = data["objects"]["towel_roll"]
    assert set(entry["free"]) == {"exact", "approximate", "switching"}
    for row in entry["free"].values():
        assert ROW_FIELDS <= set(row)
        assert row["trials"] == 2 and sum(row["statuses"].values()) == 2
    assert GRIPPER_FIELDS <= set(entry["gripper"])
    assert entry["gripper"]["deepest_fingertip"] >= 0.0
    assert len(written) == 1  # on_object once per object
    assert {"exact", "approximate", "switching", "gripper"} <= set(data["summary"])
    assert data["summary"]["gripper"]["trials"] == 2


def test_markdown_states_targets(towel_roll_run):
    text = scans_markdown(towel_roll_run[0])
    assert "## Against the issue's targets" in text and "towel_roll" in text


@pytest.mark.parametrize("name", sorted(HELD_OUT_SCANS))
def test_held_out_objects_are_refused(name):
    with pytest.raises(InvalidInputError):
        scan_surface(name, 0.01)
    with pytest.raises(InvalidInputError):
        run_scans([name], trials=1, gripper_trials=0, max_steps=1)


def test_gripper_alone_reports_no_free_contacts():
    data = run_scans(["towel_roll"], trials=0, gripper_trials=1, max_steps=20, laws=())
    entry = data["objects"]["towel_roll"]
    assert entry["free"] == {} and entry["gripper"]["trials"] == 1
    assert entry["gripper"]["reachable_equilibrium"] is True  # the roll's side pinches
    text = scans_markdown(data)
    assert "## Free contacts" not in text and "Free ≥ 95 %" not in text and "reachable equilibrium" in text


def _gripper_row(trials, converged, outcome, reason=""):
    return {"trials": trials, "converged": converged, "converged_fraction": converged / trials,
            "steps_median_converged": 100.0 if converged else None, "seconds_per_trial": 1.0, "penetrations": 0,
            "deepest_fingertip": 0.0, "outcome": outcome, "no_reachable_reason": reason}


def test_summary_pools_the_objects_that_admit_a_reachable_equilibrium_as_well():
    from graspqp.bench import scan_summary
    from graspqp.bench.scans import NO_REACHABLE_EQUILIBRIUM

    rows = [_gripper_row(4, 4, "reachable_equilibrium"), _gripper_row(4, 3, "reachable_equilibrium"),
            _gripper_row(4, 0, NO_REACHABLE_EQUILIBRIUM, "below the table reach")]
    summary = scan_summary(rows)
    assert summary["trials"] == 12 and summary["converged"] == 7  # every object stays in the headline
    assert summary["objects_with_reachable_equilibrium"] == 2
    assert summary["trials_where_reachable"] == 8 and summary["converged_where_reachable"] == 7


def test_a_gripper_row_says_why_no_equilibrium_is_reachable():
    data = run_scans(["026_sponge"], trials=0, gripper_trials=1, max_steps=60, laws=())
    row = data["objects"]["026_sponge"]["gripper"]
    assert row["outcome"] == "no_reachable_equilibrium" and row["reachable_equilibrium"] is False
    assert row["converged"] == 0 and "below the table reach" in row["no_reachable_reason"]
    assert row["equilibrium_census"]["reachable"] == 0
    text = scans_markdown(data)
    assert "none reachable" in text and row["no_reachable_reason"] in text
