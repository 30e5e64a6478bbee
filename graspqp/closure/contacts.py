"""Contact models: which forces (and torsional moments) one fingertip contact can apply.

Conventions (the package's, used by every closure function):

* ``normal`` n̂ is the **outward** unit surface normal; a contact pushes on the object, so
  its normal force is along **−n̂**.
* ``(t₁, t₂, n̂)`` is an orthonormal right-handed frame (t₁ × t₂ = n̂). When no tangent is
  given, :func:`graspqp.surfaces.base.tangent_frame` picks one. The frame only sets the
  *phase* of the linearised cone: rotating t₁ by an angle about n̂ is the same as adding
  that angle to ``phase``.

Each model describes the set of contact wrenches it can apply as the cone spanned by a few
**generators** (force f, torsional moment τ about n̂, in newton-metres per newton of
normal force). The wrench of a generator about a reference point c is
``(f, (p − c) × f + τ n̂)``; :mod:`graspqp.closure.wrench` stacks them into W.

Hard finger (point contact with Coulomb friction, coefficient μ ≥ 0): the friction cone
{f : ‖f_t‖ ≤ μ f_n} is replaced by the inscribed polyhedral cone with ``edges`` = m edges::

    f_j = −n̂ + μ (cos θ_j t₁ + sin θ_j t₂),   θ_j = phase + 2π j / m,   j = 0 … m−1

(not normalised: every edge carries unit normal force). The linearised cone is *inside*
the true cone: in a tangent direction φ it reaches μ·cos(π/m) / cos(φ − φ_mid) where φ_mid
is the middle of the nearest cone face, i.e. between μ cos(π/m) (face middles) and μ (at
the edges). With μ = 0 every edge is −n̂ (a frictionless contact).

Soft finger (hard finger plus torsional friction γ about the normal): the generators are
the m hard-finger edges (τ = 0) and two pure-normal generators with torsion,
(f, τ) = (−n̂, +γ) and (−n̂, −γ). Their cone is {‖f_t‖/μ + |τ|/γ ≤ f_n} linearised — a
conservative (linear) coupling of tangential and torsional friction, inside the usual
elliptic soft-finger model.

``torsion`` γ is a **length in metres**: the largest torsional moment per newton of normal
force, |τ| ≤ γ f_n (for a circular contact patch of radius a under uniform pressure,
γ = (2/3) μ a). In W the torques are divided by the characteristic length L, so the two
torsional generators enter W as ``(−n̂, ((p − c) × (−n̂) ± γ n̂) / L)``. The default,
γ = 0.1 μ L (a patch of radius 0.15 L), is proportional to μ (torsional friction *is*
friction: no friction, no torsion) and to L, so that a grasp and its scaled copy get the
same verdict and quality; give γ explicitly (scaled with the object) for a real fingertip.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np
from numpy.typing import NDArray

from .._validate import LENGTH_MAX, MAX_EDGES, MU_MAX, as_count, as_number
from .defaults import CONTACT_MODELS, DEFAULT_EDGES

__all__ = [
    "CONTACT_MODELS",
    "DEFAULT_EDGES",
    "DEFAULT_TORSION_FACTOR",
    "ContactModel",
    "HardFinger",
    "SoftFinger",
    "cone_angles",
]

DEFAULT_TORSION_FACTOR = 0.1
"""Default soft-finger torsion γ = DEFAULT_TORSION_FACTOR · μ · L (see module docstring)."""

ContactName = Literal["hard", "soft"]


def cone_angles(edges: int, phase: float = 0.0) -> NDArray[np.float64]:
    """(m,) edge angles θ_j = phase + 2π j / m of the linearised friction cone.

    ``phase`` is first reduced modulo 2π (exact in floating point), so a huge phase does
    not swallow the 2π j / m offsets and collapse the cone onto one edge.
    """
    return math.fmod(phase, 2.0 * math.pi) + (2.0 * math.pi / edges) * np.arange(edges, dtype=np.float64)


def _as_edges(edges: int) -> int:
    """m as an int, 3 <= m <= MAX_EDGES (the edges of the linearised friction cone)."""
    return as_count(edges, "edges", low=3, high=MAX_EDGES)


def _as_phase(phase: float) -> float:
    """Any finite phase in radians (reduced modulo 2π where used, :func:`cone_angles`)."""
    return as_number(phase, "phase", low=-math.inf, high=math.inf, unit="radians")


@dataclass(frozen=True)
class ContactModel(ABC):
    """Base class of contact models: the generators of the wrenches one contact can apply.

    Attributes:
        mu: Coulomb friction coefficient, 0 <= μ <= MU_MAX = 10³ (dimensionless).
        edges: number of friction-cone edges, 3 <= m <= MAX_EDGES = 64.
        phase: angle (radians, any finite value) of the first edge from t₁, about n̂.
    """

    mu: float
    edges: int = DEFAULT_EDGES
    phase: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "mu", as_number(self.mu, "mu", low=0.0, high=MU_MAX))
        object.__setattr__(self, "edges", _as_edges(self.edges))
        object.__setattr__(self, "phase", _as_phase(self.phase))

    name: ClassVar[str] = "contact"

    @property
    @abstractmethod
    def generators_per_contact(self) -> int:
        """Number g of generators (columns of W) per contact."""

    @abstractmethod
    def torsions(self, characteristic_length: NDArray[np.float64]) -> NDArray[np.float64]:
        """(B, g) torsional moment τ (metres per unit normal force) of each generator."""

    def forces(
        self, normals: NDArray[np.float64], tangent1: NDArray[np.float64], tangent2: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """(..., g, 3) generator forces for (..., 3) unit normals and tangents.

        The first m are the cone edges f_j = −n̂ + μ (cos θ_j t₁ + sin θ_j t₂); models with
        more generators append pure normal forces −n̂.
        """
        theta = cone_angles(self.edges, self.phase)
        cos_t = (self.mu * np.cos(theta))[:, None]
        sin_t = (self.mu * np.sin(theta))[:, None]
        edges = -normals[..., None, :] + cos_t * tangent1[..., None, :] + sin_t * tangent2[..., None, :]
        extra = self.generators_per_contact - self.edges
        if extra == 0:
            return edges
        normal_only = np.broadcast_to(-normals[..., None, :], normals.shape[:-1] + (extra, 3))
        return np.concatenate([edges, normal_only], axis=-2)


@dataclass(frozen=True)
class HardFinger(ContactModel):
    """Point contact with Coulomb friction: m cone edges, no torsion (g = m)."""

    name: ClassVar[str] = "hard"

    @property
    def generators_per_contact(self) -> int:
        return self.edges

    def torsions(self, characteristic_length: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.zeros((np.size(characteristic_length), self.edges))


@dataclass(frozen=True)
class SoftFinger(ContactModel):
    """Hard finger plus torsional friction |τ| <= γ f_n about n̂ (g = m + 2).

    Attributes:
        torsion: γ in metres (0 <= γ <= LENGTH_MAX = 10³), or None for the default γ = 0.1 μ L (L the characteristic
            length used for W; see the module docstring for why).
    """

    torsion: float | None = None
    name: ClassVar[str] = "soft"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.torsion is not None:
            object.__setattr__(
                self, "torsion", as_number(self.torsion, "torsion", low=0.0, high=LENGTH_MAX, unit="m")
            )

    @property
    def generators_per_contact(self) -> int:
        return self.edges + 2

    def torsion_length(self, characteristic_length: NDArray[np.float64]) -> NDArray[np.float64]:
        """(B,) γ in metres for each grasp (the default depends on its L)."""
        length = np.asarray(characteristic_length, dtype=np.float64).reshape(-1)
        if self.torsion is None:
            return DEFAULT_TORSION_FACTOR * self.mu * length
        return np.full(length.shape, self.torsion)

    def torsions(self, characteristic_length: NDArray[np.float64]) -> NDArray[np.float64]:
        gamma = self.torsion_length(characteristic_length)
        out = np.zeros((gamma.shape[0], self.generators_per_contact))
        out[:, -2] = gamma
        out[:, -1] = -gamma
        return out
