"""Grasp datasets at scale: many objects, N seeded trials each, one Parquet partition per object.

.. code-block:: python

    from graspqp.dataset import DatasetSettings, EngineOptions, run_dataset, read_dataset
    report = run_dataset(["meshes/", "ellipsoid:0.03,0.06,0.09"], "out",
                         DatasetSettings(hand="gripper", trials=50), EngineOptions(workers=2))
    table = read_dataset("out")          # a pyarrow.Table, one row per trial

The command is ``mesh-grasp dataset INPUTS... --out DIR`` (docs/dataset.md). Needs the
``dataset`` extra (pyarrow); ``--engine ray`` the ``ray`` extra.

Modules, down the data flow: ``inputs`` (INPUTS → objects), ``settings``, ``seeds``,
``trials`` (the one adapter to the rest of graspqp), ``schema`` (the Parquet columns),
``worker`` (a unit of work), ``engines`` (local pool, Ray), ``store`` (partitions,
manifest file, lock), ``summary``, ``manifest``, ``progress``, ``run`` (the driver),
``read``, ``command`` (the CLI subcommand).
"""

from __future__ import annotations

import importlib
from typing import Any

# Loaded on first use: ``mesh-grasp --help`` registers the dataset options through
# ``graspqp.dataset.settings`` and ``.engines`` and must not pay for the rest.
_LAZY = {
    "COLUMNS": "schema",
    "DatasetError": "errors",
    "DatasetSettings": "settings",
    "ENGINES": "engines",
    "EngineOptions": "engines",
    "ExtraNotInstalled": "errors",
    "ObjectSpec": "inputs",
    "RunReport": "run",
    "SCHEMA_VERSION": "schema",
    "TASKS": "engines",
    "TIMING_COLUMNS": "schema",
    "arrow_schema": "schema",
    "check_schema": "schema",
    "read_dataset": "read",
    "read_summaries": "read",
    "resolve_inputs": "inputs",
    "run_dataset": "run",
    "schema_markdown": "schema",
    "trial_seed": "seeds",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'graspqp.dataset' has no attribute {name!r}")


__all__ = [
    "COLUMNS",
    "DatasetError",
    "DatasetSettings",
    "ENGINES",
    "EngineOptions",
    "ExtraNotInstalled",
    "ObjectSpec",
    "RunReport",
    "SCHEMA_VERSION",
    "TASKS",
    "TIMING_COLUMNS",
    "arrow_schema",
    "check_schema",
    "read_dataset",
    "read_summaries",
    "resolve_inputs",
    "run_dataset",
    "schema_markdown",
    "trial_seed",
]
