"""Controller pairs written in Python (docs/controllers.md): both roles, batched.

Each control tick the core hands a controller pair what every flying explorer
sensed, as NumPy arrays with one row per robot (`ExplorerObs`), and takes back one
decision per robot (`ExplorerActions`); then the same for every beacon (`BeaconObs`,
`BeaconActions`). One call per role and tick. A robot's arrays hold only what its
own sensors and radio gave it, and its own memory slot: `memory_size` numbers the
controller keeps from tick to tick (a robot's only state). The controller never
sees the world.

A pair is a subclass of `Controller`, named in a trial config or a study file as
`algorithm = "python:package.module:Class"`, or registered under a name for this
process with `register_algorithm("mine", MyPair)`.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import json
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from beaconswarm import _core, checks, core
from beaconswarm.errors import UserError, said
from beaconswarm.interrupts import is_ctrl_c, noting_ctrl_c

PREFIX = "python:"
NO_SOURCE = 2**32 - 1  # the source address of a padding entry among the robots heard
# What an explorer does (ExplorerActions.act).
FLY, ATTACH, LAND, LAND_SPENT = 0, 1, 2, 3
# What it is doing, for the flight-time breakdown only (ExplorerActions.activity).
TRAVEL, HOLD, LOST = 0, 1, 2
MAX_MEMORY = 4096  # the core's largest memory slot (control/batch.rs, MAX_WIDTH)
# Each message field and the largest value its bits carry (control/message.rs).
FIELD_MAX = {"redeploying": 1, "dir": 3, "fwd": 127, "rev": 127, "room_rev": 63, "goal_cm": 127}
FIELDS = tuple(FIELD_MAX)


@dataclass(frozen=True)
class Messages:
    """The 3-byte messages of many robots, field by field (arrays of one shape).

    A beacon's message carries its phase (`redeploying`), its desired direction
    (`dir`, 0 N, 1 E, 2 S, 3 W), its forwards and reverse hop-counts and its room
    reverse hop-count; an explorer's carries its distance to its goal in cm
    (`goal_cm`, in the forwards hop-count's bits). `beacon` is the sender's role,
    which the core sets: it is read on messages heard, ignored on messages sent.
    """

    redeploying: np.ndarray
    dir: np.ndarray
    fwd: np.ndarray
    rev: np.ndarray
    room_rev: np.ndarray
    goal_cm: np.ndarray
    beacon: np.ndarray | None = None

    @classmethod
    def explorer(cls, n: int, goal_cm: Any = 127) -> Messages:
        """`n` explorers' messages: "an explorer", `goal_cm` from its goal (default 127)."""
        zero = np.zeros(n, np.uint8)
        return cls(zero, zero, zero, zero, zero, np.broadcast_to(np.asarray(goal_cm), (n,)))

    @classmethod
    def beacons(cls, redeploying: Any, dir: Any, fwd: Any, rev: Any,  # noqa: A002
                room_rev: Any = 0) -> Messages:
        """Beacons' messages from their fields (each broadcast to one shape)."""
        arrays = np.broadcast_arrays(*(np.asarray(v) for v in (redeploying, dir, fwd, rev,
                                                               room_rev)))
        return cls(*arrays, goal_cm=np.zeros(arrays[0].shape, np.uint8))


@dataclass(frozen=True)
class Heard:
    """Every robot each robot heard this tick, padded to K per robot (rows: robots)."""

    count: np.ndarray  # (n,) how many robots each heard
    source: np.ndarray  # (n, K) uint32 radio addresses; NO_SOURCE in padding
    rel: np.ndarray  # (n, K, 2) m: relative positions (range-and-bearing sensor, noisy)
    dz: np.ndarray  # (n, K) m: height of the sender above the robot
    msg: Messages  # (n, K) the messages they sent on the previous tick

    @property
    def mask(self) -> np.ndarray:
        """(n, K) bool: the entries that are robots heard (not padding)."""
        return self.source != NO_SOURCE


@dataclass(frozen=True)
class ExplorerObs:
    """What every flying explorer sensed at one control tick (n robots, rows in robot order)."""

    tick: int  # the control tick, 0 the first
    dt: float  # s: the control period
    source: np.ndarray  # (n,) uint32: each robot's own radio address
    ir: np.ndarray  # (n, 8) m: infrared readings N, NE, E, SE, S, SW, W, NW
    flown_s: np.ndarray  # (n,) s: the battery gauge, flight so far (all sorties)
    heard: Heard
    memory: np.ndarray  # (n, memory_size): each robot's slot (a writable copy)

    def __len__(self) -> int:
        """How many robots the batch holds."""
        return len(self.source)


@dataclass(frozen=True)
class BeaconObs(ExplorerObs):
    """What every beacon sensed at one control tick, also those still climbing."""

    # (n,) bool: at its perch (False while it climbs to it)
    attached: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))


