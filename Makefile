# Fast local entry points (CI, which installs from scratch, is .ci/run). Nothing here
# reinstalls: build the extension first (bash scripts/setup.sh, or
# `maturin develop --release` in .venv) and again after a Rust change.
#
#   make check   lint (rustfmt, clippy, rustdoc, ruff, mypy) and the fast tests
#   make test    every test: the core's (unit, integration, doc) and pytest's
#   make docs    the docs site, warnings as errors
#   make bench   the quick throughput table and the vector render's cost

VENV ?= .venv
PY := $(VENV)/bin/python
SITE ?= $(or $(TMPDIR),/tmp)/rmp-gym-site

.PHONY: check lint test test-fast docs bench

check: lint test-fast

lint:
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets --release -- -D warnings
	RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --workspace -q
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .
	$(PY) -m mypy

test-fast:
	cargo test --release -q -p rmp_core --lib
	$(PY) -m pytest -q -p no:cacheprovider -m "not slow"

test:
	cargo test --release -p rmp_core
	$(PY) -m pytest -q -p no:cacheprovider

docs:
	NO_MKDOCS_2_WARNING=1 $(PY) -m mkdocs build --strict --site-dir $(SITE)

bench:
	$(PY) -m benchmarks.throughput --quick
	$(PY) -m benchmarks.render_vector
