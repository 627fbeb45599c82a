"""Trials in the robotics tools (issue 41): MCAP files of ROS 2 messages read back with
mcap-ros2-support, Rerun recordings read back with rerun-sdk, and a live Foxglove stream
received by a WebSocket client; all on small trials (4 robots, under a minute)."""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import sqlite3
import struct
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

mcap_ros2_reader = pytest.importorskip("mcap_ros2.reader")
pytest.importorskip("rerun")
pytest.importorskip("foxglove")
websockets = pytest.importorskip("websockets")

import beaconswarm as bs  # noqa: E402
from beaconswarm.robotics import ros2  # noqa: E402
from beaconswarm.robotics.live import Controls  # noqa: E402
from beaconswarm.robotics.scene import (  # noqa: E402
    STATE_RGBA,
    building_of,
    message_bits,
    observed,
    replay_positions,
)
from beaconswarm.sim import Sim  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TRIAL = ("corridor", "--seed", "3", "--robots", "4", "--time-cap", "60")
FRAME_TOPICS = {"/poses": "geometry_msgs/msg/PoseArray", "/tf": "tf2_msgs/msg/TFMessage",
                "/markers": "visualization_msgs/msg/MarkerArray",
                **{f"/metrics/{n}": "std_msgs/msg/Float64" for n in ros2.SCALARS}}
FILE_TOPICS = {**FRAME_TOPICS, "/map": "nav_msgs/msg/OccupancyGrid",
               "/coverage": "nav_msgs/msg/OccupancyGrid"}
HINT = "pip install -e '.[robotics]'"


def cli(*args: str, cwd: Path = ROOT, code: str | None = None, timeout: float = 120,
        env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """The command line, optionally after some Python (`code`) in the same process."""
    prelude = code or ""
    program = f"{prelude}\nimport sys\nfrom beaconswarm.cli import main\n" \
              "sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", program, *args], capture_output=True,
                          text=True, cwd=cwd, timeout=timeout, stdin=subprocess.DEVNULL,
                          env=env)


def config() -> bs.TrialConfig:
    """The small trial of these tests, with a replay."""
    return bs.TrialConfig.generated("corridor", seed=3, robots=4, time_cap_s=60,
                                    replay_hz=4.0)


@pytest.fixture(scope="module")
def trial(tmp_path_factory) -> dict:
    """The small trial: its result (JSON replay), its MCAP and Rerun files."""
    out = tmp_path_factory.mktemp("robotics")
    done = cli("run", *TRIAL, "--replay", str(out / "r.json"), "--json")
    assert done.returncode == 0, done.stderr
    for suffix in ("mcap", "rrd"):
        made = cli("replay", "export", str(out / "r.json"), "--out", str(out / f"t.{suffix}"))
        assert made.returncode == 0 and f"wrote {out / f't.{suffix}'}" in made.stdout, made.stderr
    return {"dir": out, "result": json.loads((out / "r.json").read_text()),
            "mcap": out / "t.mcap", "rrd": out / "t.rrd"}


def messages(path: Path) -> list:
    """Every decoded ROS 2 message of an MCAP file, in time order."""
    return list(mcap_ros2_reader.read_ros2_messages(str(path)))


def test_the_mcap_has_the_topics_schemas_and_counts(trial):
    from mcap.reader import make_reader

    replay = trial["result"]["replay"]
    frames = len(replay["frames"])
    got = messages(trial["mcap"])
    counts = Counter(m.channel.topic for m in got)
    assert {m.channel.topic: m.schema.name for m in got} == FILE_TOPICS
    assert all(counts[t] == frames for t in FRAME_TOPICS), counts
    assert counts["/map"] == 1 and 1 <= counts["/coverage"] <= frames
    with open(trial["mcap"], "rb") as f:
        reader = make_reader(f)
        header, summary = reader.get_header(), reader.get_summary()
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    assert header.profile == "ros2"
    assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
    assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
    latched = [c for c in summary.channels.values() if c.topic == "/map"][0]
    assert "durability: 1" in latched.metadata["offered_qos_profiles"]  # transient local
    assert meta["beaconswarm"]["seed"] == "3" and meta["beaconswarm"]["robots"] == "4"
    # The replay holds neither rays nor radio messages: those topics are left out.
    assert not [t for t in counts if t.endswith("/scan") or t == "/radio"]


