"""Floor plans: a ROS map_server YAML with its PGM or PNG image, a plain image, or walls
as polygons (JSON, GeoJSON; metres), read into the occupancy raster the core takes.

Every reader gives an `Occupancy` (which pixels are floor, the pixel's side, where the
raster lies in the map's frame: x east, y north, as ROS maps); `Occupancy.place(base)`
puts the base beacon there and makes a `FloorPlan`: the floor reachable from the base,
as the core's run lengths. Unknown pixels are walls. Errors are one line naming the
file and the field (UserError). docs/floorplans.md describes the formats.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import struct
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from beaconswarm import checks, core
from beaconswarm.checks import short
from beaconswarm.errors import UserError, parsing, said

YAML_SUFFIXES = (".yaml", ".yml")
POLYGON_SUFFIXES = (".json", ".geojson")
IMAGE_SUFFIXES = (".pgm", ".png", ".bmp", ".gif", ".jpg", ".jpeg", ".tif", ".tiff", ".ppm")
# map_server's (Nav2 map_io's) defaults, for a plain image: dark is occupied.
IMAGE_DEFAULTS = {"negate": False, "occupied_thresh": 0.65, "free_thresh": 0.25}
POLYGON_RESOLUTION_M = 0.05  # a polygon plan's pixel unless it or --resolution says
WALL_THICKNESS_M = 0.1  # a polygon plan's walls unless it says
CELL_M = 3.0  # the paper's cells
RESOLUTION_RANGE_M = (0.001, 3.0)  # the core's
ROS_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")
GEOJSON_TYPES = ("FeatureCollection", "Feature", "GeometryCollection", "LineString",
                 "MultiLineString", "Polygon", "MultiPolygon")
POLYGON_KEYS = ("walls", "solids", "wall_thickness_m", "resolution_m", "description")
FOUR_NEIGHBOURS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]])
IMAGE_FILE_MAX_BYTES = 256 * 1024 * 1024  # above a 25 Mpixel raster of 16-bit colour
MAX_COLLECTION_DEPTH = 16  # GeometryCollections within GeometryCollections
Point = tuple[float, float]
# How a plan's settings are named to the user: `str` in Python (the arguments' names), the
# flags on the command line (flags.FLAG_OF), the group's keys in a study file.
Names = Callable[[str], str]


def is_plan_path(path: str | os.PathLike[str]) -> bool:
    """Whether a map file is a floor plan (YAML, image, polygons) rather than 3 m-cell text."""
    suffix = Path(path).suffix.lower()
    return suffix in YAML_SUFFIXES + POLYGON_SUFFIXES + IMAGE_SUFFIXES


@dataclass(frozen=True, eq=False)
class Occupancy:
    """A raster read from a map file: `free[row, col]` (row 0 the north edge), pixels of
    `resolution_m`, the south-west corner at `origin` in the map's frame."""

    source: str
    resolution_m: float
    free: np.ndarray
    origin: tuple[float, float] = (0.0, 0.0)

    @property
    def extent_m(self) -> tuple[float, float]:
        """Width and height (m)."""
        rows, cols = self.free.shape
        return cols * self.resolution_m, rows * self.resolution_m

    def pixel(self, x: float, y: float) -> tuple[int, int] | None:
        """The (row, column) of a map-frame point, None outside the raster."""
        rows, cols = self.free.shape
        col = math.floor((x - self.origin[0]) / self.resolution_m)
        row = rows - 1 - math.floor((y - self.origin[1]) / self.resolution_m)
        return (row, col) if 0 <= row < rows and 0 <= col < cols else None

    def place(self, base: Sequence[float], name: Names = str) -> FloorPlan:
        """The plan with its base beacon at `base` (map frame, m): the floor is what a
        path of free pixels joins to the base; the rest of the free pixels become walls."""
        x, y = checks.point(base, f"{self.source}: {name('base')}")
        where = f"{self.source}: {name('base')} ({x:g}, {y:g}) m"
        at = self.pixel(x, y)
        if at is None:
            w, h = self.extent_m
            ox, oy = self.origin
            raise UserError(f"{where}: outside the plan, which spans x {ox:g} to {ox + w:g} "
                            f"and y {oy:g} to {oy + h:g} m")
        if not self.free[at]:
            raise UserError(f"{where}: inside a wall")
        floor = reachable(self.free, at)
        rows, cols = floor.shape
        return FloorPlan(source=self.source, resolution_m=self.resolution_m, width=cols,
                         height=rows, runs=tuple(runs_of(floor)), origin=self.origin,
                         base=(x, y), dropped_px=int(self.free.sum() - floor.sum()))


