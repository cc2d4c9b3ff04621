"""The typed stub ``rmp_gym/_rmp_gym.pyi`` matches the compiled module (mypy's
stubtest: every name, signature and class property)."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

import rmp_gym
from rmp_gym import _rmp_gym

STUB = Path(rmp_gym.__file__).with_name("_rmp_gym.pyi")


def test_stub_and_marker_ship_with_the_package() -> None:
    assert STUB.is_file()
    assert STUB.with_name("py.typed").is_file()


def test_stub_lists_every_runtime_name() -> None:
    text = STUB.read_text(encoding="utf-8")
    for name in _rmp_gym.__all__:
        assert f'"{name}"' in text, name


@pytest.mark.slow  # mypy builds numpy's stubs from scratch: about 25 s here
@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy is not installed")
def test_stubtest() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "rmp_gym._rmp_gym"],
        capture_output=True,
        text=True,
        timeout=1200,  # a hang guard: it took 140 s on a loaded 2-core machine under -n 2
        check=False,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Success" in out.stdout
