r"""Staying feasible: the two-phase relaxation of rows violated at the start of a step.

Joint and step limits always admit Δq = 0 (:mod:`graspqp.limits.base`), and so does every
other row with h ≥ 0. Only rows with h < 0 — an aperture or collision limit already
violated (by more than :data:`~graspqp.step.build.MET_TOLERANCE` = 1e-9 m) — can make the
step QP infeasible. Those rows (``StepMetadata.soft_rows``) are relaxed in two phases
(lexicographic, no big penalty weights):

1. the *relaxation* QP (:func:`build_relaxation`) finds the smallest violations s* ≥ 0,

       minimise ½‖s‖² + ½ ε (Δqᵀ P Δq + 2 qᵀ Δq)   s.t.  G_soft Δq − s ≤ h_soft,
                                                      the other rows and bounds,

   (ε = ``StepSettings.relaxation_weight``, 1e-3: among the least-violating steps, prefer
   the one that tracks the law);
2. the step QP with those rows moved to h_soft + s* (:func:`relaxed_step`), which is
   feasible by construction, is solved as usual.

So a violated limit gives way exactly as much as the step limits force it to, and the QP
moves as far back towards it as it can; the step reports each relaxed row's s* as slack.
(A single QP with penalized slack variables does the same in one solve, but the penalty
must dominate every multiplier, and such large weights make graspqp's relative optimality
re-check accept answers that are loose in the cheap directions: measured 0.5-10 %
objective errors from interior-point backends on recorded towel-roll steps.)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._validate import as_instance, as_vector
from ..errors import InvalidInputError
from ..optim import QPProblem, SlackMap, soften
from .build import StepMetadata

__all__ = ["build_relaxation", "relaxed_step"]


def build_relaxation(problem: QPProblem, metadata: StepMetadata) -> tuple[QPProblem, SlackMap]:
    """Phase 1 for a step with violated rows: the smallest violations s* (module docstring).

    Returns:
        (the relaxation QP over (Δq, s), the :class:`~graspqp.optim.SlackMap` that reads s).

    Raises:
        InvalidInputError: the step has no violated rows, or the arguments are not a QPProblem and its StepMetadata.
    """
    as_instance(problem, QPProblem, "problem")
    as_instance(metadata, StepMetadata, "metadata")
    if not metadata.soft_rows:
        raise InvalidInputError("this step has no violated rows to relax", "metadata")
    weight = metadata.settings.relaxation_weight
    scaled = problem.replace(P=weight * problem.P, q=weight * problem.q)
    return soften(scaled, list(metadata.soft_rows), penalty=1.0)


def relaxed_step(problem: QPProblem, metadata: StepMetadata, slack: ArrayLike) -> QPProblem:
    """Phase 2: the step QP with each violated row moved out by its s*.

    h_i ← h_i + s*_i + 1e-12 + 1e-9 s*_i for every relaxed row i (the small extra keeps the
    moved row feasible after rounding).

    Raises:
        InvalidInputError: not a QPProblem and its StepMetadata, or s* not a finite vector of one entry per relaxed row.
    """
    as_instance(problem, QPProblem, "problem")
    as_instance(metadata, StepMetadata, "metadata")
    amounts = np.maximum(as_vector(slack, "slack", len(metadata.soft_rows)), 0.0)
    h = problem.h.copy()
    rows = list(metadata.soft_rows)
    h[rows] += amounts + 1e-12 + 1e-9 * amounts
    return problem.replace(h=h)
