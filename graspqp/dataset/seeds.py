"""Per-trial seeds that depend on the object and the trial only, never on scheduling.

.. math::  s(o, t) = \\mathrm{SeedSequence}(\\text{entropy}=s_0,\\ \\text{spawn\\_key}=(h(o), t))
           .\\mathrm{generate\\_state}(2, \\mathrm{uint32})  \\bmod 2^{63}

with :math:`h(o)` the first 8 bytes of SHA-256 of the object id (Python's ``hash`` of a
string changes between processes, so it cannot be used). Any worker, in any order, on any
machine, derives the same seed for trial ``t`` of object ``o``.
"""

from __future__ import annotations

import hashlib

import numpy as np

from .._validate import MAX_SEED, as_count, as_name


def object_key(object_id: str) -> int:
    """h(o): a stable 64-bit integer of the object id."""
    return int.from_bytes(hashlib.sha256(object_id.encode("utf-8")).digest()[:8], "little")


def trial_seed(base_seed: int, object_id: str, trial: int) -> int:
    """s(o, t) as a non-negative int64 (``numpy.random.default_rng(s)`` reproduces the start).

    Raises:
        InvalidInputError: a seed or trial that is not an integer in [0, MAX_SEED], an id that is not a string.
    """
    base_seed = as_count(base_seed, "base_seed", high=MAX_SEED)
    object_id = as_name(object_id, "object_id")
    trial = as_count(trial, "trial", high=MAX_SEED)
    sequence = np.random.SeedSequence(entropy=base_seed, spawn_key=(object_key(object_id), trial))
    low, high = (int(word) for word in sequence.generate_state(2, np.uint32))
    return ((high << 32) | low) & ((1 << 63) - 1)


def trial_chunks(trials: int, chunk: int) -> list[range]:
    """Trial indices 0..trials-1 cut into consecutive ranges of ``chunk`` (the last shorter)."""
    return [range(first, min(first + chunk, trials)) for first in range(0, trials, chunk)]
