"""The messages of a trial, topic by topic, to a sink: an MCAP file or a Foxglove
WebSocket server. Both get the same topics and the same bytes."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from beaconswarm.robotics import ros2
from beaconswarm.robotics.scene import Building, Frame, SensorSample


class Sink(Protocol):
    """Where messages go."""

    def write(self, topic: ros2.Topic, t: float, data: bytes) -> None:
        """One message on a topic at simulated time t (s)."""


class Publisher:
    """Turns a trial's frames and sensor samples into messages on a sink."""

    def __init__(self, sink: Sink, building: Building, robots: int) -> None:
        """A publisher of `robots` robots in `building`."""
        self.sink = sink
        self.building = building
        self.tf = ros2.tf_template(robots)
        self.markers = ros2.MarkerEncoder(building)

    def map(self, t: float = 0.0) -> None:
        """The building on /map (its stamp stays 0: the map does not change)."""
        self.sink.write(ros2.MAP, t, ros2.map_grid(self.building))

    def frame(self, frame: Frame) -> None:
        """The swarm: /poses, /tf, /markers and the /metrics series."""
        t = frame.t
        self.sink.write(ros2.POSES, t, ros2.pose_array(t, frame.pos))
        self.sink.write(ros2.TF, t, ros2.tf_message(self.tf, t, frame.pos))
        self.sink.write(ros2.MARKERS, t, self.markers.encode(frame))
        for name, value in frame.scalars().items():
            self.sink.write(ros2.METRICS[name], t, ros2.float64(value))

    def coverage(self, t: float, seen: np.ndarray) -> None:
        """The floor seen so far on /coverage."""
        self.sink.write(ros2.COVERAGE, t, ros2.coverage_grid(t, self.building, seen))

    def sensors(self, sample: SensorSample) -> None:
        """The infrared rays (/robot_I/scan) and the radio messages (/radio) of one tick."""
        t = sample.t
        for robot, ranges in sample.rays.items():
            self.sink.write(ros2.scan_topic(robot), t, ros2.laser_scan(t, robot, ranges))
        for radio in sample.radio:
            self.sink.write(ros2.RADIO, t, ros2.radio_message(t, radio))


def coverage_period_s(building: Building) -> float:
    """How often /coverage is written (simulated s): each second, less often on big
    buildings (a grid of C cells every C / 20,000 s), so the file stays small."""
    return max(1.0, building.coverage_cols * building.coverage_rows / 20_000)