def test_the_mcap_poses_are_the_replay_frames(trial):
    replay = trial["result"]["replay"]
    building = building_of(replay)
    expected = building.to_ros(replay_positions(replay))
    got = messages(trial["mcap"])
    poses = [m for m in got if m.channel.topic == "/poses"]
    times = [f["t"] for f in replay["frames"]]
    for k, m in enumerate(poses):
        xyz = np.array([(p.position.x, p.position.y, p.position.z) for p in m.ros_msg.poses])
        assert np.array_equal(xyz, expected[k])
        assert m.log_time_ns == round(times[k] * 1e9)
        stamp = m.ros_msg.header.stamp
        assert stamp.sec * 10**9 + stamp.nanosec == m.log_time_ns
    # The float32 arrays of TrialResult.frames() are the same positions.
    arrays = bs.TrialResult.from_dict(trial["result"]).frames()
    assert np.allclose(building.to_ros(arrays.pos), expected, atol=1e-5)
    tf = [m for m in got if m.channel.topic == "/tf"][-1].ros_msg.transforms
    assert [t.child_frame_id for t in tf] == [f"robot_{i}" for i in range(replay["robots"])]
    assert np.array_equal([(t.transform.translation.x, t.transform.translation.y,
                            t.transform.translation.z) for t in tf], expected[-1])


def test_the_markers_show_states_arrows_and_hop_counts(trial):
    replay = trial["result"]["replay"]
    last = replay["frames"][-1]
    markers = [m for m in messages(trial["mcap"]) if m.channel.topic == "/markers"][-1]
    by_ns = Counter(m.ns for m in markers.ros_msg.markers)
    assert markers.ros_msg.markers[0].action == 3  # DELETEALL, then the frame's markers
    stamps = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in markers.ros_msg.markers}
    assert stamps == {markers.log_time_ns}
    beacons = [i for i, s in enumerate(last["state"]) if s in (2, 3)]
    assert by_ns["robots"] == 1 and by_ns["hops"] == len(beacons) > 0
    assert by_ns["arrows"] == sum(last["dir"][i] >= 0 for i in beacons)
    spheres = next(m for m in markers.ros_msg.markers if m.ns == "robots")
    colors = np.array([(c.r, c.g, c.b, c.a) for c in spheres.colors], dtype=np.float32)
    assert np.array_equal(colors, STATE_RGBA[np.array(last["state"])])
    texts = {m.id: m.text for m in markers.ros_msg.markers if m.ns == "hops"}
    assert texts == {i: f"{last['fwd'][i]}/{last['rev'][i]}" for i in beacons}


def test_the_map_and_the_coverage_grid(trial):
    replay = trial["result"]["replay"]
    got = messages(trial["mcap"])
    grid = next(m for m in got if m.channel.topic == "/map")
    assert grid.log_time_ns == 0
    info = grid.ros_msg.info
    rows = replay["map"]
    assert (info.width, info.height, info.resolution) == (max(map(len, rows)), len(rows), 3.0)
    cells = np.array(grid.ros_msg.data).reshape(info.height, info.width)
    north_row = rows[0].ljust(info.width, "#")
    assert list(cells[-1]) == [100 if ch == "#" else 0 for ch in north_row]
    coverage = [m for m in got if m.channel.topic == "/coverage"][-1].ros_msg
    seen = int(np.count_nonzero(np.array(coverage.data) == 100))
    assert seen == round(replay["frames"][-1]["coverage"] * replay["coverage_grid"]["free"])


def test_encodings_match_mcap_ros2_supports_own_encoder(trial):
    from mcap_ros2._dynamic import serialize_dynamic

    from beaconswarm.robotics.scene import replay_frames

    replay = trial["result"]["replay"]
    building = building_of(replay)
    frame = list(replay_frames(replay, building))[-1]
    decoded = {m.channel.topic: m for m in messages(trial["mcap"])
               if m.log_time_ns == round(frame.t * 1e9)}
    for topic, data in (("/markers", ros2.marker_array(frame, building)),
                        ("/poses", ros2.pose_array(frame.t, frame.pos))):
        name = decoded[topic].schema.name
        encode = serialize_dynamic(name, decoded[topic].schema.data.decode())[name]
        assert encode(decoded[topic].ros_msg) == data