@dataclass(frozen=True)
class FloorPlan:
    """A building as the core takes it: an occupancy raster (run lengths, walls first),
    where it lies in the map's frame, and the base beacon's place there (m)."""

    source: str
    resolution_m: float
    width: int
    height: int
    runs: tuple[int, ...] = field(repr=False)
    origin: tuple[float, float]
    base: tuple[float, float]
    dropped_px: int = 0  # free pixels not joined to the base, made walls

    def to_core(self) -> dict[str, Any]:
        """The trial config's `map` object (docs/core-api.md)."""
        return {"resolution_m": self.resolution_m, "width": self.width, "height": self.height,
                "runs": list(self.runs), "base": list(self.base), "origin": list(self.origin)}

    def free(self) -> np.ndarray:
        """The floor as a (height, width) boolean array, row 0 the north edge."""
        return free_of_runs(self.runs, self.width, self.height)

    def digest(self) -> str:
        """A short hash of what is simulated (pixels, frame, base): the study's spec."""
        text = json.dumps(self.to_core(), sort_keys=True)
        return hashlib.blake2b(text.encode(), digest_size=8).hexdigest()

    def with_base(self, base: Sequence[float]) -> FloorPlan:
        """The same plan with the base moved (the floor joined to the new base)."""
        occupancy = Occupancy(self.source, self.resolution_m, self.free(), self.origin)
        return occupancy.place(base)


def free_of_runs(runs: Sequence[int], width: int, height: int) -> np.ndarray:
    """A (height, width) boolean raster from run lengths (walls first, row-major)."""
    values = np.zeros(len(runs), dtype=bool)
    values[1::2] = True
    return np.repeat(values, np.asarray(runs, dtype=np.int64)).reshape(height, width)


def shrunk(free: np.ndarray, most: int) -> np.ndarray:
    """A raster shrunk by a whole factor to at most `most` pixels a side (a block with a
    wall pixel is wall: thin walls stay drawn)."""
    f = max(1, math.ceil(max(free.shape) / most))
    if f == 1:
        return free
    rows, cols = math.ceil(free.shape[0] / f), math.ceil(free.shape[1] / f)
    padded = np.zeros((rows * f, cols * f), dtype=bool)
    padded[: free.shape[0], : free.shape[1]] = free
    return padded.reshape(rows, f, cols, f).all(axis=(1, 3))


def runs_of(free: np.ndarray) -> list[int]:
    """Row-major run lengths of a boolean raster, alternating wall and floor, walls first."""
    flat = free.ravel()
    changes = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    bounds = np.concatenate(([0], changes, [flat.size]))
    lengths = np.diff(bounds).tolist()
    return ([0] if flat.size and flat[0] else []) + lengths


def reachable(free: np.ndarray, at: tuple[int, int]) -> np.ndarray:
    """The free pixels that a path of free pixels (4-neighbours) joins to pixel `at`."""
    from scipy import ndimage

    labels, _ = ndimage.label(free, structure=FOUR_NEIGHBOURS)
    return labels == labels[at]


# ---------- reading ----------


def read_occupancy(path: str | os.PathLike[str], resolution: float | None = None,
                   name: Names = str) -> Occupancy:
    """The raster of a plan file: ROS YAML (its own resolution), an image (`resolution`
    needed), polygons (`resolution` over the file's, else 0.05 m). `name` words the
    settings in errors (Names)."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in YAML_SUFFIXES:
        if resolution is not None:
            raise UserError(f"{p}: a ROS map gives its own resolution: leave "
                            f"{name('resolution')} out")
        return _read_ros_yaml(p)
    if suffix in POLYGON_SUFFIXES:
        return _read_polygons(p, resolution, name)
    if resolution is None:
        raise UserError(f"{p}: an image needs its pixel's side in metres: give "
                        f"{name('resolution')}")
    _check_resolution(resolution, f"{p}: {name('resolution')}")
    return _threshold(_read_pixels(p, str(p), "image"), resolution, IMAGE_DEFAULTS, "trinary",
                      (0.0, 0.0), str(p))


def _load_text(path: Path) -> str:
    """A plan file's text (regular, UTF-8, of sensible size)."""
    return core.read_map_text(path)


