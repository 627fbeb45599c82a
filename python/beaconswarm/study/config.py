"""Study files (TOML): named groups of conditions, trials per condition, a base seed."""

from __future__ import annotations

import hashlib
import itertools
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from beaconswarm.checks import read_text_input, short
from beaconswarm.core import check_limit, check_sizes
from beaconswarm.errors import UserError, parsing
from beaconswarm.params import default_robots
from beaconswarm.plans import FloorPlan, is_plan_path, load_map_file
from beaconswarm.study import model as study_model

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

KINDS = ("corridor", "open", "mixed")
LEVELS = ("low", "medium", "high")
BEACON_MODES = ("ceiling", "hover", "land")
TOP_KEYS = {"name", "description", "base_seed", "trials", "time_cap_s", "pair_ilps", "groups"}
GROUP_KEYS = {
    "kind", "complexity", "obstacles", "map", "robots", "ilp_s", "beacon_mode",
    "trials", "time_cap_s", "description", "size", "model", "algorithm", "profile",
    "base", "resolution",
}
SIZE_KEYS = ("corridor_cells", "rooms", "room_side", "open_width", "open_height",
             "obstacle_count", "grid")
# Older spellings of size keys, still read: the core's name for a mixed building's corridor
# cells, and the `obstacles` of earlier docs (the level is `obstacles` outside `size`).
SIZE_ALIASES = {"mixed_corridor_cells": "corridor_cells", "obstacles": "obstacle_count"}
SIZE_APPLIES = {
    "corridor": {"corridor_cells", "grid"},
    "mixed": {"corridor_cells", "rooms", "room_side", "grid"},
    "open": {"open_width", "open_height", "obstacle_count"},
}
# The seeds' rule of a study with `pair_ilps = true`, as its keys name it.
PAIRED_SEEDS = "ilp-paired"
GROUP_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,99}")
STUDY_NAME_MAX = 200


@dataclass(frozen=True)
class Condition:
    """One cell of a study: environment, swarm, inter-launch period, beacon mode, model values.

    `model` holds the group's model values by key path (e.g. (("radio.range_m", 5.0),));
    `algorithm` None means the core's default.
    """

    group: str
    kind: str
    complexity: str
    obstacles: str
    map_path: str | None
    map_text: str | None
    robots: int
    ilp_s: float
    beacon_mode: str
    time_cap_s: float | None
    trials: int
    size: tuple[tuple[str, int], ...] = ()
    model: study_model.Assignment = ()
    algorithm: str | None = None
    profile: str | None = None
    # The study's `pair_ilps`: trials of every ILP fly the same buildings (seeds leave it out).
    ilp_paired: bool = False
    # A floor plan's raster and base (a group's `map` of a plan file; then map_text is None).
    plan: FloorPlan | None = None
    # A digest of a Python pair's module source (its algorithm's code, which the core's
    # version does not cover): an edit of the pair is another condition.
    pair_source: str | None = None

    @property
    def level(self) -> str:
        """The environment's difficulty factor: complexity (corridor, mixed) or obstacles (open)."""
        if self.map_path is not None:
            return ""
        return self.obstacles if self.kind == "open" else self.complexity

    @property
    def family(self) -> str:
        """The environment family that figures and ANOVAs pool: the kind, or map-FILESTEM."""
        return self.kind if self.map_path is None else f"map-{Path(self.map_path).stem}"

    def spec(self, paired: bool = False) -> str:
        """A canonical string of what is simulated (not the labels); seeds hash it.

        `paired` leaves out what conditions compared paired differ in: the beacon mode, the
        model values, the algorithm (and its Python pair's source digest) and the profile,
        and the ILP in a study that pairs ILPs; and the seeds' rule (`seeds=ilp-paired`),
        which the seeds follow rather than hash. Those come last and only when given, so the
        keys of conditions without them are those of earlier versions.
        """
        if self.plan is not None:
            parts = [f"map={self.plan.digest()}"]
        elif self.map_text is not None:
            digest = hashlib.blake2b(self.map_text.encode(), digest_size=8).hexdigest()
            parts = [f"map={digest}"]
        else:
            parts = [f"kind={self.kind}", f"complexity={self.complexity}",
                     f"obstacles={self.obstacles}"]
            if self.size:
                parts.append("size=" + ",".join(f"{k}:{v}" for k, v in self.size))
        parts.append(f"robots={self.robots}")
        if not (paired and self.ilp_paired):
            parts.append(f"ilp_s={self.ilp_s!r}")
        if not paired:
            parts.append(f"beacon_mode={self.beacon_mode}")
        if self.time_cap_s is not None:
            parts.append(f"time_cap_s={self.time_cap_s!r}")
        if not paired:
            parts += study_model.spec_parts(self.model)
            if self.algorithm is not None:
                parts.append(f"algorithm={self.algorithm}")
            if self.pair_source is not None:
                parts.append(f"source={self.pair_source}")
            if self.profile is not None:
                parts.append(f"profile={self.profile}")
            if self.ilp_paired:
                parts.append(f"seeds={PAIRED_SEEDS}")
        return ";".join(parts)

    def seed_spec(self) -> str:
        """The spec that trial seeds hash: without beacon mode, model values and algorithm.

        Conditions that differ only in those fly the same buildings from the same seeds, so
        they compare paired.
        """
        return self.spec(paired=True)

    @property
    def key(self) -> str:
        """The condition's key in the store: its group and its spec."""
        return f"{self.group}|{self.spec()}"


