"""Errors that the user caused and that the command line reports in one line."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


class UserError(ValueError):
    """A mistake in the user's input (file, flag, value); reported in one line, exit status 2.

    A ValueError, so that code catching the bad values of earlier versions still does."""


def os_reason(exc: OSError) -> str:
    """An OSError's reason in a few words."""
    return exc.strerror or type(exc).__name__


def output_path(path: str | os.PathLike[str], flag: str, directory: bool = False) -> Path:
    """Check early that an output file (or folder) can be written; UserError naming the flag."""
    text = os.fspath(path)
    if not text:
        raise UserError(f"{flag}: empty path")
    p = Path(text)
    if not directory and p.is_dir():
        raise UserError(f"{flag} {p}: is a directory, expected a file name")
    if directory and p.exists() and not p.is_dir():
        raise UserError(f"{flag} {p}: exists and is not a directory")
    parent = p if directory and p.is_dir() else p.parent
    probe = parent
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir():
        raise UserError(f"{flag} {p}: {probe} is not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise UserError(f"{flag} {p}: {probe} is not writable")
    return p


@contextmanager
def writing(path: str | os.PathLike[str], flag: str) -> Iterator[None]:
    """Turn an OSError while writing `path` into a UserError naming the flag and the path."""
    try:
        yield
    except OSError as exc:
        raise UserError(f"{flag} {os.fspath(path)}: cannot write: {os_reason(exc)}") from None
