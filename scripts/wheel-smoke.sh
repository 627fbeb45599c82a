#!/usr/bin/env bash
# Wheel smoke test: build the release wheel with maturin, install it alone into a fresh
# virtual environment (no Dask, no pyarrow), and run the demo, a small study and its
# report from outside the source tree. Run after scripts/setup.sh --test (it needs
# .venv/bin/maturin); `make test` runs it. Prints its time at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
start=$SECONDS
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
say() { echo "wheel-smoke [$((SECONDS - start)) s]: $*" >&2; }

say "building the wheel (maturin build --release)"
.venv/bin/maturin build --release --quiet --interpreter .venv/bin/python --out "$work/wheels" >&2
wheel=$(ls "$work"/wheels/beaconswarm-*.whl)

say "installing $(basename "$wheel") into a fresh virtual environment"
python3 -m venv "$work/venv"
"$work/venv/bin/python" -m pip install -q "$wheel"
py="$work/venv/bin/python"
"$py" - <<'PY'
import importlib.metadata as md
import importlib.resources as res
import importlib.util
import sys

extra = [m for m in ("dask", "distributed", "pyarrow", "mcap", "rerun", "foxglove")
         if importlib.util.find_spec(m)]
if extra:
    sys.exit(f"wheel-smoke: the wheel pulled in {', '.join(extra)}: they are extras")
if not res.files("beaconswarm").joinpath("py.typed").is_file():
    sys.exit("wheel-smoke: py.typed is not in the wheel")
msg = res.files("beaconswarm.robotics").joinpath("msg/beaconswarm_msgs/msg/Message.msg")
if not msg.is_file():
    sys.exit("wheel-smoke: the radio message's definition (Message.msg) is not in the wheel")
files = [str(f) for f in md.files("beaconswarm") or []]
if not any(f.endswith("LICENSE") for f in files):
    sys.exit("wheel-smoke: LICENSE is not in the wheel")
PY

cd "$work"
say "beaconswarm demo"
venv/bin/beaconswarm demo --out demo > demo.txt
grep -q "coverage:" demo.txt && test -s demo/replay.html
say "replay export --out t.mcap without the robotics extra: one line naming it, status 2"
code=0
venv/bin/beaconswarm replay export demo/replay.html --out t.mcap 2> mcap.txt || code=$?
test "$code" = 2 && grep -qF "pip install -e '.[robotics]'" mcap.txt && test ! -e t.mcap
say "beaconswarm study run experiments/small.toml"
study_start=$SECONDS
venv/bin/beaconswarm study run "$repo/experiments/small.toml" --db small.sqlite --quiet
say "study run took $((SECONDS - study_start)) s"
say "beaconswarm study report (without pyarrow: no trials.parquet, and it says so)"
venv/bin/beaconswarm study report small.sqlite --out report
test -s report/summary.md && test -s report/fig_corridor_coverage_time_s.png
grep -q "pyarrow is not installed" report/summary.md && test ! -e report/trials.parquet
venv/bin/beaconswarm study optimal-ilp small.sqlite --env corridor-high --out opt.png
say "ok in $((SECONDS - start)) s"