@dataclass(frozen=True)
class Study:
    """A parsed study file."""

    name: str
    path: str
    base_seed: int
    conditions: tuple[Condition, ...]
    text: str

    def groups(self) -> list[str]:
        """The group names in file order."""
        return list(dict.fromkeys(c.group for c in self.conditions))


class _Checker:
    """Validates values and names the file and key of what is wrong."""

    def __init__(self, path: str) -> None:
        self.path = path

    def fail(self, key: str, message: str) -> UserError:
        """An error naming the file and the key."""
        return UserError(f"{self.path}: {key}: {message}")

    def known_keys(self, table: dict[str, Any], allowed: set[str], where: str) -> None:
        """Reject keys that the format does not know (typos)."""
        for key in table:
            if key not in allowed:
                known = ", ".join(sorted(allowed))
                raise self.fail(f"{where}{key}", f"unknown key (known keys: {known})")

    def positive_int(self, value: Any, key: str) -> int:
        """A positive integer."""
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise self.fail(key, f"expected a positive integer, got {short(value)}")
        return value

    def positive_number(self, value: Any, key: str) -> float:
        """A positive finite number (nan and inf refused)."""
        if (isinstance(value, bool) or not isinstance(value, (int, float))
                or not (math.isfinite(value) and value > 0)):
            raise self.fail(key, f"expected a positive finite number, got {short(value)}")
        return float(value)

    def within(self, value: float, limit: str, key: str) -> None:
        """Refuse a value above one of the core's limits, saying how to raise it."""
        try:
            check_limit(value, limit, key)
        except UserError as exc:
            raise UserError(f"{self.path}: {exc}") from None

    def choice(self, value: Any, options: tuple[str, ...], key: str) -> str:
        """One of a few strings."""
        if value not in options:
            raise self.fail(key, f"expected one of {', '.join(options)}, got {short(value)}")
        return value

    def ilps(self, value: Any, key: str) -> list[float]:
        """A non-empty list of distinct positive inter-launch periods."""
        if not isinstance(value, list) or not value:
            raise self.fail(key, f"expected a non-empty list of seconds, got {short(value)}")
        ilps = [self.positive_number(v, f"{key}[{i}]") for i, v in enumerate(value)]
        if len(set(ilps)) != len(ilps):
            raise self.fail(key, f"inter-launch periods repeat: {short(value)}")
        return ilps


def load_study(path: str | Path, trials_override: int | None = None) -> Study:
    """Read and validate a study file; raise UserError naming file, key and problem."""
    path = Path(path)
    text = read_text_input(path, "study file")
    return parse_study(text, str(path), path.parent, trials_override)


def parse_study(text: str, source: str = "<study>", base_dir: Path | None = None,
                trials_override: int | None = None) -> Study:
    """Parse study TOML text; map paths are relative to base_dir."""
    check = _Checker(source)
    try:
        with parsing(f"{source}: invalid TOML"):
            doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{source}: invalid TOML: {exc}") from None
    check.known_keys(doc, TOP_KEYS, "")
    name = _study_name(check, doc.get("name", Path(source).stem))
    base_seed = doc.get("base_seed")
    if isinstance(base_seed, bool) or not isinstance(base_seed, int) or base_seed < 0:
        raise check.fail("base_seed", f"expected a non-negative integer, got {short(base_seed)}")
    defaults = {
        "trials": check.positive_int(doc.get("trials", 100), "trials"),
        "time_cap_s": _optional_number(check, doc, "time_cap_s", None, ""),
        "ilp_paired": _flag(check, doc.get("pair_ilps", False), "pair_ilps"),
    }
    if trials_override is not None:
        defaults["trials"] = check.positive_int(trials_override, "--trials")
    if defaults["time_cap_s"] is not None:
        check.within(defaults["time_cap_s"], "time_cap_s", "time_cap_s")
    groups = doc.get("groups")
    if not isinstance(groups, dict) or not groups:
        raise check.fail("groups", "expected at least one [groups.NAME] table")
    conditions: list[Condition] = []
    for gname, table in groups.items():
        conditions += _group_conditions(check, gname, table, defaults, base_dir,
                                        trials_override is not None)
    return Study(name=name, path=source, base_seed=base_seed,
                 conditions=tuple(conditions), text=text)