def test_run_record_adds_the_rays_and_radio_and_keeps_the_result(tmp_path):
    plain = cli("run", *TRIAL, "--json")
    done = cli("run", *TRIAL, "--json", "--record", str(tmp_path / "rec.mcap"))
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == json.loads(plain.stdout)  # the same trial
    got = messages(tmp_path / "rec.mcap")
    types = {m.channel.topic: m.schema.name for m in got}
    scans = [m for m in got if m.channel.topic.endswith("/scan")]
    radio = [m.ros_msg for m in got if m.channel.topic == "/radio"]
    assert types["/radio"] == "beaconswarm_msgs/msg/Message" and scans and radio
    assert {t for t in types if t.endswith("/scan")} <= {f"/robot_{i}/scan" for i in range(1, 5)}
    assert all(len(m.ros_msg.ranges) == 8 and m.ros_msg.header.frame_id ==
               m.channel.topic.split("/")[1] for m in scans)
    assert all(0 < r < 4 for m in scans for r in m.ros_msg.ranges)
    assert all(m.receivers and m.sender not in m.receivers for m in radio)
    assert any(m.bits & 1 for m in radio) and any(not m.bits & 1 for m in radio)
    schema = next(m.schema for m in got if m.channel.topic == "/radio").data.decode()
    assert schema.startswith(ros2.message_definition().rstrip("\n"))
    times = [m.log_time_ns for m in got]
    assert times == sorted(times)  # written in time order


def test_the_radio_messages_are_what_the_robots_heard():
    sim = Sim(config())
    sim.step(300)
    sample, _ = observed(sim)
    assert sample.radio
    for radio in sample.radio:
        for i in radio.receivers:
            heard = {h[0]: h[4] for h in sim.observation_dict(i)["heard"]}
            assert message_bits(heard[radio.sender]) == radio.bits
    # The layout of docs/model.md: a beacon, redeploying, going E, fwd 3, rev 126, room 5.
    bits = message_bits((True, True, 1, 3, 126, 5, 0))
    assert bits == 1 | 1 << 1 | 1 << 2 | 3 << 4 | 126 << 11 | 5 << 18 and bits < 1 << 24
    assert message_bits((False, False, 0, 0, 0, 0, 40)) == 40 << 4


def test_the_message_definition_is_shipped_in_the_package():
    from importlib import resources

    path = resources.files("beaconswarm.robotics") / "msg/beaconswarm_msgs/msg/Message.msg"
    fields = [line.split()[:2] for line in path.read_text().splitlines()
              if line and not line.startswith("#")]
    assert fields == [["std_msgs/Header", "header"], ["uint32", "sender"], ["uint32", "bits"],
                      ["uint32[]", "receivers"]]


def test_to_mcap_and_to_rrd_of_a_result(tmp_path):
    result = config().run()
    assert result.to_mcap(tmp_path / "a.mcap").stat().st_size > 0
    assert result.to_rrd(tmp_path / "a.rrd").stat().st_size > 0
    assert len(messages(tmp_path / "a.mcap")) > 0
    with pytest.raises(ValueError, match="no replay"):
        bs.TrialConfig.generated("corridor", seed=3, robots=4, time_cap_s=60).run().to_mcap(
            tmp_path / "b.mcap")


def test_the_rerun_recording_loads_with_its_entities_and_timeline(trial):
    from rerun.chunk import RrdReader

    reader = RrdReader(trial["rrd"])
    assert len(reader.recordings()) == 1 and len(reader.blueprints()) == 1
    chunks = reader.stream().to_chunks()
    rows: Counter = Counter()  # rows on the timeline (static ones apart)
    static: Counter = Counter()
    for chunk in chunks:
        (static if chunk.is_static else rows)[chunk.entity_path] += chunk.num_rows
    replay = trial["result"]["replay"]
    frames = len(replay["frames"])
    for entity in ("/robots", "/robots/trails", "/beacons/arrows", "/beacons/hops",
                   "/metrics/coverage", "/metrics/energy_j", "/metrics/flying"):
        assert rows[entity] == frames, entity
    assert static["/building/walls"] == 1 and static["/building/floor"] == 1
    assert 1 <= rows["/coverage"] <= frames
    robots = [c for c in chunks if c.entity_path == "/robots" and not c.is_static]
    assert all("sim_time" in c.timeline_names for c in robots)
    batch = robots[0].to_record_batch()
    times = batch.column("sim_time").to_pylist()
    first = np.array(batch.column("Points3D:positions").to_pylist()[0])
    expected = building_of(replay).to_ros(replay_positions(replay))
    assert times[0].total_seconds() == replay["frames"][0]["t"]
    assert np.allclose(first, expected[0], atol=1e-5)


