"""Running a study: plan its trials, run what is missing, store each result as it finishes."""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from beaconswarm.errors import UserError
from beaconswarm.study.config import Condition, Study
from beaconswarm.study.seeds import trial_seed
from beaconswarm.study.store import Store, TrialRecord


@dataclass(frozen=True)
class TrialSpec:
    """One trial to run: a condition, the trial's index in it, and its seed."""

    condition: Condition
    index: int
    seed: int

    @property
    def key(self) -> tuple[str, int]:
        """The trial's key in the store."""
        return (self.condition.key, self.seed)


@dataclass
class RunSummary:
    """What a study run did."""

    planned: int
    already: int
    ran: int
    failed_now: int
    lost: int
    wall_s: float


Executor = Callable[[list[TrialSpec]], Iterator[TrialRecord]]


def plan(study: Study) -> list[TrialSpec]:
    """Every trial of the study, trial index first, so a partial study is balanced."""
    specs = [TrialSpec(c, i, trial_seed(study.base_seed, c.seed_spec(), i))
             for c in study.conditions for i in range(c.trials)]
    order = {c.key: n for n, c in enumerate(study.conditions)}
    return sorted(specs, key=lambda s: (s.index, order[s.condition.key]))


def missing(specs: Iterable[TrialSpec], done: set[tuple[str, int]]) -> list[TrialSpec]:
    """The trials whose key is not stored yet."""
    return [s for s in specs if s.key not in done]


def trial_config(spec: TrialSpec) -> dict[str, Any]:
    """The core's config for a trial: its map (generated from the trial seed, or the file)."""
    from beaconswarm import core

    cond = spec.condition
    if cond.map_text is not None:
        map_text = cond.map_text
    else:
        map_text = core.generate_map(cond.kind, spec.seed, complexity=cond.complexity,
                                     obstacles=cond.obstacles, **dict(cond.size))
    config: dict[str, Any] = {"map": map_text, "robots": cond.robots, "ilp_s": cond.ilp_s,
                              "seed": spec.seed, "beacon_mode": cond.beacon_mode}
    if cond.time_cap_s is not None:
        config["time_cap_s"] = cond.time_cap_s
    return config


def _git(*args: str) -> str:
    """A git command's output, run in the package's directory."""
    done = subprocess.run(["git", *args], capture_output=True, text=True, timeout=5,
                          cwd=Path(__file__).parent, check=True)
    return done.stdout.strip()


@functools.cache
def package_version() -> str:
    """The Python package's version, and the git revision when run from its own checkout."""
    try:
        version = importlib.metadata.version("beaconswarm")
    except importlib.metadata.PackageNotFoundError:
        version = "unknown"
    try:
        top = Path(_git("rev-parse", "--show-toplevel"))
        if not (top / "crates" / "beaconswarm-core").is_dir():
            return version  # installed inside some other repository
        return f"{version}+{_git('describe', '--always', '--dirty')}"
    except (OSError, subprocess.SubprocessError):
        return version


@functools.cache
def core_build() -> str:
    """A digest of the compiled core, which tells builds apart that share a version number."""
    try:
        from beaconswarm import _core

        data = Path(_core.__file__).read_bytes()
    except (ImportError, OSError, TypeError):
        return "unknown"
    return hashlib.blake2b(data, digest_size=6).hexdigest()


def code_version(metrics: dict[str, Any] | None) -> str:
    """The code version stored with a trial: package version and git revision, core build."""
    core = None if metrics is None else metrics.get("core_version")
    version = f"beaconswarm {package_version()}; core "
    return version + (f"{core} " if core else "") + f"build {core_build()}"


def run_one(spec: TrialSpec) -> TrialRecord:
    """Run one trial; a trial that fails becomes a failed record, never an exception."""
    from beaconswarm import core

    start = time.perf_counter()
    try:
        metrics, error = core.run_trial(trial_config(spec)), None
        metrics.pop("replay", None)
    except Exception as exc:  # a failed trial is data: the study goes on
        metrics, error = None, f"{type(exc).__name__}: {exc}"
    cond = spec.condition
    return TrialRecord(
        condition=cond.key, seed=spec.seed, trial_index=spec.index, group_name=cond.group,
        family=cond.family, kind=cond.kind, level=cond.level, map_path=cond.map_path,
        robots=cond.robots, ilp_s=cond.ilp_s, beacon_mode=cond.beacon_mode,
        status="ok" if error is None else "failed", error=error, metrics=metrics,
        code_version=code_version(metrics), wall_s=time.perf_counter() - start)


def run_local(specs: list[TrialSpec], workers: int) -> Iterator[TrialRecord]:
    """Run trials on a thread pool (the core releases the GIL); yield them as they finish."""
    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="trial")
    futures: list[Future[TrialRecord]] = [pool.submit(run_one, s) for s in specs]
    try:
        for future in as_completed(futures):
            yield future.result()
    finally:
        pool.shutdown(wait=False, cancel_futures=True)


def local_executor(workers: int) -> Executor:
    """An executor that runs trials on `workers` local threads."""
    return functools.partial(run_local, workers=workers)


def default_workers() -> int:
    """All the cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def claim_store(store: Store, study: Study) -> None:
    """Bind the store to this study (name, base seed); refuse a store of another study."""
    for key, value in (("study_name", study.name), ("base_seed", str(study.base_seed))):
        stored = store.get_meta(key)
        if stored is not None and stored != value:
            raise UserError(f"{store.path}: holds study {store.get_meta('study_name')!r} with "
                            f"base seed {store.get_meta('base_seed')}; this is {study.name!r} "
                            f"with base seed {study.base_seed}: use another --db")
        store.set_meta(key, value)
    store.set_meta("study_file", study.path)
    store.set_meta("study_toml", study.text)


def run_study(study: Study, store: Store, execute: Executor, quiet: bool = False) -> RunSummary:
    """Run the study's missing trials with `execute`, storing each result in the driver."""
    start = time.perf_counter()
    claim_store(store, study)
    specs = plan(study)
    todo = missing(specs, store.done_keys())
    ran = failed = 0
    bar = tqdm(total=len(specs), initial=len(specs) - len(todo), unit="trial",
               desc=study.name, file=sys.stderr, disable=quiet, dynamic_ncols=True)
    try:
        for record in execute(todo):
            ran += store.add(record)
            failed += record.status == "failed"
            bar.update(1)
            if record.status == "failed":
                bar.write(f"trial failed: {record.condition} seed {record.seed}: {record.error}")
    finally:
        bar.close()
    return RunSummary(planned=len(specs), already=len(specs) - len(todo), ran=ran,
                      failed_now=failed, lost=len(todo) - ran, wall_s=time.perf_counter() - start)
