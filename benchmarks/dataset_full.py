"""The full-size datasets of ``benchmarks/dataset.py --full DIR``: what was built, how fast.

``DIR/<hand>`` is a dataset made by the command itself (every allowed YCB scan, 50 trials, 2
local workers, possibly over several runs joined by ``--resume``), e.g.::

    nice -n 15 mesh-grasp dataset <71 scans> --out DIR/free --hand free --trials 50 --workers 2 --quiet

``DIR/load-<hand>.log`` (optional) holds lines ``<UTC time> <1-min> <5-min> <15-min load>``
sampled during the build. The figures come from the partitions (the truth) and the
manifest's ``runs`` (each run's wall time and rows).
"""

from __future__ import annotations

import statistics
from pathlib import Path
from typing import Any, Sequence

from graspqp.dataset import read_dataset
from graspqp.dataset.store import DatasetStore
from graspqp.dataset.summary import totals


def _load_figures(path: Path) -> dict[str, Any] | None:
    try:
        values = [float(line.split()[1]) for line in path.read_text().splitlines() if len(line.split()) >= 2]
    except (OSError, ValueError):
        return None
    if not values:
        return None
    return {"samples": len(values), "min": min(values), "median": statistics.median(values), "max": max(values)}


def full_build(root: Path, expected_objects: int) -> dict[str, Any]:
    """One hand's full dataset: objects done out of ``expected_objects``, rows, runs, grasps/s."""
    store = DatasetStore(root)
    manifest = store.read_manifest() or {}
    summaries = [summary for _, summary in store.partitions()]
    table = read_dataset(root).select(["status", "converged", "force_closure"])
    runs = [{key: run.get(key) for key in ("started", "finished", "status", "rows", "wall_time", "options")}
            for run in manifest.get("runs", [])]
    wall = sum(run["wall_time"] or 0.0 for run in runs)
    rows = table.num_rows
    statuses = table.column("status").to_pylist()
    return {
        "settings": manifest.get("settings"), "expected_objects": expected_objects, "totals": totals(summaries),
        "rows": rows, "wall_time": wall, "grasps_per_second": rows / wall if wall else None, "runs": runs,
        "statuses": {status: statuses.count(status) for status in sorted(set(statuses))},
        "load": _load_figures(root.parent / f"load-{root.name}.log"),
    }


def full_runs(folder: Path, hands: Sequence[str], expected_objects: int) -> dict[str, Any]:
    return {hand: full_build(folder / hand, expected_objects) for hand in hands if (folder / hand / "_manifest.json").exists()}


def full_markdown(full: dict[str, Any]) -> list[str]:
    lines = ["", "Full-size datasets (every allowed scan, 50 trials each, 2 local workers under `nice -n 15`, "
             "built by `mesh-grasp dataset` itself, `--resume` joining the runs):", "",
             "| hand | objects done / all | rows | converged | force closure | runs | wall (s) | grasps/s | "
             "load (1 min: min / median / max) |", "|---|---|---|---|---|---|---|---|---|"]
    for hand, build in full.items():
        total, load = build["totals"], build["load"]
        load_text = "-" if load is None else f"{load['min']:.1f} / {load['median']:.1f} / {load['max']:.1f}"
        rate = "-" if build["grasps_per_second"] is None else f"{build['grasps_per_second']:.2f}"
        lines.append(f"| {hand} | {total['done'] + total['skipped']} / {build['expected_objects']} | {build['rows']} | "
                     f"{total['converged']} | {total['force_closure']} | {len(build['runs'])} | "
                     f"{build['wall_time']:.0f} | {rate} | {load_text} |")
    return lines
