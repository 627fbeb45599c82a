"""The study store: one SQLite file (WAL), one row per finished trial, written by one process."""

from __future__ import annotations

import json
import os
import sqlite3
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import wraps
from pathlib import Path
from typing import Any, TypeVar

from filelock import FileLock, Timeout

from beaconswarm.checks import input_file
from beaconswarm.errors import UserError, parsing

try:  # POSIX: a lock on the database file itself (its inode), however the file is reached
    import fcntl
except ImportError:  # pragma: no cover - Windows keeps the lock file beside the path only
    fcntl = None  # type: ignore[assignment]

SCHEMA_VERSION = "1"
# PRAGMA application_id of a study store ("BSW1"), written when the store is created.
APPLICATION_ID = 0x42535731
T = TypeVar("T")
SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS trials (
    id INTEGER PRIMARY KEY,
    condition TEXT NOT NULL,
    seed INTEGER NOT NULL,
    trial_index INTEGER NOT NULL,
    group_name TEXT NOT NULL,
    family TEXT NOT NULL,
    kind TEXT NOT NULL,
    level TEXT NOT NULL,
    map_path TEXT,
    robots INTEGER NOT NULL,
    ilp_s REAL NOT NULL,
    beacon_mode TEXT NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('ok', 'failed')),
    error TEXT,
    metrics TEXT,
    code_version TEXT NOT NULL,
    wall_s REAL NOT NULL,
    finished_at REAL NOT NULL,
    UNIQUE (condition, seed)
);
"""
# Looks a trial up by its condition and index (a stored set never gains a second copy);
# made by every writer, so stores of earlier versions get it too.
INDEX = "CREATE INDEX IF NOT EXISTS trials_by_index ON trials (condition, trial_index)"
COLUMNS = (
    "condition", "seed", "trial_index", "group_name", "family", "kind", "level", "map_path",
    "robots", "ilp_s", "beacon_mode", "status", "error", "metrics", "code_version", "wall_s",
    "finished_at",
)


@dataclass(frozen=True)
class TrialRecord:
    """One finished trial, as stored: its condition, seed, outcome and metrics."""

    condition: str
    seed: int
    trial_index: int
    group_name: str
    family: str
    kind: str
    level: str
    map_path: str | None
    robots: int
    ilp_s: float
    beacon_mode: str
    status: str
    error: str | None
    metrics: dict[str, Any] | None
    code_version: str
    wall_s: float

    def row(self) -> tuple[Any, ...]:
        """The record as a row of the trials table (metrics as canonical JSON)."""
        metrics = None if self.metrics is None else json.dumps(self.metrics, sort_keys=True)
        values = dict(self.__dict__, metrics=metrics, finished_at=time.time())
        return tuple(values[c] for c in COLUMNS)


# SQLite's errors that are about the disk or the file's access, not the file's contents.
ACCESS_ERRORS = {
    "SQLITE_FULL": "the disk is full",
    "SQLITE_READONLY": "the file or its folder is read-only",
    "SQLITE_CANTOPEN": "cannot open the file",
    "SQLITE_BUSY": "another program holds it locked",
    "SQLITE_LOCKED": "another program holds it locked",
    "SQLITE_IOERR": "the disk could not be read or written",
    "SQLITE_PERM": "permission denied",
}


def database_problem(exc: sqlite3.Error) -> str:
    """What an SQLite error says of the file: the disk or access, else damage."""
    name = getattr(exc, "sqlite_errorname", "") or ""
    for code, words in ACCESS_ERRORS.items():
        if name.startswith(code):
            return f"{words} ({exc})"
    text = str(exc)
    for needle, words in (("disk is full", "the disk is full"),
                          ("readonly", "the file or its folder is read-only"),
                          ("unable to open", "cannot open the file"),
                          ("locked", "another program holds it locked"),
                          ("disk I/O", "the disk could not be read or written")):
        if needle in text:
            return f"{words} ({exc})"
    return f"damaged or not a study database ({exc})"


def _database_errors(method: Callable[..., T]) -> Callable[..., T]:
    """A store method whose SQLite or JSON failures become one-line UserErrors (metrics
    nested thousands deep or holding a number of thousands of digits too)."""

    @wraps(method)
    def wrapper(self: Store, *args: Any, **kwargs: Any) -> T:
        try:
            with parsing(f"{self.path}: damaged study database (bad metrics)"):
                return method(self, *args, **kwargs)
        except sqlite3.Error as exc:
            raise UserError(f"{self.path}: {database_problem(exc)}") from None
        except (json.JSONDecodeError, TypeError) as exc:
            raise UserError(f"{self.path}: damaged study database (bad metrics: {exc})"
                            ) from None

    return wrapper


class Store:
    """A study database; open it for writing with `writer=True` (one writer at a time).

    A writer holds two locks: a lock file beside the database's real path (`filelock`, on
    every system) and, on POSIX, an exclusive `flock` on the database file itself, so a
    second writer is refused however it reaches the file (a symlink, a hard link, another
    mount of the folder). A reader opens the file read-only and writes nothing to it."""

    def __init__(self, path: str | Path, writer: bool = False) -> None:
        self.path = Path(path)
        self.db: sqlite3.Connection | None = None
        self._lock: FileLock | None = None
        self._inode_lock: int | None = None
        if writer:
            self._take_lock()
        else:
            input_file(self.path, "study database")
        try:
            self._open(writer)
        except sqlite3.Error as exc:
            self.close()
            raise UserError(f"{self.path}: {database_problem(exc)}") from None
        except BaseException:
            self.close()
            raise

    def _open(self, writer: bool) -> None:
        """Connect, check that the file is a study store (or new), and create the schema."""
        if self.path.exists() and not self.path.is_file():
            raise UserError(f"{self.path}: not a file")
        self.db = self._connect(writer)
        tables = {r[0] for r in self.db.execute("SELECT name FROM sqlite_master")}
        if tables:
            self._check_schema(tables)
        elif not writer:
            raise UserError(f"{self.path}: not a study database (it is empty)")
        if not writer:
            return
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=NORMAL")
        if not tables:
            self.db.executescript(SCHEMA)
            self.db.execute(f"PRAGMA application_id = {APPLICATION_ID}")
            self.set_meta("schema_version", SCHEMA_VERSION)
        with self.db:
            self.db.execute(INDEX)

    def _connect(self, writer: bool) -> sqlite3.Connection:
        """A connection: read-write for the writer; read-only for a reader, and on media that
        cannot be written at all (no -shm file can be made), as an immutable file."""
        if writer:
            return sqlite3.connect(self.path, timeout=30.0)
        uri = self.path.resolve().as_uri()
        db = sqlite3.connect(f"{uri}?mode=ro", uri=True, timeout=30.0)
        try:
            db.execute("SELECT name FROM sqlite_master").fetchall()
            return db
        except sqlite3.OperationalError:
            db.close()
        return sqlite3.connect(f"{uri}?mode=ro&immutable=1", uri=True, timeout=30.0)

    def _take_lock(self) -> None:
        """Hold the writer's locks (see the class), or refuse: another run is writing."""
        busy = UserError(f"{self.path}: another study run is writing to it")
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            lock = FileLock(f"{self.path.resolve()}.lock")
            lock.acquire(timeout=0)
        except Timeout:
            raise busy from None
        except OSError as exc:
            raise UserError(f"{self.path}: cannot create its lock file: "
                            f"{exc.strerror or exc}") from None
        self._lock = lock
        if fcntl is None or self.path.is_dir():
            return
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            self.close()
            raise UserError(f"{self.path}: cannot open it for writing: "
                            f"{exc.strerror or exc}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            self.close()
            raise busy from None
        self._inode_lock = fd

    def _check_schema(self, tables: set[str]) -> None:
        """Refuse a file that is SQLite but not a study store of this schema, before writing."""
        app_id = self.db.execute("PRAGMA application_id").fetchone()[0]
        if app_id not in (0, APPLICATION_ID) or not {"meta", "trials"} <= tables:
            raise UserError(f"{self.path}: not a study database (another application's "
                            "SQLite file?): use another --db")
        version = self.get_meta("schema_version")
        if version is None:
            raise UserError(f"{self.path}: not a study database (no schema version): "
                            "use another --db")
        if version != SCHEMA_VERSION:
            raise UserError(f"{self.path}: study database schema {version}, "
                            f"this version reads {SCHEMA_VERSION}")
        columns = {r[1] for r in self.db.execute("PRAGMA table_info(trials)")}
        lacking = [c for c in COLUMNS if c not in columns]
        if lacking:
            raise UserError(f"{self.path}: damaged study database (trials lack the column(s) "
                            f"{', '.join(lacking)})")

    def close(self) -> None:
        """Close the database and release the writer's locks (the file's after SQLite's
        connection: closing a descriptor of the file drops the process's POSIX locks)."""
        if self.db is not None:
            self.db.close()
            self.db = None
        if self._inode_lock is not None:
            os.close(self._inode_lock)
            self._inode_lock = None
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def __enter__(self) -> Store:
        """Use the store as a context manager."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close on leaving the context."""
        self.close()

    @_database_errors
    def get_meta(self, key: str) -> str | None:
        """A value from the meta table, or None."""
        row = self.db.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return None if row is None else row[0]

    @_database_errors
    def set_meta(self, key: str, value: str) -> None:
        """Set a meta value (committed at once)."""
        with self.db:
            self.db.execute("INSERT INTO meta (key, value) VALUES (?, ?) "
                            "ON CONFLICT (key) DO UPDATE SET value = excluded.value",
                            (key, value))

    @_database_errors
    def done_keys(self) -> set[tuple[str, int]]:
        """The (condition, seed) keys already stored."""
        return {(c, s) for c, s in self.db.execute("SELECT condition, seed FROM trials")}

    @_database_errors
    def has(self, condition: str, seed: int) -> bool:
        """Whether the trial (condition, seed) is stored."""
        return self.db.execute("SELECT 1 FROM trials WHERE condition = ? AND seed = ?",
                               (condition, seed)).fetchone() is not None

    @_database_errors
    def count_below(self, condition: str, trials: int) -> int:
        """How many trials of `condition` with an index below `trials` are stored."""
        return self.db.execute("SELECT COUNT(*) FROM trials WHERE condition = ? "
                               "AND trial_index < ?", (condition, trials)).fetchone()[0]

    @_database_errors
    def conditions(self) -> list[str]:
        """The distinct condition keys of the stored trials."""
        return [r[0] for r in self.db.execute("SELECT DISTINCT condition FROM trials")]

    @_database_errors
    def clear(self) -> int:
        """Forget every trial and the study's meta data (a fresh start); how many trials."""
        with self.db:
            n = self.db.execute("DELETE FROM trials").rowcount
            self.db.execute("DELETE FROM meta WHERE key != 'schema_version'")
        return n

    @_database_errors
    def delete_conditions_except(self, keep: set[str]) -> int:
        """Forget the trials of every condition not in `keep`; how many were removed."""
        with self.db:
            return sum(self.db.execute("DELETE FROM trials WHERE condition = ?", (c,)).rowcount
                       for c in self.conditions() if c not in keep)

    @_database_errors
    def seeds_of(self, condition: str) -> list[tuple[int, int]]:
        """The (trial index, seed) of every stored trial of `condition`."""
        return list(self.db.execute("SELECT trial_index, seed FROM trials WHERE condition = ?",
                                    (condition,)))

    @_database_errors
    def rename_condition(self, old: str, new: str) -> int:
        """Give the trials of condition `old` the key `new` (a key's format of an earlier
        version); how many trials."""
        with self.db:
            return self.db.execute("UPDATE trials SET condition = ? WHERE condition = ?",
                                   (new, old)).rowcount

    @_database_errors
    def relabel(self, condition: str, map_path: str | None, family: str) -> int:
        """Set the labels that are no part of a trial's key (its map file's name and the
        family named after it) on the trials of `condition`; how many changed."""
        with self.db:
            return self.db.execute(
                "UPDATE trials SET map_path = ?, family = ? WHERE condition = ? "
                "AND (map_path IS NOT ? OR family IS NOT ?)",
                (map_path, family, condition, map_path, family)).rowcount

    @_database_errors
    def add(self, record: TrialRecord) -> bool:
        """Store one trial and commit at once; False if that key was already stored.

        Refuses (UserError) a trial whose condition holds its index with another seed: a
        second copy of a stored set (the seeds' rule changed, but not the key)."""
        placeholders = ", ".join("?" for _ in COLUMNS)
        with self.db:
            other = self.db.execute(
                "SELECT seed FROM trials WHERE condition = ? AND trial_index = ? AND seed != ?",
                (record.condition, record.trial_index, record.seed)).fetchone()
            if other is not None:
                raise UserError(f"{self.path}: already holds trial {record.trial_index} of "
                                f"{record.condition!r} with seed {other[0]}, not {record.seed}")
            cur = self.db.execute(
                f"INSERT INTO trials ({', '.join(COLUMNS)}) VALUES ({placeholders}) "
                "ON CONFLICT (condition, seed) DO NOTHING", record.row())
        return cur.rowcount == 1

    def add_many(self, records: Iterable[TrialRecord]) -> int:
        """Store trials one commit each; the number newly stored."""
        return sum(self.add(r) for r in records)

    @_database_errors
    def delete_failed(self) -> int:
        """Forget failed trials so that the next run retries them; how many were removed."""
        with self.db:
            return self.db.execute("DELETE FROM trials WHERE status = 'failed'").rowcount

    @_database_errors
    def rows(self) -> list[dict[str, Any]]:
        """All stored trials as dicts (metrics parsed), in key order."""
        cur = self.db.execute(f"SELECT {', '.join(COLUMNS)} FROM trials "
                              "ORDER BY condition, trial_index, seed")
        out = []
        for values in cur:
            row = dict(zip(COLUMNS, values, strict=True))
            row["metrics"] = None if row["metrics"] is None else json.loads(row["metrics"])
            if row["metrics"] is not None and not isinstance(row["metrics"], dict):
                raise UserError(f"{self.path}: damaged study database (trial {row['seed']}: "
                                "metrics are not an object)")
            out.append(row)
        return out

    @_database_errors
    def code_versions(self) -> list[str]:
        """The distinct code versions of the stored trials."""
        return [r[0] for r in self.db.execute(
            "SELECT DISTINCT code_version FROM trials ORDER BY code_version")]

    @_database_errors
    def counts(self) -> dict[str, int]:
        """How many trials are stored per status."""
        return dict(self.db.execute("SELECT status, COUNT(*) FROM trials GROUP BY status"))
