"""Step QPs on disk: one ``.npz`` per problem set (arrays ``{i}/{field}``, labels and metadata as JSON)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .._validate import as_path
from ..errors import InvalidInputError
from ..optim import QPProblem

__all__ = ["PROBLEM_FIELDS", "load_problems", "save_problems"]

#: The arrays of a :class:`~graspqp.optim.QPProblem` that are written (those that are not None).
PROBLEM_FIELDS = ("P", "q", "G", "h", "A", "b", "lb", "ub")


def save_problems(path: str | Path, problems: Sequence[QPProblem], meta: dict[str, Any] | None = None) -> Path:
    """Write problems to one ``.npz`` (arrays ``{i}/{field}``, labels and meta as JSON).

    Raises:
        InvalidInputError: a path that is not one, problems that are not a list of QPProblem,
            meta that is not a dict (checked before anything is written).
    """
    path = as_path(path, "path")
    if not isinstance(problems, (list, tuple)) or not all(isinstance(p, QPProblem) for p in problems):
        raise InvalidInputError("problems must be a list of QPProblem", "problems")
    if meta is not None and not isinstance(meta, dict):
        raise InvalidInputError(f"meta must be a dict, got {type(meta).__name__}", "meta")
    arrays: dict[str, np.ndarray] = {}
    labels = []
    for i, problem in enumerate(problems):
        for name in PROBLEM_FIELDS:
            value = getattr(problem, name)
            if value is not None:
                arrays[f"{i}/{name}"] = np.asarray(value)
        labels.append(list(problem.row_labels) if problem.row_labels is not None else None)
    header = {"count": len(problems), "labels": labels, "meta": meta or {}}
    arrays["header"] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **arrays)
    return path


def load_problems(path: str | Path) -> tuple[list[QPProblem], dict[str, Any]]:
    """Read a file written by :func:`save_problems`: (problems, meta).

    Raises:
        InvalidInputError: the file is missing, unreadable, or not a graspqp problem set.
    """
    path = as_path(path, "path")
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as error:
        raise InvalidInputError(f"cannot read a problem set from {path}: {error}", "path") from None
    with data:
        if "header" not in data:
            raise InvalidInputError(f"{path} is not a graspqp problem set (no header)", "path")
        header = json.loads(bytes(data["header"]).decode())
        problems = []
        for i in range(header["count"]):
            fields = {name: data[f"{i}/{name}"] for name in PROBLEM_FIELDS if f"{i}/{name}" in data}
            labels = header["labels"][i]
            problems.append(QPProblem(**fields, row_labels=tuple(labels) if labels is not None else None))
    return problems, header.get("meta", {})
