"""`beaconswarm bench`: fixed, seeded workloads that measure the core's speed and scaling."""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from beaconswarm import core
from beaconswarm.params import default_robots, trial_defaults

# The paper's swarm per building kind (open spaces: medium obstacle density).
PAPER_KINDS = {kind: default_robots(kind) for kind in ("corridor", "open", "mixed")}
ILP_S = float(trial_defaults()["ilp_s"])  # the core's default
# ARGoS 3, one thread, 20 and 200 eye-bots (the design brief's figures, docs/performance.md):
# simulated robot-seconds per second.
ARGOS_ROBOT_SECONDS_PER_S = {20: 3400.0, 200: 770.0}
ALL_FLYING_ROOM_CELLS = 20  # 20 x 20 cells of 3 m: the 60 m x 60 m building
ALL_FLYING_ROUNDS = 3  # the same trial timed thrice, the best kept: short runs are noisy
# The fair race with ARGoS's eye-bot (issue 27): its 24-ray proximity ring sees robots.
FAIR_SENSING = {"sees_robots": True, "rays_per_sensor": 3}
FAIR_BIG_SWARM = 2000  # the fair workload's big swarm, in the scaling workload's building


@dataclass(frozen=True)
class Plan:
    """How much of each workload to run."""

    trials_per_kind: int
    scaling_robots: tuple[int, ...]
    scaling_steps: int  # robot-steps to aim at per swarm size (repeats over seeds)
    big_swarm_s: float  # simulated seconds for swarms over 200 robots
    small_swarm_s: float
    all_flying_s: float
    control_ticks: int  # ticks of the Python-controlled workload
    vec_steps: int  # steps of the batched environment (and of SearchEnv beside it)


FULL = Plan(60, (20, 200, 2000, 10000), 1_000_000, 120.0, 600.0, 600.0, 2000, 2000)
QUICK = Plan(2, (20, 200), 5_000, 10.0, 10.0, 10.0, 30, 20)


@dataclass
class Run:
    """What a batch of trials cost: wall seconds, simulated robot-steps and seconds."""

    trials: int = 0
    wall_s: float = 0.0
    robot_steps: int = 0
    robot_seconds: float = 0.0

    def add(self, result: dict[str, Any], wall_s: float) -> None:
        """Adds one trial's result and wall time."""
        tick_s = result["sim_time_s"] / max(result["ticks"], 1)
        self.trials += 1
        self.wall_s += wall_s
        self.robot_steps += result["robot_steps"]
        self.robot_seconds += result["robot_steps"] * tick_s


def timed_trials(configs: Iterable[dict[str, Any]]) -> Run:
    """Runs trials one after another on this thread (one core) and times each."""
    run = Run()
    for config in configs:
        start = time.perf_counter()
        result = core.run_trial(config)
        run.add(result, time.perf_counter() - start)
    return run


def paper_configs(kind: str, trials: int, profile: str | None = None
                  ) -> list[dict[str, Any]]:
    """The paper's default trials of one building kind, seeds 1..trials (under `profile`)."""
    extra = {} if profile in (None, "default") else {"profile": profile}
    return [
        {"map": core.generate_map(kind, seed), "robots": PAPER_KINDS[kind], "ilp_s": ILP_S,
         "seed": seed, **extra}
        for seed in range(1, trials + 1)
    ]


