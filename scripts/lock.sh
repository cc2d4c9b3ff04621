#!/usr/bin/env bash
# Refresh the locks: every package that uv.lock holds to the newest version that
# pyproject.toml allows, and uv itself (scripts/uv-requirements.txt) to its newest
# release. Run it after changing a dependency in pyproject.toml (scripts/setup.sh refuses
# a stale lock), or on purpose to take new releases, e.g. after `RMP_LATEST=1 bash .ci/run`
# has shown that they pass; then run `bash .ci/run` and commit both files.
#
#   bash scripts/lock.sh               everything to its newest allowed version
#   bash scripts/lock.sh --keep        only what pyproject.toml's change needs (uv lock)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
PY=${PYTHON:-python3}
export UV_PYTHON_DOWNLOADS=never
if [ ! -x .uv/bin/uv ]; then
    "$PY" -m venv .uv
    .uv/bin/python -m pip install -q --disable-pip-version-check --require-hashes \
        -r scripts/uv-requirements.txt
fi
uv=.uv/bin/uv
if [ "${1:-}" = --keep ]; then
    "$uv" lock --python "$PY"
else
    "$uv" lock --python "$PY" --upgrade
    echo uv | "$uv" pip compile - --universal --generate-hashes --upgrade --quiet \
        --custom-compile-command "bash scripts/lock.sh" -o scripts/uv-requirements.txt
fi
git --no-pager diff --stat -- uv.lock scripts/uv-requirements.txt