def test_the_rerun_walls_are_the_maps_wall_cells(trial):
    from beaconswarm.robotics.rerun_file import wall_boxes

    building = building_of(trial["result"]["replay"])
    centers, half = wall_boxes(building)
    area = float((4 * half[:, 0] * half[:, 1]).sum())
    assert area == pytest.approx(np.count_nonzero(building.grid == 100) * building.res_m ** 2)
    assert np.all(half[:, 2] == building.ceiling_m / 2)


async def _watch(url: str, seconds: float) -> tuple[dict, list[tuple[int, int, bytes]], list]:
    """Subscribe to every channel a Foxglove server advertises; its channels, the messages
    (channel, time ns, payload) until it closes or `seconds` pass, and its status reports."""
    channels: dict[int, dict] = {}
    got = []
    status = []
    # foxglove-sdk's server speaks the Foxglove WebSocket protocol under its new name.
    async with websockets.connect(url, subprotocols=["foxglove.sdk.v1"]) as ws:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                message = await asyncio.wait_for(ws.recv(), 2)
            except (TimeoutError, asyncio.TimeoutError, websockets.ConnectionClosed):
                break
            if isinstance(message, str):
                op = json.loads(message)
                if op["op"] == "status":
                    status.append(op)
                if op["op"] == "advertise":
                    fresh = {c["id"]: c for c in op["channels"]}
                    channels |= fresh
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                        {"id": i, "channelId": i} for i in fresh]}))
            elif message[0] == 1:  # message data: subscription, time, payload
                sub, ns = struct.unpack_from("<IQ", message, 1)
                got.append((sub, ns, message[13:]))
    return channels, got, status


