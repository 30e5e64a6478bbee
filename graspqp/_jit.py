"""The one switch of graspqp's optional numba kernels, and their compilation.

Every compiled kernel (the collision rows' plane kernels in :mod:`graspqp.limits`, the
free-contact loop in :mod:`graspqp.refinement.compiled_free`) has a numpy twin that gives
the same answers (tested to 1e-12 on recorded inputs). The twins run when numba is not
installed or when the environment variable ``GRASPQP_NO_JIT`` is set to anything but ""
or "0". numba is imported lazily, at the first kernel a run needs, so ``import graspqp``
and the CLI stay fast; ``cache=True`` compiles each kernel once per machine.
"""

from __future__ import annotations

import os
from typing import Any, Callable

__all__ = ["JIT_SWITCH", "compiled", "jit_disabled", "numba_enabled"]

#: Set this environment variable to anything but "" or "0" to run the numpy twins even with numba installed.
JIT_SWITCH = "GRASPQP_NO_JIT"

_COMPILED: dict[Callable[..., Any], Callable[..., Any]] = {}


def jit_disabled() -> bool:
    """Whether the user switched the compiled kernels off (``GRASPQP_NO_JIT``)."""
    return os.environ.get(JIT_SWITCH, "").strip() not in ("", "0")


def numba_enabled() -> bool:
    """Whether compiled kernels are in use: numba importable and not switched off."""
    if jit_disabled():
        return False
    try:
        import numba  # noqa: F401  (lazy: ~0.4 s, paid only when a kernel is first needed)
    except ImportError:
        return False
    return True


def _fused_multiply_add() -> Any:
    """A numba intrinsic for LLVM's fma: a·b + c with one rounding (made on first use)."""
    if "fma" not in _INTRINSICS:
        from llvmlite import ir
        from numba.core import types
        from numba.extending import intrinsic

        @intrinsic
        def fma(typing_context, a, b, c):  # noqa: ARG001  (numba's intrinsic signature)
            signature = types.float64(types.float64, types.float64, types.float64)

            def codegen(context, builder, sig, args):  # noqa: ARG001
                double = ir.DoubleType()
                function = builder.module.declare_intrinsic("llvm.fma", [double],
                                                            ir.FunctionType(double, [double, double, double]))
                return builder.call(function, args)

            return signature, codegen

        _INTRINSICS["fma"] = fma
    return _INTRINSICS["fma"]


_INTRINSICS: dict[str, Any] = {}


def compiled(function: Callable[..., Any], helpers: tuple[Callable[..., Any], ...] = ()) -> Callable[..., Any] | None:
    """``function`` compiled by ``numba.njit(cache=True)``, or None without numba (or switched off).

    Callers resolve their kernels once (at construction), so the switch is read then.
    ``helpers`` are plain functions the kernel calls: each is compiled too and replaces its
    plain self among the kernel module's globals (nopython code calls only compiled code).
    A module global named ``fma`` (a plain a·b + c) becomes LLVM's fused multiply-add, so
    that kernels can round as OpenBLAS's matrix products do (one rounding per term).
    """
    if not numba_enabled():
        return None
    if function in _COMPILED:
        return _COMPILED[function]
    import numba

    if "fma" in function.__globals__:
        function.__globals__["fma"] = _fused_multiply_add()
    for helper in helpers:
        if not isinstance(function.__globals__.get(helper.__name__), numba.core.registry.CPUDispatcher):
            function.__globals__[helper.__name__] = numba.njit(cache=True, nogil=True)(helper)
    kernel = numba.njit(cache=True, nogil=True)(function)
    _COMPILED[function] = kernel
    return kernel