@dataclass
class ExplorerActions:
    """One decision per explorer of an `ExplorerObs`, rows in its order.

    `act` FLY (by `t`), ATTACH (climb and become a beacon; `msg` is then its first
    beacon message and `memory` its first beacon memory), LAND or LAND_SPENT (the
    battery is spent). `memory` None keeps `obs.memory` (changed in place or not).
    """

    t: Any  # (n, 2) m: translation vector T for the flight computer
    act: Any = FLY  # (n,) or one value for all
    msg: Messages | None = None  # default: Messages.explorer(n)
    activity: Any = TRAVEL  # (n,) TRAVEL, HOLD or LOST
    memory: Any = None


@dataclass
class BeaconActions:
    """One decision per beacon of a `BeaconObs`, rows in its order.

    `detach`: fly again as an explorer (ignored while climbing; `memory` is then its
    first explorer memory). `pending`: it may still change the network (it waits to
    detach, say): the trial does not end while any beacon is pending. `waiting` (of
    those, waiting to detach), `gave_up` (gave its empty places up this tick) and
    `lost` (the radio source of a neighbour it declares failed, -1 none) are counted
    in the results; `frontier` (n, 4): the directions N E S W where it wants a new
    beacon (a trial that ends with one left ends `exhausted`). `t`: while it climbs,
    the translation that holds its place.
    """

    msg: Messages
    detach: Any = False
    t: Any = 0.0
    pending: Any = False
    waiting: Any = False
    gave_up: Any = False
    lost: Any = -1
    frontier: Any = False
    memory: Any = None
    # What the results and the viewer show of it, nothing more: its lattice neighbour in
    # each direction N E S W (n, 4) (radio sources, -1 none) and whether it is in open space.
    links: Any = -1
    open_space: Any = False


@dataclass(frozen=True)
class Context:
    """What a controller pair is configured from: the trial's model and launch settings."""

    algorithm: str  # the name the trial runs it under
    model: dict[str, dict[str, Any]]  # every model parameter's value (`beaconswarm params`)
    ilp_s: float  # the inter-launch period (s)
    seed: int  # the trial's seed: seed any random stream from it (trials stay reproducible)
    dt: float  # s: the control period

    def param(self, key: str) -> Any:
        """A model parameter's value by key path: `ctx.param("explorer.epsilon_m")`."""
        section, name = key.removeprefix("model.").split(".")
        return self.model[section][name]


class Controller:
    """A controller pair: subclass it, set `memory_size`, override `explore` and `relay`.

    One instance runs one trial: `__init__` receives the trial's `Context`.
    """

    memory_size: int = 0

    def __init__(self, context: Context) -> None:
        """Keeps the trial's context (override to read parameters; call super)."""
        self.context = context

    def base_memory(self) -> np.ndarray:
        """The pre-deployed base beacon's slot (default zeros, as every robot's at the start)."""
        return np.zeros(self.memory_size)

    def explore(self, obs: ExplorerObs) -> ExplorerActions:
        """One decision per flying explorer."""
        raise NotImplementedError(f"{type(self).__name__} has no explore")

    def relay(self, obs: BeaconObs) -> BeaconActions:
        """One decision per beacon."""
        raise NotImplementedError(f"{type(self).__name__} has no relay")


_REGISTRY: dict[str, type] = {}
NAME_BAD = set(";=|\n")  # what a study's condition keys use as separators


