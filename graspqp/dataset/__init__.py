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

from .engines import ENGINES, TASKS, EngineOptions
from .errors import DatasetError, ExtraNotInstalled
from .inputs import ObjectSpec, resolve_inputs
from .read import read_dataset, read_summaries
from .run import RunReport, run_dataset
from .schema import COLUMNS, SCHEMA_VERSION, TIMING_COLUMNS, arrow_schema, check_schema, schema_markdown
from .seeds import trial_seed
from .settings import DatasetSettings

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
