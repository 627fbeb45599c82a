"""Trial seeds: a stable hash of the base seed, the condition and the trial index."""

from __future__ import annotations

import hashlib

SEED_BITS = 63  # fits SQLite's signed INTEGER and the core's u64


def trial_seed(base_seed: int, spec: str, index: int) -> int:
    """The seed of trial `index` of the condition `spec` (blake2b, stable across runs)."""
    text = f"beaconswarm-study/v1/{base_seed}/{spec}/{index}"
    digest = hashlib.blake2b(text.encode("utf-8"), digest_size=8).digest()
    return int.from_bytes(digest, "big") >> (64 - SEED_BITS)
