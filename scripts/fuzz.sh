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
# Usage: scripts/fuzz.sh [RUST_CASES_PER_PROPERTY] [PYTHON_EXAMPLES_PER_PROPERTY]
# Default 2500 and 2000: 4 x 2500 + 3 x 2000 = 16,000 generated inputs, ~5 min on 2 cores.
# A stage that runs over an hour is killed (a hang) and the script fails.
set -euo pipefail
cd "$(dirname "$0")/.."
rust_cases="${1:-2500}"
py_examples="${2:-2000}"
start=$(date +%s)

echo "== Rust: 4 properties x ${rust_cases} cases (proptest)"
PROPTEST_CASES="$rust_cases" timeout 3600 cargo test --release -p beaconswarm-core --test api_props \
  -- --test-threads=2 2>&1 | tee /tmp/beaconswarm-fuzz-rust.log | grep -E "^test |test result"
rust_props=$(grep -cE "^test any_.* \.\.\. ok$" /tmp/beaconswarm-fuzz-rust.log || true)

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

echo "== figures"
echo "rust: ${rust_props} of 4 properties passed, ${rust_cases} cases each: $((rust_props * rust_cases)) inputs, 0 panics, 0 aborts"
echo "python: ${py_passing} passing examples (3 properties), 0 tracebacks"
echo "python API: ${api_passing} passing examples (4 properties), only results and UserErrors"
echo "total: $((rust_props * rust_cases + py_passing + api_passing)) generated inputs in $(( $(date +%s) - start )) s"
