"""The paper's controller pair (Stirling, Wischmann & Floreano 2010) in NumPy.

`PaperPair` is the Rust `stirling2010` (crates/beaconswarm-core/src/control/
stirling2010/) written against the batched protocol of `beaconswarm.controllers`:
every rule, threshold and departure of docs/model.md, the model's parameters read
from the trial's context, each role's robots decided together, robot along the
first axis of every array. Run it as

    algorithm = "python:beaconswarm.examples.paper:PaperPair"

What the Rust controllers keep in their memories lives here in each robot's memory
slot (`EXPLORER_SLOT` and `BEACON_SLOT` below name its fields; a robot is one role at a
time, so the two layouts share the slot). Radio sources are kept plus one, so that
a slot of zeros is a fresh robot's.

Given the same observations, it decides as the Rust pair does, number for number:
the neighbour averaging, labels, gradients and the explorers' vectors are the same
arithmetic in the same order, vectorised over robots and over the robots heard
(tests/test_controllers.py runs it against `stirling2010_batched`, the Rust pair
on the same batched path). Its trials differ from `stirling2010`'s only by the
batched path's order of random draws (docs/controllers.md, "The paper's pair in
Python").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from beaconswarm.controllers import (
    ATTACH,
    FLY,
    HOLD,
    LAND,
    LAND_SPENT,
    LOST,
    TRAVEL,
    BeaconActions,
    BeaconObs,
    Context,
    Controller,
    ExplorerActions,
    ExplorerObs,
    Messages,
)

# The four cardinal unit vectors N, E, S, W (y grows south) and the eight rays.
DIR_X = np.array([0.0, 1.0, 0.0, -1.0])
DIR_Y = np.array([-1.0, 0.0, 1.0, 0.0])
_D = math.sqrt(0.5)
RAY_X = np.array([0.0, _D, 1.0, _D, 0.0, -_D, -1.0, -_D])
RAY_Y = np.array([-1.0, -_D, 0.0, _D, 1.0, _D, 0.0, -_D])
HOP_MAX, ROOM_HOP_MAX = 127, 63
TRACKED, TRACK_MAX_N, WATCH_AFTER_S = 8, 50, 3.0  # control/stirling2010/beacon/labels.rs
# A direction's label (Fig. 3).
EMPTY, OBSTACLE, OCCUPIED, BEACON = 0, 1, 2, 3
MSG = ("redeploying", "dir", "fwd", "rev", "room_rev")  # a message as a slot keeps it


class Layout:
    """Named fields of a memory slot, each `size` numbers long."""

    def __init__(self, **sizes: int) -> None:
        """Fields in the order given."""
        self.at: dict[str, tuple[int, int]] = {}
        offset = 0
        for name, size in sizes.items():
            self.at[name] = (offset, size)
            offset += size
        self.width = offset

    def get(self, memory: np.ndarray, name: str) -> np.ndarray:
        """Field `name` of every robot's slot: (n,) or (n, size), a copy."""
        offset, size = self.at[name]
        part = memory[:, offset:offset + size]
        return (part[:, 0] if size == 1 else part).copy()

    def put(self, memory: np.ndarray, **values: Any) -> None:
        """Writes fields into every robot's slot."""
        for name, value in values.items():
            offset, size = self.at[name]
            value = np.asarray(value, dtype=float)
            memory[:, offset:offset + size] = (value if value.ndim == 0
                                               else value.reshape(len(memory), size))


EXPLORER_SLOT = Layout(guide=1, n=2, lost_s=1, committed=1, dir=1, activity=1, msg=len(MSG),
                  unheard_s=1, held_s=1)
BEACON_SLOT = Layout(is_base=1, fwd=1, rev=1, room_rev=1, searched=4, redeploying=1, open_space=1,
                dir=1, links=4, empty=4, link_msg=4 * len(MSG), silent_s=4, linked_s=4, gap=4,
                lost_fwd=1, cut_off_s=1, track_src=TRACKED, track_x=TRACKED, track_y=TRACKED,
                track_n=TRACKED, track_len=1, wait_s=1, idle_s=1, station=1, station_guide=1,
                station_dir=1, station_n=2)


