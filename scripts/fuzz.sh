#!/usr/bin/env bash
# The longer fuzz run of issue 13: the property tests of the suite with many more cases.
#   Rust (proptest, crates/beaconswarm-core/tests/api_props.rs): map texts, generator sizes,
#     trial configs (trials run when short) and arbitrary JSON at the core's entry points;
#     a panic fails the property, an abort kills the test binary.
#   Python (Hypothesis, tests/test_property.py): command lines run in-process through
#     beaconswarm.cli.main, study files through the loader and the core, map texts;
#     an exception other than a clean exit fails the property (a traceback for a user).
#   Python API (Hypothesis, tests/test_fuzz_api.py, issue 28): Sim driven by arbitrary
#     calls, SearchEnv by arbitrary actions, TrialConfig by arbitrary values, study
#     databases with arbitrary JSON in their rows (a tenth as many: a report each);
#     anything but a result or a UserError fails the property.
#   Python surface (Hypothesis, tests/test_fuzz_surface.py, issue 40): floor plans of any
#     content (ROS YAML, images, polygons, GeoJSON; in Python and through `env stats`),
#     the vector and learner environments fed any actions and seeds, Python controller
#     pairs that answer or raise anything (a tenth as many: a trial each), damaged
#     replays at any picture settings (a tenth: a drawing each) and `study run --update`
#     after any edits of a stored study (a fortieth: three study runs each), which must
#     store what a fresh run stores.
# Usage: scripts/fuzz.sh [RUST_CASES_PER_PROPERTY] [PYTHON_EXAMPLES_PER_PROPERTY]
# Default 2500 and 2000: 4 x 2500 (Rust) + 3 x 2000 (command lines) + 3 x 2000 + 200 (API)
# + 2 x 2000 + 2 x 200 + 50 (surface) = 26,650 generated inputs. RUST_CASES 0 skips the
# Rust stage (it builds with cargo). A stage that runs over an hour is killed (a hang) and
# the script fails.
set -euo pipefail
cd "$(dirname "$0")/.."
rust_cases="${1:-2500}"
py_examples="${2:-2000}"
start=$(date +%s)

if [ "$rust_cases" -gt 0 ]; then
  echo "== Rust: 4 properties x ${rust_cases} cases (proptest)"
  PROPTEST_CASES="$rust_cases" timeout 3600 cargo test --release -p beaconswarm-core --test api_props \
    -- --test-threads=2 2>&1 | tee /tmp/beaconswarm-fuzz-rust.log | grep -E "^test |test result"
  rust_props=$(grep -cE "^test any_.* \.\.\. ok$" /tmp/beaconswarm-fuzz-rust.log || true)
else
  echo "== Rust: skipped (0 cases)"
  rust_props=0
fi

# One Hypothesis test file with the fuzz profile; prints its passing examples' count last.
hypothesis_stage() {
  local file=$1 log=$2
  HYPOTHESIS_PROFILE=fuzz BEACONSWARM_FUZZ_EXAMPLES="$py_examples" \
    timeout 3600 .venv/bin/python -m pytest -q -p no:cacheprovider "$file" \
    --hypothesis-show-statistics 2>&1 | tee "$log" | grep -E "::|passing|passed|failed" >&2
  grep -oE "[0-9]+ passing" "$log" | awk '{s += $1} END {print s + 0}'
}

echo "== Python: 3 properties x ${py_examples} examples (Hypothesis)"
py_passing=$(hypothesis_stage tests/test_property.py /tmp/beaconswarm-fuzz-python.log)

echo "== Python API: 4 properties (Sim, TrialConfig, SearchEnv: ${py_examples} examples; study rows: $((py_examples / 10)))"
api_passing=$(hypothesis_stage tests/test_fuzz_api.py /tmp/beaconswarm-fuzz-api.log)

echo "== Python surface: 5 properties (plans, envs: ${py_examples} examples; pairs, pictures: $((py_examples / 10)); --update edits: $((py_examples / 40)))"
surface_passing=$(hypothesis_stage tests/test_fuzz_surface.py /tmp/beaconswarm-fuzz-surface.log)

echo "== figures"
if [ "$rust_cases" -gt 0 ]; then
  echo "rust: ${rust_props} of 4 properties passed, ${rust_cases} cases each: $((rust_props * rust_cases)) inputs, 0 panics, 0 aborts"
else
  echo "rust: skipped"
fi
echo "python: ${py_passing} passing examples (3 properties), 0 tracebacks"
echo "python API: ${api_passing} passing examples (4 properties), only results and UserErrors"
echo "python surface: ${surface_passing} passing examples (5 properties), only results and one-line errors; every update equal to a fresh run"
echo "total: $((rust_props * rust_cases + py_passing + api_passing + surface_passing)) generated inputs in $(( $(date +%s) - start )) s"
# A failing property fails the run (the stages' statuses are lost in their pipes).
logs=(/tmp/beaconswarm-fuzz-python.log /tmp/beaconswarm-fuzz-api.log /tmp/beaconswarm-fuzz-surface.log)
[ "$rust_cases" -gt 0 ] && logs+=(/tmp/beaconswarm-fuzz-rust.log)
if grep -qE "[0-9]+ failed|test result: FAILED" "${logs[@]}"; then
  echo "FAILED: $(grep -lE "[0-9]+ failed|test result: FAILED" "${logs[@]}" | tr '\n' ' ')"
  exit 1
fi