def _read_ros_yaml(path: Path) -> Occupancy:
    """A ROS map_server (Nav2 map_io) map: its YAML and the image it names."""
    import yaml

    try:
        with parsing(str(path)):
            doc = yaml.safe_load(_load_text(path))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise UserError(f"{path}: not valid YAML: {problem}{where}") from None
    if not isinstance(doc, dict):
        raise UserError(f"{path}: expected a ROS map YAML (keys {', '.join(ROS_KEYS)}), "
                        f"got {type(doc).__name__}")
    for key in ROS_KEYS:
        if key not in doc:
            raise UserError(f"{path}: {key}: missing (a ROS map YAML has "
                            f"{', '.join(ROS_KEYS)})")
    where = lambda key: f"{path}: {key}"  # noqa: E731
    resolution = _check_resolution(doc["resolution"], where("resolution"))
    origin = _origin(doc["origin"], where("origin"))
    rules = {"negate": _negate(doc["negate"], where("negate")),
             "occupied_thresh": _share(doc["occupied_thresh"], where("occupied_thresh")),
             "free_thresh": _share(doc["free_thresh"], where("free_thresh"))}
    if rules["free_thresh"] >= rules["occupied_thresh"]:
        raise UserError(f"{where('free_thresh')}: {rules['free_thresh']:g} is not below "
                        f"occupied_thresh {rules['occupied_thresh']:g}")
    mode = doc.get("mode", "trinary")
    if mode not in ("trinary", "scale"):
        raise UserError(f"{where('mode')}: expected trinary or scale, got {short(mode)}"
                        + (" (raw is not supported)" if mode == "raw" else ""))
    image = doc["image"]
    if not isinstance(image, str) or not image:
        raise UserError(f"{where('image')}: expected the image's file name, got "
                        f"{short(image)}")
    image_path = Path(image) if os.path.isabs(image) else path.parent / image
    pixels = _read_pixels(image_path, str(path), "image")
    return _threshold(pixels, resolution, rules, mode, origin, str(path))


def _check_resolution(value: Any, where: str) -> float:
    """A pixel's side in metres, in the core's range."""
    lo, hi = RESOLUTION_RANGE_M
    return _within(value, lo, hi, where, f"a pixel's side of {lo:g} to {hi:g} m")


def _origin(value: Any, where: str) -> tuple[float, float]:
    """ROS's origin [x, y, yaw]: the south-west corner's map-frame place; yaw must be 0."""
    if not (isinstance(value, list) and len(value) in (2, 3)):
        raise UserError(f"{where}: expected [x, y, yaw] of numbers, got {short(value)}")
    x, y = checks.point(value[:2], where)
    yaw = checks.coordinate(value[2], f"{where}[2]") if len(value) == 3 else 0.0
    if yaw != 0:
        raise UserError(f"{where}: a turned map (yaw {yaw:g}) is not supported; "
                        "turn the image instead")
    return x, y


def _negate(value: Any, where: str) -> bool:
    """ROS's negate: 0 or 1 (or a YAML boolean)."""
    if value in (0, 1) and not isinstance(value, float):
        return bool(value)
    raise UserError(f"{where}: expected 0 or 1, got {short(value)}")


def _share(value: Any, where: str) -> float:
    """A threshold: a number from 0 to 1."""
    return _within(value, 0.0, 1.0, where, "a number from 0 to 1")


def _within(value: Any, low: float, high: float, where: str, expected: str) -> float:
    """A number from `low` to `high` (checks.number), refused in the words `expected`."""
    try:
        return checks.number(value, where, low, high, low_ok=True)
    except checks.FieldError:
        raise UserError(f"{where}: expected {expected}, got {short(value)}") from None