@dataclass(frozen=True)
class Params:
    """The rules' settings from the model (control/stirling2010/params.rs)."""

    interspace: float
    epsilon: float
    avoid_gain: float
    avoid_range: float
    radius: float
    avoid_dz: float
    alpha: float
    lost_land_s: float
    ir_range: float
    endurance_s: float
    switch_margin: float
    place_taken: float
    hold_radius: float
    give_way: bool
    give_way_after_s: float
    attach_rule: str
    guide_commit: bool
    climb_station: bool
    return_home: bool
    guide_hold_s: float
    obstacle: float
    diagonal_free: float
    clearance: float
    ilp_s: float
    strict_cos: float
    keep_cos: float
    sure_cos: float
    occupied_radius: float
    link_min_readings: int
    strict_dfs: bool
    wait_from_phase: bool
    redeploy_home: bool
    room_phase: bool
    patience_s: float
    silence_timeout_s: float
    repair: bool

    @classmethod
    def of(cls, ctx: Context) -> Params:
        """The settings of the trial's model."""
        e, b = ctx.model["explorer"], ctx.model["beacon"]
        patience = max(b["frontier_patience_ilps"] * ctx.ilp_s, b["frontier_patience_min_s"])
        return cls(
            interspace=b["interspace_m"], epsilon=e["epsilon_m"], avoid_gain=e["avoid_gain"],
            avoid_range=e["avoid_range_m"], radius=ctx.model["body"]["radius_m"],
            avoid_dz=e["avoid_dz_m"], alpha=e["filter_alpha"], lost_land_s=e["lost_land_s"],
            ir_range=ctx.model["sensing"]["ir_range_m"],
            endurance_s=ctx.model["energy"]["endurance_s"],
            switch_margin=e["guide_switch_margin_m"], place_taken=e["place_taken_m"],
            hold_radius=e["hold_radius_m"], give_way=e["give_way"],
            give_way_after_s=e["give_way_after_s"], attach_rule=e["attach_rule"],
            guide_commit=e["guide_commit"], climb_station=e["climb_station"],
            return_home=e["search_over"] == "return_to_base",
            guide_hold_s=guide_hold_s(ctx.model["radio"]["packet_loss"], ctx.dt),
            obstacle=b["interspace_m"] + ctx.model["body"]["radius_m"],
            diagonal_free=b["diagonal_free_m"], clearance=b["detach_clearance_m"],
            ilp_s=ctx.ilp_s, strict_cos=math.cos(math.radians(b["sector_half_width_deg"])),
            keep_cos=math.cos(math.radians(b["sector_keep_deg"])),
            sure_cos=math.cos(math.radians(b["link_sure_deg"])),
            occupied_radius=b["occupied_radius_m"], link_min_readings=b["link_min_readings"],
            strict_dfs=b["strict_dfs"], wait_from_phase=b["detach_wait_from"] == "phase",
            redeploy_home=b["redeploy_direction"] == "home",
            room_phase=b["open_space_phase"] == "room", patience_s=patience,
            silence_timeout_s=b["silence_timeout_s"], repair=b["repair"])


def guide_hold_s(loss: float, dt: float) -> float:
    """How long an explorer keeps a silent guide on a radio that loses `loss` of messages."""
    if loss <= 0.0:
        return 0.0
    return math.ceil(math.log(1e-3) / math.log(min(loss, 0.99))) * dt


# Switches of the Rust rules this pair has only the default of (the quiet detach cue of
# issue 25, issue 21's literal searched memory): refused, never silently ignored.
NOT_WRITTEN = {"detach_cue": "ilp", "searched_rule": "phase"}


class PaperPair(Controller):
    """The paper's beacons and explorers (Figs. 2-4), as the Rust `stirling2010` runs them."""

    memory_size = max(EXPLORER_SLOT.width, BEACON_SLOT.width)

    def __init__(self, context: Context) -> None:
        """The rules' settings from the trial's model (ValueError for a switch it lacks)."""
        super().__init__(context)
        beacon = context.model["beacon"]
        for key, written in NOT_WRITTEN.items():
            if beacon[key] != written:
                raise ValueError(f"beacon.{key} = {beacon[key]} is not written in this pair "
                                 f"(only {written}); the Rust stirling2010 has it")
        self.p = Params.of(context)

    def base_memory(self) -> np.ndarray:
        """The pre-deployed base: forwards hop-count 1."""
        slot = np.zeros((1, self.memory_size))
        BEACON_SLOT.put(slot, is_base=1.0, fwd=1.0)
        return slot[0]

    def explore(self, obs: ExplorerObs) -> ExplorerActions:
        """Fig. 4: L = N + D, C, T = L + C; attach where the rule holds (explorer.rs)."""
        return explore(obs, self.p)

    def relay(self, obs: BeaconObs) -> BeaconActions:
        """Figs. 2-3: labels, gradients, phase, direction and detaching (beacon/mod.rs)."""
        return relay(obs, self.p)


# ---------------------------------------------------------------- shared geometry