def _flag(check: _Checker, value: Any, key: str) -> bool:
    """A true or false."""
    if not isinstance(value, bool):
        raise check.fail(key, f"expected true or false, got {short(value)}")
    return value


def _study_name(check: _Checker, name: Any) -> str:
    """The study's name: one line of printable text (it goes into reports)."""
    if not isinstance(name, str) or not name.strip():
        raise check.fail("name", f"expected a non-empty string, got {short(name)}")
    if not name.isprintable() or len(name) > STUDY_NAME_MAX:
        raise check.fail("name", f"expected one line of at most {STUDY_NAME_MAX} printable "
                         f"characters, got {short(name)}")
    return name


def _optional_number(check: _Checker, table: dict[str, Any], key: str,
                     default: float | None, where: str) -> float | None:
    """An optional positive number."""
    if key not in table:
        return default
    return check.positive_number(table[key], f"{where}{key}")


def _group_conditions(check: _Checker, gname: str, table: Any, defaults: dict[str, Any],
                      base_dir: Path | None, override: bool) -> list[Condition]:
    """Expand one [groups.NAME] table into its conditions (one per ILP)."""
    where = f"groups.{gname}."
    if not GROUP_NAME.fullmatch(gname):
        raise check.fail(f"groups.{short(gname)}", "group names use up to 100 letters, digits, "
                         "'_', '.', '-', starting with a letter or digit")
    if not isinstance(table, dict):
        raise check.fail(f"groups.{gname}", "expected a table")
    check.known_keys(table, GROUP_KEYS, where)
    kind, map_path, map_text = _environment(check, table, where, base_dir)
    plan = map_text if isinstance(map_text, FloorPlan) else None
    map_text = None if plan is not None else map_text
    if "ilp_s" not in table:
        raise check.fail(f"{where}ilp_s", "missing (a list of inter-launch periods, seconds)")
    trials = defaults["trials"]
    if "trials" in table and not override:
        trials = check.positive_int(table["trials"], f"{where}trials")
    obstacles = table.get("obstacles", "medium")
    paper_robots = default_robots(kind, obstacles if obstacles in LEVELS else "medium")
    robots = check.positive_int(table.get("robots", paper_robots), f"{where}robots")
    check.within(robots, "robots", f"{where}robots")
    time_cap_s = _optional_number(check, table, "time_cap_s", defaults["time_cap_s"], where)
    if time_cap_s is not None:
        check.within(time_cap_s, "time_cap_s", f"{where}time_cap_s")
    common = {
        "group": gname,
        "kind": kind,
        "complexity": check.choice(table.get("complexity", "medium"), LEVELS,
                                   f"{where}complexity"),
        "obstacles": check.choice(table.get("obstacles", "medium"), LEVELS,
                                  f"{where}obstacles"),
        "map_path": map_path,
        "map_text": map_text,
        "plan": plan,
        "robots": robots,
        "beacon_mode": check.choice(table.get("beacon_mode", "ceiling"), BEACON_MODES,
                                    f"{where}beacon_mode"),
        "time_cap_s": time_cap_s,
        "trials": trials,
        "size": _size(check, table.get("size", {}), f"{where}size", kind),
        "ilp_paired": defaults["ilp_paired"],
    }
    _levels_apply(check, table, kind, where)
    ilps = check.ilps(table["ilp_s"], f"{where}ilp_s")
    algorithm = (study_model.algorithm(table["algorithm"], check.fail, f"{where}algorithm")
                 if "algorithm" in table else None)
    common["pair_source"] = study_model.pair_source(algorithm, check.fail, f"{where}algorithm")
    profile = (study_model.profile(table["profile"], check.fail, f"{where}profile")
               if "profile" in table else None)
    models = study_model.assignments(table.get("model", {}), check.fail, f"{where}model")
    return [Condition(ilp_s=ilp, model=values, algorithm=algorithm, profile=profile, **common)
            for values, ilp in itertools.product(models, ilps)]


