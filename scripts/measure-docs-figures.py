"""Re-measures every figure that the README and docs quote and a user can check, and prints
each with the place that quotes it, the machine and the commit, to refresh the docs in one go.

    .venv/bin/python scripts/measure-docs-figures.py [PART ...]

PART is any of: counts (no timing), study (the paper's study and its report, ~5 min),
bench (`beaconswarm bench`, ~2 min), viewer (the demo's page size), audit, small,
make-test (`make test` in a fresh clone of this checkout, ~10 min). Default: all but
make-test. Timings depend on the machine and on what else runs on it: the load average is
printed before and after each timing; run it on a quiet machine.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = ROOT / ".venv" / "bin"
PARTS = ("counts", "study", "bench", "viewer", "audit", "small", "make-test")


def cli(*args: str, cwd: Path = ROOT) -> tuple[float, str]:
    """Runs `beaconswarm ARGS`; its wall time (s) and its standard output."""
    start = time.perf_counter()
    done = subprocess.run([str(BIN / "beaconswarm"), *args], cwd=cwd, check=True,
                          capture_output=True, text=True)
    return time.perf_counter() - start, done.stdout


def load() -> str:
    """The 1-minute load average (what else ran while timing)."""
    return f"{os.getloadavg()[0]:.1f}"


def figure(where: str, what: str, value: str) -> None:
    """One measured figure and the place that quotes it."""
    print(f"{where:<44} {what}: {value}", flush=True)


def machine() -> None:
    """The machine and the commit the figures come from."""
    cpu = "unknown"
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo")
                   if line.startswith("model name"))
    except (OSError, StopIteration):
        cpu = platform.processor() or cpu
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    commit = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT,
                            capture_output=True, text=True).stdout.strip()
    print(f"machine: {os.cpu_count()} cores, {cpu}, {mem:.0f} GiB; load {load()}; "
          f"commit {commit}; {time.strftime('%Y-%m-%d %H:%M')}")


def counts() -> None:
    """Figures that are no timing: parameters, study files."""
    _, text = cli("params", "--json")
    figure("README.md (Use: `params` lists all N)", "model parameters", str(len(json.loads(text))))
    studies = sorted(p.name for p in (ROOT / "experiments").glob("*.toml"))
    figure("docs/study.md (the study files' table)", "study files", f"{len(studies)}: "
           + ", ".join(studies))


def study() -> None:
    """The paper's study and its report, as README and docs/results/README.md run them."""
    with tempfile.TemporaryDirectory() as tmp:
        db = Path(tmp) / "paper.sqlite"
        before = load()
        wall, _ = cli("study", "run", "experiments/paper.toml", "--db", str(db), "--quiet",
                      "--workers", "2")
        figure("README.md, docs/results/README.md", "study run paper.toml (2 workers)",
               f"{wall:.0f} s (load {before} -> {load()})")
        before = load()
        wall, _ = cli("study", "report", str(db), "--out", str(Path(tmp) / "report"))
        figure("README.md, docs/results/README.md", "study report of it",
               f"{wall:.0f} s (load {before} -> {load()})")


def bench() -> None:
    """`beaconswarm bench --json`: its run time and the figures the README quotes."""
    before = load()
    wall, text = cli("bench", "--json")
    r = json.loads(text)
    figure("README.md (Speed), bench --help", "bench run time", f"{wall:.0f} s "
           f"(load {before} -> {load()})")
    where = "README.md (Speed), docs/performance.md"
    figure(where, "robot-steps/s per core, paper trials",
           f"{r['robot_steps_per_s_per_core'] / 1e6:.2f} M")
    figure(where, "robot-seconds/s per core", f"{r['robot_seconds_per_s_per_core']:,.0f}")
    figure(where, "paper trials/s per core (corridor, open, mixed)",
           " / ".join(f"{v:.0f}" for v in r["trials_per_s"].values()))
    ns = [s["ns_per_robot_step"] for s in r["scaling"]]
    figure(where, "ns per robot-step at " + " / ".join(str(s["robots"]) for s in r["scaling"])
           + " robots", " / ".join(f"{v:.0f}" for v in ns) + f" ({ns[-1] / ns[0]:.2f}x)")
    figure(where, "all flying vs ARGoS at 20 / 200 robots",
           " / ".join(f"{a['vs_argos']:.0f}x" for a in r["all_flying"]))
    p = r["parallel"]
    figure(where, "run_trials 1 thread / all", f"{p['trials_per_s_1']:.1f} / "
           f"{p['trials_per_s_n']:.1f} trials/s ({p['speedup']:.2f}x)")


