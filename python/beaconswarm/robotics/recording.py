"""A trial run through `Sim`, sampling what its replay does not hold: the flying robots'
infrared rays and the radio messages received (`run --record`). Stepping a `Sim` gives
the same result, bit for bit, as running the trial; the sampling only reads."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from beaconswarm.robotics.scene import Sensors, observed


class SensorSampler:
    """Samples a `Sim`'s sensors after each tick once `1 / hz` simulated seconds passed."""

    def __init__(self, hz: float) -> None:
        """Sample at `hz` per simulated second (the replay's rate)."""
        self.period = 1.0 / hz
        self.due = 0.0
        self.sensors = Sensors()

    def after_tick(self, sim: Any) -> None:
        """Sample now if a sample is due."""
        if sim.time + 1e-9 >= self.due:
            sample, _ = observed(sim)
            self.sensors.samples.append(sample)
            self.due = sim.time + self.period


def run_sampled(sim: Any, hz: float,
                each_tick: Callable[[Any], None] | None = None) -> tuple[dict[str, Any], Sensors]:
    """Step `sim` to its end, sampling its sensors at `hz`; its result (the core's dict)."""
    sampler = SensorSampler(hz)
    while not sim.done:
        sim.step(1)
        sampler.after_tick(sim)
        if each_tick is not None:
            each_tick(sim)
    return sim.result_dict(), sampler.sensors
