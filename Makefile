# The two commands of the README: `make demo` and `make test`; each does all set-up first.
# `make test` builds the Rust code three ways, each once: the release extension (set-up;
# the wheel smoke test reuses it), clippy's check, and the core's tests (profile `ci`: the
# release optimisation without link-time optimisation, which would redo each test binary).
.PHONY: demo test setup setup-test lint rust-test py-test wheel-smoke

demo: setup
	.venv/bin/beaconswarm demo

test: setup-test lint rust-test py-test wheel-smoke
	@echo "make test: everything passed"

setup:
	scripts/setup.sh

setup-test:
	scripts/setup.sh --test

lint:
	@echo "== lint: rustfmt, clippy (a check build of every target), ruff"
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets -- -D warnings
	.venv/bin/ruff check python tests

# The bindings crate has no tests of its own (tests/ covers it through Python).
rust-test:
	@echo "== Rust tests (the core's unit and integration tests)"
	cargo test -p beaconswarm-core --profile ci --lib --tests

py-test:
	@echo "== Python tests (pytest, Playwright)"
	.venv/bin/python -m pytest -q

# The release wheel alone in a fresh virtualenv (no Dask, no pyarrow): demo, small study, report.
wheel-smoke:
	@echo "== the release wheel in a fresh virtualenv"
	scripts/wheel-smoke.sh
