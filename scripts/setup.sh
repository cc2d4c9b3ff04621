#!/usr/bin/env bash
# Create (or refresh) the virtual environment .venv: build rmp_gym (Rust, release) and
# install it with its test and training extras. Needs python3 >= 3.10 and cargo.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q ".[test]"
.venv/bin/python -c "import rmp_gym; print('rmp_gym', rmp_gym.__version__, 'installed in .venv')"
