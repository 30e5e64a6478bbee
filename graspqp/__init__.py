"""graspqp: null-space grasp control (Platt, Fagg, Grupen 2010) with every step a QP.

Two or three fingertip contacts slide over an object using only local surface normals
(and curvature where known), following the gradients of the unit frictionless force and
moment residuals until they reach unit frictionless equilibrium, which is force closure.

Quick start::

    import graspqp as gq
    surface = gq.Ellipsoid([1.0, 2.0, 3.0])
    result = gq.refine(surface, initial=surface.sample(2, rng=0), law="exact")
    result.converged, result.points, result.history[-1]
    result.closure.is_force_closure, result.quality.epsilon   # soft contacts, μ = 0.5
"""

from .closure import (
    ForceClosureResult,
    QualityResult,
    ferrari_canny,
    ferrari_canny_batch,
    force_closure,
    force_closure_batch,
)
from .errors import (
    GraspQPError,
    InvalidInputError,
    MeshError,
    NoSolutionFound,
    SolverNotAvailable,
    UnknownNameError,
)
from .laws import LAWS, ApproximateNullSpace, ExactNullSpace, ForceResidual, Law, MomentResidual, Switching, get_law
from .refine import ClosureSettings, RefineResult, refine, refine_batch
from .residuals import Residuals, compute_residuals, force_residual, moment_residual
from .surfaces import Box, Cylinder, Ellipsoid, Sphere, Surface, SurfacePoint

__version__ = "0.1.0"

__all__ = [
    "ApproximateNullSpace",
    "ClosureSettings",
    "ForceClosureResult",
    "QualityResult",
    "ferrari_canny",
    "ferrari_canny_batch",
    "force_closure",
    "force_closure_batch",
    "Box",
    "Cylinder",
    "Ellipsoid",
    "ExactNullSpace",
    "ForceResidual",
    "GraspQPError",
    "InvalidInputError",
    "LAWS",
    "Law",
    "MeshError",
    "MomentResidual",
    "NoSolutionFound",
    "RefineResult",
    "Residuals",
    "SolverNotAvailable",
    "Sphere",
    "Surface",
    "SurfacePoint",
    "Switching",
    "UnknownNameError",
    "compute_residuals",
    "force_residual",
    "get_law",
    "moment_residual",
    "refine",
    "refine_batch",
]
