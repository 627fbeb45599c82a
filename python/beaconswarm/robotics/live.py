"""A trial streamed while it runs, through a Foxglove WebSocket server (`foxglove-sdk`):
`run ... --live` and `Sim.serve(...)`. docs/viewer.md, "Live".

The stream has the MCAP file's topics and messages (publish.Publisher), less /coverage
(a running `Sim` does not show the coverage raster; /metrics/coverage has its share):
every message carries the whole swarm, and /map comes again each second, so a viewer
that joins late sees the whole scene. The trial is paced at `speed` simulated seconds
per second and only read, so its result equals the same trial run at once, bit for bit.
"""

from __future__ import annotations

import math
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TextIO

from beaconswarm.errors import UserError
from beaconswarm.robotics import need, ros2
from beaconswarm.robotics.cdr import nanoseconds
from beaconswarm.robotics.publish import Publisher
from beaconswarm.robotics.recording import SensorSampler
from beaconswarm.robotics.scene import Sensors, building_of_config, observed, sim_frame

MAX_HZ = 20.0  # at most this many states a (wall-clock) second
LINGER_S = 0.5  # the server stays up this long after the end (the last messages leave)
KEYS_HELP = ("keys: space pause/resume, s one step while paused, + faster, - slower, "
             "q stop streaming (the trial runs to its end)")


class FoxgloveSink:
    """Channels on a Foxglove WebSocket server, one per topic, made when first used."""

    def __init__(self, foxglove: Any, context: Any) -> None:
        """Channels of `context` (the server's)."""
        self.foxglove = foxglove
        self.context = context
        self.channels: dict[str, Any] = {}

    def advertise(self, topic: ros2.Topic) -> Any:
        """The topic's channel, made (and so advertised to viewers) if it is new."""
        channel = self.channels.get(topic.name)
        if channel is None:
            schema = self.foxglove.Schema(name=topic.type, encoding="ros2msg",
                                          data=ros2.schema_text(topic.type).encode("utf-8"))
            channel = self.foxglove.Channel(topic.name, schema=schema, message_encoding="cdr",
                                            context=self.context)
            self.channels[topic.name] = channel
        return channel

    def write(self, topic: ros2.Topic, t: float, data: bytes) -> None:
        """One message, stamped with simulated time."""
        self.advertise(topic).log(data, log_time=nanoseconds(t))


@dataclass
class Controls:
    """Pause, step and speed, changed from another thread (the keys)."""

    speed: float
    paused: bool = False
    steps: int = 0
    stop: bool = False
    changed: threading.Event = field(default_factory=threading.Event)

    def key(self, ch: str) -> None:
        """React to one key."""
        if ch in (" ", "p"):
            self.paused = not self.paused
        elif ch in ("s", "n") and self.paused:
            self.steps += 1
        elif ch == "+":
            self.speed *= 2
        elif ch == "-":
            self.speed /= 2
        elif ch == "q":
            self.stop = True
        self.changed.set()


def _viewers(foxglove: Any) -> Any:
    """A server listener that notes the first subscription (a viewer is watching)."""

    class Viewers(foxglove.websocket.ServerListener):  # the protocol's other callbacks: no-ops
        """Sets `first` when a client first subscribes to a channel."""

        def __init__(self) -> None:
            """No viewer yet."""
            self.first = threading.Event()

        def on_subscribe(self, client: Any, channel: Any) -> None:
            """A viewer subscribed to a channel."""
            self.first.set()

    return Viewers()


def parse_address(text: str) -> tuple[str, int]:
    """`HOST:PORT` or `PORT` (host 127.0.0.1) as (host, port); UserError naming --live."""
    host, _, port = text.rpartition(":")
    if not port.isdigit() or int(port) > 65535:
        raise UserError(f"--live {text}: expected HOST:PORT or PORT, e.g. 127.0.0.1:8765")
    return host or "127.0.0.1", int(port)


