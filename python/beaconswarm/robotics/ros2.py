"""The ROS 2 messages of a trial: their definitions (the schemas of an MCAP file or a
Foxglove channel) and their CDR encodings, built from `scene` frames.

Topics (docs/viewer.md, "MCAP and ROS 2"): /map, /poses, /tf, /markers, /coverage,
/metrics/*, /radio and /robot_I/scan.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources

import numpy as np

from beaconswarm.robotics.cdr import Cdr, Template, stamp_of
from beaconswarm.robotics.scene import (
    BEACON,
    IR_RANGE_M,
    REDEPLOYING,
    ROBOT_RADIUS_M,
    SCAN_ANGLE_MIN,
    SCAN_STEP,
    STATE_RGBA,
    Building,
    Frame,
    Radio,
)

MAP_FRAME = "map"
SEPARATOR = "=" * 80

# The standard definitions (ros2/common_interfaces, rcl_interfaces; comments left out),
# every type named in full so that each one reads alone.
DEFINITIONS = {
    "builtin_interfaces/Time": "int32 sec\nuint32 nanosec\n",
    "builtin_interfaces/Duration": "int32 sec\nuint32 nanosec\n",
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
    "std_msgs/ColorRGBA": "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
    "std_msgs/Float64": "float64 data\n",
    "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
    "geometry_msgs/Pose": "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
    "geometry_msgs/PoseArray": "std_msgs/Header header\ngeometry_msgs/Pose[] poses\n",
    "geometry_msgs/Transform":
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
    "geometry_msgs/TransformStamped":
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
    "tf2_msgs/TFMessage": "geometry_msgs/TransformStamped[] transforms\n",
    "nav_msgs/MapMetaData": "builtin_interfaces/Time map_load_time\nfloat32 resolution\n"
                            "uint32 width\nuint32 height\ngeometry_msgs/Pose origin\n",
    "nav_msgs/OccupancyGrid": "std_msgs/Header header\nnav_msgs/MapMetaData info\nint8[] data\n",
    "sensor_msgs/LaserScan": "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\n"
                             "float32 angle_increment\nfloat32 time_increment\n"
                             "float32 scan_time\nfloat32 range_min\nfloat32 range_max\n"
                             "float32[] ranges\nfloat32[] intensities\n",
    "sensor_msgs/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data\n",
    "visualization_msgs/UVCoordinate": "float32 u\nfloat32 v\n",
    "visualization_msgs/MeshFile": "string filename\nuint8[] data\n",
    "visualization_msgs/Marker": """int32 ARROW=0
int32 CUBE=1
int32 SPHERE=2
int32 CYLINDER=3
int32 LINE_STRIP=4
int32 LINE_LIST=5
int32 CUBE_LIST=6
int32 SPHERE_LIST=7
int32 POINTS=8
int32 TEXT_VIEW_FACING=9
int32 MESH_RESOURCE=10
int32 TRIANGLE_LIST=11
int32 ARROW_STRIP=12
int32 ADD=0
int32 MODIFY=0
int32 DELETE=2
int32 DELETEALL=3
std_msgs/Header header
string ns
int32 id
int32 type
int32 action
geometry_msgs/Pose pose
geometry_msgs/Vector3 scale
std_msgs/ColorRGBA color
builtin_interfaces/Duration lifetime
bool frame_locked
geometry_msgs/Point[] points
std_msgs/ColorRGBA[] colors
string texture_resource
sensor_msgs/CompressedImage texture
visualization_msgs/UVCoordinate[] uv_coordinates
string text
string mesh_resource
visualization_msgs/MeshFile mesh_file
bool mesh_use_embedded_materials
""",
    "visualization_msgs/MarkerArray": "visualization_msgs/Marker[] markers\n",
}
MESSAGE = "beaconswarm_msgs/msg/Message"


def message_definition() -> str:
    """Our radio message's definition, as shipped in the package (msg/.../Message.msg)."""
    return (resources.files("beaconswarm.robotics") / "msg" / "beaconswarm_msgs" / "msg"
            / "Message.msg").read_text(encoding="utf-8")


def _fields(text: str) -> list[str]:
    """The complex field types a definition names (pkg/Name, without [])."""
    types = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or "=" in line:  # a blank line, a comment or a constant
            continue
        kind = line.split()[0].split("[")[0]
        if "/" in kind:
            types.append(kind)
    return types


def schema_text(name: str) -> str:
    """A type's definition with those of every type it uses, as a ROS 2 bag stores it."""
    short = name.replace("/msg/", "/")
    main = message_definition() if name == MESSAGE else DEFINITIONS[short]
    seen: list[str] = []

    def visit(text: str) -> None:
        for dep in _fields(text):
            if dep not in seen:
                seen.append(dep)
                visit(DEFINITIONS[dep])

    visit(main)
    parts = [main.rstrip("\n")]
    parts += [f"{SEPARATOR}\nMSG: {dep}\n{DEFINITIONS[dep].rstrip(chr(10))}" for dep in seen]
    return "\n".join(parts) + "\n"


@dataclass(frozen=True)
class Topic:
    """A topic: its name, its message type, and whether it is written once (latched)."""

    name: str
    type: str
    latched: bool = False


