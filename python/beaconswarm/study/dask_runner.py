"""Running a study's trials on a Dask cluster, in batches; the driver stores the results."""

from __future__ import annotations

import math
import sys
from collections.abc import Iterator
from typing import TYPE_CHECKING

from beaconswarm.errors import UserError
from beaconswarm.study.runner import Executor, TrialSpec, run_one
from beaconswarm.study.store import TrialRecord

if TYPE_CHECKING:
    from dask.distributed import Client

MAX_BATCH = 50
BATCHES_PER_THREAD = 4
CONNECT_TIMEOUT = "10s"


def run_batch(specs: list[TrialSpec]) -> list[TrialRecord]:
    """Run a batch of trials one after another on a worker (its threads run other batches)."""
    return [run_one(s) for s in specs]


def batch_size(trials: int, threads: int) -> int:
    """Batches big enough to amortise the scheduler, small enough to balance the load."""
    return max(1, min(MAX_BATCH, math.ceil(trials / max(1, BATCHES_PER_THREAD * threads))))


def batches(specs: list[TrialSpec], size: int) -> list[list[TrialSpec]]:
    """Split the trials into consecutive batches of `size`."""
    return [specs[i:i + size] for i in range(0, len(specs), size)]


def connect(address: str) -> Client:
    """A Dask client connected to the scheduler at `address` (UserError if unreachable)."""
    from dask.distributed import Client

    try:
        return Client(address, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        raise UserError(f"cannot reach the Dask scheduler at {address}: {exc}") from exc


def run_dask(address: str, size: int | None = None) -> Executor:
    """An executor that sends batches of trials to the cluster at `address`."""

    def execute(specs: list[TrialSpec]) -> Iterator[TrialRecord]:
        """Submit the batches and yield their trials as each batch finishes."""
        from dask.distributed import as_completed

        if not specs:
            return
        client = connect(address)
        try:
            threads = sum(client.nthreads().values())
            parts = batches(specs, size or batch_size(len(specs), threads))
            futures = [client.submit(run_batch, b, pure=False) for b in parts]
            for future in as_completed(futures):
                try:
                    records = future.result()
                except Exception as exc:  # the cluster lost it: the trials stay missing
                    print(f"a batch failed on the cluster ({type(exc).__name__}: {exc}); "
                          "its trials stay missing: run the study again", file=sys.stderr)
                    continue
                yield from records
        finally:
            client.close()

    return execute

