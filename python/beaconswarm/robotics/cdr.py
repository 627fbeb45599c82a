"""A small encoder of ROS 2 messages as CDR (little-endian XCDR1, as rmw writes them).

mcap-ros2-support encodes a message from nested dicts field by field in Python, about
18 ms for 2,000 poses; this encoder writes arrays of numbers with NumPy in one go, so a
2,000-robot trial exports in about the time its replay takes to write. The tests decode
every message it writes with mcap-ros2-support's reader.
"""

from __future__ import annotations

import struct

import numpy as np

HEADER = b"\x00\x01\x00\x00"  # CDR, little-endian
_PACK = {"i32": struct.Struct("<i"), "u32": struct.Struct("<I"), "f32": struct.Struct("<f"),
         "f64": struct.Struct("<d"), "u8": struct.Struct("<B")}


class Cdr:
    """One message being encoded; `done()` gives its bytes (encapsulation header first)."""

    def __init__(self) -> None:
        """An empty message."""
        self.buf = bytearray(HEADER)

    @property
    def pos(self) -> int:
        """The offset from the start of the payload (where alignment counts from)."""
        return len(self.buf) - 4

    def align(self, n: int) -> None:
        """Pad to a multiple of n bytes."""
        pad = -self.pos % n
        if pad:
            self.buf += bytes(pad)

    def put(self, kind: str, value: float) -> None:
        """One primitive: i32, u32, f32, f64 or u8 (a bool too)."""
        packer = _PACK[kind]
        self.align(packer.size)
        self.buf += packer.pack(value)

    def string(self, text: str) -> None:
        """A string: its length with the terminating NUL, the bytes, the NUL."""
        data = text.encode("utf-8")
        self.put("u32", len(data) + 1)
        self.buf += data + b"\x00"

    def array(self, values: np.ndarray, dtype: str, sequence: bool = True) -> None:
        """Numbers of one type (a sequence: its count first); dtype as NumPy's, e.g. '<f8'."""
        data = np.ascontiguousarray(values, dtype=dtype)
        if sequence:
            self.put("u32", data.shape[0] if data.ndim else 1)
        if data.size:
            self.align(data.dtype.itemsize)
            self.buf += data.tobytes()

    def raw(self, data: bytes, alignment: int) -> None:
        """Bytes encoded elsewhere that start at this alignment."""
        self.align(alignment)
        self.buf += data

    def stamp(self, t: float) -> None:
        """A builtin_interfaces/Time of simulated seconds."""
        sec, nanosec = stamp_of(t)
        self.put("i32", sec)
        self.put("u32", nanosec)

    def header(self, t: float, frame_id: str) -> None:
        """A std_msgs/Header."""
        self.stamp(t)
        self.string(frame_id)

    def done(self) -> bytes:
        """The message's bytes."""
        return bytes(self.buf)


def stamp_of(t: float) -> tuple[int, int]:
    """Seconds as (sec, nanosec)."""
    ns = nanoseconds(t)
    return ns // 1_000_000_000, ns % 1_000_000_000


def nanoseconds(t: float) -> int:
    """Seconds as whole nanoseconds."""
    return int(round(t * 1e9))


class Template:
    """A message whose layout stays the same from one time to the next (one entry per
    robot): encoded once, then only its stamps and numbers are written over."""

    def __init__(self, data: bytes, stamps: list[int], numbers: list[int]) -> None:
        """The bytes, the payload offsets of each Time and of each run of float64 to fill."""
        self.data = np.frombuffer(data, dtype=np.uint8).copy()
        self.stamps = np.asarray(stamps, dtype=np.int64) + 4
        self.numbers = np.asarray(numbers, dtype=np.int64) + 4

    def fill(self, t: float, values: np.ndarray) -> bytes:
        """The message at time t with `values` (one row of float64 per number offset)."""
        out = self.data.copy()
        sec, nanosec = stamp_of(t)
        stamp = np.array([sec, nanosec], dtype="<u4").view(np.uint8)
        if len(self.stamps):
            out[self.stamps[:, None] + np.arange(8)] = stamp
        rows = np.ascontiguousarray(values, dtype="<f8").reshape(len(self.numbers), -1)
        width = rows.shape[1] * 8
        out[self.numbers[:, None] + np.arange(width)] = rows.view(np.uint8)
        return out.tobytes()
