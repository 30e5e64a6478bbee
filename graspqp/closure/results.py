"""Result objects of the force-closure test and of ε (frozen; statuses, never sentinels)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..optim.solution import LPResiduals

__all__ = [
    "CLOSURE_STATUSES",
    "QUALITY_STATUSES",
    "ForceClosureResult",
    "ForceClosureBatch",
    "QualityResult",
    "QualityBatch",
]

CLOSURE_STATUSES = {
    "force_closure": "rank W = 6 and t* > 0: force closure",
    "rank_deficient": "rank W < 6: some wrench direction cannot be resisted",
    "margin_not_positive": "rank W = 6 but t* <= margin tolerance: the origin is not inside conv W",
    "lp_infeasible": "no λ with W λ = 0, 1ᵀλ = 1: all primitive wrenches lie on a hyperplane missing the origin",
}
"""Every :attr:`ForceClosureResult.status` and what it means."""

QUALITY_STATUSES = {
    "ok": "the origin is inside conv W; epsilon is its distance to the boundary",
    "not_force_closure": "the origin is outside or on the boundary of conv W; epsilon = 0",
    "degenerate_hull": "rank W < 6 (or qhull found the points flat): conv W has no interior; epsilon = 0",
}
"""Every :attr:`QualityResult.status` and what it means."""


@dataclass(frozen=True)
class ForceClosureResult:
    """Verdict of the force-closure test for one grasp.

    Attributes:
        is_force_closure: rank W = 6 and margin > margin tolerance.
        margin: t* = max min λ over W λ = 0, 1ᵀλ = 1 (certified by the re-check), at most
            1/M; −inf when that set is empty (status "lp_infeasible").
        rank: rank of W (relative tolerance :data:`graspqp.closure.lp.RANK_RTOL`).
        solver: backend whose answer passed the re-check (None when no LP was needed).
        residuals: re-check residuals of the accepted answer (None when no LP was needed).
        status: one of :data:`CLOSURE_STATUSES`.
        message: one human-readable line.
    """

    is_force_closure: bool
    margin: float
    rank: int
    solver: str | None
    residuals: LPResiduals | None
    status: str
    message: str

    def __bool__(self) -> bool:
        return self.is_force_closure


@dataclass(frozen=True)
class ForceClosureBatch:
    """Verdicts for B grasps as arrays; ``batch[i]`` is the :class:`ForceClosureResult` of grasp i.

    Attributes:
        is_force_closure: (B,) bool.
        margin: (B,) t* (−inf where infeasible).
        rank: (B,) int.
        solver: B backend names (None where no LP was needed).
        residuals: (B, 6) re-check residuals (NaN where no LP was needed), columns as
            :data:`graspqp.optim.solution.RESIDUAL_NAMES`.
        status: B statuses.
    """

    is_force_closure: NDArray[np.bool_]
    margin: NDArray[np.float64]
    rank: NDArray[np.int64]
    solver: tuple[str | None, ...]
    residuals: NDArray[np.float64]
    status: tuple[str, ...]

    def __len__(self) -> int:
        return int(self.margin.shape[0])

    def __getitem__(self, index: int) -> ForceClosureResult:
        row = self.residuals[index]
        status = self.status[index]
        return ForceClosureResult(
            is_force_closure=bool(self.is_force_closure[index]),
            margin=float(self.margin[index]),
            rank=int(self.rank[index]),
            solver=self.solver[index],
            residuals=None if np.isnan(row).all() else LPResiduals.from_row(row),
            status=status,
            message=f"{CLOSURE_STATUSES[status]} (rank {int(self.rank[index])}, "
            f"t* = {float(self.margin[index]):.6g})",
        )

    @property
    def fraction(self) -> float:
        """Fraction of the grasps that are force closure."""
        return float(np.mean(self.is_force_closure)) if len(self) else 0.0


@dataclass(frozen=True)
class QualityResult:
    """Ferrari–Canny ε of one grasp (L1 grasp wrench space).

    Attributes:
        epsilon: distance from the origin to the boundary of conv W when the origin is
            inside (status "ok"), else 0.0. Dimensionless (torques over L).
        status: one of :data:`QUALITY_STATUSES`.
        rank: rank of W.
        facets: number of hull facets (0 when no hull was built).
        message: one human-readable line.
    """

    epsilon: float
    status: str
    rank: int
    facets: int
    message: str


@dataclass(frozen=True)
class QualityBatch:
    """ε for B grasps as arrays; ``batch[i]`` is the :class:`QualityResult` of grasp i."""

    epsilon: NDArray[np.float64]
    status: tuple[str, ...]
    rank: NDArray[np.int64]
    facets: NDArray[np.int64]
    messages: tuple[str, ...]

    def __len__(self) -> int:
        return int(self.epsilon.shape[0])

    def __getitem__(self, index: int) -> QualityResult:
        return QualityResult(
            epsilon=float(self.epsilon[index]),
            status=self.status[index],
            rank=int(self.rank[index]),
            facets=int(self.facets[index]),
            message=self.messages[index],
        )