@dataclass(frozen=True, eq=False)
class _Pixels:
    """An image's shade (0-255, the mean of its colour channels) and alpha (or None)."""

    shade: np.ndarray
    alpha: np.ndarray | None


@contextmanager
def _own_pixel_limit() -> Iterator[None]:
    """Pillow's decompression-bomb guard off while an image is opened: opening reads only
    its header, and `_read_pixels` checks the size against our raster limit (which names
    the variable that raises it) before any pixel is decoded."""
    from PIL import Image

    before = Image.MAX_IMAGE_PIXELS
    Image.MAX_IMAGE_PIXELS = None
    try:
        yield
    finally:
        Image.MAX_IMAGE_PIXELS = before


def _read_pixels(path: Path, doc: str, key: str) -> _Pixels:
    """An image's pixels; errors name the document and key that named the image."""
    from PIL import Image, UnidentifiedImageError

    where = f"{doc}: {key}" if doc != str(path) else str(path)
    named = str(path) if where == str(path) else f"{where}: {path}"  # the file, as named
    try:
        checks.input_file(path, "plan image", IMAGE_FILE_MAX_BYTES)
    except UserError as exc:
        raise UserError(str(exc) if where == str(path) else f"{where}: {exc}") from None
    try:
        with _own_pixel_limit(), Image.open(path) as img:
            width, height = img.size
            core.check_limit(width * height, "raster_cells",
                             f"{where}: {path.name} ({width} x {height} pixels)")
            return _channels(img, where)
    except UserError:
        raise
    except UnidentifiedImageError:
        raise UserError(f"{named}: not an image Pillow can read") from None
    except (ValueError, SyntaxError, EOFError, struct.error) as exc:  # Pillow's, on bad data
        raise UserError(f"{named}: a damaged image ({said(exc, 80)})") from None
    except OSError as exc:
        raise UserError(f"{named}: cannot read: {said(exc, 80)}") from None


def _channels(img: Any, where: str) -> _Pixels:
    """Shade and alpha of an opened image (16-bit greys scaled to 0-255)."""
    mode = img.mode
    if mode.startswith("I;16") or mode == "I":
        shade = np.asarray(img, dtype=np.float64) * (255.0 / 65535.0)
        return _Pixels(np.clip(shade, 0.0, 255.0), None)
    if mode == "F":
        raise UserError(f"{where}: floating-point images are not supported")
    has_alpha = mode in ("RGBA", "LA", "PA") or (mode == "P" and "transparency" in img.info)
    rgba = np.asarray(img.convert("RGBA" if has_alpha else "RGB"), dtype=np.float64)
    alpha = rgba[..., 3] if has_alpha else None
    grey = mode in ("1", "L", "LA", "I;16")
    shade = rgba[..., 0] if grey else rgba[..., :3].mean(axis=-1)
    return _Pixels(shade, alpha)


def _threshold(pixels: _Pixels, resolution: float, rules: dict[str, Any], mode: str,
               origin: tuple[float, float], source: str) -> Occupancy:
    """Free pixels by map_server's rule: occupancy p = 1 - shade/255 (negated: shade/255);
    free where p < free_thresh. Occupied and unknown pixels (between the thresholds; in
    scale mode also those not wholly opaque) are walls."""
    shade = pixels.shade / 255.0
    p = shade if rules["negate"] else 1.0 - shade
    free = p < rules["free_thresh"]
    if mode == "scale" and pixels.alpha is not None:
        free &= pixels.alpha >= 255.0
    return Occupancy(source=source, resolution_m=resolution, free=free, origin=origin)


# ---------- polygons ----------


@dataclass(frozen=True)
class Shapes:
    """Walls as polylines of some thickness and solid polygons (holes are floor), metres."""

    walls: tuple[tuple[tuple[float, float], ...], ...] = ()
    thickness: tuple[float, ...] = ()  # per wall polyline (m)
    solids: tuple[tuple[tuple[tuple[float, float], ...], ...], ...] = ()  # rings: outer, holes


