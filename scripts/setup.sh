#!/usr/bin/env bash
# All set-up on a fresh machine: a virtualenv with beaconswarm built from source
# (Rust core by maturin, release profile) and, with --test, what the tests need
# (Debian's chromium for the browser tests). Safe to run again: it only catches up.
# Each step says what it does; the long ones (apt, the Rust build) show their progress
# and keep their whole output in .venv/setup-*.log (shown if the step fails).
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
say() { echo "setup [$((SECONDS - start)) s]: $*" >&2; }

for tool in python3 cargo; do
  command -v "$tool" >/dev/null || { echo "setup: '$tool' is needed but not installed" >&2; exit 1; }
done

[ -x .venv/bin/python ] || { say "making the virtualenv .venv"; python3 -m venv .venv; }

# A step whose output goes to .venv/setup-NAME.log, the lines matching PATTERN shown.
logged() {
  local name=$1 pattern=$2
  shift 2
  local log=".venv/setup-$name.log"
  if ! "$@" > "$log" 2>&1 < /dev/null; then
    echo "setup: '$*' failed; the end of $log:" >&2
    tail -n 30 "$log" >&2
    exit 1
  fi
  [ -z "$pattern" ] || grep -E "$pattern" "$log" >&2 || true
}

# Like `logged`, but shows the matching lines as they come (a long build's progress).
streamed() {
  local name=$1 pattern=$2
  shift 2
  local log=".venv/setup-$name.log"
  set +e
  "$@" < /dev/null 2>&1 | tee "$log" | grep --line-buffered -E "$pattern" | \
    sed -u -E 's/^ +/  /' >&2
  local status=${PIPESTATUS[0]}
  set -e
  if [ "$status" -ne 0 ]; then
    echo "setup: '$*' failed; the end of $log:" >&2
    tail -n 30 "$log" >&2
    exit 1
  fi
}

if [ "${1:-}" = "--test" ] && [ ! -x /usr/bin/chromium ]; then
  say "installing Debian's chromium for the browser tests (apt-get; about a minute)"
  export DEBIAN_FRONTEND=noninteractive
  logged apt "" apt-get update -q
  logged apt-install "" apt-get install -y -q chromium
fi

say "updating pip"
logged pip "" .venv/bin/python -m pip install -q --upgrade pip
extras=""
[ "${1:-}" = "--test" ] && extras="[test,robotics]"
# Editable install: Python edits need no rebuild; the Rust core is rebuilt by re-running
# this script (cargo keeps target/ between builds, so a second run only checks it).
say "installing the Python dependencies${extras:+ and the test tools}, building the Rust core (release: 1-3 minutes on 2 cores the first time)"
streamed build "^ *(Compiling|Finished|Successfully installed|ERROR|error)" \
  .venv/bin/python -m pip install -v --progress-bar off -e ".${extras}"
say "done: source .venv/bin/activate puts beaconswarm on your PATH"