def test_a_live_run_streams_every_channel_and_its_result_is_the_same(tmp_path):
    plain = cli("run", *TRIAL, "--json")
    proc = subprocess.Popen(
        [sys.executable, "-m", "beaconswarm", "run", *TRIAL, "--json", "--live",
         "127.0.0.1:0", "--speed", "20"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL, text=True, cwd=ROOT)
    try:
        line = proc.stderr.readline()
        assert line.startswith("live: ws://127.0.0.1:"), line
        started = time.monotonic()
        channels, got, status = asyncio.run(_watch(line.split()[1], 30))
        watched = time.monotonic() - started
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    assert json.loads(out) == json.loads(plain.stdout)  # streaming only observes
    types = {c["topic"]: c["schemaName"] for c in channels.values()}
    assert {c["encoding"] for c in channels.values()} == {"cdr"}
    assert {c["schemaEncoding"] for c in channels.values()} == {"ros2msg"}
    assert set(FRAME_TOPICS.items()) | {("/map", "nav_msgs/msg/OccupancyGrid"),
                                        ("/radio", ros2.MESSAGE)} <= set(types.items())
    assert {f"/robot_{i}/scan" for i in range(1, 5)} <= set(types) and "/coverage" not in types
    assert not [s for s in status if s["level"] >= 2], status  # no subscription was refused
    topics = Counter(channels[sub]["topic"] for sub, _, _ in got)
    assert all(topics[t] > 10 for t in FRAME_TOPICS) and topics["/map"] >= 1
    stamps = [ns for _, ns, _ in got]
    assert (max(stamps) - min(stamps)) / 1e9 >= 1.0 and watched >= 1.0
    # A live /poses message is the MCAP file's encoding: the reader's decoder takes it.
    from mcap_ros2.decoder import DecoderFactory

    poses_id = next(i for i, c in channels.items() if c["topic"] == "/poses")
    schema = type("Schema", (), {"name": "geometry_msgs/msg/PoseArray", "encoding": "ros2msg",
                                 "data": channels[poses_id]["schema"].encode(), "id": 1})()
    decode = DecoderFactory().decoder_for("cdr", schema)
    last = decode(next(p for sub, _, p in reversed(got) if sub == poses_id))
    assert len(last.poses) == 5 and last.header.frame_id == "map"


def test_sim_serve_returns_the_result_of_run(capsys):
    result = Sim(config()).serve(port=0, speed=400, wait=False)
    assert result == config().run()
    said = capsys.readouterr().err.splitlines()
    assert said[0].startswith("live: ws://127.0.0.1:") and "trial over" in said[-1]


def test_keys_from_a_pipe_pause_and_stop_a_live_run_and_leave_its_result():
    plain = cli("run", *TRIAL, "--json")
    proc = subprocess.Popen(
        [sys.executable, "-m", "beaconswarm", "run", *TRIAL, "--json", "--live", "127.0.0.1:0",
         "--no-wait", "--speed", "10"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        assert proc.stderr.readline().startswith("live: ws://")
        time.sleep(0.3)
        proc.stdin.write(" ")  # pause
        proc.stdin.flush()
        time.sleep(1.0)
        proc.stdin.write("ssq")  # two steps, then stop streaming: the rest runs at once
        proc.stdin.flush()
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0 and "live: trial over" in err, err
    assert json.loads(out) == json.loads(plain.stdout)


def test_the_keys_pause_step_and_change_the_speed():
    controls = Controls(speed=4.0)
    for key in " s+s":
        controls.key(key)
    assert controls.paused and controls.steps == 2 and controls.speed == 8.0
    controls.key(" ")
    controls.key("-")
    controls.key("q")
    assert not controls.paused and controls.speed == 4.0 and controls.stop


HIDE = "import sys\nsys.modules[{name!r}] = None"


@pytest.mark.parametrize(("module", "args"), [
    ("mcap", ("replay", "export", "{json}", "--out", "x.mcap")),
    ("rerun", ("replay", "export", "{json}", "--out", "x.rrd")),
    ("rerun", ("replay", "view", "{json}", "--rerun")),
    ("mcap", ("run", *TRIAL, "--record", "x.mcap")),
    ("foxglove", ("run", *TRIAL, "--live")),
])
def test_each_path_without_its_library_says_what_to_install(trial, tmp_path, module, args):
    done = cli(*(a.format(json=trial["dir"] / "r.json") for a in args), cwd=tmp_path,
               code=HIDE.format(name=module))
    assert done.returncode == 2 and done.stdout == "", done.stderr  # before any work
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert HINT in done.stderr and done.stderr.startswith("beaconswarm: error: ")
    assert not list(tmp_path.iterdir())


def test_replay_view_without_a_display_is_one_line(trial):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    done = cli("replay", "view", str(trial["dir"] / "r.json"), "--rerun", env=env)
    assert done.returncode == 2 and "no display" in done.stderr, done.stderr
    assert done.stderr.count("\n") == 1


@pytest.mark.parametrize(("args", "message"), [
    (("run", *TRIAL, "--record", "x.bag"), "--record x.bag: expected a .mcap or .rrd file"),
    (("run", *TRIAL, "--out", "x.mcap"), "a .mcap or .rrd of the trial: --record FILE"),
    (("run", *TRIAL, "--no-wait"), "--no-wait applies with --live"),
    (("run", *TRIAL, "--live", "here"), "--live here: expected HOST:PORT or PORT"),
    (("replay", "export", "{json}", "--snapshot", "t=1", "--out", "x.mcap"),
     "--snapshot needs --out FIG"),
    (("replay", "view", "{json}"), "replay view: give --rerun"),
])
def test_bad_robotics_flags_are_one_line_and_status_2(trial, tmp_path, args, message):
    done = cli(*(a.format(json=trial["dir"] / "r.json") for a in args), cwd=tmp_path)
    assert done.returncode == 2 and message in done.stderr, done.stderr
    assert done.stderr.count("\n") == 1 and not list(tmp_path.iterdir())


STUDY = """
name = "one corridor"
base_seed = 5
trials = 1
[groups.corridor]
kind = "corridor"
size = { corridor_cells = 10 }
robots = 4
ilp_s = [6]
"""


def test_study_report_exports_the_trial(tmp_path):
    (tmp_path / "s.toml").write_text(STUDY)
    db = tmp_path / "s.sqlite"
    ran = cli("study", "run", str(tmp_path / "s.toml"), "--db", str(db), "--quiet")
    assert ran.returncode == 0, ran.stderr
    (seed,) = sqlite3.connect(db).execute("SELECT seed FROM trials").fetchone()
    from beaconswarm.study.sequence import report_sequence
    from beaconswarm.study.store import Store

    exports = [str(tmp_path / "t.mcap"), str(tmp_path / "t.rrd")]
    args = argparse.Namespace(trial=str(seed), times=None, export=exports)
    with Store(db) as store:  # the report's --trial part (the rest of the report is slow)
        files = report_sequence(store, args, tmp_path)
    assert set(exports) <= set(files)
    assert Counter(m.channel.topic for m in messages(tmp_path / "t.mcap"))["/map"] == 1
    refused = cli("study", "report", str(db), "--out", str(tmp_path / "r2"), "--export",
                  str(tmp_path / "u.mcap"))
    assert refused.returncode == 2 and "--export applies with --trial" in refused.stderr


SCREENSHOT = ROOT / "docs" / "images" / "mcap-markers.png"


def test_a_picture_drawn_from_the_mcaps_messages_alone(tmp_path):
    """docs/viewer.md's picture: what Foxglove's 3-D panel gets, drawn from the decoded
    /map, /coverage and /markers (a headless Foxglove or Rerun viewer cannot render here)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    result = bs.TrialConfig.generated("mixed", seed=1, replay_hz=2.0).run()
    got = messages(result.to_mcap(tmp_path / "m.mcap"))
    markers = [m for m in got if m.channel.topic == "/markers"]
    moment = markers[int(len(markers) * 0.6)]
    cover = [m for m in got if m.channel.topic == "/coverage"
             and m.log_time_ns <= moment.log_time_ns][-1]
    fig, ax = plt.subplots(figsize=(8, 5.2), dpi=110)
    for grid, colors in ((next(m for m in got if m.channel.topic == "/map").ros_msg,
                          {100: (0.17, 0.19, 0.23, 1), 0: (0.97, 0.96, 0.95, 1)}),
                         (cover.ros_msg, {100: (0.13, 0.67, 0.63, 0.45)})):
        info = grid.info
        cells = np.array(grid.data).reshape(info.height, info.width)
        rgba = np.zeros((*cells.shape, 4))
        for value, color in colors.items():
            rgba[cells == value] = color
        x0, y0 = info.origin.position.x, info.origin.position.y
        ax.imshow(rgba, origin="lower", interpolation="nearest", extent=(
            x0, x0 + info.width * info.resolution, y0, y0 + info.height * info.resolution))
    drawn = 0
    for m in moment.ros_msg.markers:
        if m.ns == "robots":
            xy = np.array([(p.x, p.y) for p in m.points])
            ax.scatter(xy[:, 0], xy[:, 1], s=18, c=[(c.r, c.g, c.b) for c in m.colors],
                       edgecolors="white", linewidths=0.5, zorder=3)
            drawn = len(xy)
        elif m.ns == "arrows":
            (a, b) = m.points
            ax.annotate("", (b.x, b.y), (a.x, a.y), zorder=4,
                        arrowprops={"arrowstyle": "-|>", "color": "#1f2430", "lw": 0.8})
        elif m.ns == "hops":
            ax.text(m.pose.position.x + 0.3, m.pose.position.y + 0.3, m.text, fontsize=5,
                    color="#1f2430", zorder=5)
    t = moment.log_time_ns / 1e9
    ax.set_title(f"{SCREENSHOT.name}: /map, /coverage and /markers of an MCAP file at "
                 f"t = {t:.0f} s (mixed building, seed 1)", fontsize=8)
    ax.set_xlabel("x (m, east)", fontsize=7)
    ax.set_ylabel("y (m, north)", fontsize=7)
    ax.tick_params(labelsize=6)
    fig.tight_layout()
    SCREENSHOT.parent.mkdir(exist_ok=True)
    fig.savefig(SCREENSHOT, metadata={"Software": None})
    plt.close(fig)
    assert drawn == result.robots + 1
    assert SCREENSHOT.read_bytes()[:4] == b"\x89PNG"
