"""Running a study: plan its trials, run what is missing, store each result as it finishes."""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import importlib.metadata
import itertools
import json
import os
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from beaconswarm.errors import UserError
from beaconswarm.interrupts import is_ctrl_c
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
THREAD_PREFIX = "beaconswarm-trial"  # the local workers' thread names
TINY_TRIAL = {"map": "#####\n#B..#\n#####\n", "robots": 1, "seed": 0, "time_cap_s": 1.0}
# What a key says of a field, where its name alone would not tell (the refusal names it).
FIELD_WORDS = {"seeds": "pair_ilps (the seeds' rule)", "source": "the Python pair's source",
               "map": "the map's content"}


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


@functools.cache
def core_version() -> str | None:
    """The core's version as its trials' metrics give it (`core_version`: version and source
    hash), from one tiny trial; for the records of failed trials, which have no metrics."""
    from beaconswarm import _core

    try:
        return str(json.loads(_core.run_trial(json.dumps(TINY_TRIAL)))["core_version"])
    except Exception:  # a core that cannot run the tiniest trial: its failures say so
        return None


def code_version(metrics: dict[str, Any] | None) -> str:
    """The code version stored with a trial: package version and git revision, core version
    (a failed trial's too) and build."""
    core = core_version() if metrics is None else metrics.get("core_version")
    version = f"beaconswarm {package_version()}; core "
    return version + (f"{core} " if core else "") + f"build {core_build()}"


def run_one(spec: TrialSpec) -> TrialRecord:
    """Run one trial; a trial that fails becomes a failed record, never an exception (but a
    real Ctrl-C): whatever a Python pair raises, SystemExit and KeyboardInterrupt too."""
    from beaconswarm import core

    start = time.perf_counter()
    try:
        _check_pair_source(spec.condition)
        metrics, error = core.run_trial(trial_config(spec)), None
        metrics.pop("replay", None)
    except Exception as exc:  # a failed trial is data: the study goes on
        metrics, error = None, f"{type(exc).__name__}: {exc}"
    except getattr(core, "PanicException", ()) as exc:  # a core bug (a BaseException)
        metrics, error = None, f"core panic: {exc}"
    except BaseException as exc:  # a pair's SystemExit, KeyboardInterrupt...: its failure
        if is_ctrl_c(exc):
            raise
        metrics, error = None, f"{type(exc).__name__}: {exc}"
    return record_of(spec, "ok" if error is None else "failed", error, metrics,
                     code_version(metrics), time.perf_counter() - start)


def _check_pair_source(cond: Condition) -> None:
    """Refuse to run a Python pair whose module here (a Dask worker's, say) is not the one
    whose source digest the condition's key holds."""
    if cond.pair_source is None or cond.algorithm is None:
        return
    from beaconswarm import controllers

    here = controllers.source_digest(cond.algorithm)
    if here != cond.pair_source:
        raise UserError(f"algorithm {cond.algorithm!r}: its module here has source digest "
                        f"{here}, the study's has {cond.pair_source} (another version of the "
                        "pair's file)")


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
    pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix=THREAD_PREFIX)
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


def trials_still_running(grace_s: float) -> bool:
    """Whether a local worker thread still runs a trial after up to `grace_s` seconds, once
    its pool is shut down (idle workers end at once; a Python pair may block for ever, and
    an interrupted run must not wait for it)."""
    deadline = time.monotonic() + grace_s
    for thread in threading.enumerate():
        if thread.name.startswith(THREAD_PREFIX):
            thread.join(max(0.0, deadline - time.monotonic()))
            if thread.is_alive():
                return True
    return False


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
    return _digest(study.base_seed, (c.key for c in study.conditions))


def _digest(base_seed: int, keys: Iterable[str]) -> str:
    """The conditions digest of a base seed and condition keys."""
    text = json.dumps({"base_seed": base_seed, "conditions": sorted(keys)})
    return hashlib.blake2b(text.encode("utf-8"), digest_size=16).hexdigest()


def earlier_key(cond: Condition) -> str:
    """The condition's key as versions before the seeds' rule and the pair's source digest
    were in keys wrote it."""
    return dataclasses.replace(cond, pair_source=None, ilp_paired=False).key


def claim_store(store: Store, study: Study, force: bool = False,
                update: bool = False) -> int:
    """Bind the store to this study; refuse a store of another study or of changed conditions.

    With `force`, a store that holds another study is emptied first (a fresh start). With
    `update`, a store of this study (its name and base seed) whose conditions changed keeps
    the trials of the conditions the study still has and forgets the others: a trial is a
    pure function of its condition's key (everything that decides it) and its seed, so those
    trials are the ones a fresh run would give. The trials of a study with `pair_ilps` that an
    earlier version stored (keys without the seeds' rule) take the keys of today, where their
    seeds prove them that rule's. Returns how many trials were forgotten.
    """
    same = _same_study(store, study)
    renames = _earlier_paired_keys(store, study) if same else {}
    problem = _claim_problem(store, study, renames)
    if problem and not force and not (update and same):
        keep = "--update to keep the trials of the conditions it still has, " if same else ""
        raise UserError(f"{store.path}: {problem}: use {keep}--force to discard its trials "
                        "and start over, or another --db")
    for old, new in renames.items():
        store.rename_condition(old, new)
    forgotten = 0
    if problem and update and same:
        forgotten = store.delete_conditions_except({c.key for c in study.conditions})
    elif problem:
        forgotten = store.clear()
    _write_claim(store, study)
    return forgotten


