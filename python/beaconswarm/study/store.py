"""The study store: one SQLite file (WAL), one row per finished trial, written by one process."""

from __future__ import annotations

import fcntl
import json
import sqlite3
import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from beaconswarm.errors import UserError

SCHEMA_VERSION = "1"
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


class Store:
    """A study database; open it for writing with `writer=True` (one writer at a time)."""

    def __init__(self, path: str | Path, writer: bool = False) -> None:
        self.path = Path(path)
        self._lock: IO[str] | None = None
        if writer:
            self._take_lock()
        elif not self.path.is_file():
            raise UserError(f"{self.path}: no such study database")
        try:
            self.db = sqlite3.connect(self.path, timeout=30.0)
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.execute("PRAGMA synchronous=NORMAL")
            if writer:
                self.db.executescript(SCHEMA)
            self._check_schema()
        except sqlite3.DatabaseError as exc:
            self.close()
            raise UserError(f"{self.path}: not a study database ({exc})") from exc

    def _take_lock(self) -> None:
        """Hold an exclusive lock beside the database so that only one driver writes."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = open(f"{self.path}.lock", "w")  # held open while writing
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            self._lock.close()
            self._lock = None
            raise UserError(f"{self.path}: another study run is writing to it") from exc

    def _check_schema(self) -> None:
        """Refuse files that are SQLite but not a study store."""
        tables = {r[0] for r in self.db.execute("SELECT name FROM sqlite_master")}
        if not {"meta", "trials"} <= tables:
            raise UserError(f"{self.path}: not a study database (no trials table)")
        version = self.get_meta("schema_version")
        if version is None and self._lock is not None:
            self.set_meta("schema_version", SCHEMA_VERSION)
        elif version is not None and version != SCHEMA_VERSION:
            raise UserError(f"{self.path}: study database schema {version}, "
                            f"this version reads {SCHEMA_VERSION}")

    def close(self) -> None:
        """Close the database and release the writer's lock."""
        if getattr(self, "db", None) is not None:
            self.db.close()
            self.db = None
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def __enter__(self) -> Store:
        """Use the store as a context manager."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close on leaving the context."""
        self.close()

    def get_meta(self, key: str) -> str | None:
        """A value from the meta table, or None."""
        row = self.db.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return None if row is None else row[0]

    def set_meta(self, key: str, value: str) -> None:
        """Set a meta value (committed at once)."""
        with self.db:
            self.db.execute("INSERT INTO meta (key, value) VALUES (?, ?) "
                            "ON CONFLICT (key) DO UPDATE SET value = excluded.value",
                            (key, value))

    def done_keys(self) -> set[tuple[str, int]]:
        """The (condition, seed) keys already stored."""
        return {(c, s) for c, s in self.db.execute("SELECT condition, seed FROM trials")}

    def add(self, record: TrialRecord) -> bool:
        """Store one trial and commit at once; False if that key was already stored."""
        placeholders = ", ".join("?" for _ in COLUMNS)
        with self.db:
            cur = self.db.execute(
                f"INSERT INTO trials ({', '.join(COLUMNS)}) VALUES ({placeholders}) "
                "ON CONFLICT (condition, seed) DO NOTHING", record.row())
        return cur.rowcount == 1

    def add_many(self, records: Iterable[TrialRecord]) -> int:
        """Store trials one commit each; the number newly stored."""
        return sum(self.add(r) for r in records)

    def delete_failed(self) -> int:
        """Forget failed trials so that the next run retries them; how many were removed."""
        with self.db:
            return self.db.execute("DELETE FROM trials WHERE status = 'failed'").rowcount

    def rows(self) -> list[dict[str, Any]]:
        """All stored trials as dicts (metrics parsed), in key order."""
        cur = self.db.execute(f"SELECT {', '.join(COLUMNS)} FROM trials "
                              "ORDER BY condition, trial_index, seed")
        out = []
        for values in cur:
            row = dict(zip(COLUMNS, values, strict=True))
            row["metrics"] = None if row["metrics"] is None else json.loads(row["metrics"])
            out.append(row)
        return out

    def code_versions(self) -> list[str]:
        """The distinct code versions of the stored trials."""
        return [r[0] for r in self.db.execute(
            "SELECT DISTINCT code_version FROM trials ORDER BY code_version")]

    def counts(self) -> dict[str, int]:
        """How many trials are stored per status."""
        return dict(self.db.execute("SELECT status, COUNT(*) FROM trials GROUP BY status"))
