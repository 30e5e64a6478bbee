"""Where graspqp keeps its disk caches (the offset tables of meshes, the physics decompositions)."""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["CACHE_VARIABLE", "cache_root"]

#: The environment variable that moves every graspqp cache.
CACHE_VARIABLE = "GRASPQP_CACHE_DIR"


def cache_root() -> Path:
    """``$GRASPQP_CACHE_DIR``, else ``$XDG_CACHE_HOME/graspqp``, else ``~/.cache/graspqp``."""
    if os.environ.get(CACHE_VARIABLE):
        return Path(os.environ[CACHE_VARIABLE]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "graspqp"
