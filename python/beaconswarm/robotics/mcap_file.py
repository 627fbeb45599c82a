"""A trial as an MCAP file of ROS 2 messages (profile ros2, CDR): it opens in Foxglove,
and ROS 2's `ros2 bag` reads MCAP as its default storage. docs/viewer.md, "MCAP and ROS 2".
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np

from beaconswarm import __version__
from beaconswarm.robotics import ros2
from beaconswarm.robotics.cdr import nanoseconds
from beaconswarm.robotics.publish import Publisher, coverage_period_s
from beaconswarm.robotics.scene import (
    Building,
    Frame,
    Sensors,
    SensorSample,
    building_of,
    replay_frames,
)

# rosbag2's QoS of a recorded topic (`offered_qos_profiles`): reliable, keep last; /map
# transient local, so that `ros2 bag play` hands it to subscribers that come late.
_QOS = """- history: 1
  depth: 1
  reliability: 1
  durability: {durability}
  deadline:
    sec: 2147483647
    nsec: 4294967295
  lifespan:
    sec: 2147483647
    nsec: 4294967295
  liveliness: 1
  liveliness_lease_duration:
    sec: 2147483647
    nsec: 4294967295
  avoid_ros_namespace_conventions: false
"""


class McapSink:
    """An MCAP writer that registers each schema and topic the first time it is used."""

    def __init__(self, stream: IO[bytes]) -> None:
        """Start an MCAP file (ros2 profile, zstd chunks) on a binary stream."""
        from mcap.writer import CompressionType, Writer

        self.writer = Writer(stream, compression=CompressionType.ZSTD, chunk_size=4 << 20)
        self.writer.start(profile="ros2", library=f"beaconswarm {__version__}")
        self.schemas: dict[str, int] = {}
        self.channels: dict[str, int] = {}
        self.counts: dict[str, int] = {}

    def _channel(self, topic: ros2.Topic) -> int:
        """The channel id of a topic (registered now if new)."""
        if topic.name not in self.channels:
            if topic.type not in self.schemas:
                text = ros2.schema_text(topic.type).encode("utf-8")
                self.schemas[topic.type] = self.writer.register_schema(
                    topic.type, "ros2msg", text)
            qos = _QOS.format(durability=1 if topic.latched else 2)
            self.channels[topic.name] = self.writer.register_channel(
                topic.name, "cdr", self.schemas[topic.type], {"offered_qos_profiles": qos})
        return self.channels[topic.name]

    def write(self, topic: ros2.Topic, t: float, data: bytes) -> None:
        """One message at simulated time t."""
        channel = self._channel(topic)
        sequence = self.counts.get(topic.name, 0)
        self.counts[topic.name] = sequence + 1
        ns = nanoseconds(t)
        self.writer.add_message(channel, log_time=ns, data=data, publish_time=ns,
                                sequence=sequence)

    def finish(self, summary: Mapping[str, Any] | None) -> None:
        """The trial's metrics as the metadata record `beaconswarm`, and the file's end."""
        if summary:
            self.writer.add_metadata("beaconswarm", _strings(summary))
        self.writer.finish()


def _strings(summary: Mapping[str, Any]) -> dict[str, str]:
    """Metrics as metadata: every value a string (JSON where it is not one)."""
    return {str(k): v if isinstance(v, str) else json.dumps(v) for k, v in summary.items()
            if k != "replay"}


def write_mcap(replay: Mapping[str, Any], path: Path,
               summary: Mapping[str, Any] | None = None, sensors: Sensors | None = None) -> None:
    """Write a replay (and the sensors sampled while it ran, if any) as an MCAP file."""
    building = building_of(replay)
    with open(path, "wb") as stream:
        sink = McapSink(stream)
        publisher = Publisher(sink, building, int(replay["robots"]))
        publisher.map()
        coverage = _Coverage(publisher, building, len(replay["frames"]))
        samples = iter(sensors.samples if sensors else ())
        for frame, batch in _with_samples(replay_frames(replay, building), samples):
            for sample in batch:
                publisher.sensors(sample)
            publisher.frame(frame)
            coverage.add(frame)
        sink.finish({**(summary or {}), "beaconswarm_version": __version__})


def _with_samples(frames: Iterator[Frame], samples: Iterator[SensorSample]
                  ) -> Iterator[tuple[Frame, list[SensorSample]]]:
    """Each frame with the sensor samples up to its time (the last frame takes the rest)."""
    pending = next(samples, None)
    frame = next(frames, None)
    while frame is not None:
        after = next(frames, None)
        batch = []
        while pending is not None and (after is None or pending.t <= frame.t + 1e-9):
            batch.append(pending)
            pending = next(samples, None)
        yield frame, batch
        frame = after


class _Coverage:
    """/coverage: the floor seen so far, each coverage period and at the last frame."""

    def __init__(self, publisher: Publisher, building: Building, frames: int) -> None:
        """Nothing seen yet; `frames` frames to come."""
        self.publisher = publisher
        self.seen = np.zeros(building.coverage_cols * building.coverage_rows, dtype=bool)
        self.period = coverage_period_s(building)
        self.left = frames
        self.due = 0.0

    def add(self, frame: Frame) -> None:
        """The cells a frame saw; the grid written if it is due."""
        self.left -= 1
        if frame.cov_new is not None:
            self.seen[frame.cov_new] = True
        if frame.t + 1e-9 >= self.due or self.left == 0:
            self.publisher.coverage(frame.t, self.seen)
            self.due = frame.t + self.period