MAP = Topic("/map", "nav_msgs/msg/OccupancyGrid", latched=True)
POSES = Topic("/poses", "geometry_msgs/msg/PoseArray")
TF = Topic("/tf", "tf2_msgs/msg/TFMessage")
MARKERS = Topic("/markers", "visualization_msgs/msg/MarkerArray")
COVERAGE = Topic("/coverage", "nav_msgs/msg/OccupancyGrid")
RADIO = Topic("/radio", MESSAGE)
SCALARS = ("coverage", "energy_j", "flying", "collisions")
METRICS = {name: Topic(f"/metrics/{name}", "std_msgs/msg/Float64") for name in SCALARS}


def scan_topic(robot: int) -> Topic:
    """The infrared rays of one robot."""
    return Topic(f"/robot_{robot}/scan", "sensor_msgs/msg/LaserScan")


def robot_frame(robot: int) -> str:
    """A robot's tf frame."""
    return f"robot_{robot}"


def occupancy_grid(t: float, grid: np.ndarray, res_m: float,
                   origin: tuple[float, float, float]) -> bytes:
    """A nav_msgs/OccupancyGrid in the map's frame (grid rows from the south)."""
    c = Cdr()
    c.header(t, MAP_FRAME)
    c.stamp(t)
    c.put("f32", res_m)
    c.put("u32", grid.shape[1])
    c.put("u32", grid.shape[0])
    c.array(np.array([*origin, 0.0, 0.0, 0.0, 1.0]), "<f8", sequence=False)
    c.array(grid.ravel(), "<i1")
    return c.done()


def map_grid(building: Building) -> bytes:
    """The building as /map (written once, at t = 0)."""
    return occupancy_grid(0.0, building.grid, building.res_m, (0.0, 0.0, 0.0))


def coverage_grid(t: float, building: Building, seen: np.ndarray) -> bytes:
    """The coverage raster seen so far (100 seen, 0 not yet) as /coverage, rows from south."""
    rows, cols = building.coverage_rows, building.coverage_cols
    grid = np.where(seen.reshape(rows, cols)[::-1], 100, 0).astype(np.int8)
    x0, y0 = building.coverage_origin
    return occupancy_grid(t, grid, building.coverage_res_m, (x0, y0, 0.01))


def pose_array(t: float, pos: np.ndarray) -> bytes:
    """Every robot's pose (identity orientation: the robots have no heading)."""
    c = Cdr()
    c.header(t, MAP_FRAME)
    poses = np.zeros((len(pos), 7))
    poses[:, :3] = pos
    poses[:, 6] = 1.0
    c.array(poses, "<f8")
    return c.done()


def tf_template(robots: int) -> Template:
    """/tf of `robots` robots: map -> robot_I, filled per frame with the positions."""
    c = Cdr()
    c.put("u32", robots)
    stamps, numbers = [], []
    for i in range(robots):
        c.align(4)
        stamps.append(c.pos)
        c.header(0.0, MAP_FRAME)
        c.string(robot_frame(i))
        c.align(8)
        numbers.append(c.pos)
        c.array(np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]), "<f8", sequence=False)
    return Template(c.done(), stamps, numbers)


def tf_message(template: Template, t: float, pos: np.ndarray) -> bytes:
    """The robots' frames at time t."""
    return template.fill(t, pos)


# Marker types and actions.
ARROW, SPHERE_LIST, TEXT_VIEW_FACING, DELETEALL = 0, 7, 9, 3
ARROW_M = 1.2
TEXT_RGBA = (0.12, 0.14, 0.19, 1.0)
ARROW_RGBA = (0.12, 0.14, 0.19, 0.85)


def _marker(c: Cdr, t: float, ns: str, ident: int, kind: int, position: tuple[float, ...],
            scale: tuple[float, float, float], rgba: tuple[float, ...],
            points: np.ndarray | None = None, colors: np.ndarray | None = None,
            text: str = "", action: int = 0) -> None:
    """One visualization_msgs/Marker."""
    c.header(t, MAP_FRAME)
    c.string(ns)
    c.put("i32", ident)
    c.put("i32", kind)
    c.put("i32", action)
    c.array(np.array([*position, 0.0, 0.0, 0.0, 1.0, *scale]), "<f8", sequence=False)
    c.array(np.asarray(rgba), "<f4", sequence=False)
    c.put("i32", 0)  # lifetime: forever (each message replaces the last)
    c.put("u32", 0)
    c.put("u8", 0)  # frame_locked
    c.array(np.empty((0, 3)) if points is None else points, "<f8")
    c.array(np.empty((0, 4)) if colors is None else colors, "<f4")
    c.string("")  # texture_resource
    c.header(0.0, "")  # texture: an empty CompressedImage
    c.string("")
    c.put("u32", 0)
    c.put("u32", 0)  # uv_coordinates
    c.string(text)
    c.string("")  # mesh_resource
    c.string("")  # mesh_file: filename, data
    c.put("u32", 0)
    c.put("u8", 0)  # mesh_use_embedded_materials


