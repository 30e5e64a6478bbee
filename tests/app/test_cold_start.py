"""``mesh-grasp --help`` (and each subcommand's) loads no numpy, scipy or trimesh: the parser's
option types and defaults come from standard-library modules (:mod:`graspqp.ranges`,
:mod:`graspqp.closure.defaults`, :mod:`graspqp.geometry.bundled`), the commands' imports wait
for the command that runs."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from graspqp.app.cli import COMMANDS
from graspqp.errors import InvalidInputError
from graspqp.ranges import as_positive

HEAVY = ("numpy", "scipy", "trimesh", "fcl", "matplotlib")

# The console script's own entry point (graspqp.app.entry:main, signal handlers and all), run
# once per --help in one fresh interpreter; after each, the heavy packages then loaded.
PROBE = """
import contextlib, io, json, sys
from graspqp.app.entry import main
argvs, watched = json.loads(sys.argv[1]), set(json.loads(sys.argv[2]))
found = {}
for argv in argvs:
    sys.argv = ["mesh-grasp", *argv, "--help"]
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            code = main()
    except SystemExit as stop:
        code = stop.code
    heavy = sorted({name.split(".")[0] for name in sys.modules} & watched)
    found[" ".join(argv)] = [code, out.getvalue().startswith("usage: mesh-grasp"), heavy]
print(json.dumps(found))
"""


def test_help_of_every_command_imports_no_numpy_scipy_or_trimesh() -> None:
    argvs = [[], *([name] for name in COMMANDS), ["hand", "check"]]
    result = subprocess.run([sys.executable, "-c", PROBE, json.dumps(argvs), json.dumps(HEAVY)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    found = json.loads(result.stdout)
    assert list(found) == [" ".join(argv) for argv in argvs]
    for command, (code, printed_help, heavy) in found.items():
        assert (code, printed_help, heavy) == (0, True, []), command


@pytest.mark.parametrize("value", [True, np.bool_(True), "1", b"1", 1j, np.complex128(1.0), None])
def test_the_numpy_free_positive_check_still_refuses_numpy_bools_and_complex(value: object) -> None:
    with pytest.raises(InvalidInputError, match="must be a real number"):
        as_positive(value, "x")


def test_the_positive_check_takes_numpy_and_python_numbers_alike() -> None:
    assert as_positive(np.float32(0.5), "x") == as_positive(0.5, "x") == 0.5
    assert as_positive(np.int64(0), "x", allow_zero=True) == 0.0
    for bad in (np.float64("nan"), float("inf"), -1.0, 0.0, 2.0):
        with pytest.raises(InvalidInputError, match="must be finite and > 0 and <= 1"):
            as_positive(bad, "x", high=1.0)
