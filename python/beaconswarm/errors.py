"""Errors that the user caused and that the command line reports in one line."""

from __future__ import annotations

import os
import reprlib
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any


class _Short(reprlib.Repr):
    """reprlib's bounded repr, with integers too long to print (Python refuses to print
    more than 4300 digits) shown by their length."""

    def repr_int(self, x: int, level: int) -> str:
        """An integer; a huge one by its number of digits."""
        if x.bit_length() > 128:
            return f"<an integer of about {int(x.bit_length() * 0.30103)} digits>"
        return super().repr_int(x, level)


_SHORT = _Short()  # a value's repr at bounded cost: 3 levels, 6 items each
_SHORT.maxlevel, _SHORT.maxlist, _SHORT.maxtuple, _SHORT.maxdict = 3, 6, 6, 6
_SHORT.maxset = _SHORT.maxfrozenset = _SHORT.maxdeque = _SHORT.maxarray = 6
_SHORT.maxstring, _SHORT.maxother, _SHORT.maxlong = 60, 60, 40


class UserError(ValueError):
    """A mistake in the user's input (file, flag, value); reported in one line, exit status 2.

    A ValueError, so that code catching the bad values of earlier versions still does."""


def short(value: Any, most: int = 60) -> str:
    """A value as an error message quotes it: its repr cut to the first `most` characters,
    at a cost bounded whatever the value (a YAML alias bomb's billion strings are shown by
    their first few; an array by its shape). checks.py and the flags quote through it."""
    if hasattr(value, "dtype") and getattr(value, "ndim", 0):  # an array, not a scalar
        return f"an array of shape {value.shape} ({value.dtype})"
    text = _SHORT.repr(value)
    if "\n" in text:  # an object's own repr over lines (a NumPy scalar array's)
        text = " ".join(text.split())
    return text if len(text) <= most else text[:most] + "..."


def said(exc: BaseException, most: int = 200) -> str:
    """What an exception says, as one line of at most `most` characters (the message of a
    user's code may be huge, span lines, or fail to print)."""
    try:
        text = " ".join(str(exc).split())
    except Exception:  # a __str__ that raises
        text = "(its message cannot be printed)"
    return text if len(text) <= most else text[:most] + "..."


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
def parsing(where: str) -> Iterator[None]:
    """Turn what a parser (JSON, TOML, YAML) raises on a hostile input into a UserError
    naming the input (`where`: its file, or the argument): a nesting thousands deep (a
    RecursionError), a number of more digits than Python converts (a bare ValueError)."""
    try:
        yield
    except RecursionError:
        raise UserError(f"{where}: nested too deeply") from None
    except ValueError as exc:
        if type(exc) is not ValueError or "digits" not in str(exc):
            raise
        raise UserError(f"{where}: a number of more than {sys.get_int_max_str_digits()} "
                        "digits") from None


@contextmanager
def writing(path: str | os.PathLike[str], flag: str) -> Iterator[None]:
    """Turn an OSError while writing `path` into a UserError naming the flag and the path."""
    try:
        yield
    except OSError as exc:
        raise UserError(f"{flag} {os.fspath(path)}: cannot write: {os_reason(exc)}") from None