def _read_polygons(path: Path, resolution: float | None, name: Names = str) -> Occupancy:
    """Walls and solids of a polygon file (JSON of walls and solids, or GeoJSON), drawn."""
    text = _load_text(path)
    try:
        with parsing(str(path)):
            doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserError(f"{path}: not valid JSON: {exc.msg} (line {exc.lineno}, column "
                        f"{exc.colno})") from None
    if not isinstance(doc, dict):
        raise UserError(f"{path}: expected a JSON object (walls and solids, or GeoJSON)")
    where = str(path)
    if doc.get("type") in GEOJSON_TYPES:
        shapes = _geojson(doc, where, _thickness(doc, "wall_thickness_m", where))
    else:
        shapes = _wall_document(doc, where)
    key = "resolution_m" if resolution is None else name("resolution")
    if resolution is None:
        resolution = doc.get("resolution_m", POLYGON_RESOLUTION_M)
    res = _check_resolution(resolution, f"{where}: {key}")
    return rasterise(shapes, res, where)


def _wall_document(doc: dict[str, Any], where: str) -> Shapes:
    """beaconswarm's polygon format: `walls` (polylines), `solids` (polygons), metres."""
    unknown = sorted(set(doc) - set(POLYGON_KEYS))
    if unknown:
        raise UserError(f"{where}: {unknown[0]}: unknown key (known: {', '.join(POLYGON_KEYS)}; "
                        "or a GeoJSON object)")
    thick = _thickness(doc, "wall_thickness_m", where)
    walls = _list(doc.get("walls", []), f"{where}: walls")
    solids = _list(doc.get("solids", []), f"{where}: solids")
    lines = tuple(_polyline(w, f"{where}: walls[{i}]", 2) for i, w in enumerate(walls))
    rings = tuple((_polyline(s, f"{where}: solids[{i}]", 3),) for i, s in enumerate(solids))
    if not lines and not rings:
        raise UserError(f"{where}: no walls and no solids")
    return Shapes(walls=lines, thickness=(thick,) * len(lines), solids=rings)


def _thickness(doc: dict[str, Any], key: str, where: str) -> float:
    """A wall thickness (m): positive and finite; WALL_THICKNESS_M if not given."""
    return checks.number(doc.get(key, WALL_THICKNESS_M), f"{where}: {key}",
                         high=checks.MAX_COORDINATE_M)


def _list(value: Any, where: str) -> list[Any]:
    """A JSON list."""
    if not isinstance(value, list):
        raise UserError(f"{where}: expected a list, got {type(value).__name__}")
    return value


def _polyline(value: Any, where: str, least: int) -> tuple[tuple[float, float], ...]:
    """At least `least` points [x, y] (m)."""
    points = _list(value, where)
    if len(points) < least:
        raise UserError(f"{where}: expected at least {least} points [x, y], got {len(points)}")
    return tuple(checks.point(p, f"{where}[{j}]") for j, p in enumerate(points))


