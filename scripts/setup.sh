#!/usr/bin/env bash
# Create (or refresh) the virtual environment .venv from the lock: every package that the
# test, training and docs extras need, at the exact version and hash that uv.lock records,
# then rmp_gym itself, built from this tree (Rust, release) by the locked maturin.
# Needs python3 >= 3.10 and cargo.
#
#   bash scripts/setup.sh                 the locked set (what CI and the main job run)
#   RMP_LATEST=1 bash scripts/setup.sh    the newest versions pyproject.toml allows, ignoring
#                                         the lock and leaving it as it is (the drift check)
#
# uv (a Rust resolver and installer, in a wheel that pip installs) does the work; it is
# itself pinned by hash in scripts/uv-requirements.txt and lives in its own venv, .uv/.
# A uv.lock that is stale against pyproject.toml fails here: refresh it with
# `bash scripts/lock.sh`.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
PY=${PYTHON:-python3}
# Only the interpreter named above: no downloads of managed Pythons.
export UV_PYTHON_DOWNLOADS=never
extras=(--extra test --extra docs)

want=$(sed -n 's/^uv==\([^ ]*\).*/\1/p' scripts/uv-requirements.txt)
if [ ! -x .uv/bin/uv ] || [ "$(.uv/bin/uv --version | cut -d' ' -f2)" != "$want" ]; then
    "$PY" -m venv --clear .uv
    .uv/bin/python -m pip install -q --disable-pip-version-check --require-hashes \
        -r scripts/uv-requirements.txt
fi
uv=.uv/bin/uv

if [ "${RMP_LATEST:-0}" = 1 ]; then
    echo "RMP_LATEST=1: the newest versions that pyproject.toml allows, not the lock"
    "$uv" venv -q --allow-existing --python "$PY" .venv
    "$uv" pip install -q --python .venv/bin/python --upgrade --reinstall-package rmp-gym \
        ".[test,docs]"
else
    if ! "$uv" lock --check -q --python "$PY"; then
        echo "uv.lock is stale against pyproject.toml: run 'bash scripts/lock.sh' and commit it" >&2
        exit 1
    fi
    # The locked dependencies first, maturin among them; then rmp_gym, built without build
    # isolation so that the locked maturin builds it, and installed as a wheel (not
    # editable), rebuilt on every run so that .venv always holds this tree's code.
    "$uv" sync -q --locked --python "$PY" "${extras[@]}" --no-install-project
    "$uv" sync -q --locked --python "$PY" "${extras[@]}" --no-editable \
        --no-build-isolation-package rmp-gym --reinstall-package rmp-gym
fi
.venv/bin/python -c "import rmp_gym; print('rmp_gym', rmp_gym.__version__, 'installed in .venv')"
