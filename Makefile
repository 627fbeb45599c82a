# The two commands of the README: `make demo` and `make test`; each does all set-up first.
.PHONY: demo test setup setup-test lint rust-test py-test wheel-smoke

demo: setup
	.venv/bin/beaconswarm demo

test: setup-test lint rust-test py-test wheel-smoke

setup:
	scripts/setup.sh

setup-test:
	scripts/setup.sh --test

lint:
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets -- -D warnings
	.venv/bin/ruff check python tests

rust-test:
	cargo test --workspace --release

py-test:
	.venv/bin/python -m pytest -q

# The release wheel alone in a fresh virtualenv (no Dask, no pyarrow): demo, small study, report.
wheel-smoke:
	scripts/wheel-smoke.sh