def _write_claim(store: Store, study: Study) -> None:
    """The study's meta data in the store, and the labels of its trials as the file has them
    (a map file renamed with the same content is the same condition, under its new name)."""
    store.set_meta("study_name", study.name)
    store.set_meta("base_seed", str(study.base_seed))
    store.set_meta("conditions_digest", conditions_digest(study))
    store.set_meta("condition_keys", json.dumps(sorted({c.key for c in study.conditions})))
    store.set_meta("study_file", study.path)
    store.set_meta("study_toml", study.text)
    for cond in study.conditions:
        if cond.map_path is not None:
            store.relabel(cond.key, cond.map_path, cond.family)


def _same_study(store: Store, study: Study) -> bool:
    """Whether the store holds this study's name and base seed (or no study yet)."""
    name, seed = store.get_meta("study_name"), store.get_meta("base_seed")
    return name is None or (name, seed) == (study.name, str(study.base_seed))


def _earlier_paired_keys(store: Store, study: Study) -> dict[str, str]:
    """Stored conditions of an earlier version's key (no seeds' rule) whose every trial has
    the seed of this study's paired condition: their key of today, by their stored key."""
    stored, keys = set(store.conditions()), {c.key for c in study.conditions}
    out = {}
    for cond in study.conditions:
        old = earlier_key(cond)
        if not cond.ilp_paired or old not in stored or old in keys or cond.key in stored:
            continue
        spec = cond.seed_spec()
        if all(seed == trial_seed(study.base_seed, spec, index)
               for index, seed in store.seeds_of(old)):
            out[old] = cond.key
    return out


def _claim_problem(store: Store, study: Study, renames: dict[str, str]) -> str | None:
    """Why the store cannot take this study's trials (None: it can), naming what differs."""
    name, seed = store.get_meta("study_name"), store.get_meta("base_seed")
    if not _same_study(store, study):
        return (f"holds study {name!r} with base seed {seed}; this is {study.name!r} "
                f"with base seed {study.base_seed}")
    keys = {c.key for c in study.conditions}
    stored = {renames.get(k, k) for k in store.conditions()}
    listed = _listed_keys(store)
    if listed is not None:
        ok = listed == keys and stored <= keys
    else:  # a store of an earlier version: its digest, of its keys then, or none at all
        digest = store.get_meta("conditions_digest")
        earlier = _digest(study.base_seed, (earlier_key(c) for c in study.conditions))
        ok = stored <= keys and digest in (None, conditions_digest(study), earlier)
    if ok:
        return None
    return f"holds study {name!r} with other conditions ({differences(listed or stored, keys)})"


def _listed_keys(store: Store) -> set[str] | None:
    """The condition keys the store was last claimed with (None before they were kept)."""
    text = store.get_meta("condition_keys")
    if text is None:
        return None
    try:
        keys = json.loads(text)
    except json.JSONDecodeError:
        keys = None
    if not isinstance(keys, list) or not all(isinstance(k, str) for k in keys):
        raise UserError(f"{store.path}: damaged study database (its condition keys)")
    return set(keys)


def differences(before: set[str], after: set[str], most: int = 3) -> str:
    """What differs between two sets of condition keys, group by group, in a few words:
    `groups.a: pair_ilps (the seeds' rule) changed; groups.b is new`."""
    old, new = _specs_by_group(before), _specs_by_group(after)
    notes = []
    for group in sorted(old.keys() | new.keys()):
        if group not in new:
            notes.append(f"groups.{group} is gone")
        elif group not in old:
            notes.append(f"groups.{group} is new")
        elif fields := _changed_fields(old[group], new[group]):
            notes.append(f"groups.{group}: {', '.join(fields)} changed")
    if not notes:
        return "the study file changed"
    more = f"; {len(notes) - most} more" if len(notes) > most else ""
    return "; ".join(notes[:most]) + more


def _specs_by_group(keys: Iterable[str]) -> dict[str, list[dict[str, str]]]:
    """Condition keys as their spec's fields (`name=value` parts), by group."""
    out: dict[str, list[dict[str, str]]] = {}
    for key in keys:
        group, _, spec = key.partition("|")
        fields = dict(part.partition("=")[::2] for part in spec.split(";") if part)
        out.setdefault(group, []).append(fields)
    return out


def _changed_fields(old: list[dict[str, str]], new: list[dict[str, str]]) -> list[str]:
    """The fields whose values differ between two lists of specs, in words (FIELD_WORDS)."""
    names = dict.fromkeys([n for spec in [*old, *new] for n in spec])
    return [FIELD_WORDS.get(n, n) for n in names
            if {s.get(n) for s in old} != {s.get(n) for s in new}]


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
