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

from .errors import (
    GraspQPError,
    GraspQPWarning,
    InvalidInputError,
    MeshError,
    NoSolutionFound,
    SolverNotAvailable,
    UnknownNameError,
)

__version__ = "0.1.0"

# Everything but the errors is loaded on first use, so that `import graspqp` (and with it
# `mesh-grasp --help`, whose package is graspqp.app) starts fast: the limits pull in FCL and
# trimesh, the closure qhull and LP solvers, the laws and surfaces numpy's linear algebra.
_LAZY = {
    **{name: "laws" for name in ("LAWS", "ApproximateNullSpace", "ExactNullSpace", "ForceResidual", "Law",
                                 "MomentResidual", "Switching", "get_law")},
    **{name: "closure.settings" for name in ("ClosureSettings",)},
    **{name: "optim" for name in ("QPCheck", "QPDuals", "QPProblem", "QPSolution", "SlackMap", "Tolerance", "soften")},
    **{name: "refinement" for name in ("RefineResult", "StepRecords", "refine", "refine_batch")},
    **{name: "residuals" for name in ("Residuals", "compute_residuals", "force_residual", "moment_residual")},
    **{name: "solvers" for name in ("QPSolver", "available_solvers", "default_solver", "make_solver", "solve_qp")},
    **{name: "surfaces" for name in ("Box", "Cylinder", "Ellipsoid", "OffsetSurface", "Sphere", "Surface", "SurfacePoint")},
    **{
        name: "closure"
        for name in (
            "ForceClosureBatch",
            "ForceClosureResult",
            "HardFinger",
            "QualityBatch",
            "QualityResult",
            "SoftFinger",
            "closure_backends",
            "default_closure_backend",
            "ferrari_canny",
            "ferrari_canny_batch",
            "ferrari_canny_from_wrench",
            "force_closure",
            "force_closure_batch",
            "force_closure_from_wrench",
            "primitive_wrench_matrix",
            "primitive_wrench_matrix_batch",
        )
    },
    **{name: "hands" for name in ("Body", "FreeContacts", "Hand", "ModelHand", "TwoFingerGripper", "barrett_hand")},
    **{
        name: "limits"
        for name in (
            "ApertureLimit",
            "CollisionLimit",
            "Constraint",
            "JointLimit",
            "Limit",
            "ObjectObstacle",
            "StepLimit",
            "TablePlane",
            "default_limits",
        )
    },
    **{name: "step" for name in ("StepSettings", "build_step", "solve_step")},
    # refine_hand(_batch): deprecated wrappers of refine(_batch)(..., hand=...), kept for one release.
    **{name: "refinement" for name in ("QPStepper", "refine_hand", "refine_hand_batch")},
    **{name: "geometry.meshes" for name in ("bundled_meshes", "load_mesh")},
    **{name: "geometry.repair" for name in ("repair_mesh",)},
    **{name: "surfaces.load" for name in ("load_surface", "parse_spec")},
    **{name: "dataset" for name in ("DatasetSettings", "read_dataset", "run_dataset")},
    # MuJoCo validation (the physics extra); importing graspqp.physics itself needs no MuJoCo.
    **{
        name: "physics"
        for name in ("DisturbanceOutcome", "PhysicsNotAvailable", "RobustnessResult", "SettleOutcome",
                     "ValidationResult", "validate", "validate_batch")
    },
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'graspqp' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))

__all__ = [
    "ApertureLimit",
    "ApproximateNullSpace",
    "Body",
    "Box",
    "ClosureSettings",
    "CollisionLimit",
    "Constraint",
    "Cylinder",
    "DisturbanceOutcome",
    "Ellipsoid",
    "ExactNullSpace",
    "ForceClosureBatch",
    "ForceClosureResult",
    "ForceResidual",
    "FreeContacts",
    "GraspQPError",
    "GraspQPWarning",
    "Hand",
    "HardFinger",
    "InvalidInputError",
    "JointLimit",
    "LAWS",
    "Law",
    "Limit",
    "MeshError",
    "MomentResidual",
    "NoSolutionFound",
    "ObjectObstacle",
    "OffsetSurface",
    "PhysicsNotAvailable",
    "QPCheck",
    "QPDuals",
    "QPProblem",
    "QPSolution",
    "QPSolver",
    "QPStepper",
    "QualityBatch",
    "QualityResult",
    "RefineResult",
    "Residuals",
    "RobustnessResult",
    "SettleOutcome",
    "SlackMap",
    "SoftFinger",
    "SolverNotAvailable",
    "Sphere",
    "StepLimit",
    "StepRecords",
    "StepSettings",
    "Surface",
    "SurfacePoint",
    "Switching",
    "TablePlane",
    "Tolerance",
    "TwoFingerGripper",
    "ModelHand",
    "barrett_hand",
    "UnknownNameError",
    "ValidationResult",
    "available_solvers",
    "build_step",
    "bundled_meshes",
    "closure_backends",
    "compute_residuals",
    "default_closure_backend",
    "default_limits",
    "default_solver",
    "ferrari_canny",
    "ferrari_canny_batch",
    "ferrari_canny_from_wrench",
    "force_closure",
    "force_closure_batch",
    "force_closure_from_wrench",
    "force_residual",
    "get_law",
    "load_mesh",
    "load_surface",
    "make_solver",
    "moment_residual",
    "parse_spec",
    "primitive_wrench_matrix",
    "primitive_wrench_matrix_batch",
    "refine",
    "refine_batch",
    "refine_hand",
    "refine_hand_batch",
    "repair_mesh",
    "soften",
    "solve_qp",
    "solve_step",
    "validate",
    "validate_batch",
]
