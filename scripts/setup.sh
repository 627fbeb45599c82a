#!/usr/bin/env bash
# All set-up on a fresh machine: a virtualenv with beaconswarm built from source
# (Rust core by maturin, release profile) and, with --test, what the tests need
# (Debian's chromium for the browser tests). Safe to run again: it only catches up.
set -euo pipefail
cd "$(dirname "$0")/.."

for tool in python3 cargo; do
  command -v "$tool" >/dev/null || { echo "setup: '$tool' is needed but not installed" >&2; exit 1; }
done

if [ "${1:-}" = "--test" ] && [ ! -x /usr/bin/chromium ]; then
  echo "setup: installing Debian's chromium for the browser tests" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq && apt-get install -y -qq chromium >/dev/null
fi

[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
extras=""
[ "${1:-}" = "--test" ] && extras="[test]"
# Editable install: Python edits need no rebuild; the Rust core is rebuilt by
# re-running this script (cargo keeps target/ between builds).
.venv/bin/python -m pip install -q -e ".${extras}"