def serve(sim: Any, *, host: str = "127.0.0.1", port: int = 8765, speed: float = 1.0,
          wait: bool = True, keys: bool = False, say: Callable[[str], None] | None = None
          ) -> Any:
    """Stream `sim` to its end through a Foxglove WebSocket server on host:port at `speed`
    simulated seconds per second; its result (TrialResult). With `wait`, the trial starts
    when a viewer subscribes (or a key is pressed); `keys` reads pause, step and speed from
    stdin. Port 0 takes a free port (said on stderr, as `live: ws://HOST:PORT`)."""
    serve_recorded(sim, host=host, port=port, speed=speed, wait=wait, keys=keys, say=say)
    return sim.result()


def serve_recorded(sim: Any, *, host: str = "127.0.0.1", port: int = 8765,
                   speed: float = 1.0, wait: bool = True, keys: bool = False,
                   record_hz: float | None = None, say: Callable[[str], None] | None = None
                   ) -> Sensors | None:
    """`serve`, also sampling the sensors at `record_hz` (None: not); the samples."""
    foxglove = need("live", "--live")["foxglove"]
    if not (math.isfinite(speed) and speed > 0):
        raise UserError(f"speed: expected a finite number above 0, got {speed!r}")
    say = say or (lambda text: print(text, file=sys.stderr, flush=True))
    viewers = _viewers(foxglove)
    context = foxglove.Context()
    server = _start_server(foxglove, host, port, context, viewers)
    controls = Controls(speed=speed)
    restore = _start_keys(controls) if keys else None
    try:
        say(f"live: ws://{host}:{server.port} (Foxglove: Open connection, Foxglove WebSocket)")
        if keys:
            say(KEYS_HELP)
        sink = FoxgloveSink(foxglove, context)
        _advertise_all(sink, sim.robots)
        streamer = _Streamer(sim, server, sink, controls, record_hz)
        streamer.publish()
        if wait:
            _wait_for_viewer(viewers, controls, keys, say)
        streamer.run()
        time.sleep(LINGER_S)
        say(f"live: trial over at {sim.time:.1f} s ({sim.end_reason})")
        return streamer.sampler.sensors if streamer.sampler else None
    finally:
        server.stop()
        if restore:
            restore()


def _start_server(foxglove: Any, host: str, port: int, context: Any, listener: Any) -> Any:
    """A Foxglove WebSocket server on host:port (it sends simulated time)."""
    try:
        return foxglove.start_server(name="beaconswarm", host=host, port=port, context=context,
                                     server_listener=listener,
                                     capabilities=[foxglove.Capability.Time])
    except Exception as exc:  # the SDK raises its own error types
        raise UserError(f"--live {host}:{port}: cannot listen there ({exc})") from None


def _advertise_all(sink: FoxgloveSink, robots: int) -> None:
    """The channels that first come mid-stream, made now: a viewer that subscribed to one
    as soon as it was advertised mid-stream was refused by foxglove-sdk 0.30 ("Unknown
    channel ID")."""
    for topic in (ros2.RADIO, *(ros2.scan_topic(i) for i in range(1, robots))):
        sink.advertise(topic)


def _wait_for_viewer(viewers: Any, controls: Controls, keys: bool,
                     say: Callable[[str], None]) -> None:
    """Until a viewer subscribes (or, with keys, a key is pressed)."""
    say("live: waiting for a viewer to subscribe"
        + (" (any key starts without one)" if keys else ""))
    while not viewers.first.wait(0.1) and not controls.changed.is_set():
        pass
    controls.changed.clear()
    controls.paused = False


