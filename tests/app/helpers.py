"""Helpers of the ``mesh-grasp`` tests: run the command in this process or in a real one."""

from __future__ import annotations

import contextlib
import io
import subprocess
import sys
from pathlib import Path

import numpy as np

from graspqp.app import cli

REPO = Path(__file__).resolve().parents[2]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def run_in_process(argv: list[str]) -> tuple[int, str, str]:
    """cli.main in this process (argparse's own messages captured too): (code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(argv)
    return code, out.getvalue(), err.getvalue()


def run(*args: str, cwd: Path, module: str = "graspqp.app.cli") -> subprocess.CompletedProcess[str]:
    """``python -m graspqp.app.cli ARGS`` in ``cwd`` (stdout and stderr are pipes)."""
    return subprocess.run(
        [sys.executable, "-m", module, *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )


def assert_valid_png(path: Path) -> None:
    from matplotlib.image import imread

    assert path.read_bytes()[:8] == PNG_SIGNATURE
    image = imread(path)
    assert image.ndim == 3 and image.shape[0] > 300 and image.shape[1] > 300 and image.shape[2] in (3, 4)
    assert float(np.std(image[..., :3])) > 0.02  # not a blank canvas


def leftovers(directory: Path) -> list[str]:
    """Files a failed run must not leave behind: outputs and temporary files."""
    return sorted(p.name for p in directory.iterdir() if p.suffix in (".json", ".png", ".tmp") or p.name.startswith("."))


class Terminal(io.StringIO):
    """A text stream that says it is a terminal (for the progress bar)."""

    def isatty(self) -> bool:
        return True
