"""Trial seeds depend on (base seed, object id, trial) only."""

from __future__ import annotations

from graspqp.dataset.seeds import trial_chunks, trial_seed


def test_seeds_are_stable_distinct_and_non_negative() -> None:
    seeds = {trial_seed(0, name, trial) for name in ("a", "b") for trial in range(100)}
    assert len(seeds) == 200 and all(0 <= seed < 2**63 for seed in seeds)
    # A fixed value: the seed must never change between processes, machines or releases.
    assert trial_seed(0, "sphere-0.05", 0) == trial_seed(0, "sphere-0.05", 0) == 3740732477547543930
    assert trial_seed(1, "a", 0) != trial_seed(0, "a", 0)


def test_chunks_cover_every_trial_once_in_order() -> None:
    assert [list(chunk) for chunk in trial_chunks(5, 2)] == [[0, 1], [2, 3], [4]]