class _Streamer:
    """Steps a `Sim` at the controls' pace and publishes each state it reaches."""

    def __init__(self, sim: Any, server: Any, sink: FoxgloveSink, controls: Controls,
                 record_hz: float | None) -> None:
        """Ready to stream `sim`."""
        self.sim, self.server, self.controls = sim, server, controls
        self.building = building_of_config(sim.config)
        self.publisher = Publisher(sink, self.building, sim.robots)
        self.sampler = SensorSampler(record_hz) if record_hz else None
        self.last_map = -math.inf
        self.anchor = (time.monotonic(), sim.time)

    def run(self) -> None:
        """Stream until the trial ends (or the controls stop the streaming)."""
        self.anchor = (time.monotonic(), self.sim.time)
        while not self.sim.done:
            if self.controls.stop:
                self._finish_unstreamed()
                return
            if self.controls.paused and not self._hold():
                continue
            self.advance()

    def ticks_per_state(self) -> int:
        """Ticks between two published states (at most MAX_HZ states a second)."""
        return max(1, math.ceil(self.controls.speed * 10 / MAX_HZ))

    def advance(self) -> None:
        """Step to the next state, publish it, and wait for its time to come."""
        for _ in range(self.ticks_per_state()):
            if self.sim.done:
                break
            self.sim.step(1)
            if self.sampler is not None:
                self.sampler.after_tick(self.sim)
        self.publish()
        t0_wall, t0_sim = self.anchor
        wait = t0_wall + (self.sim.time - t0_sim) / self.controls.speed - time.monotonic()
        if wait > 0 and self.controls.changed.wait(wait):
            self.controls.changed.clear()
            self.anchor = (time.monotonic(), self.sim.time)

    def _hold(self) -> bool:
        """While paused: keep the map coming; True when a step was asked for."""
        self.controls.changed.wait(0.2)
        self.controls.changed.clear()
        self._map_if_due()
        if self.controls.steps:
            self.controls.steps -= 1
            return True
        self.anchor = (time.monotonic(), self.sim.time)
        return False

    def publish(self) -> None:
        """The swarm now (and the sensors of the last tick) to every viewer."""
        sample, redeploying = observed(self.sim)
        frame = sim_frame(self.sim, self.building, redeploying)
        self.publisher.sensors(sample)
        self.publisher.frame(frame)
        self.server.broadcast_time(nanoseconds(frame.t))
        self._map_if_due()

    def _map_if_due(self) -> None:
        """/map again once a (wall-clock) second, for viewers that joined late."""
        now = time.monotonic()
        if now - self.last_map >= 1.0:
            self.publisher.map(self.sim.time)
            self.last_map = now

    def _finish_unstreamed(self) -> None:
        """The rest of the trial at once (sampled if recording)."""
        while not self.sim.done:
            self.sim.step(1)
            if self.sampler is not None:
                self.sampler.after_tick(self.sim)


def _start_keys(controls: Controls, stream: TextIO | None = None
                ) -> Callable[[], None] | None:
    """Read keys from stdin in a daemon thread (one at a time on a terminal, put in cbreak
    mode here); the undo of the terminal's mode (None if it is no terminal)."""
    stream = stream or sys.stdin
    restore = _cbreak(stream)
    threading.Thread(target=_read_keys, args=(controls, stream, restore is None),
                     daemon=True).start()
    return restore


def _read_keys(controls: Controls, stream: TextIO, lines: bool) -> None:
    """Feed each key read to the controls until the stream ends (Enter alone, on lines,
    only wakes the stream: it starts a trial that waits for a viewer)."""
    try:
        while ch := stream.read(1):
            if ch not in "\r\n":
                controls.key(ch)
            elif lines:
                controls.changed.set()
    except (OSError, ValueError):  # stdin closed
        return


def _cbreak(stream: TextIO) -> Callable[[], None] | None:
    """Put a terminal into cbreak mode (keys without Enter); the undo, None if no terminal."""
    try:
        import termios
        import tty

        fd = stream.fileno()
        if not stream.isatty():
            return None
        old = termios.tcgetattr(fd)
        tty.setcbreak(fd)
    except (ImportError, OSError, ValueError, AttributeError):
        return None
    return lambda: termios.tcsetattr(fd, termios.TCSADRAIN, old)
