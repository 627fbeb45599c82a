"""Controller pairs the tests name as `python:pairs_for_tests:NAME` (tests/ is on the path).

`Wrong` goes wrong in the way and at the tick its class attributes say; `Counting`
keeps its robots' ticks in their memory slots and lands them after 8 s of flight.
"""

from __future__ import annotations

import time

import numpy as np

from beaconswarm import controllers as c

AT_TICK = 60  # when `Wrong` goes wrong (the first explorers fly from about tick 36)
# What a pair may raise that is no Exception, by `Wrong.how`.
BASE_EXCEPTIONS = {"exit": SystemExit(7), "interrupt": KeyboardInterrupt(),
                   "generator-exit": GeneratorExit("closed")}


class Counting(c.Controller):
    """Explorers fly east off the side walls, count their ticks, land after 8 s of flight;
    beacons say they are there (forwards hop-count 1)."""

    memory_size = 2

    def explore(self, obs: c.ExplorerObs) -> c.ExplorerActions:
        """East, the north and south rays centring it."""
        n = len(obs)
        obs.memory[:, 0] += 1.0
        t = np.stack([np.ones(n), (obs.ir[:, 4] - obs.ir[:, 0]) * 0.5], axis=1)
        act = np.where(obs.flown_s > 8.0, c.LAND, c.FLY)
        return c.ExplorerActions(t=t, act=act)

    def relay(self, obs: c.BeaconObs) -> c.BeaconActions:
        """A beacon that only says it is there."""
        obs.memory[:, 1] += 1.0
        return c.BeaconActions(msg=c.Messages.beacons(0, 0, 1, 0))


class Wrong(Counting):
    """Counting until AT_TICK; then `how` (raise, shape, nan, inf, type, act, message,
    memory; exit, interrupt and generator-exit raise those; block sleeps an hour;
    relay-raise and relay-inf go wrong in the beacons' role)."""

    how = "raise"

    def explore(self, obs: c.ExplorerObs) -> c.ExplorerActions:
        """Counting's answer, or a wrong one from AT_TICK on."""
        out = super().explore(obs)
        if obs.tick < AT_TICK:
            return out
        n = len(obs)
        if self.how == "raise":
            raise ZeroDivisionError("east is not a direction")
        if self.how in BASE_EXCEPTIONS:
            raise BASE_EXCEPTIONS[self.how]
        if self.how == "block":
            time.sleep(3600)  # what a Ctrl-C must not wait for
        if self.how == "shape":
            out.t = np.zeros((n, 3))
        elif self.how in ("nan", "inf"):
            out.t = np.full((n, 2), float(self.how))
        elif self.how == "type":
            return {"t": out.t}  # type: ignore[return-value]
        elif self.how == "act":
            out.act = np.full(n, 7)
        elif self.how == "message":
            out.msg = c.Messages.explorer(n, goal_cm=300)
        elif self.how == "memory":
            out.memory = np.full_like(obs.memory, np.nan)
        return out

    def relay(self, obs: c.BeaconObs) -> c.BeaconActions:
        """Counting's answer, or from AT_TICK on a beacon role that goes wrong too."""
        out = super().relay(obs)
        if obs.tick < AT_TICK or not self.how.startswith("relay-"):
            return out
        if self.how == "relay-raise":
            raise KeyError("no such neighbour")
        out.t = np.full((len(obs), 2), np.inf)  # relay-inf
        return out


def wrong(how: str) -> type:
    """A `Wrong` that goes wrong by `how` (registered under `wrong-HOW` by the tests)."""
    return type(f"Wrong_{how}", (Wrong,), {"how": how})


class Raises(Wrong):
    """Wrong by raising (importable by path, for the study's workers)."""

    how = "raise"


class Exits(Wrong):
    """Wrong by calling sys.exit(7) (importable by path, for the study's workers)."""

    how = "exit"


class Blocks(Wrong):
    """Wrong by blocking for an hour (importable by path)."""

    how = "block"