class MarkerEncoder:
    """/markers, frame by frame: the robots (spheres coloured by state), the beacons'
    desired-direction arrows and their hop-counts (forwards/reverse); each message deletes
    the last. A beacon's markers are encoded once while it stays as it is (a beacon does
    not move): only their stamps are written anew."""

    MOST = 200_000  # cached markers at most (then the cache starts again)

    def __init__(self, building: Building) -> None:
        """An encoder of markers in `building`."""
        self.building = building
        self.cache: dict[tuple[object, ...], bytes] = {}

    def encode(self, frame: Frame) -> bytes:
        """The frame's MarkerArray."""
        beacons = np.flatnonzero((frame.state == BEACON) | (frame.state == REDEPLOYING))
        pointing = beacons[frame.dir[beacons] >= 0]
        c = Cdr()
        c.put("u32", 2 + len(pointing) + len(beacons))
        starts = [c.pos]  # where each marker (its stamp) starts: 4-aligned
        _marker(c, 0.0, "", 0, 0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0),
                action=DELETEALL)
        c.align(4)
        starts.append(c.pos)
        d = 2 * ROBOT_RADIUS_M
        _marker(c, 0.0, "robots", 0, SPHERE_LIST, (0.0, 0.0, 0.0), (d, d, d),
                (1.0, 1.0, 1.0, 1.0), points=frame.pos, colors=STATE_RGBA[frame.state])
        if len(self.cache) > self.MOST:
            self.cache.clear()
        for i in pointing.tolist():
            c.align(4)
            starts.append(c.pos)
            c.buf += self._cached(("arrow", i, int(frame.dir[i]), frame.pos[i].tobytes()),
                                  c.pos % 8, lambda m, i=i: self._arrow(m, frame, i))
        for i in beacons.tolist():
            c.align(4)
            starts.append(c.pos)
            key = ("hops", i, int(frame.fwd[i]), int(frame.rev[i]), frame.pos[i].tobytes())
            c.buf += self._cached(key, c.pos % 8, lambda m, i=i: self._hops(m, frame, i))
        return _stamped(c.done(), starts, frame.t)

    def _cached(self, key: tuple[object, ...], at: int, build: Callable[[Cdr], None]) -> bytes:
        """One marker's bytes when it starts `at` bytes past a multiple of 8."""
        key = (*key, at)
        data = self.cache.get(key)
        if data is None:
            m = Cdr()
            m.buf += bytes(at)
            build(m)
            data = self.cache[key] = bytes(m.buf[4 + at:])
        return data

    def _arrow(self, c: Cdr, frame: Frame, i: int) -> None:
        """Beacon i's desired-direction arrow."""
        vector = self.building.arrows(frame.dir[i: i + 1])[0] * ARROW_M
        ends = np.stack([frame.pos[i], frame.pos[i] + vector])
        _marker(c, 0.0, "arrows", i, ARROW, (0.0, 0.0, 0.0), (0.08, 0.22, 0.3), ARROW_RGBA,
                points=ends)

    @staticmethod
    def _hops(c: Cdr, frame: Frame, i: int) -> None:
        """Beacon i's hop-counts, forwards/reverse, above it."""
        x, y, z = frame.pos[i]
        _marker(c, 0.0, "hops", i, TEXT_VIEW_FACING, (x, y, z + 0.45), (0.0, 0.0, 0.4),
                TEXT_RGBA, text=f"{frame.fwd[i]}/{frame.rev[i]}")


def _stamped(data: bytes, starts: list[int], t: float) -> bytes:
    """A message with the stamp t written at each of these payload offsets."""
    out = np.frombuffer(data, dtype=np.uint8).copy()
    sec, nanosec = stamp_of(t)
    out[np.asarray(starts)[:, None] + 4 + np.arange(8)] = np.array(
        [sec, nanosec], dtype="<u4").view(np.uint8)
    return out.tobytes()


def marker_array(frame: Frame, building: Building) -> bytes:
    """The frame's MarkerArray (MarkerEncoder, without its cache)."""
    return MarkerEncoder(building).encode(frame)


def laser_scan(t: float, robot: int, ranges: np.ndarray) -> bytes:
    """One robot's 8 infrared readings (m), counter-clockwise from south."""
    c = Cdr()
    c.header(t, robot_frame(robot))
    for value in (SCAN_ANGLE_MIN, SCAN_ANGLE_MIN + SCAN_STEP * (len(ranges) - 1), SCAN_STEP,
                  0.0, 0.1, 0.0, IR_RANGE_M):
        c.put("f32", value)
    c.array(ranges, "<f4")
    c.array(np.empty(0), "<f4")
    return c.done()


def radio_message(t: float, radio: Radio) -> bytes:
    """One beaconswarm_msgs/msg/Message."""
    c = Cdr()
    c.header(t, MAP_FRAME)
    c.put("u32", radio.sender)
    c.put("u32", radio.bits)
    c.array(np.asarray(radio.receivers, dtype=np.uint32), "<u4")
    return c.done()


def float64(value: float) -> bytes:
    """A std_msgs/Float64."""
    c = Cdr()
    c.put("f64", value)
    return c.done()
