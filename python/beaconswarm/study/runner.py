"""Running a study: plan its trials, run what is missing, store each result as it finishes."""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import itertools
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from beaconswarm.errors import UserError
from beaconswarm.params import algorithm_model
from beaconswarm.study import model as study_model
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


# An executor runs the given trials (an iterator, consumed lazily; `count` of them) and
# yields their records as they finish.
Executor = Callable[[Iterable["TrialSpec"], int], Iterator[TrialRecord]]
IN_FLIGHT_PER_WORKER = 4  # local trials submitted ahead of the results: bounded memory


def plan(study: Study) -> Iterator[TrialSpec]:
    """Every trial of the study, lazily, trial index first, so a partial study is balanced."""
    most = max((c.trials for c in study.conditions), default=0)
    for index in range(most):
        for cond in study.conditions:
            if index < cond.trials:
                yield TrialSpec(cond, index, trial_seed(study.base_seed, cond.seed_spec(), index))


def planned_count(study: Study) -> int:
    """How many trials the study has."""
    return sum(c.trials for c in study.conditions)


def missing(specs: Iterable[TrialSpec], store: Store) -> Iterator[TrialSpec]:
    """The trials not stored yet, lazily (one look-up each: memory stays bounded)."""
    return (s for s in specs if not store.has(*s.key))


def stored_count(study: Study, store: Store) -> int:
    """How many of the study's trials the store holds."""
    return sum(store.count_below(c.key, c.trials) for c in study.conditions)


def trial_config(spec: TrialSpec) -> dict[str, Any]:
    """The core's config for a trial: its map (generated from the trial seed, or the file).

    The condition's model values go in as the nested `model` table, its algorithm (unless the
    core's default) as `algorithm`.
    """
    from beaconswarm import core

    cond = spec.condition
    map_text: str | dict[str, Any]
    if cond.plan is not None:
        map_text = cond.plan.to_core()
    elif cond.map_text is not None:
        map_text = cond.map_text
    else:
        map_text = core.generate_map(cond.kind, spec.seed, complexity=cond.complexity,
                                     obstacles=cond.obstacles, **dict(cond.size))
    config: dict[str, Any] = {"map": map_text, "robots": cond.robots, "ilp_s": cond.ilp_s,
                              "seed": spec.seed, "beacon_mode": cond.beacon_mode}
    if cond.time_cap_s is not None:
        config["time_cap_s"] = cond.time_cap_s
    model = algorithm_model(cond.algorithm, study_model.nested(cond.model))
    if model:
        config["model"] = model
    if cond.algorithm is not None:
        config["algorithm"] = cond.algorithm
    if cond.profile is not None:
        config["profile"] = cond.profile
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
    except getattr(core, "PanicException", ()) as exc:  # a core bug (a BaseException)
        metrics, error = None, f"core panic: {exc}"
    return record_of(spec, "ok" if error is None else "failed", error, metrics,
                     code_version(metrics), time.perf_counter() - start)


def record_of(spec: TrialSpec, status: str, error: str | None, metrics: dict[str, Any] | None,
              version: str, wall_s: float) -> TrialRecord:
    """The record of a trial: the condition's fields from the spec, the outcome as given."""
    cond = spec.condition
    return TrialRecord(
        condition=cond.key, seed=spec.seed, trial_index=spec.index, group_name=cond.group,
        family=cond.family, kind=cond.kind, level=cond.level, map_path=cond.map_path,
        robots=cond.robots, ilp_s=cond.ilp_s, beacon_mode=cond.beacon_mode, status=status,
        error=error, metrics=metrics, code_version=version, wall_s=wall_s)


def run_local(specs: Iterable[TrialSpec], count: int, workers: int) -> Iterator[TrialRecord]:
    """Run trials on a thread pool (the core releases the GIL); yield them as they finish.

    At most IN_FLIGHT_PER_WORKER trials per worker are submitted ahead, so memory stays
    bounded whatever the number of trials.
    """
    del count  # the local pool needs no batch sizes
    todo = iter(specs)
    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="trial")
    pending: set[Future[TrialRecord]] = set()
    try:
        while True:
            for spec in itertools.islice(todo, workers * IN_FLIGHT_PER_WORKER - len(pending)):
                pending.add(pool.submit(run_one, spec))
            if not pending:
                return
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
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