def swarm_map(robots: int) -> str:
    """A generated mixed building sized to the swarm: 2 corridor cells a robot, a room per 50.

    The tree generator's, as before issue 10: the benchmark's buildings stay the same
    across versions (and the compact generator cannot place 200 rooms at 20,000 cells).
    """
    return core.generate_map(
        "mixed", 1, rooms=max(2, robots // 50), corridor_cells=2 * robots, generator="tree"
    )


def open_room_map(side: int) -> str:
    """A walled square room of `side` x `side` free cells, the base in the middle."""
    wall = "#" * (side + 2)
    rows = ["#" + "." * side + "#" for _ in range(side)]
    mid = side // 2
    rows[mid] = "#" + "." * mid + "B" + "." * (side - mid - 1) + "#"
    return "\n".join([wall, *rows, wall]) + "\n"


def flying_config(map_text: str, robots: int, sim_s: float, seed: int,
                  sensing: dict[str, Any] | None = None) -> dict[str, Any]:
    """The benchmark workload: every robot airborne the whole time, none attaching
    (with the infrared sensors of `sensing`, the model's by default)."""
    model: dict[str, Any] = {"launch": {"policy": "bench_scatter"}}
    if sensing:
        model["sensing"] = sensing
    return {"map": map_text, "robots": robots, "ilp_s": ILP_S, "seed": seed,
            "time_cap_s": sim_s, "model": model}


def bench_paper(plan: Plan, profile: str | None = None) -> dict[str, Run]:
    """Times the paper's default trials per building kind (under `profile`)."""
    return {kind: timed_trials(paper_configs(kind, plan.trials_per_kind, profile))
            for kind in PAPER_KINDS}


def bench_scaling(plan: Plan) -> list[dict[str, Any]]:
    """Cost per robot-step as the swarm grows, in buildings sized to the swarm."""
    rows = []
    for robots in plan.scaling_robots:
        sim_s = plan.small_swarm_s if robots <= 200 else plan.big_swarm_s
        repeats = max(1, math.ceil(plan.scaling_steps / (robots * sim_s * 10)))
        map_text = swarm_map(robots)
        run = timed_trials(
            flying_config(map_text, robots, sim_s, seed) for seed in range(1, repeats + 1)
        )
        rows.append({"robots": robots, "ns_per_robot_step": 1e9 * run.wall_s / run.robot_steps,
                     "simulated_s": sim_s, "trials": repeats, "robot_steps": run.robot_steps,
                     "free_cells": map_text.count(".") + 1})
    return rows


def flying_rate(map_text: str, robots: int, sim_s: float,
                sensing: dict[str, Any] | None = None) -> float:
    """Robot-seconds per second of N robots flying (best of 3), the N robots only (the
    base beacon's steps are left out, as in ARGoS)."""
    config = flying_config(map_text, robots, sim_s, 1, sensing)
    wall_s = min(timed_trials([config]).wall_s for _ in range(ALL_FLYING_ROUNDS))
    return robots * sim_s / wall_s


def bench_all_flying(plan: Plan) -> list[dict[str, Any]]:
    """The ARGoS comparison: N robots flying in a walled 60 m x 60 m room, with the
    model's eight wall rays and with the fair workload's 24 robot-seeing rays."""
    rows = []
    room = open_room_map(ALL_FLYING_ROOM_CELLS)
    for robots in (20, 200):
        robot_s = flying_rate(room, robots, plan.all_flying_s)
        fair_s = flying_rate(room, robots, plan.all_flying_s, FAIR_SENSING)
        argos = ARGOS_ROBOT_SECONDS_PER_S[robots]
        rows.append({"robots": robots, "robot_seconds_per_s": robot_s,
                     "robot_steps_per_s": robot_s * 10,
                     "argos_robot_seconds_per_s": argos, "vs_argos": robot_s / argos,
                     "fair_robot_seconds_per_s": fair_s, "fair_vs_argos": fair_s / argos,
                     "fair_over_plain": fair_s / robot_s})
    return rows


def bench_fair_big_swarm(plan: Plan) -> dict[str, Any]:
    """The fair workload at 2,000 robots in the scaling workload's building, beside the
    same swarm with the model's sensors: ns per robot-step of each (one trial each)."""
    robots = FAIR_BIG_SWARM if plan is FULL else plan.scaling_robots[-1]
    map_text = swarm_map(robots)
    cost = {}
    for name, sensing in (("plain", None), ("fair", FAIR_SENSING)):
        run = timed_trials([flying_config(map_text, robots, plan.big_swarm_s, 1, sensing)])
        cost[name] = 1e9 * run.wall_s / run.robot_steps
    return {"robots": robots, "plain_ns_per_robot_step": cost["plain"],
            "fair_ns_per_robot_step": cost["fair"], "fair_over_plain": cost["fair"] / cost["plain"]}


PLAN_RESOLUTION_M = 0.05  # the floor-plan workloads' pixel
ROOMS_A_SIDE = 8  # the 99 m x 99 m building: 8 x 8 rooms of 3 x 3 cells, doors of one cell


def rooms_map(rooms: int = ROOMS_A_SIDE) -> str:
    """Map text of `rooms` x `rooms` rooms of 3 x 3 cells, a wall cell between neighbours
    with a door cell in its middle, the base in the north-west room."""
    side = 4 * rooms + 1
    grid = [["#"] * side for _ in range(side)]
    for r in range(side):
        for c in range(side):
            in_room = r % 4 != 0 and c % 4 != 0
            door = (r % 4 == 2 and c % 4 == 0 or c % 4 == 2 and r % 4 == 0)
            inside = 0 < r < side - 1 and 0 < c < side - 1
            if inside and (in_room or door):
                grid[r][c] = "."
    grid[2][2] = "B"
    return "".join("".join(row) + "\n" for row in grid)


def plan_of(map_text: str, resolution: float = PLAN_RESOLUTION_M) -> dict[str, Any]:
    """The same building as a floor plan's raster (the core's `map` object)."""
    from beaconswarm.plans import occupancy_of_grid

    occupancy, base = occupancy_of_grid(map_text, resolution)
    return occupancy.place(base).to_core()


def bench_rays(plan: Plan) -> dict[str, Any]:
    """Infrared rays (3.5 m, eight directions, from seeded floor points) per second on the
    paper's mixed building (seed 1): its 3 m grid against the same walls at 0.05 m."""
    casts = 4_000_000 if plan is FULL else 40_000
    text = core.generate_map("mixed", 1)
    grid = core.bench_rays(text, casts)
    raster = core.bench_rays(plan_of(text), casts)
    return {"casts": casts, "grid_casts_per_s": grid["casts_per_s"],
            "raster_casts_per_s": raster["casts_per_s"],
            "raster_vs_grid": raster["casts_per_s"] / grid["casts_per_s"],
            "resolution_m": PLAN_RESOLUTION_M,
            "mean_ray_m": {"grid": grid["mean_m"], "raster": raster["mean_m"]}}


BIG_PLAN_ROBOTS = 100  # enough robots for a search of some minutes in the 64 rooms


def bench_big_plan(plan: Plan) -> dict[str, Any]:
    """A search of the 99 m x 99 m building of 64 rooms (`rooms_map`), 100 robots, ILP 6 s,
    on its 3 m grid and as a 0.05 m floor plan (1980 x 1980 pixels), the same seeds: the
    search's speed, and the time to read the building (the config's check)."""
    rooms = ROOMS_A_SIDE if plan is FULL else 2
    text = rooms_map(rooms)
    seeds = range(1, 4 if plan is FULL else 2)
    rows = {}
    for name, building in (("grid", text), ("raster", plan_of(text))):
        configs = [{"map": building, "robots": BIG_PLAN_ROBOTS, "ilp_s": ILP_S, "seed": seed}
                   for seed in seeds]
        start = time.perf_counter()
        core.check_trial(configs[0])
        setup_s = time.perf_counter() - start
        run = timed_trials(configs)
        rows[name] = {"trials": run.trials, "wall_s": run.wall_s, "setup_s": setup_s,
                      "robot_seconds_per_s": run.robot_seconds / run.wall_s}
    side = (4 * rooms + 1) * 3.0
    return {"side_m": side, "pixels": round(side / PLAN_RESOLUTION_M) ** 2,
            "robots": BIG_PLAN_ROBOTS, **rows,
            "raster_vs_grid": rows["raster"]["robot_seconds_per_s"]
            / rows["grid"]["robot_seconds_per_s"]}


CONTROL_ROBOTS = 20
# The ray directions N, NE, E, SE, S, SW, W, NW (y grows south).
_D = math.sqrt(0.5)
RAYS = ((0.0, -1.0), (_D, -_D), (1.0, 0.0), (_D, _D), (0.0, 1.0), (-_D, _D), (-1.0, 0.0),
        (-_D, -_D))


def wall_shy_policy(obs: dict[str, Any]) -> tuple[float, float]:
    """A hand-written explorer policy: drift east, pushed off walls nearer than 1.5 m."""
    tx, ty = 0.5, 0.0
    for d, (ux, uy) in zip(obs["dist"], RAYS, strict=True):
        push = max(0.0, 1.5 - d)
        tx, ty = tx - ux * push, ty - uy * push
    return tx, ty


def control_config(algorithm: str, ticks: int) -> dict[str, Any]:
    """The Python-control workload: 20 explorers in the air all the time (none attach)."""
    config = flying_config(open_room_map(ALL_FLYING_ROOM_CELLS), CONTROL_ROBOTS,
                           ticks / 10.0 + 1.0, 1)
    return {**config, "algorithm": algorithm}


def _per_tick_us(run: Callable[[], int]) -> float:
    """Wall microseconds per tick of `run` (which returns the ticks it ran)."""
    start = time.perf_counter()
    ticks = run()
    return 1e6 * (time.perf_counter() - start) / max(ticks, 1)


def bench_python_control(plan: Plan) -> dict[str, Any]:
    """One control tick of 20 explorers steered from Python against the all-Rust path.

    Rust: the paper's explorers, stepped inside the core. Python: each tick reads
    every explorer's observation, runs `wall_shy_policy` and hands the actions over
    (`stirling2010_external`). Env: `SearchEnv.step` with random actions drawn
    beforehand (None without the `envs` extra).
    """
    from beaconswarm.sim import Sim

    n = plan.control_ticks
    rust = Sim(control_config("stirling2010", n))
    rust_us = _per_tick_us(lambda: rust.step(n))
    sim = Sim(control_config("stirling2010_external", n))

    def steered() -> int:
        for _ in range(n):
            actions = {}
            for i in range(1, sim.robots):
                obs = sim.observation_dict(i)
                if obs is not None and obs["role"] == "explorer":
                    actions[i] = wall_shy_policy(obs)
            sim.set_actions(actions)
            sim.step()
        return n

    python_us = _per_tick_us(steered)
    return {"robots": CONTROL_ROBOTS, "ticks": n, "rust_us_per_tick": rust_us,
            "python_us_per_tick": python_us, "python_vs_rust": python_us / rust_us,
            "env_us_per_step": bench_env_step(n)}


def bench_env_step(n: int) -> float | None:
    """Wall microseconds per `SearchEnv.step` on the control workload, random actions."""
    import numpy as np

    try:
        from beaconswarm.api import TrialConfig
        from beaconswarm.envs import SearchEnv
    except ImportError:
        return None
    env = SearchEnv(TrialConfig(**control_config("stirling2010_external", n)))
    env.reset(seed=1)
    rng = np.random.default_rng(1)
    actions = rng.uniform(-1.0, 1.0, (n, CONTROL_ROBOTS + 1, 2))  # drawn beforehand

    def stepped() -> int:
        for k in range(n):
            env.step({a: actions[k, int(a[6:])] for a in env.agents})
        return n

    return _per_tick_us(stepped)


PAPER_PAIR = "python:beaconswarm.examples.paper:PaperPair"


def bench_python_pair(plan: Plan) -> dict[str, Any]:
    """One control tick of the paper's pair written in Python (`PaperPair`, both roles)
    against the Rust pair, robot by robot and batched: the paper's mixed building (seed 1,
    20 robots), its first `control_ticks` ticks."""
    config = {**paper_configs("mixed", 1)[0], "time_cap_s": plan.control_ticks / 10.0}
    out: dict[str, Any] = {"building": "mixed", "robots": PAPER_KINDS["mixed"]}
    for name, algorithm in (("rust", "stirling2010"), ("batched", "stirling2010_batched"),
                            ("python", PAPER_PAIR)):
        walls = []
        for _ in range(2):  # the best of two: the first also pays for imports and caches
            start = time.perf_counter()
            result = core.run_trial({**config, "algorithm": algorithm})
            walls.append(time.perf_counter() - start)
        out[f"{name}_us_per_tick"] = 1e6 * min(walls) / result["ticks"]
        out["ticks"] = result["ticks"]
    out["python_vs_rust"] = out["python_us_per_tick"] / out["rust_us_per_tick"]
    return out


VEC_ENVS = 64


def bench_vec_env(plan: Plan) -> dict[str, Any] | None:
    """`VecSearchEnv(64)` stepped with random actions (drawn beforehand) against
    `SearchEnv` on the same building (`env_config()`): agent-steps per second, an
    agent-step one action of an active agent. None without the `envs` extra."""
    import numpy as np

    try:
        from beaconswarm.envs import SearchEnv, VecSearchEnv
    except ImportError:
        return None
    env = VecSearchEnv(VEC_ENVS, seed=1)
    env.reset()
    rng = np.random.default_rng(1)
    actions = [env.random_actions(rng) for _ in range(plan.vec_steps)]
    start = time.perf_counter()
    for a in actions:
        env.step(a)
    wall = time.perf_counter() - start
    return {"n_envs": VEC_ENVS, "agents": env.n_agents, "steps": plan.vec_steps,
            "agent_steps_per_s": env.agent_steps / wall,
            "slot_steps_per_s": plan.vec_steps * VEC_ENVS * env.n_agents / wall,
            "us_per_step": 1e6 * wall / plan.vec_steps,
            "search_env_agent_steps_per_s": search_env_rate(SearchEnv, plan.vec_steps, rng)}


def search_env_rate(search_env: Any, steps: int, rng: Any) -> float:
    """Agent-steps per second of `SearchEnv` over `steps` steps of random actions (episodes
    started over as they end)."""
    env = search_env()
    env.reset(seed=1)
    actions = rng.uniform(-3.0, 3.0, (steps, env.config.robots + 1, 2)).astype("float32")
    agent_steps, start = 0, time.perf_counter()
    for k in range(steps):
        if not env.agents:
            env.reset()
        agent_steps += len(env.agents)
        env.step({a: actions[k, int(a[6:])] for a in env.agents})
    return agent_steps / (time.perf_counter() - start)


def bench_parallel(plan: Plan) -> dict[str, Any]:
    """Trials per second on one thread and on all cores, through core.run_trials.

    Each rate is the best of two rounds, taken in turn, against a noisy machine.
    """
    configs = paper_configs("mixed", max(4, 2 * plan.trials_per_kind))
    threads = os.cpu_count() or 1

    def rate(n: int) -> float:
        """Trials per wall second on `n` threads."""
        start = time.perf_counter()
        core.run_trials(configs, threads=n)
        return len(configs) / (time.perf_counter() - start)

    rounds = [(rate(1), rate(threads)) for _ in range(2)]
    one, many = max(r[0] for r in rounds), max(r[1] for r in rounds)
    return {"threads": threads, "trials_per_s_1": one, "trials_per_s_n": many,
            "speedup": many / one}


def peak_rss_mb() -> float | None:
    """This process's peak resident set size (MB; Linux reports kB), None where unknown."""
    try:
        import resource  # POSIX only: imported here so that bench runs on Windows too
    except ImportError:
        return None
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def cpu_model() -> str:
    """The CPU model from /proc/cpuinfo, or the platform's name for it."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def run_bench(plan: Plan, profile: str | None = None) -> dict[str, Any]:
    """Runs every workload of `plan` and gathers the figures (the paper's trials under
    `profile`; the other workloads are not searches and take none)."""
    paper = bench_paper(plan, profile)
    total = Run()
    for run in paper.values():
        total.trials += run.trials
        total.wall_s += run.wall_s
        total.robot_steps += run.robot_steps
        total.robot_seconds += run.robot_seconds
    return {
        "robot_seconds_per_s_per_core": total.robot_seconds / total.wall_s,
        "robot_steps_per_s_per_core": total.robot_steps / total.wall_s,
        "trials_per_s": {kind: run.trials / run.wall_s for kind, run in paper.items()},
        "scaling": bench_scaling(plan),
        "all_flying": bench_all_flying(plan),
        "fair_big_swarm": bench_fair_big_swarm(plan),
        "parallel": bench_parallel(plan),
        "python_control": bench_python_control(plan),
        "floor_plans": {"rays": bench_rays(plan), "big_plan": bench_big_plan(plan)},
        "python_pair": bench_python_pair(plan),
        "vec_env": bench_vec_env(plan),
        "peak_rss_mb": peak_rss_mb(),
        "quick": plan is QUICK,
        "machine": {"nproc": os.cpu_count(), "cpu": cpu_model()},
    }


def format_report(r: dict[str, Any]) -> str:
    """The figures as a short human-readable report."""
    lines = [
        f"paper trials, one core: {r['robot_steps_per_s_per_core']:,.0f} robot-steps/s, "
        f"{r['robot_seconds_per_s_per_core']:,.0f} robot-seconds/s",
        "trials/s: " + ", ".join(f"{k} {v:.1f}" for k, v in r["trials_per_s"].items()),
        "cost per robot-step as the swarm grows:",
        *(f"  {s['robots']:>6} robots: {s['ns_per_robot_step']:,.0f} ns" for s in r["scaling"]),
        "all flying in a 60 m x 60 m room (robot-seconds/s, and against ARGoS):",
        *(f"  {a['robots']:>6} robots: {a['robot_seconds_per_s']:,.0f} ({a['vs_argos']:.0f}x); "
          f"fair (24 robot-seeing rays): {a['fair_robot_seconds_per_s']:,.0f} "
          f"({a['fair_vs_argos']:.0f}x)" for a in r["all_flying"]),
        _fair_line(r["fair_big_swarm"]),
        f"parallel: {r['parallel']['speedup']:.2f}x on {r['parallel']['threads']} threads",
        _control_line(r["python_control"]),
        *_plan_lines(r["floor_plans"]),
        _pair_line(r["python_pair"]),
        *_vec_lines(r["vec_env"]),
        "peak RSS: " + ("unknown on this platform" if r["peak_rss_mb"] is None
                        else f"{r['peak_rss_mb']:.0f} MB"),
    ]
    return "\n".join(lines)


def _fair_line(f: dict[str, Any]) -> str:
    """The fair workload's big swarm beside the same swarm with the model's sensors."""
    return (f"fair workload, {f['robots']:,} robots flying: {f['fair_ns_per_robot_step']:,.0f} ns "
            f"per robot-step ({f['plain_ns_per_robot_step']:,.0f} ns with eight wall rays, "
            f"{f['fair_over_plain']:.2f}x)")


def _plan_lines(p: dict[str, Any]) -> list[str]:
    """The floor-plan figures: rays per second, and the search of the big building."""
    rays, big = p["rays"], p["big_plan"]
    return [
        f"rays of 3.5 m: 3 m grid {rays['grid_casts_per_s'] / 1e6:,.1f} M/s, "
        f"{rays['resolution_m']:g} m raster {rays['raster_casts_per_s'] / 1e6:,.1f} M/s "
        f"({rays['raster_vs_grid']:.2f}x)",
        f"a search of a {big['side_m']:.0f} m x {big['side_m']:.0f} m building, robot-seconds/s: "
        f"grid {big['grid']['robot_seconds_per_s']:,.0f}, raster "
        f"{big['raster']['robot_seconds_per_s']:,.0f} ({big['raster_vs_grid']:.2f}x)",
    ]


def _control_line(c: dict[str, Any]) -> str:
    """The Python-control figures in one line."""
    env = ("" if c["env_us_per_step"] is None
           else f", SearchEnv.step {c['env_us_per_step']:,.0f} us")
    return (f"one tick of {c['robots']} explorers: all-Rust {c['rust_us_per_tick']:,.0f} us, "
            f"Python-controlled {c['python_us_per_tick']:,.0f} us "
            f"({c['python_vs_rust']:.1f}x){env}")


def _pair_line(p: dict[str, Any]) -> str:
    """The Python pair's figures in one line."""
    return (f"the paper's pair, one tick of {p['robots']} robots: Rust {p['rust_us_per_tick']:,.0f}"
            f" us (batched {p['batched_us_per_tick']:,.0f} us), Python "
            f"{p['python_us_per_tick']:,.0f} us ({p['python_vs_rust']:.0f}x)")


def _vec_lines(v: dict[str, Any] | None) -> list[str]:
    """The batched environment's figures (none without the envs extra)."""
    if v is None:
        return []
    return [f"VecSearchEnv({v['n_envs']}), random actions: {v['agent_steps_per_s']:,.0f} "
            f"agent-steps/s ({v['us_per_step']:,.0f} us a step); SearchEnv: "
            f"{v['search_env_agent_steps_per_s']:,.0f} agent-steps/s"]


def cmd_bench(args: argparse.Namespace) -> int:
    """Runs the benchmark and prints its figures (JSON with --json)."""
    report = run_bench(QUICK if args.quick else FULL, args.profile)
    emit: Callable[[dict[str, Any]], str] = json.dumps if args.json else format_report
    print(emit(report))
    return 0


def add_bench_parser(subparsers: Any) -> None:
    """Adds the `bench` sub-command."""
    from beaconswarm.flags import add_trial_flags

    p = subparsers.add_parser(
        "bench", help="fixed seeded workloads: speed and scaling figures (a few minutes on 2 "
        "cores; docs/performance.md)"
    )
    p.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    p.add_argument("--quick", action="store_true", help="tiny workloads (for tests; no figures)")
    add_trial_flags(p, "bench", model=False)  # the TRIAL_FLAGS that bench takes: --profile
    p.set_defaults(func=cmd_bench)