def _geojson(doc: dict[str, Any], where: str, thick: float) -> Shapes:
    """GeoJSON in metres (a local frame, not longitude and latitude): LineStrings are
    walls (`thickness_m` per feature, else the document's), Polygons solid."""
    walls: list[tuple[tuple[float, float], ...]] = []
    widths: list[float] = []
    solids: list[tuple[tuple[tuple[float, float], ...], ...]] = []

    def geometry(g: Any, at: str, width: float, depth: int = 0) -> None:
        if not isinstance(g, dict) or "type" not in g:
            raise UserError(f"{at}: expected a GeoJSON geometry")
        kind, coords = g["type"], g.get("coordinates")
        if kind == "GeometryCollection":
            if depth == MAX_COLLECTION_DEPTH:
                raise UserError(f"{where}: GeometryCollections nested more than "
                                f"{MAX_COLLECTION_DEPTH} deep")
            for k, inner in enumerate(_list(g.get("geometries"), f"{at}.geometries")):
                geometry(inner, f"{at}.geometries[{k}]", width, depth + 1)
        elif kind in ("LineString", "MultiLineString"):
            lines = [coords] if kind == "LineString" else _list(coords, f"{at}.coordinates")
            for k, line in enumerate(lines):
                walls.append(_polyline(line, f"{at}.coordinates[{k}]", 2))
                widths.append(width)
        elif kind in ("Polygon", "MultiPolygon"):
            polys = [coords] if kind == "Polygon" else _list(coords, f"{at}.coordinates")
            for k, rings in enumerate(polys):
                outline = _list(rings, f"{at}.coordinates[{k}]")
                if not outline:
                    raise UserError(f"{at}.coordinates[{k}]: expected its rings, the outline "
                                    "first; got none")
                solids.append(tuple(_polyline(r, f"{at}.coordinates[{k}][{j}]", 3)
                                    for j, r in enumerate(outline)))
        elif kind not in ("Point", "MultiPoint"):
            raise UserError(f"{at}: unsupported geometry type {short(kind)}")

    def feature(f: Any, at: str) -> None:
        if not isinstance(f, dict):
            raise UserError(f"{at}: expected a GeoJSON feature")
        props = f.get("properties") or {}
        width = _thickness(props, "thickness_m", at) if "thickness_m" in props else thick
        if f.get("geometry") is not None:
            geometry(f["geometry"], f"{at}.geometry", width)

    kind = doc["type"]
    if kind == "FeatureCollection":
        for i, f in enumerate(_list(doc.get("features"), f"{where}: features")):
            feature(f, f"{where}: features[{i}]")
    elif kind == "Feature":
        feature(doc, where)
    else:
        geometry(doc, where, thick)
    if not walls and not solids:
        raise UserError(f"{where}: no LineString or Polygon in it")
    return Shapes(walls=tuple(walls), thickness=tuple(widths), solids=tuple(solids))


def rasterise(shapes: Shapes, resolution: float, source: str) -> Occupancy:
    """Walls and solids drawn into a raster over their bounding box: a pixel is wall where
    its centre lies within half a wall's thickness of the wall's polyline (round joints
    and ends; at least 0.75 pixel, so no wall slips between pixel centres) or inside a
    solid polygon (outside its holes). Judging pixels by their centres keeps an edge on
    a pixel boundary exact: a plan of 3 m cells turned by 0 degrees is the grid itself."""
    points = [p for w in shapes.walls for p in w] + [p for s in shapes.solids for p in s[0]]
    margin = max(shapes.thickness, default=0.0) / 2  # the walls' bands; solids are their extent
    x0, y0 = min(p[0] for p in points) - margin, min(p[1] for p in points) - margin
    x1, y1 = max(p[0] for p in points) + margin, max(p[1] for p in points) + margin
    cols, rows = math.ceil((x1 - x0) / resolution), math.ceil((y1 - y0) / resolution)
    core.check_limit(cols * rows, "raster_cells",
                     f"{source}: its bounding box at {resolution:g} m ({cols} x {rows} pixels)")
    grid = _PixelGrid(x0, y0 + rows * resolution, resolution, cols, rows)
    wall = np.zeros((rows, cols), dtype=bool)
    for line, thick in zip(shapes.walls, shapes.thickness, strict=True):
        half = max(thick / 2, 0.75 * resolution)
        for a, b in zip(line[:-1], line[1:], strict=True):
            grid.mark_band(wall, a, b, half)
    for rings in shapes.solids:
        grid.mark_inside(wall, rings)
    return Occupancy(source=source, resolution_m=resolution, free=~wall, origin=(x0, y0))


