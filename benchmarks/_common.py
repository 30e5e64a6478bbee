"""Shared pieces of the benchmark scripts: machine description, result writing, timing."""

from __future__ import annotations

import json
import os
import platform
import shlex
import sys
import time
from importlib import metadata
from pathlib import Path
from typing import Any, Callable

import numpy as np

RESULTS = Path(__file__).resolve().parent / "results"
PACKAGES = ("numpy", "scipy", "trimesh", "python-fcl", "qpsolvers", "daqp", "osqp", "clarabel",
            "proxsuite", "piqp", "highspy", "quadprog", "cvxpy", "matplotlib")


def machine() -> dict[str, Any]:
    """What this was measured on: CPU, cores, Python and package versions."""
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "packages": versions,
        "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
    }


def command() -> str:
    """The command line that reproduces this run (from the repository root)."""
    script = Path(sys.argv[0]).resolve()
    try:
        script = script.relative_to(Path.cwd())
    except ValueError:
        pass
    return " ".join(["python", shlex.quote(str(script))] + [shlex.quote(arg) for arg in sys.argv[1:]])


def machine_markdown(info: dict[str, Any]) -> str:
    packages = ", ".join(f"{name} {version}" for name, version in info["packages"].items())
    return (
        f"- Machine: {info['cpu']}, {info['cores']} cores; Python {info['python']} on {info['platform']}\n"
        f"- Packages: {packages}\n- Measured: {info['date']}\n"
    )


def write_results(name: str, data: dict[str, Any], markdown: str) -> tuple[Path, Path]:
    """Write ``results/<name>.json`` and ``results/<name>.md`` (markdown gets machine + command)."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    info = machine()
    data = {"command": command(), "machine": info, **data}
    json_path = RESULTS / f"{name}.json"
    md_path = RESULTS / f"{name}.md"
    json_path.write_text(json.dumps(data, indent=2, default=_jsonable) + "\n")
    md_path.write_text(markdown.rstrip() + f"\n\n## Reproduce\n\n```\n{command()}\n```\n\n{machine_markdown(info)}")
    return json_path, md_path


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def median_time(function: Callable[[], Any], repeats: int = 200, inner: int = 1) -> float:
    """Median seconds per call of ``function`` over ``repeats`` samples of ``inner`` calls."""
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(inner):
            function()
        samples.append((time.perf_counter() - start) / inner)
    return float(np.median(samples))


CLOSURE_MUS = (0.05, 0.2, 0.5)


def closure_fractions(surface: Any, results: list, mus: tuple[float, ...] = CLOSURE_MUS) -> dict[str, Any]:
    """Fraction of final grasps that are force closure (soft contacts, 8 edges), per μ.

    Judged as ``graspqp.refine`` does: at the physical contacts, torques about the object's
    centroid over its characteristic length. Also counts converged grasps that are not
    force closure (Lemma 1 says there should be none).
    """
    import graspqp as gq

    points = np.stack([result.contacts for result in results])
    normals = np.stack([result.normals for result in results])
    converged = np.array([result.converged for result in results])
    report = {}
    for mu in mus:
        verdicts = gq.force_closure_batch(
            points, normals, gq.ClosureSettings(mu=mu, contact="soft"),
            center=surface.centroid, characteristic_length=surface.characteristic_length,
        )
        flags = np.asarray(verdicts.is_force_closure)
        report[f"mu={mu:g}"] = {
            "force_closure_fraction": float(flags.mean()),
            "force_closure": int(flags.sum()),
            "converged_and_not_closure": int(np.sum(converged & ~flags)),
        }
    return report


def closure_markdown(report: dict[str, Any], trials: int) -> str:
    """'μ = 0.05: 58/58, μ = 0.2: ...' for one run's closure_fractions."""
    parts = []
    for key, value in report.items():
        exception = value["converged_and_not_closure"]
        parts.append(f"{key.replace('mu=', 'μ = ')}: {value['force_closure']}/{trials}"
                     + (f" ({exception} converged but not closure)" if exception else ""))
    return ", ".join(parts)