def viewer() -> None:
    """The demo's replay page and its raw replay JSON (docs/viewer.md)."""
    with tempfile.TemporaryDirectory() as tmp:
        cli("demo", "--out", tmp)
        page = (Path(tmp) / "replay.html").stat().st_size
        code = ("import json,sys; from beaconswarm import core; "
                "t=core.generate_map('mixed',1); "
                "r=core.run_trial({'map':t,'robots':20,'ilp_s':6.0,'seed':1,'replay_hz':4}); "
                "print(len(json.dumps(r['replay'])))")
        raw = int(subprocess.run([str(BIN / "python"), "-c", code], check=True,
                                 capture_output=True, text=True).stdout)
    figure("docs/viewer.md (Size)", "demo page (mixed, 20 robots, seed 1)",
           f"{page / 1024:.0f} KB (raw replay JSON {raw / 1024:.0f} KB)")


def audit() -> None:
    """`audit --paper --samples 3` (117 trials, every condition of the paper's study) on all
    cores, per 100 trials (docs/audit.md)."""
    before = load()
    wall, _ = cli("audit", "--paper", "--samples", "3")
    figure("docs/audit.md", "audit --paper, per 100 trials (all cores)",
           f"{100 * wall / 117:.0f} s (load {before} -> {load()})")


def small() -> None:
    """experiments/small.toml on 1 and 2 workers (docs/performance.md)."""
    with tempfile.TemporaryDirectory() as tmp:
        walls = []
        for workers in ("1", "2"):
            wall, _ = cli("study", "run", "experiments/small.toml", "--db",
                          str(Path(tmp) / f"s{workers}.sqlite"), "--quiet", "--workers", workers)
            walls.append(wall)
    figure("docs/performance.md", "study run small.toml, 1 / 2 workers",
           f"{walls[0]:.1f} / {walls[1]:.1f} s")


def make_test() -> None:
    """`make test` in a fresh clone of this checkout (its committed state)."""
    with tempfile.TemporaryDirectory() as tmp:
        clone = Path(tmp) / "clone"
        subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
        before = load()
        start = time.perf_counter()
        done = subprocess.run(["make", "test"], cwd=clone, capture_output=True, text=True)
        wall = time.perf_counter() - start
    status = "passed" if done.returncode == 0 else f"FAILED ({done.returncode})"
    figure("README.md (Set-up)", "make test from a fresh clone",
           f"{wall / 60:.1f} min, {status} (load {before} -> {load()})")


STEPS: dict[str, Callable[[], None]] = {
    "counts": counts, "study": study, "bench": bench, "viewer": viewer, "audit": audit,
    "small": small, "make-test": make_test}


def main() -> int:
    """Measures the parts asked for (default: all but make-test)."""
    asked = sys.argv[1:] or [p for p in PARTS if p != "make-test"]
    unknown = [p for p in asked if p not in STEPS]
    if unknown:
        print(f"unknown part(s) {', '.join(unknown)}; the parts: {', '.join(PARTS)}",
              file=sys.stderr)
        return 2
    machine()
    for part in asked:
        STEPS[part]()
    return 0


if __name__ == "__main__":
    sys.exit(main())