def register_algorithm(name: str, pair: type) -> None:
    """Makes controller pair class `pair` an algorithm called `name` in this process
    (`TrialConfig(algorithm=name)`, a study's groups run on local workers). A Dask
    worker is another process: a study for a cluster names `python:module:Class`."""
    if not isinstance(name, str) or not name or NAME_BAD & set(name) or not name.isprintable():
        raise UserError(f"register_algorithm: {name!r} is no name (one line of printable "
                        "text without ';', '=' or '|')")
    if name.startswith(PREFIX):
        raise UserError(f"register_algorithm: {name!r}: names starting with {PREFIX!r} are "
                        "module paths (python:package.module:Class), not registered names")
    if name in _core_names():
        raise UserError(f"register_algorithm: {name!r} is one of the core's algorithms")
    _check_pair(pair, name)
    _REGISTRY[name] = pair


def _core_names() -> list[str]:
    """The algorithms the Rust core has (its registry)."""
    return json.loads(_core.trial_defaults())["algorithms"]


def _check_pair(pair: Any, name: str) -> None:
    """Refuses what is no controller pair class (UserError naming it)."""
    if not isinstance(pair, type) or not all(callable(getattr(pair, m, None))
                                             for m in ("explore", "relay")):
        raise UserError(f"algorithm {name!r}: {pair!r} is not a controller pair (a class with "
                        "explore and relay methods, e.g. a beaconswarm.controllers.Controller)")


def is_python(name: Any) -> bool:
    """Whether `name` is a Python controller pair's: registered, or `python:module:Class`."""
    return isinstance(name, str) and (name in _REGISTRY or name.startswith(PREFIX))


def names() -> list[str]:
    """The registered Python algorithms' names."""
    return list(_REGISTRY)


def resolve(name: str) -> type:
    """The controller pair class of algorithm `name` (importing its module); UserError."""
    if name in _REGISTRY:
        return _REGISTRY[name]
    if not name.startswith(PREFIX):
        raise UserError(f"algorithm {name!r} is no Python controller pair")
    module_name, colon, attr = name.removeprefix(PREFIX).rpartition(":")
    if not colon or not module_name or not attr:
        raise UserError(f"algorithm {name!r}: expected python:package.module:Class")
    try:
        with noting_ctrl_c():
            module = _import(module_name)
    except BaseException as e:  # an import that fails for any reason is the user's module
        if is_ctrl_c(e):
            raise
        raise UserError(f"algorithm {name!r}: cannot import {module_name} "
                        f"({type(e).__name__}: {e})") from None
    pair: Any = module
    for part in attr.split("."):
        pair = getattr(pair, part, None)
        if pair is None:
            raise UserError(f"algorithm {name!r}: {module_name} has no {attr}")
    _check_pair(pair, name)
    return pair


def _import(module_name: str) -> Any:
    """The module, found as `python -m` finds it: on the path, or else in the working
    directory (which the `beaconswarm` script leaves off the path; appended, so that it
    never shadows an installed module)."""
    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as e:
        here = os.getcwd()
        if e.name != module_name.partition(".")[0] or {"", here} & set(sys.path):
            raise
        sys.path.append(here)
        importlib.invalidate_caches()
        return importlib.import_module(module_name)


# Launch policies that read the request bit (docs/model.md, rule 14), not in the protocol.
REQUEST_POLICIES = ("demand", "gated")


def context(config: dict[str, Any]) -> Context:
    """The context of a trial config's controller (its model as the core resolves it)."""
    model = json.loads(core._call(_core.batched_model, core._trial_json(config)))
    policy = model["launch"]["policy"]
    if policy in REQUEST_POLICIES:
        raise UserError(f"algorithm {config['algorithm']!r}: model.launch.policy = {policy} "
                        "launches on the beacons' request bit, which a Python pair's messages "
                        "do not carry; use staggered, all_at_once, one_at_a_time or density")
    if model["launch"]["crowd_k"]:
        raise UserError(f"algorithm {config['algorithm']!r}: model.launch.crowd_k holds the "
                        "launches on the beacons' crowd bit, which a Python pair's messages do "
                        "not carry; leave it 0")
    return Context(algorithm=str(config["algorithm"]), model=_numbers(model),
                   ilp_s=float(config.get("ilp_s", 6.0)), seed=int(config.get("seed", 0)),
                   dt=float(model["sim"]["control_dt_s"]))


