"""``mesh-grasp solvers``: the QP and LP backends installed here and the default of each."""

from __future__ import annotations

import argparse
from typing import Sequence, TextIO

from ..exits import EXIT_OK
from ..outputs import check_output_paths, write_outputs
from ..records import report_header

__all__ = ["run"]


def run(args: argparse.Namespace, argv: Sequence[str], out: TextIO, err: TextIO) -> int:
    """List the QP backends (step QP) and LP backends (force-closure test); ``--json`` writes them."""
    from ...solvers import LP_FALLBACK_ORDER as LP_ORDER
    from ...solvers import available_solvers, backend_names, closure_backends, default_solver, registry

    qp_installed = available_solvers()
    lp_installed = closure_backends()
    qp_default = default_solver() if qp_installed else None
    lp_default = lp_installed[0] if lp_installed else None
    print("QP backends (the step QP; --solver NAME):", file=out)
    for name in backend_names():
        mark = "default" if name == qp_default else ("installed" if name in qp_installed else "missing")
        description = getattr(registry.spec(name), "description", "")
        print(f"  {name:<22} {mark:<9}  {description}", file=out)
    print("LP backends (the force-closure test; tried in this order until one passes the re-check):", file=out)
    for name in LP_ORDER:
        mark = "default" if name == lp_default else ("installed" if name in lp_installed else "missing")
        print(f"  {name:<22} {mark}", file=out)
    report = None
    if args.json is not None:
        report = {
            **report_header("solvers", argv),
            "qp": {"installed": list(qp_installed), "default": qp_default},
            "lp": {"installed": list(lp_installed), "default": lp_default},
        }
        check_output_paths(args.json)
    write_outputs(args.json, report, None, None)
    return EXIT_OK