def norm(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Euclidean length, as `Vec2::norm` computes it."""
    return np.sqrt(x * x + y * y)


def push(s: np.ndarray, p: Params) -> np.ndarray:
    """The potential-field push away from something at surface distance `s` (m)."""
    return p.avoid_gain * (1.0 / np.maximum(s, 0.05) - 1.0 / p.avoid_range)


def in_order(terms: np.ndarray) -> np.ndarray:
    """Row sums added left to right from 0.0, as a loop adds them (NumPy's `sum` pairs
    terms up, which rounds differently)."""
    if terms.shape[1] == 0:
        return np.zeros(len(terms))
    return np.cumsum(terms, axis=1)[:, -1] + 0.0


def wall_avoidance(ir: np.ndarray, p: Params) -> tuple[np.ndarray, np.ndarray]:
    """The walls' part of C: away from near walls, ray by ray (explorer.rs)."""
    s = ir - p.radius
    near = (ir < p.ir_range) & (s < p.avoid_range)
    k_push = -push(s, p)
    return (in_order(np.where(near, RAY_X * k_push, 0.0)),
            in_order(np.where(near, RAY_Y * k_push, 0.0)))


def within(x: np.ndarray, y: np.ndarray, d: int, cos_limit: float) -> np.ndarray:
    """Whether a relative position lies within the angle of cardinal direction `d`."""
    length = norm(x, y)
    dot = x * DIR_X[d] + y * DIR_Y[d]
    return np.where(length == 0.0, d == 2, dot >= cos_limit * length)


def first_true(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row: whether any entry is true, and the first true one's index (0 if none)."""
    return mask.any(axis=1), mask.argmax(axis=1)


def pick(values: np.ndarray, index: np.ndarray) -> np.ndarray:
    """Per row, `values[row, index[row]]` (values (n, K, ...))."""
    return values[np.arange(len(index)), index]


class Fields:
    """Message fields as one int64 array, fields along its last axis: `f["fwd"]`."""

    def __init__(self, array: np.ndarray, names: tuple[str, ...] = MSG) -> None:
        """Fields `names`, in that order, along the last axis of `array`."""
        self.a = array
        self.col = {f: i for i, f in enumerate(names)}

    def __getitem__(self, name: str) -> np.ndarray:
        """One field."""
        return self.a[..., self.col[name]]


HEARD = ("beacon", *MSG, "goal_cm")  # a heard message's fields


def messages_of(heard_msg: Messages) -> Fields:
    """The heard messages' fields (n, K, 7)."""
    return Fields(np.stack([getattr(heard_msg, f) for f in HEARD], axis=-1).astype(np.int64),
                  HEARD)


def sent(m: Fields) -> np.ndarray:
    """The fields of heard messages that a slot keeps (MSG), (..., 5)."""
    return m.a[..., 1:1 + len(MSG)]


def next_hop(fwd: np.ndarray) -> np.ndarray:
    """The forwards hop-count a new beacon starts with: one more than its guide's."""
    return np.where((fwd == 0) | (fwd >= HOP_MAX), 0, fwd + 1)


def goal_cm(metres: np.ndarray) -> np.ndarray:
    """A goal distance as an explorer's message sends it: round(cm) capped at 127."""
    cm = metres * 100.0
    rounded = np.where(cm - np.floor(cm) >= 0.5, np.ceil(cm), np.floor(cm))  # half away from 0
    return np.clip(rounded, 0.0, 127.0).astype(np.int64)


# ---------------------------------------------------------------- explorers


@dataclass
class Guide:
    """The beacon each explorer follows this tick (rows without one are marked `found`)."""

    found: np.ndarray
    held: np.ndarray
    source: np.ndarray
    x: np.ndarray
    y: np.ndarray
    msg: dict[str, np.ndarray]


def choose_guide(obs: ExplorerObs, m: Fields, mem: dict[str, np.ndarray],
                 p: Params) -> Guide:
    """The nearest beacon heard, with the guide's hysteresis (explorer.rs, choose_guide);
    a silent guide kept for `guide_hold_s` on a lossy radio (held_guide)."""
    h = obs.heard
    src = h.source.astype(np.int64)
    beacon = h.mask & (m["beacon"] == 1)
    guide = mem["guide"] - 1
    held = np.zeros(len(obs), bool)
    if p.guide_hold_s > 0.0:
        silent = (guide >= 0) & ~((src == guide[:, None]) & h.mask).any(axis=1)
        mem["unheard_s"] = np.where(silent, mem["unheard_s"] + obs.dt, 0.0)
        held = silent & (mem["unheard_s"] <= p.guide_hold_s + 1e-9)
    rng = np.where(beacon, norm(h.rel[..., 0], h.rel[..., 1]), np.inf)
    any_beacon = beacon.any(axis=1)
    nearest = rng.argmin(axis=1)
    has_cur, cur = first_true(beacon & (src == guide[:, None]))
    use_cur = has_cur & (pick(rng, cur) <= pick(rng, nearest) + p.switch_margin)
    if p.guide_commit:
        same_dir = pick(m["dir"], cur) == mem["dir"]
        use_cur |= has_cur & (mem["committed"] == 1) & same_dir
    j = np.where(use_cur, cur, nearest)
    msg = {f: np.where(held, mem["msg"][:, MSG.index(f)], pick(m[f], j)).astype(np.int64)
           for f in MSG}
    msg["beacon"] = np.where(held, 1, pick(m["beacon"], j))
    return Guide(found=held | any_beacon, held=held,
                 source=np.where(held, guide, pick(src, j)),
                 x=np.where(held, mem["n"][:, 0], pick(h.rel[..., 0], j)),
                 y=np.where(held, mem["n"][:, 1], pick(h.rel[..., 1], j)), msg=msg)


def robot_avoidance(obs: ExplorerObs, m: Fields, goal: np.ndarray,
                    way: np.ndarray, p: Params) -> tuple[np.ndarray, np.ndarray]:
    """The robots' part of C: away from robots flying near; with `way`, not from explorers
    farther from their goal than this one (explorer.rs, robot_avoidance)."""
    h = obs.heard
    x, y = h.rel[..., 0], h.rel[..., 1]
    dist = norm(x, y)
    s = dist - 2.0 * p.radius
    has_way = way[:, None] & (m["beacon"] == 0) & (m["goal_cm"] > goal[:, None])
    near = (h.mask & ~has_way & (np.abs(h.dz) < p.avoid_dz) & (s < p.avoid_range)
            & (dist > 1e-6))
    scale = -push(s, p) / np.where(near, dist, 1.0)
    return in_order(np.where(near, x * scale, 0.0)), in_order(np.where(near, y * scale, 0.0))


def place_taken(obs: ExplorerObs, m: Fields, guide: np.ndarray,
                lx: np.ndarray, ly: np.ndarray, p: Params) -> np.ndarray:
    """Whether a beacon other than the guide is heard near the place (explorer.rs)."""
    h = obs.heard
    other = h.mask & (m["beacon"] == 1) & (h.source.astype(np.int64) != guide[:, None])
    near = norm(h.rel[..., 0] - lx[:, None], h.rel[..., 1] - ly[:, None]) < p.place_taken
    return (other & near).any(axis=1)


def settles(lx: np.ndarray, ly: np.ndarray, w: tuple[np.ndarray, np.ndarray],
            r: tuple[np.ndarray, np.ndarray], n: tuple[np.ndarray, np.ndarray],
            p: Params) -> np.ndarray:
    """Whether the explorer attaches here (explorer.rs, settles; docs/model.md)."""
    away = norm(*n) > p.interspace / 2.0
    lw = (lx + w[0], ly + w[1])
    total = norm(lw[0] + r[0], lw[1] + r[1]) <= p.epsilon
    if p.attach_rule == "total":
        return total
    if p.attach_rule == "total_away":
        return total & away
    return (norm(*lw) <= p.epsilon) & (norm(*r) <= p.epsilon) & away


def explore(obs: ExplorerObs, p: Params) -> ExplorerActions:
    """One control step of every flying explorer (explorer.rs, step)."""
    n = len(obs)
    memory = obs.memory
    mem = {f: EXPLORER_SLOT.get(memory, f) for f in EXPLORER_SLOT.at}
    m = messages_of(obs.heard.msg)
    spent = obs.flown_s > p.endurance_s
    g = choose_guide(obs, m, mem, p)
    walls = wall_avoidance(obs.ir, p)
    act = np.full(n, FLY)
    tx, ty = np.zeros(n), np.zeros(n)
    goal = np.full(n, 127)
    activity = mem["activity"].astype(np.int64)

    # No beacon heard: avoid, and land once lost for long enough.
    lost = ~g.found
    mem["lost_s"] = np.where(lost, mem["lost_s"] + obs.dt, 0.0)
    ax, ay = robot_avoidance(obs, m, np.full(n, 127), np.full(n, p.give_way), p)
    lost_c = (walls[0] + ax, walls[1] + ay)
    activity = np.where(lost, LOST, activity)
    act = np.where(lost & (mem["lost_s"] > p.lost_land_s), LAND, act)
    tx, ty = np.where(lost, lost_c[0], tx), np.where(lost, lost_c[1], ty)

    # A guide: N smoothed, L = N + D, C, T = L + C.
    new = g.found & (g.source != mem["guide"] - 1)
    smooth = g.found & ~new & ~g.held
    nx = np.where(new, g.x, np.where(smooth, mem["n"][:, 0] + (g.x - mem["n"][:, 0]) * p.alpha,
                                     mem["n"][:, 0]))
    ny = np.where(new, g.y, np.where(smooth, mem["n"][:, 1] + (g.y - mem["n"][:, 1]) * p.alpha,
                                     mem["n"][:, 1]))
    over = (g.msg["beacon"] == 1) & (g.msg["redeploying"] == 1) & (g.msg["rev"] == 0)
    land_over = g.found & over & ((g.msg["fwd"] == 1) if p.return_home else True)
    d = g.msg["dir"] & 3
    lx, ly = nx + DIR_X[d] * p.interspace, ny + DIR_Y[d] * p.interspace
    way = np.full(n, p.give_way) | (mem["held_s"] + 1e-9 >= p.give_way_after_s)
    goal_here = goal_cm(norm(lx, ly))
    rx, ry = robot_avoidance(obs, m, goal_here, way, p)
    settled = ~over & settles(lx, ly, walls, (rx, ry), (nx, ny), p)
    flying = g.found & ~land_over
    hold = ~settled & (norm(lx, ly) < p.hold_radius)
    taken = place_taken(obs, m, g.source, lx, ly, p)
    attach = flying & settled
    act = np.where(flying, np.where(attach, ATTACH, FLY), np.where(land_over, LAND, act))
    tx = np.where(flying, lx + walls[0] + rx, tx)
    ty = np.where(flying, ly + walls[1] + ry, ty)
    goal = np.where(flying, goal_here, goal)
    activity = np.where(flying, np.where(hold, HOLD, TRAVEL), activity)

    mem["guide"] = np.where(lost, 0.0, np.where(g.found, g.source + 1.0, mem["guide"]))
    mem["committed"] = np.where(lost, 0.0, np.where(flying, (~taken).astype(float),
                                                    mem["committed"]))
    mem["n"] = np.where(g.found[:, None], np.stack([nx, ny], axis=1), mem["n"])
    mem["msg"] = np.where(g.found[:, None], np.stack([g.msg[f] for f in MSG], axis=1),
                          mem["msg"])
    mem["dir"] = np.where(flying, d, mem["dir"])
    mem["held_s"] = np.where(flying, np.where(hold, mem["held_s"] + obs.dt, 0.0),
                             mem["held_s"])
    mem["activity"] = activity
    act = np.where(spent, LAND_SPENT, act)
    activity = np.where(spent, EXPLORER_SLOT.get(memory, "activity"), activity)
    out = np.zeros_like(memory)
    EXPLORER_SLOT.put(out, **mem)
    out = np.where(spent[:, None], memory, out)
    # An explorer that attaches starts its beacon's memory here: a fresh beacon,
    # forwards hop-count one more than its guide's, and its place to hold as it climbs.
    fwd = next_hop(g.msg["fwd"])
    beacon_slot = np.zeros_like(memory)
    BEACON_SLOT.put(beacon_slot, fwd=fwd, station=1.0, station_guide=g.source + 1.0,
               station_dir=d, station_n=np.stack([nx, ny], axis=1))
    attaching = act == ATTACH
    out = np.where(attaching[:, None], beacon_slot, out)
    zero = np.zeros(n, np.int64)
    msg = Messages(redeploying=zero, dir=zero, fwd=np.where(attaching, fwd, 0), rev=zero,
                   room_rev=zero, goal_cm=np.where(act == FLY, goal, np.where(attaching, 0, 127)))
    t = np.stack([np.where(act == FLY, tx, 0.0), np.where(act == FLY, ty, 0.0)], axis=1)
    return ExplorerActions(t=t, act=act, msg=msg, activity=activity, memory=out)


# ---------------------------------------------------------------- beacons


@dataclass
class Labels:
    """Each beacon's four labelled directions (Fig. 3) and their links' messages."""

    kind: np.ndarray  # (n, 4) EMPTY, OBSTACLE, OCCUPIED or BEACON
    source: np.ndarray  # (n, 4) the link's radio source, -1 none
    msg: Fields  # (n, 4): the link's message (zeros without one)

    def lattice(self) -> np.ndarray:
        """(n, 4) whether a direction's label is a lattice neighbour (a beacon)."""
        return self.kind == BEACON


@dataclass
class Lost:
    """A link declared silent past the timeout this tick (at most one per beacon)."""

    dir: np.ndarray  # (n,) the direction, -1 none
    source: np.ndarray
    msg: Any  # (n,): its last message (Fields; an array while it is built)
    established: np.ndarray


def track(obs: BeaconObs, mem: dict[str, np.ndarray], m: Fields
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Running averages of the beacons heard (labels.rs, NeighbourTrack::update): the
    first TRACKED beacons heard keep slots; returns every heard robot's averaged relative
    position (its reading if not tracked) and the readings averaged (0 if not tracked)."""
    h = obs.heard
    n, k = h.source.shape
    src = h.source.astype(np.int64)
    beacon = h.mask & (m["beacon"] == 1)
    rank = np.cumsum(beacon, axis=1) - 1
    tracked = beacon & (rank < TRACKED)
    old_src = mem["track_src"].astype(np.int64) - 1
    valid = np.arange(TRACKED)[None, :] < mem["track_len"][:, None]
    match = (src[:, :, None] == old_src[:, None, :]) & valid[:, None, :]
    found = match.any(axis=2)
    which = match.argmax(axis=2)
    rows = np.arange(n)[:, None]
    old_x, old_y = mem["track_x"][rows, which], mem["track_y"][rows, which]
    old_n = mem["track_n"][rows, which]
    inv = 1.0 / (old_n + 1.0)
    mean_x = np.where(found, old_x + (h.rel[..., 0] - old_x) * inv, h.rel[..., 0])
    mean_y = np.where(found, old_y + (h.rel[..., 1] - old_y) * inv, h.rel[..., 1])
    count = np.where(found, np.minimum(old_n + 1.0, TRACK_MAX_N), 1.0)
    ii, jj = np.nonzero(tracked)
    slot = rank[ii, jj]
    for name, values in (("track_src", src + 1.0), ("track_x", mean_x), ("track_y", mean_y),
                         ("track_n", count)):
        fresh = np.zeros((n, TRACKED))
        fresh[ii, slot] = values[ii, jj]
        mem[name] = fresh
    mem["track_len"] = np.minimum(beacon.sum(axis=1), TRACKED).astype(float)
    rel_x = np.where(tracked, mean_x, h.rel[..., 0])
    rel_y = np.where(tracked, mean_y, h.rel[..., 1])
    return rel_x, rel_y, np.where(tracked, count, 0.0)


def link_messages(mem: dict[str, np.ndarray]) -> np.ndarray:
    """The links' last messages, (n, 4, fields of MSG)."""
    return mem["link_msg"].reshape(-1, 4, len(MSG)).astype(np.int64)


def label_directions(obs: BeaconObs, mem: dict[str, np.ndarray], m: Fields,
                     p: Params) -> tuple[Labels, Lost]:
    """Labels the four directions and updates the links (labels.rs, label_directions)."""
    h = obs.heard
    n = len(obs)
    src = h.source.astype(np.int64)
    beacon = h.mask & (m["beacon"] == 1)
    heard_msg = sent(m)
    rel_x, rel_y, readings = track(obs, mem, m)
    links = mem["links"].astype(np.int64) - 1
    held = link_messages(mem)
    kind = np.full((n, 4), EMPTY)
    source = np.full((n, 4), -1)
    msg = np.zeros((n, 4, len(MSG)), np.int64)
    lost = Lost(dir=np.full(n, -1), source=np.full(n, -1),
                msg=np.zeros((n, len(MSG)), np.int64), established=np.zeros(n, bool))
    silent_s, linked_s = mem["silent_s"], mem["linked_s"]
    for d in range(4):
        link = links[:, d]
        hit, j = first_true(beacon & (src == link[:, None]) & within(rel_x, rel_y, d, p.keep_cos))
        kind[hit, d] = BEACON
        source[hit, d] = link[hit]
        msg[hit, d] = pick(heard_msg, j)[hit]
        silent_s[hit, d] = 0.0
        linked_s[hit & obs.attached, d] += obs.dt
        silent = ~hit & (link >= 0) & ~(h.mask & (src == link[:, None])).any(axis=1)
        silent_s[silent, d] += obs.dt
        keep = silent & ((silent_s[:, d] + 1e-9 < p.silence_timeout_s) | (lost.dir >= 0))
        kind[keep, d] = BEACON
        source[keep, d] = link[keep]
        msg[keep, d] = held[keep, d]
        gone = silent & ~keep
        lost.established[gone] = linked_s[gone, d] + 1e-9 >= WATCH_AFTER_S
        lost.source[gone] = link[gone]
        lost.msg[gone] = held[gone, d]
        lost.dir[gone] = d
    settled = readings >= p.link_min_readings
    length = norm(rel_x, rel_y)
    for d in range(4):
        taken = ((kind[:, None, :] == BEACON) & (source[:, None, :] == src[:, :, None])).any(2)
        accepted = within(rel_x, rel_y, d, p.strict_cos) & (
            settled | within(rel_x, rel_y, d, p.sure_cos))
        candidate = beacon & ~taken & accepted & (kind[:, d] == EMPTY)[:, None]
        has = candidate.any(axis=1)
        j = np.where(candidate, length, np.inf).argmin(axis=1)
        kind[has, d] = BEACON
        source[has, d] = pick(src, j)[has]
        msg[has, d] = pick(heard_msg, j)[has]
    is_link = kind == BEACON
    new_links = np.where(is_link, source, -1)
    linked_s[new_links != links] = 0.0
    silent_s[~is_link] = 0.0
    mem["links"] = new_links + 1.0
    mem["link_msg"] = np.where(is_link[..., None], msg, 0).reshape(n, 4 * len(MSG))
    for d in range(4):
        empty = kind[:, d] == EMPTY
        wall = empty & (obs.ir[:, 2 * d] < p.obstacle)
        spot_x, spot_y = DIR_X[d] * p.interspace, DIR_Y[d] * p.interspace
        near_spot = beacon & (norm(rel_x - spot_x, rel_y - spot_y) < p.occupied_radius)
        occupied = empty & ~wall & near_spot.any(axis=1)
        kind[wall, d] = OBSTACLE
        kind[occupied, d] = OCCUPIED
    return Labels(kind, source, Fields(msg)), Lost(lost.dir, lost.source, Fields(lost.msg),
                                                   lost.established)


def is_open_space(ir: np.ndarray, p: Params) -> np.ndarray:
    """Open space: some quadrant is free (labels.rs)."""
    out = np.zeros(len(ir), bool)
    for q in range(4):
        a, diag, b = 2 * q, 2 * q + 1, (2 * q + 2) % 8
        out |= ((ir[:, a] >= p.obstacle) & (ir[:, b] >= p.obstacle)
                & (ir[:, diag] >= p.diagonal_free))
    return out


def record_searched(mem: dict[str, np.ndarray], lab: Labels) -> None:
    """A direction is searched when its beacon redeploys with forwards >= ours (mod.rs)."""
    fwd = mem["fwd"][:, None]
    known = (mem["fwd"] != 0)[:, None] & lab.lattice()
    redeploying = lab.msg["redeploying"] == 1
    searched = mem["searched"] == 1
    searched = np.where(known & redeploying & (lab.msg["fwd"] >= fwd), True,
                        np.where(known & ~redeploying, False, searched))
    mem["searched"] = searched.astype(float)


def on_silent(mem: dict[str, np.ndarray], lost: Lost, p: Params) -> np.ndarray:
    """A link silent past the timeout: gap or searched; whether it is declared failed."""
    has = (lost.dir >= 0) & lost.established
    failed = has & (lost.msg["redeploying"] == 0)
    refill = failed & p.repair
    rows = np.flatnonzero(has)
    mem["gap"][rows, lost.dir[rows]] = refill[rows].astype(float)
    mem["searched"][rows, lost.dir[rows]] = (~refill[rows]).astype(float)
    return failed


def route_home_lost(mem: dict[str, np.ndarray], before: tuple[np.ndarray, Fields], lab: Labels,
                    lost: Lost) -> np.ndarray:
    """Whether the route home has just gone (mod.rs, route_home_lost)."""
    had = mem["fwd"]
    links_before, msgs_before = before

    def offers(fwd: np.ndarray) -> np.ndarray:
        return (fwd > 0) & (fwd < (had[:, None] if fwd.ndim == 2 else had))

    skip = (mem["is_base"] == 1) | (had == 0) | (lab.lattice() & offers(lab.msg["fwd"])).any(1)
    failed = (lost.dir >= 0) & offers(lost.msg["fwd"])
    unknown = (lab.lattice() & (lab.source == links_before) & (lab.msg["fwd"] == 0)
               & offers(msgs_before["fwd"])).any(axis=1)
    return ~skip & (failed | unknown)


def give_up_if_starved(obs: BeaconObs, mem: dict[str, np.ndarray], m: Fields,
                       lab: Labels, p: Params) -> tuple[np.ndarray, np.ndarray]:
    """A frontier that heard no explorer for its patience gives its places up (mod.rs)."""
    h = obs.heard
    rows = np.arange(len(obs))
    d = mem["dir"].astype(np.int64) & 3
    asking = (lab.kind[rows, d] == EMPTY) & (mem["searched"][rows, d] == 0)
    links = mem["links"].astype(np.int64) - 1
    linked = (h.source.astype(np.int64)[:, :, None] == links[:, None, :]).any(axis=2)
    releasing = ((m["redeploying"] == 1) & (m["fwd"] > 0) & (m["fwd"] >= mem["fwd"][:, None])
                 & linked)
    supply = (h.mask & ((m["beacon"] == 0) | releasing)).any(axis=1)
    mem["idle_s"] = np.where(asking & ~supply, mem["idle_s"] + obs.dt, 0.0)
    gave_up = mem["idle_s"] + 1e-9 >= p.patience_s
    mem["searched"] = np.where(gave_up[:, None] & (lab.kind == EMPTY), 1.0, mem["searched"])
    mem["idle_s"] = np.where(gave_up, 0.0, mem["idle_s"])
    patient = ~gave_up & asking & math.isfinite(p.patience_s) & (mem["fwd"] > 0)
    return patient, gave_up


def forwards(mem: dict[str, np.ndarray], lab: Labels, dt: float, p: Params) -> np.ndarray:
    """Forwards hop-count: the smallest known plus one (direction.rs, forwards)."""
    fwd = np.where(lab.lattice(), lab.msg["fwd"], 0)
    lost = mem["lost_fwd"].astype(np.int64)
    cut = lost > 0
    mem["cut_off_s"] = np.where(cut & (mem["is_base"] == 0), mem["cut_off_s"] + dt,
                                mem["cut_off_s"])
    usable = (fwd > 0) & np.where(cut[:, None], fwd < lost[:, None], True)
    has = usable.any(axis=1)
    shortest = np.where(usable, fwd, HOP_MAX + 1).min(axis=1)
    reset = cut & (has | (mem["cut_off_s"] + 1e-9 >= p.silence_timeout_s)) & (mem["is_base"] == 0)
    mem["lost_fwd"] = np.where(reset, 0.0, mem["lost_fwd"])
    out = np.where(has & (shortest < HOP_MAX - 1), shortest + 1, 0)
    return np.where(mem["is_base"] == 1, 1, out)


def relay_max(source: np.ndarray, most: int, lab: Labels, field: str) -> np.ndarray:
    """A relayed maximum-minus-one gradient, or `most` at a source (direction.rs)."""
    values = np.where(lab.lattice(), lab.msg[field], 0).max(axis=1)
    return np.where(source, most, np.maximum(values - 1, 0))


def best_dir(lab: Labels, allowed: np.ndarray, key: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The allowed beacon direction whose key is greatest, ties clockwise from North."""
    ok = lab.lattice() & allowed
    score = np.where(ok, key.astype(float), -np.inf)
    return ok.any(axis=1), score.argmax(axis=1)


def deeper_than(fwd: np.ndarray, own: np.ndarray) -> np.ndarray:
    """Whether a neighbour with forwards hop-count `fwd` lies deeper than `own` (or unknown)."""
    return (fwd == 0) | (fwd > own[:, None])


def choose_direction(mem: dict[str, np.ndarray], lab: Labels, empty: np.ndarray,
                     blocked: np.ndarray, p: Params) -> np.ndarray:
    """The desired direction for the phase (direction.rs, choose_direction); -1 keeps it."""
    n = len(empty)
    fwd = mem["fwd"].astype(np.int64)
    out = np.full(n, -1)
    todo = mem["redeploying"] == 0
    deeper = deeper_than(lab.msg["fwd"], fwd)
    back = np.stack([lab.msg["dir"][:, d] == (d + 2) % 4 for d in range(4)], axis=1)
    points_back = lab.lattice() & back & deeper

    def take(mask: np.ndarray, found: np.ndarray, d: np.ndarray) -> None:
        nonlocal todo
        hit = todo & mask & found
        out[hit] = d[hit]
        todo = todo & ~hit

    take(np.ones(n, bool), *first_true((mem["gap"] == 1) & empty))
    if p.strict_dfs:
        onward = ((lab.kind == EMPTY) & empty) | (
            lab.lattice() & (fwd > 0)[:, None] & deeper & ~blocked & ~points_back)
        take(mem["open_space"] == 0, *first_true(onward))
    take(np.ones(n, bool), *first_true(empty))
    open_space = mem["open_space"] == 1
    unknown_deepest = np.where(lab.msg["fwd"] == 0, 128, lab.msg["fwd"])
    room = best_dir(lab, ~blocked, lab.msg["rev"])
    corridor = best_dir(lab, ~blocked & ~points_back, unknown_deepest)
    take(open_space, *room)
    take(~open_space, *corridor)
    todo = out < 0
    if not p.redeploy_home:
        by_rev = todo & (mem["rev"] > 0)
        has, d = best_dir(lab, np.ones((n, 4), bool), lab.msg["rev"])
        out[by_rev & has] = d[by_rev & has]
        todo = todo & ~by_rev
    home_key = np.where(lab.msg["fwd"] == 0, -1_000_000, -lab.msg["fwd"])
    has, d = best_dir(lab, np.ones((n, 4), bool), home_key)
    out[todo & has] = d[todo & has]
    return out


def station_steer(obs: BeaconObs, mem: dict[str, np.ndarray], p: Params
                  ) -> tuple[np.ndarray, np.ndarray]:
    """A climbing beacon holds its place N + D relative to its guide (explorer.rs, Station)."""
    n = len(obs)
    wx, wy = wall_avoidance(obs.ir, p)
    climbing = ~obs.attached & (mem["station"] == 1)
    if not p.climb_station:
        return np.zeros(n), np.zeros(n)
    h = obs.heard
    guide = mem["station_guide"].astype(np.int64) - 1
    found, j = first_true(h.mask & (h.source.astype(np.int64) == guide[:, None]))
    gx, gy = pick(h.rel[..., 0], j), pick(h.rel[..., 1], j)
    steer = climbing & found
    sx = np.where(steer, mem["station_n"][:, 0] + (gx - mem["station_n"][:, 0]) * p.alpha,
                  mem["station_n"][:, 0])
    sy = np.where(steer, mem["station_n"][:, 1] + (gy - mem["station_n"][:, 1]) * p.alpha,
                  mem["station_n"][:, 1])
    mem["station_n"] = np.stack([sx, sy], axis=1)
    d = mem["station_dir"].astype(np.int64) & 3
    tx = np.where(steer, sx + DIR_X[d] * p.interspace + wx, wx)
    ty = np.where(steer, sy + DIR_Y[d] * p.interspace + wy, wy)
    return np.where(climbing, tx, 0.0), np.where(climbing, ty, 0.0)


def relay(obs: BeaconObs, p: Params) -> BeaconActions:
    """One control step of every beacon (beacon/mod.rs, step)."""
    memory = obs.memory
    mem = {f: BEACON_SLOT.get(memory, f) for f in BEACON_SLOT.at}
    m = messages_of(obs.heard.msg)
    before = (mem["links"].astype(np.int64) - 1, Fields(link_messages(mem)))
    lab, lost = label_directions(obs, mem, m, p)
    mem["open_space"] = is_open_space(obs.ir, p).astype(float)
    record_searched(mem, lab)
    failed = on_silent(mem, lost, p)
    mem["gap"] = np.where(lab.kind == EMPTY, mem["gap"], 0.0)
    cut = route_home_lost(mem, before, lab, lost)
    mem["lost_fwd"] = np.where(cut, mem["fwd"], mem["lost_fwd"])
    mem["cut_off_s"] = np.where(cut, 0.0, mem["cut_off_s"])
    patient, gave_up = give_up_if_starved(obs, mem, m, lab, p)
    blocked = (mem["searched"] == 1) | (lab.kind == OBSTACLE)
    empty = (lab.kind == EMPTY) & ~blocked
    mem["empty"] = empty.astype(float)
    frontier = empty.any(axis=1)

    fwd = forwards(mem, lab, obs.dt, p)
    mem["fwd"] = fwd.astype(float)
    last_rev = mem["rev"].copy()
    rev = relay_max(frontier, HOP_MAX, lab, "rev")
    open_space = mem["open_space"] == 1
    room_rev = np.where(open_space, relay_max(frontier, ROOM_HOP_MAX, lab, "room_rev"), 0)
    deeper_unblocked = (lab.lattice() & ~blocked & deeper_than(lab.msg["fwd"], fwd)).any(1)
    phase = (room_rev == 0) if p.room_phase else (rev == 0)
    redeploying = np.where(open_space, phase, ~frontier & ~deeper_unblocked)
    mem["rev"], mem["room_rev"] = rev.astype(float), room_rev.astype(float)
    mem["redeploying"] = redeploying.astype(float)
    new_dir = choose_direction(mem, lab, empty, blocked, p)
    mem["dir"] = np.where(new_dir >= 0, new_dir, mem["dir"])

    is_base = mem["is_base"] == 1
    lattice_home = np.where(lab.lattice(), (lab.msg["fwd"] > 0) & (lab.msg["fwd"] <= fwd[:, None]),
                            True).all(axis=1)
    eligible = (~is_base & redeploying & (rev > 0) & (rev >= last_rev) & (fwd > 0)
                & lattice_home)
    waiting = (~is_base & redeploying) if p.wait_from_phase else eligible
    mem["wait_s"] = np.where(waiting, mem["wait_s"] + obs.dt, 0.0)
    h = obs.heard
    near = (h.mask & (m["beacon"] == 0)
            & (norm(h.rel[..., 0], h.rel[..., 1]) < p.clearance)).any(axis=1)
    detach = eligible & (mem["wait_s"] + 1e-9 >= p.ilp_s) & ~near
    tx, ty = station_steer(obs, mem, p)

    out = np.zeros_like(memory)
    BEACON_SLOT.put(out, **mem)
    # A beacon that detaches flies on as a fresh explorer.
    out = np.where((detach & obs.attached)[:, None], 0.0, out)
    msg = Messages.beacons(redeploying.astype(np.int64), mem["dir"].astype(np.int64), fwd, rev,
                           room_rev)
    return BeaconActions(msg=msg, detach=detach, t=np.stack([tx, ty], axis=1),
                         pending=eligible | patient, waiting=eligible, gave_up=gave_up,
                         lost=np.where(failed, lost.source, -1), frontier=empty, memory=out,
                         links=mem["links"].astype(np.int64) - 1, open_space=open_space)