def conditions_digest(study: Study) -> str:
    """A digest of the study's resolved conditions and base seed (not of trial counts)."""
    keys = sorted(c.key for c in study.conditions)
    text = json.dumps({"base_seed": study.base_seed, "conditions": keys})
    return hashlib.blake2b(text.encode("utf-8"), digest_size=16).hexdigest()


def claim_store(store: Store, study: Study, force: bool = False,
                update: bool = False) -> int:
    """Bind the store to this study; refuse a store of another study or of changed conditions.

    With `force`, a store that holds another study is emptied first (a fresh start). With
    `update`, a store of this study (its name and base seed) whose conditions changed keeps
    the trials of the conditions the study still has and forgets the others: a trial is a
    pure function of its condition's key (everything simulated) and its seed, so those
    trials are the ones a fresh run would give. Returns how many trials were forgotten.
    """
    digest = conditions_digest(study)
    problem = _claim_problem(store, study, digest)
    forgotten = 0
    same = _same_study(store, study)
    if problem and update and same:
        forgotten = store.delete_conditions_except({c.key for c in study.conditions})
    elif problem and not force:
        keep = "--update to keep the trials of the conditions it still has, " if same else ""
        raise UserError(f"{store.path}: {problem}: use {keep}--force to discard its trials "
                        "and start over, or another --db")
    elif problem:
        forgotten = store.clear()
    store.set_meta("study_name", study.name)
    store.set_meta("base_seed", str(study.base_seed))
    store.set_meta("conditions_digest", digest)
    store.set_meta("study_file", study.path)
    store.set_meta("study_toml", study.text)
    return forgotten


def _same_study(store: Store, study: Study) -> bool:
    """Whether the store holds this study's name and base seed (or no study yet)."""
    name, seed = store.get_meta("study_name"), store.get_meta("base_seed")
    return name is None or (name, seed) == (study.name, str(study.base_seed))


def _claim_problem(store: Store, study: Study, digest: str) -> str | None:
    """Why the store cannot take this study's trials (None: it can)."""
    name, seed = store.get_meta("study_name"), store.get_meta("base_seed")
    if not _same_study(store, study):
        return (f"holds study {name!r} with base seed {seed}; this is {study.name!r} "
                f"with base seed {study.base_seed}")
    stored = store.get_meta("conditions_digest")
    if stored is not None and stored != digest:
        return f"holds study {name!r} with other conditions (the study file changed)"
    if stored is None:  # a store from before digests: its trials must be of these conditions
        foreign = set(store.conditions()) - {c.key for c in study.conditions}
        if foreign:
            return f"holds trials of {len(foreign)} condition(s) that this study does not have"
    return None


def run_study(study: Study, store: Store, execute: Executor, quiet: bool = False,
              force: bool = False) -> RunSummary:
    """Run the study's missing trials with `execute`, storing each result in the driver."""
    start = time.perf_counter()
    claim_store(store, study, force)
    total, already = planned_count(study), stored_count(study, store)
    todo = total - already
    ran = failed = 0
    bar = tqdm(total=total, initial=already, unit="trial", desc=study.name, file=sys.stderr,
               disable=quiet or todo == 0, dynamic_ncols=True)
    try:
        for record in execute(missing(plan(study), store), todo):
            ran += store.add(record)
            failed += record.status == "failed"
            bar.update(1)
            if record.status == "failed":
                bar.write(f"trial failed: {record.condition} seed {record.seed}: {record.error}")
    finally:
        bar.close()
    return RunSummary(planned=total, already=already, ran=ran, failed_now=failed,
                      lost=todo - ran, wall_s=time.perf_counter() - start)