def _numbers(tree: Any) -> Any:
    """The core's model JSON with its words for non-finite numbers ("inf") as floats."""
    if isinstance(tree, dict):
        return {k: _numbers(v) for k, v in tree.items()}
    if tree in ("inf", "-inf", "nan"):
        return float(tree)
    return tree


def check_trial(config: dict[str, Any]) -> None:
    """Refuses (UserError) a config whose Python algorithm or whose values cannot run."""
    resolve(config["algorithm"])
    context(config)


def run_trial(config: dict[str, Any]) -> dict[str, Any]:
    """Runs one trial of the config's Python controller pair; its result (the core's dict).

    A controller that raises or answers what the trial cannot apply fails the trial:
    UserError with one line naming the algorithm and the tick."""
    name = str(config["algorithm"])
    pair = resolve(name)
    ctx = context(config)
    with noting_ctrl_c():
        bridge = _bridge(pair, ctx, name)
        text = core._call(_core.run_batched, core._trial_json(config), bridge, bridge.width)
    return json.loads(text)


def _bridge(pair: type, ctx: Context, name: str) -> _Bridge:
    """The bridge to a new controller of the pair (UserError if its constructor raises
    anything, or its memory slot is no width)."""
    try:
        controller = pair(ctx)
        width = getattr(controller, "memory_size", 0)
    except BaseException as e:  # the user's constructor, whatever it raises
        if is_ctrl_c(e):
            raise
        raise UserError(f"algorithm {name!r} failed before its first tick: {pair.__name__}"
                        f"(context) raised {type(e).__name__}: {said(e)}") from None
    return _Bridge(controller, _width(width, name))


def source_digest(name: str) -> str | None:
    """A digest of the source file of the module that defines algorithm `name`'s pair class
    (a study's condition key holds it, so that an edit of the pair is a new condition);
    None where the class has no source file (defined interactively)."""
    return _module_digest(resolve(name), name)


@functools.cache
def _module_digest(pair: type, name: str) -> str | None:
    """`source_digest` of a class, read once: the source of the code that was imported, even
    if its file is edited while a study runs."""
    module = sys.modules.get(getattr(pair, "__module__", None) or "")
    path = getattr(module, "__file__", None)
    if not path:
        return None
    try:
        data = checks.read_input(path, "Python source file")
    except UserError as e:
        raise UserError(f"algorithm {name!r}: its module's source: {e}") from None
    return hashlib.blake2b(data, digest_size=8).hexdigest()


def _width(width: Any, name: str) -> int:
    """The controller's memory slot width, checked."""
    if isinstance(width, bool) or not isinstance(width, (int, np.integer)) \
            or not 0 <= width <= MAX_MEMORY:
        raise UserError(f"algorithm {name!r}: memory_size must be a whole number from 0 to "
                        f"{MAX_MEMORY}, got {width!r}")
    return int(width)


class ControllerError(Exception):
    """What the controller did wrong, in one line (the core adds the algorithm and tick)."""


def _guarded(call: Callable[[], Any]) -> Any:
    """`call()`; whatever it raises (SystemExit, KeyboardInterrupt and GeneratorExit too) as
    a ControllerError saying what, which fails the trial only. A real Ctrl-C goes through."""
    try:
        return call()
    except ControllerError:
        raise
    except BaseException as e:
        if is_ctrl_c(e):
            raise
        raise ControllerError(f"raised {type(e).__name__}: {said(e)}") from None


class _Bridge:
    """What the core calls: the batch's bytes in, the checked decisions' bytes out."""

    def __init__(self, controller: Any, width: int) -> None:
        self.controller = controller
        self.width = width

    def base_memory(self) -> tuple[bytes]:
        """The base beacon's slot."""
        return (_guarded(lambda: _floats(self.controller.base_memory(), (self.width,),
                                         "memory", None).tobytes()),)

    def explore(self, sizes: tuple[int, float, int, int, int], *arrays: bytes) -> list[bytes]:
        """One tick of the explorers."""
        obs = _observation(ExplorerObs, sizes, arrays)
        return _guarded(lambda: _explorer_bytes(self.controller.explore(obs), obs))

    def relay(self, sizes: tuple[int, float, int, int, int], *arrays: bytes) -> list[bytes]:
        """One tick of the beacons."""
        obs = _observation(BeaconObs, sizes, arrays)
        return _guarded(lambda: _beacon_bytes(self.controller.relay(obs), obs))


