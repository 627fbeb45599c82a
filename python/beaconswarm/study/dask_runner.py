"""Running a study's trials on a Dask cluster, in batches; the driver stores the results.

The driver trusts the cluster with the trials' specs and the code that runs them, and checks
what comes back: a batch's records must be exactly its trials (docs/study.md).
"""

from __future__ import annotations

import asyncio
import itertools
import logging
import math
import sys
from collections.abc import Iterable, Iterator
from typing import TYPE_CHECKING, Any

from beaconswarm.errors import UserError
from beaconswarm.study.runner import Executor, TrialSpec, record_of, run_one
from beaconswarm.study.store import TrialRecord

if TYPE_CHECKING:
    from dask.distributed import Client

MAX_BATCH = 50
BATCHES_PER_THREAD = 4
IN_FLIGHT_PER_THREAD = 2 * BATCHES_PER_THREAD  # batches submitted ahead: bounded memory
CONNECT_TIMEOUT = "10s"


def run_batch(specs: list[TrialSpec]) -> list[TrialRecord]:
    """Run a batch of trials one after another on a worker (its threads run other batches)."""
    return [run_one(s) for s in specs]


def batch_size(trials: int, threads: int) -> int:
    """Batches big enough to amortise the scheduler, small enough to balance the load."""
    return max(1, min(MAX_BATCH, math.ceil(trials / max(1, BATCHES_PER_THREAD * threads))))


def batches(specs: Iterable[TrialSpec], size: int) -> Iterator[list[TrialSpec]]:
    """Split the trials into consecutive batches of `size`, lazily."""
    it = iter(specs)
    while batch := list(itertools.islice(it, size)):
        yield batch


def connect(address: str) -> Client:
    """A Dask client connected to the scheduler at `address` (UserError if unreachable)."""
    try:
        from dask.distributed import Client
    except ImportError:
        raise UserError("--scheduler needs Dask: pip install 'dask[distributed]' (in a "
                        "checkout: pip install -e '.[cluster]')") from None

    try:
        return Client(address, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise UserError(f"--scheduler {address}: cannot reach the Dask scheduler: {exc}"
                        ) from None


def checked_records(batch: list[TrialSpec], result: Any) -> list[TrialRecord]:
    """The batch's records as the driver builds them from the worker's outcomes.

    Refuses (UserError) a result that is not one record per trial of the batch, in order;
    the condition's fields come from the driver's own specs, never from the worker.
    """
    if not isinstance(result, list) or len(result) != len(batch):
        raise UserError(f"expected {len(batch)} trial records, got {type(result).__name__}")
    out = []
    for spec, rec in zip(batch, result, strict=True):
        if not isinstance(rec, TrialRecord) or (rec.condition, rec.seed, rec.trial_index) != (
                spec.condition.key, spec.seed, spec.index):
            raise UserError(f"a record that does not match the trial asked for "
                            f"(seed {spec.seed} of {spec.condition.key})")
        if rec.status not in ("ok", "failed") or not (
                rec.metrics is None or isinstance(rec.metrics, dict)):
            raise UserError(f"a malformed record for seed {spec.seed}")
        out.append(record_of(spec, rec.status, None if rec.error is None else str(rec.error),
                             rec.metrics, str(rec.code_version), float(rec.wall_s)))
    return out


def _refill(client: Client, parts: Iterator[list[TrialSpec]], pending: dict[Any, Any],
            ahead: int) -> None:
    """Submit batches until `ahead` are in flight (or none are left)."""
    for batch in itertools.islice(parts, max(0, ahead - len(pending))):
        pending[client.submit(run_batch, batch, pure=False)] = batch


def run_dask(address: str, size: int | None = None) -> Executor:
    """An executor that sends batches of trials to the cluster at `address` (connected now)."""
    client = connect(address)
    # Dask's client logs a lost connection at INFO with its traceback, from its own thread
    # and before the loss reaches us: a killed scheduler must still be one line. Set after
    # connect(): importing distributed configures its loggers anew (at INFO).
    logging.getLogger("distributed").setLevel(logging.ERROR)
    lost = _lost_errors()

    def execute(specs: Iterable[TrialSpec], count: int) -> Iterator[TrialRecord]:
        """Submit the batches and yield their trials as each batch finishes; if the
        scheduler goes away, say so in one line and stop (the stored trials are kept)."""
        try:
            if count:
                yield from _submitted(client, specs, count, size)
        except lost as exc:
            print(f"lost the Dask scheduler at {address} ({type(exc).__name__}: {exc}); "
                  "the trials not stored stay missing: run the study again", file=sys.stderr)
            _quiet_dask()
        finally:
            try:
                client.close()
            except lost:
                pass

    return execute


def _quiet_dask() -> None:
    """Said once: Dask's own reconnection attempts would add pages of tracebacks."""
    for name in ["distributed", *logging.root.manager.loggerDict]:
        if name.startswith("distributed"):
            logging.getLogger(name).disabled = True


def _lost_errors() -> tuple[type[BaseException], ...]:
    """What a client raises once its scheduler is gone (a killed or unreachable one)."""
    from distributed.client import ClosedClientError

    return (OSError, TimeoutError, asyncio.CancelledError, ClosedClientError)


def _submitted(client: Client, specs: Iterable[TrialSpec], count: int,
               size: int | None) -> Iterator[TrialRecord]:
    """The trials' records, batch by batch as the cluster finishes them."""
    from dask.distributed import as_completed

    threads = max(1, sum(client.nthreads().values()))
    parts = batches(specs, size or batch_size(count, threads))
    pending: dict[Any, list[TrialSpec]] = {}
    _refill(client, parts, pending, threads * IN_FLIGHT_PER_THREAD)
    running = as_completed(list(pending))
    for future in running:
        batch = pending.pop(future)
        if future.status != "finished" and client.status != "running":
            raise ConnectionError(f"the client is {client.status}")
        yield from _batch_records(future, batch)
        before = set(pending)
        _refill(client, parts, pending, threads * IN_FLIGHT_PER_THREAD)
        for new in set(pending) - before:
            running.add(new)


def _batch_records(future: Any, batch: list[TrialSpec]) -> list[TrialRecord]:
    """A finished batch's checked records; none (with a warning) if it failed or is wrong."""
    try:
        return checked_records(batch, future.result())
    except (Exception, asyncio.CancelledError) as exc:  # lost or mangled: trials stay missing
        print(f"a batch of {len(batch)} trials failed on the cluster "
              f"({type(exc).__name__}: {exc}); its trials stay missing: run the study again",
              file=sys.stderr)
        return []
