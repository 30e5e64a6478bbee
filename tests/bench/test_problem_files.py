"""Problem files: a list of QPs written as ``.npz`` and read back, labels and all."""

from __future__ import annotations

import numpy as np
import pytest

from graspqp.bench import load_problems, save_problems
from graspqp.errors import InvalidInputError
from graspqp.optim import QPProblem

from ..solvers.problems import feasible_problem, infeasible_problem


def test_problem_sets_round_trip(tmp_path):
    problems = [infeasible_problem(), feasible_problem(), QPProblem(np.eye(2), [1, 2], A=[[1.0, 1.0]], b=[0.0])]
    path = save_problems(tmp_path / "set.npz", problems, meta={"source": "test"})
    loaded, meta = load_problems(path)
    assert meta == {"source": "test"} and len(loaded) == 3
    for original, copy in zip(problems, loaded):
        for name in ("P", "q", "G", "h", "A", "b", "lb", "ub"):
            a, b = getattr(original, name), getattr(copy, name)
            assert (a is None and b is None) or np.array_equal(a, b)
        assert original.row_labels == copy.row_labels
    with pytest.raises(InvalidInputError):
        load_problems(tmp_path / "missing.npz")
