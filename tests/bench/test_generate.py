"""Problem sets generated on the fly, without the repository's data."""

from __future__ import annotations

from graspqp.bench import generate_problem_sets


def test_generated_problem_sets_are_real_step_problems():
    sets = generate_problem_sets(seed=1, count=8, trials=1, max_steps=200)
    roll = sets["towel_roll"]
    assert 0 < len(roll.problems) <= 8 and all(p.n == 7 and p.n_ineq > 0 for p in roll.problems)
    assert len(sets["experiment1"].problems) == 8 and all(p.n == 6 for p in sets["experiment1"].problems)
    assert sets["experiment1"].grasp_sets()[0].points.shape == (3, 2, 3)