@dataclass(frozen=True)
class _PixelGrid:
    """Pixel centres of a raster whose north-west corner is (x0, top) in the map's frame."""

    x0: float
    top: float
    res: float
    cols: int
    rows: int

    def window(self, lo: Point, hi: Point) -> tuple[slice, slice, np.ndarray, np.ndarray]:
        """The rows and columns whose centres may lie in the box lo-hi, and those centres."""
        c0 = max(0, math.floor((lo[0] - self.x0) / self.res))
        c1 = min(self.cols, math.ceil((hi[0] - self.x0) / self.res) + 1)
        r0 = max(0, math.floor((self.top - hi[1]) / self.res))
        r1 = min(self.rows, math.ceil((self.top - lo[1]) / self.res) + 1)
        xs = self.x0 + (np.arange(c0, c1) + 0.5) * self.res
        ys = self.top - (np.arange(r0, r1) + 0.5) * self.res
        return slice(r0, r1), slice(c0, c1), xs, ys

    def mark_band(self, wall: np.ndarray, a: Point, b: Point, half: float) -> None:
        """Marks the pixels whose centre is within `half` of the segment a-b."""
        lo = (min(a[0], b[0]) - half, min(a[1], b[1]) - half)
        hi = (max(a[0], b[0]) + half, max(a[1], b[1]) + half)
        rs, cs, xs, ys = self.window(lo, hi)
        px, py = np.meshgrid(xs, ys)
        dx, dy = b[0] - a[0], b[1] - a[1]
        length2 = dx * dx + dy * dy
        t = 0.0 if length2 == 0 else np.clip(((px - a[0]) * dx + (py - a[1]) * dy) / length2,
                                             0.0, 1.0)
        near = np.hypot(px - (a[0] + t * dx), py - (a[1] + t * dy)) <= half
        wall[rs, cs] |= near

    def mark_inside(self, wall: np.ndarray, rings: tuple[tuple[Point, ...], ...]) -> None:
        """Marks the pixels whose centre lies inside the first ring and outside the others."""
        from matplotlib.path import Path as Outline

        outer = np.asarray(rings[0])
        rs, cs, xs, ys = self.window(tuple(outer.min(axis=0)), tuple(outer.max(axis=0)))
        px, py = np.meshgrid(xs, ys)
        centres = np.column_stack([px.ravel(), py.ravel()])
        inside = Outline(outer).contains_points(centres)
        for hole in rings[1:]:
            inside &= ~Outline(np.asarray(hole)).contains_points(centres)
        wall[rs, cs] |= inside.reshape(px.shape)


def occupancy_of_grid(text: str, resolution: float, source: str = "<map>"
                      ) -> tuple[Occupancy, Point]:
    """A map of 3 m cells (canonical text) as a raster of `resolution` pixels (3 m must be a
    whole number of them), and its base cell's centre in the map's frame (y north)."""
    per = round(CELL_M / resolution)
    if per < 1 or abs(per * resolution - CELL_M) > 1e-9:
        raise UserError(f"{source}: {resolution:g} m does not divide a 3 m cell")
    rows = text.splitlines()
    width = max(len(r) for r in rows)
    cells = np.array([[ch != "#" for ch in r.ljust(width, "#")] for r in rows])
    free = np.repeat(np.repeat(cells, per, axis=0), per, axis=1)
    row = next(i for i, r in enumerate(rows) if "B" in r)
    base = ((rows[row].index("B") + 0.5) * CELL_M, (len(rows) - row - 0.5) * CELL_M)
    return Occupancy(source=source, resolution_m=resolution, free=free), base


# ---------- the entry points ----------


def load_map_file(path: str | os.PathLike[str], base: Sequence[float] | None = None,
                  resolution: float | None = None, name: Names = str) -> str | FloorPlan:
    """A map file: 3 m-cell text (its canonical form), or a floor plan placed at `base`
    (map frame, m), which a plan needs and a text map refuses. `name` words the settings
    `base` and `resolution` in errors (Names)."""
    p = Path(path)
    if not is_plan_path(p):
        if base is not None or resolution is not None:
            what = name("base" if base is not None else "resolution")
            raise UserError(f"{p}: a map of 3 m cells has its base cell 'B' and no "
                            f"resolution: leave {what} out")
        return core.load_map(p)
    occupancy = read_occupancy(p, resolution, name)
    if base is None:
        raise UserError(f"{p}: a floor plan needs the base beacon's place, a point x, y in "
                        f"the map's frame (m): give {name('base')}")
    return occupancy.place(base, name)


def parse_point(text: str, flag: str) -> tuple[float, float]:
    """`X,Y` as two numbers (a flag's value)."""
    parts = text.split(",")
    try:
        x, y = (float(v) for v in parts)
    except ValueError:
        raise UserError(f"{flag} {text[:60]}: expected X,Y, two numbers (m)") from None
    try:
        return checks.point((x, y), flag)
    except checks.FieldError as exc:
        raise UserError(f"{flag} {text[:60]}: {exc.problem}") from None


