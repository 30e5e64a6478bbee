"""Optional dependencies, imported on first use with an error that names the extra."""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import ExtraNotInstalled


def _require(module: str, package: str, extra: str, purpose: str) -> ModuleType:
    try:
        return importlib.import_module(module)
    except ImportError:
        raise ExtraNotInstalled(package, extra, purpose) from None


def require_pyarrow() -> ModuleType:
    """``pyarrow``, with ``pyarrow.parquet`` loaded (``pa.parquet.write_table``...).

    Raises:
        ExtraNotInstalled: pyarrow is missing (``pip install 'graspqp[dataset]'``).
    """
    _require("pyarrow.parquet", "pyarrow", "dataset", "writing or reading a grasp dataset (Parquet)")
    return importlib.import_module("pyarrow")


def require_ray() -> ModuleType:
    """The ``ray`` module.

    Raises:
        ExtraNotInstalled: ray is missing (``pip install 'graspqp[ray]'``).
    """
    return _require("ray", "ray", "ray", "--engine ray")
