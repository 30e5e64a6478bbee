"""Optional numba compilation of the collision limits' hot loops, with a numpy fallback.

The kernels of :mod:`graspqp.limits.plane_kernels` are plain Python loops that numba
compiles (``cache=True``: compiled once per machine into ``__pycache__``, then loaded).
numba is imported lazily, at the first call of a compiled kernel, so ``import graspqp`` and
the CLI stay fast. Without numba (not installed, or ``GRASPQP_NUMBA=0`` in the
environment) :func:`compiled` returns None and callers use their numpy twins, which give
the same answers (tested to 1e-12 on recorded inputs) at numpy's speed.
"""

from __future__ import annotations

import os
from typing import Any, Callable

__all__ = ["NUMBA_SWITCH", "compiled", "numba_enabled"]

#: Set this environment variable to ``0`` to use the numpy twins even with numba installed.
NUMBA_SWITCH = "GRASPQP_NUMBA"

_COMPILED: dict[Callable[..., Any], Callable[..., Any]] = {}


def numba_enabled() -> bool:
    """Whether compiled kernels are in use: numba importable and not switched off."""
    if os.environ.get(NUMBA_SWITCH, "1").strip() == "0":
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
