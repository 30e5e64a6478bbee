"""The package's layering, read from its own source: every import points down the data flow.

surface query → residuals → law → step QP (hand, limits, solver) → refinement loop →
closure → report / CLI. Each package may import itself and packages of a lower layer;
shims kept for one release (``graspqp.cli``, ``report``, ``plots``, ``objects``, ``qp``)
and the package root are outside the layers.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "graspqp"

#: Layer of each top-level module or package (lower layers know nothing of higher ones).
LAYERS: dict[str, float] = {
    "errors": 0,
    "ranges": 0.5,  # the valid ranges and as_positive: above errors, below _validate (which re-exports them)
    "_linalg": 1, "_validate": 1, "_jit": 1, "caches": 1,
    "geometry": 2, "optim": 2, "atomic": 2,  # atomic checks its paths with _validate
    "surfaces": 3, "solvers": 3,
    "residuals": 4, "hands": 4,
    "laws": 5, "limits": 5,
    "closure": 6,
    "step": 7,
    "refinement": 8,
    "physics": 9, "bench": 9,
    "dataset": 10,  # validates its rows with physics
    "app": 11,
}
SHIMS = {"__init__", "__main__", "cli", "report", "plots", "objects", "qp"}
#: Package-private modules any package may import from.
SHARED_PRIVATE = {"_linalg", "_validate", "_jit"}


def _imports(path: Path) -> list[tuple[str, tuple[str, ...]]]:
    """(absolute module, imported names) of every graspqp import in ``path``."""
    relative = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(relative.parts)
    package = parts[:-1] if parts[-1] != "__init__" else parts[:-1]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else [])) if node.level else (node.module or "")
            if module.startswith("graspqp"):
                found.append((module, tuple(alias.name for alias in node.names)))
        elif isinstance(node, ast.Import):
            found += [(alias.name, ()) for alias in node.names if alias.name.startswith("graspqp")]
    return found


def _top(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


MODULES = sorted(p for p in PACKAGE.rglob("*.py"))


def _owner(path: Path) -> str:
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return parts[0]


def test_every_top_level_module_has_a_layer():
    owners = {_owner(path) for path in MODULES} - SHIMS
    assert owners <= set(LAYERS), f"give these a layer in LAYERS: {sorted(owners - set(LAYERS))}"


@pytest.mark.parametrize("path", [p for p in MODULES if _owner(p) not in SHIMS], ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_point_down_and_use_no_private_name_of_another_package(path: Path):
    owner = _owner(path)
    for module, names in _imports(path):
        target = _top(module)
        if target == owner:
            continue
        if target == "":
            assert set(names) <= {"__version__"}, f"{path.name} imports {names} from the package root"
            continue
        assert target in LAYERS, f"{path.name} imports the shim {module}"
        assert LAYERS[target] < LAYERS[owner], (
            f"{path.relative_to(PACKAGE)} ({owner}, layer {LAYERS[owner]}) imports {module} (layer {LAYERS[target]})"
        )
        if target in SHARED_PRIVATE:
            continue
        hidden = [part for part in module.split(".")[2:] if part.startswith("_")]
        assert not hidden, f"{path.name} imports the private module {module}"
        private = [name for name in names if name.startswith("_")]
        assert not private, f"{path.name} imports private names {private} from {module}"


def test_the_step_package_never_imports_the_loop():
    for path in (PACKAGE / "step").rglob("*.py"):
        assert not any(_top(module) == "refinement" for module, _ in _imports(path)), path.name
