"""Every script in ``examples/`` runs with ``--smoke`` (tiny sizes) and prints its key
line (issue 12 item 14). Each runs in its own process, as a user would run it."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
# Generous: the smoke sizes take seconds; the bound only stops a hang.
TIMEOUT_S = 300


def run_example(name: str, *args: str, cwd: Path) -> str:
    env = {**os.environ, "PYTHONUNBUFFERED": "1", "OMP_NUM_THREADS": "1"}
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / name), "--smoke", *args],
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
        cwd=cwd,
        env=env,
    )
    assert proc.returncode == 0, f"{name} failed:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


def test_cleanrl_ppo(tmp_path: Path) -> None:
    out = run_example("cleanrl_ppo.py", cwd=tmp_path)
    assert "PPO done: 3 updates, 1536 steps" in out
    # Some NEXT_STEP reset steps were masked out (episodes end in the smoke run).
    valid = [
        int(line.split("valid ")[1].split("/")[0]) for line in out.splitlines() if "valid" in line
    ]
    assert valid and min(valid) < 512


def test_behaviour_cloning(tmp_path: Path) -> None:
    out = run_example("behaviour_cloning.py", cwd=tmp_path)
    assert "expert success rate: 1.00" in out
    assert "DAgger 1:" in out and "DAgger success rate:" in out


def test_controls(tmp_path: Path) -> None:
    png = tmp_path / "controls.png"
    out = run_example("controls.py", "--png", str(png), cwd=tmp_path)
    assert "controllability rank: 17 of 20" in out
    assert "unstable eigenvalues [3.381 3.454]" in out
    if importlib.util.find_spec("matplotlib") is not None:
        assert png.stat().st_size > 1000


@pytest.mark.skipif(
    any(importlib.util.find_spec(m) is None for m in ("minari", "h5py", "jax")),
    reason="needs minari[create] and h5py",
)
def test_minari_dataset(tmp_path: Path) -> None:
    out = run_example("minari_dataset.py", "--out", str(tmp_path / "datasets"), cwd=tmp_path)
    assert "Minari dataset rmp/balance/theorem1-v0: 4 episodes, 200 steps" in out