def plan_stats(occupancy: Occupancy, base: Sequence[float] | None, radius_m: float,
               robots: int, spacing_m: float = 3.0, name: Names = str) -> dict[str, Any]:
    """A plan's measures: its free area and, with a base, what is reachable from it: the
    floor (joined to the base), where a robot of `radius_m` fits, the farthest flight
    from the base and the floor within `robots` lattice steps of it."""
    res = occupancy.resolution_m
    rows, cols = occupancy.free.shape
    out: dict[str, Any] = {
        "source": occupancy.source, "resolution_m": res, "width_px": cols, "height_px": rows,
        "width_m": cols * res, "height_m": rows * res, "origin": list(occupancy.origin),
        "free_m2": float(occupancy.free.sum()) * res * res,
    }
    if base is None:
        return out
    plan = occupancy.place(base, name)
    floor = plan.free()
    fits = _fits(floor, radius_m, res)
    at = occupancy.pixel(*plan.base)
    flyable = reachable(fits, at) if at is not None and fits[at] else np.zeros_like(fits)
    dist = _flight_distances(flyable, at, res)
    finite = dist[np.isfinite(dist)]
    chain = robots * spacing_m
    out.update({
        "base": list(plan.base), "floor_m2": float(floor.sum()) * res * res,
        "unreachable_m2": plan.dropped_px * res * res,
        "flyable_m2": float(flyable.sum()) * res * res,
        "reach_m": float(finite.max()) if finite.size else 0.0,
        "robots": robots,
        "within_chain_share": float((dist <= chain).sum() / max(1, flyable.sum())),
    })
    return out


def _fits(floor: np.ndarray, radius_m: float, res: float) -> np.ndarray:
    """Pixels where a body of `radius_m` centred on the pixel clears every wall (to within
    half a pixel: the distance from a pixel's centre to a wall pixel's edge)."""
    from scipy import ndimage

    padded = np.pad(floor, 1, constant_values=False)  # the outside is wall
    edt = ndimage.distance_transform_edt(padded)[1:-1, 1:-1] * res
    return edt - res / 2 >= radius_m


def _flight_distances(flyable: np.ndarray, at: tuple[int, int] | None,
                      res: float) -> np.ndarray:
    """Shortest flight from `at` to every pixel over `flyable` (m; inf elsewhere), on
    cells of about 0.25 m (8-neighbour steps)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    dist = np.full(flyable.shape, np.inf)
    if at is None or not flyable[at]:
        return dist
    f = max(1, round(0.25 / res))
    rows, cols = math.ceil(flyable.shape[0] / f), math.ceil(flyable.shape[1] / f)
    padded = np.zeros((rows * f, cols * f), dtype=bool)
    padded[: flyable.shape[0], : flyable.shape[1]] = flyable
    coarse = padded.reshape(rows, f, cols, f).any(axis=(1, 3))
    index = np.full(coarse.shape, -1)
    index[coarse] = np.arange(coarse.sum())
    src, dst, w = [], [], []
    for dr, dc, step in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2))):
        c0, c1 = max(0, -dc), cols - max(0, dc)
        a, b = index[: rows - dr, c0:c1], index[dr:, c0 + dc: c1 + dc]
        both = (a >= 0) & (b >= 0)
        src.append(a[both])
        dst.append(b[both])
        w.append(np.full(int(both.sum()), step * f * res))
    n = int(coarse.sum())
    graph = coo_matrix((np.concatenate(w), (np.concatenate(src), np.concatenate(dst))),
                       shape=(n, n))
    start = index[at[0] // f, at[1] // f]
    d = dijkstra(graph, directed=False, indices=int(start))
    coarse_d = np.where(index >= 0, d[np.maximum(index, 0)], np.inf)
    fine = np.repeat(np.repeat(coarse_d, f, axis=0), f, axis=1)[: flyable.shape[0],
                                                                 : flyable.shape[1]]
    dist[flyable] = fine[flyable]
    return dist