def _levels_apply(check: _Checker, table: dict[str, Any], kind: str, where: str) -> None:
    """Refuse a level that does not apply to the kind (complexity of an open space...)."""
    wrong = {"open": "complexity", "corridor": "obstacles", "mixed": "obstacles"}.get(kind)
    if wrong is not None and wrong in table:
        raise check.fail(f"{where}{wrong}", f"does not apply to {kind} buildings")


def _size(check: _Checker, table: Any, key: str, kind: str) -> tuple[tuple[str, int], ...]:
    """The generator's size parameters (canonical names, sorted), e.g. {corridor_cells = 10}."""
    if not isinstance(table, dict):
        raise check.fail(key, f"expected a table of generator sizes, got {short(table)}")
    if table and kind == "map":
        raise check.fail(key, "not allowed together with 'map'")
    size: dict[str, int] = {}
    for name, value in table.items():
        canonical = SIZE_ALIASES.get(name, name)
        if canonical not in SIZE_KEYS:
            raise check.fail(f"{key}.{name}", f"unknown size (known: {', '.join(SIZE_KEYS)})")
        if canonical not in SIZE_APPLIES[kind]:
            raise check.fail(f"{key}.{name}", f"does not apply to {kind} buildings")
        if canonical in size:
            raise check.fail(f"{key}.{name}", f"given twice (as {canonical} too)")
        size[canonical] = check.positive_int(value, f"{key}.{name}")
    _size_limits(check, size, key)
    return tuple(sorted(size.items()))


def _size_limits(check: _Checker, size: dict[str, int], key: str) -> None:
    """Refuse sizes that the core would refuse, naming the key and the limit."""
    try:
        check_sizes(dict(size), lambda name: f"{key}.{name}")
    except UserError as exc:
        raise UserError(f"{check.path}: {exc}") from None


def _environment(check: _Checker, table: dict[str, Any], where: str,
                 base_dir: Path | None) -> tuple[str, str | None, str | FloorPlan | None]:
    """The group's environment: a generated kind, or a map file (read and validated now):
    map text, or a floor plan with its `base` (and an image's `resolution`)."""
    if "map" not in table:
        for key in ("base", "resolution"):
            if key in table:
                raise check.fail(f"{where}{key}", "applies to a floor plan given as 'map'")
    if "map" in table:
        for key in ("kind", "complexity", "obstacles"):
            if key in table:
                raise check.fail(f"{where}{key}", "not allowed together with 'map'")
        value = table["map"]
        if not isinstance(value, str) or not value:
            raise check.fail(f"{where}map", f"expected a path to a map file, got {short(value)}")
        map_path = Path(value) if base_dir is None else base_dir / value
        return "map", str(map_path), _read_map(check, map_path, table, where)
    if "kind" not in table:
        raise check.fail(f"{where}kind", f"missing (one of {', '.join(KINDS)}, or give 'map')")
    return check.choice(table["kind"], KINDS, f"{where}kind"), None, None


def _read_map(check: _Checker, path: Path, table: dict[str, Any],
              where: str) -> str | FloorPlan:
    """Read a map file: text through the core, which validates it, or a floor plan at the
    group's `base` (and `resolution`). A mistake in the file names the study file, the
    group's `map` and the map file's own field; a setting, the group's key for it (e.g.
    groups.a.resolution), never a flag."""
    plan = is_plan_path(path)
    for key in ("base", "resolution"):
        if key in table and not plan:
            raise check.fail(f"{where}{key}", "applies to a floor plan, not to a map of "
                             "3 m cells")
    if plan and "base" not in table:
        raise check.fail(f"{where}base", "missing: a floor plan needs the base beacon's "
                         "place, [x, y] in the map's frame (m)")
    base = table.get("base")
    if plan and not (isinstance(base, list) and len(base) == 2):
        raise check.fail(f"{where}base", f"expected [x, y] (m), got {short(base)}")
    resolution = table.get("resolution")
    if resolution is not None:
        resolution = check.positive_number(resolution, f"{where}resolution")
    try:
        return load_map_file(path, base, resolution, lambda key: f"{where}{key}")
    except UserError as exc:
        raise check.fail(f"{where}map", str(exc)) from None