def _observation(kind: type, sizes: tuple[int, float, int, int, int],
                 arrays: tuple[bytes, ...]) -> Any:
    """A batch from the core's bytes (read-only views; the memory a writable copy)."""
    tick, dt, n, k, width = sizes
    source, ir, flown, attached, count, h_source, h_rel, h_dz, h_msg, memory = arrays
    m = np.frombuffer(h_msg, np.uint8).reshape(n, k, 7)
    msg = Messages(redeploying=m[..., 1].view(bool), dir=m[..., 2], fwd=m[..., 3],
                   rev=m[..., 4], room_rev=m[..., 5], goal_cm=m[..., 6],
                   beacon=m[..., 0].view(bool))
    heard = Heard(count=np.frombuffer(count, "<u4"),
                  source=np.frombuffer(h_source, "<u4").reshape(n, k),
                  rel=np.frombuffer(h_rel, "<f8").reshape(n, k, 2),
                  dz=np.frombuffer(h_dz, "<f8").reshape(n, k), msg=msg)
    fields: dict[str, Any] = {
        "tick": tick, "dt": dt, "source": np.frombuffer(source, "<u4"),
        "ir": np.frombuffer(ir, "<f8").reshape(n, 8), "flown_s": np.frombuffer(flown, "<f8"),
        "heard": heard, "memory": np.frombuffer(memory, "<f8").reshape(n, width).copy()}
    if kind is BeaconObs:
        fields["attached"] = np.frombuffer(attached, np.uint8).view(bool)
    return kind(**fields)


def _shaped(value: Any, shape: tuple[int, ...], name: str) -> np.ndarray:
    """`value` broadcast to `shape` (ControllerError naming it if it cannot be)."""
    if isinstance(value, np.ndarray) and value.shape == shape:
        return value
    try:
        return np.broadcast_to(np.asarray(value), shape)
    except (ValueError, TypeError):
        got = np.shape(value) if not isinstance(value, (list, tuple)) else len(value)
        raise ControllerError(f"returned {name} of shape {got}, expected {shape}") from None


def _robot(source: np.ndarray | None, row: int) -> str:
    """' for robot N' naming the robot of a batch's row (nothing without sources)."""
    return "" if source is None else f" for robot {int(source[row])}"


def _floats(value: Any, shape: tuple[int, ...], name: str,
            source: np.ndarray | None) -> np.ndarray:
    """Finite float64 numbers of `shape` (ControllerError naming the robot otherwise)."""
    array = _shaped(value, shape, name)
    if not (np.issubdtype(array.dtype, np.number) or array.dtype == bool):
        raise ControllerError(f"returned {name} that is not numbers ({array.dtype})")
    array = np.ascontiguousarray(array, dtype="<f8")
    bad = ~np.isfinite(array)
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ControllerError(f"returned a non-finite {name}{_robot(source, where[0])}: "
                              f"{array[where]}")
    return array


def _whole(value: Any, n: int, name: str, most: int, source: np.ndarray) -> np.ndarray:
    """Whole numbers from 0 to `most`, one per robot, as uint8."""
    array = _shaped(value, (n,), name)
    if array.dtype.kind in "biu" and (not n or (array.min() >= 0 and array.max() <= most)):
        return array.astype(np.uint8)  # the common case, checked at once
    if not (np.issubdtype(array.dtype, np.number) or array.dtype == bool):
        raise ControllerError(f"returned {name} that is not numbers ({array.dtype})")
    numbers = array.astype(float)
    bad = ~np.isfinite(numbers) | (numbers != np.round(numbers)) | (numbers < 0) \
        | (numbers > most)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise ControllerError(f"returned {name} = {array[row].item()!r}{_robot(source, row)}, "
                              f"expected a whole number from 0 to {most}")
    return numbers.astype(np.uint8)


