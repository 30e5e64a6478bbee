"""The runnable examples run and print what they promise."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
EXPECTED = {
    "refine_ellipsoid.py": ["exact: converged=True", "approximate: converged=True", "switching: converged=True"],
    "gripper_towel_roll.py": ["status converged", "force closure: True"],
    "check_grasp.py": ["hard: force closure False (rank 5", "soft: force closure True", "120 deg: force closure True"],
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_runs(name: str) -> None:
    completed = subprocess.run([sys.executable, str(EXAMPLES / name)], capture_output=True, text=True, timeout=120)
    assert completed.returncode == 0, completed.stderr
    for fragment in EXPECTED[name]:
        assert fragment in completed.stdout, completed.stdout


def test_every_example_is_tested() -> None:
    assert sorted(path.name for path in EXAMPLES.glob("*.py")) == sorted(EXPECTED)