def _flags(value: Any, n: int, name: str, source: np.ndarray) -> np.ndarray:
    """True/false per robot as uint8 0/1."""
    return _whole(value, n, name, 1, source)


def _message_bytes(msg: Any, n: int, default: Messages, source: np.ndarray) -> bytes:
    """The messages' fields as (n, 6) bytes in the core's order (FIELDS)."""
    msg = default if msg is None else msg
    if not isinstance(msg, Messages):
        raise ControllerError(f"returned msg of type {type(msg).__name__}, expected Messages")
    columns = [_whole(getattr(msg, f), n, f"msg.{f}", FIELD_MAX[f], source) for f in FIELDS]
    return np.stack(columns, axis=1).tobytes() if n else b""


def _memory(value: Any, obs: ExplorerObs) -> bytes:
    """The robots' new memory slots (obs.memory when None)."""
    memory = obs.memory if value is None else value
    return _floats(memory, obs.memory.shape, "memory", obs.source).tobytes()


def _explorer_bytes(out: Any, obs: ExplorerObs) -> list[bytes]:
    """Checked explorer decisions as the core's bytes: t, act, msg, activity, memory."""
    if not isinstance(out, ExplorerActions):
        raise ControllerError(f"returned {type(out).__name__}, expected ExplorerActions")
    n, src = len(obs), obs.source
    return [_floats(out.t, (n, 2), "t", src).tobytes(),
            _whole(out.act, n, "act", LAND_SPENT, src).tobytes(),
            _message_bytes(out.msg, n, Messages.explorer(n), src),
            _whole(out.activity, n, "activity", LOST, src).tobytes(),
            _memory(out.memory, obs)]


def _beacon_bytes(out: Any, obs: BeaconObs) -> list[bytes]:
    """Checked beacon decisions as the core's bytes: msg, flags, lost, t, report bits (the
    frontier's directions and open space), links, memory."""
    if not isinstance(out, BeaconActions):
        raise ControllerError(f"returned {type(out).__name__}, expected BeaconActions")
    n, src = len(obs), obs.source
    flags = (_flags(out.detach, n, "detach", src) | _flags(out.pending, n, "pending", src) << 1
             | _flags(out.waiting, n, "waiting", src) << 2
             | _flags(out.gave_up, n, "gave_up", src) << 3)
    lost = _shaped(out.lost, (n,), "lost")
    if not np.issubdtype(lost.dtype, np.integer) or np.any((lost < -1) | (lost >= 2**32)):
        raise ControllerError("returned lost that is not radio sources (or -1 for none)")
    frontier = _shaped(out.frontier, (n, 4), "frontier").astype(bool)
    open_space = _flags(out.open_space, n, "open_space", src)
    report_bits = ((frontier * np.array([1, 2, 4, 8], np.uint8)).sum(axis=1).astype(np.uint8)
                   | open_space << 4)
    links = _shaped(out.links, (n, 4), "links")
    if not np.issubdtype(links.dtype, np.integer) or np.any((links < -1) | (links >= 2**32)):
        raise ControllerError("returned links that are not radio sources (or -1 for none)")
    return [_message_bytes(out.msg, n, Messages.beacons(0, 0, 0, 0), src), flags.tobytes(),
            np.ascontiguousarray(lost, "<i8").tobytes(),
            _floats(out.t, (n, 2), "t", src).tobytes(), report_bits.tobytes(),
            np.ascontiguousarray(links, "<i8").tobytes(), _memory(out.memory, obs)]


def known(name: Any) -> bool:
    """Whether a trial can run algorithm `name`: the core's, or a Python pair's."""
    return is_python(name) or name in _core_names()


def describe_known() -> str:
    """The algorithm names a config takes, for error messages."""
    listed = ", ".join([*_core_names(), *names()])
    return f"one of {listed}, or python:package.module:Class"


__all__ = ["ATTACH", "FLY", "HOLD", "LAND", "LAND_SPENT", "LOST", "NO_SOURCE", "TRAVEL",
           "BeaconActions", "BeaconObs", "Context", "Controller", "ControllerError",
           "ExplorerActions", "ExplorerObs", "Heard", "Messages", "register_algorithm",
           "resolve", "run_trial"]
