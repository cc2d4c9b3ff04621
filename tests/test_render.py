"""Tests of the pure-numpy RMP renderer, ``rmp_gym/python/rmp_gym/render.py``.

The module is loaded straight from its file, so these tests run before the package's
compiled extension (imported by ``rmp_gym/__init__.py``) has been built.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest
from conftest import changed_pixels

RENDER_PATH = Path(__file__).resolve().parents[1] / "rmp_gym" / "python" / "rmp_gym" / "render.py"

E2 = np.diag([-1.0, 1.0, -1.0])  # upright leg attitude, R_L e3 = -e3
S_E = np.array([0.0735, 0.0525, 0.0588])


def _load_render() -> ModuleType:
    spec = importlib.util.spec_from_file_location("rmp_gym_render_by_path", RENDER_PATH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


render = _load_render()


def rotation(axis: np.ndarray | list[float], angle: float) -> np.ndarray:
    """Rodrigues' formula: rotation by ``angle`` about ``axis``."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


R_PL = rotation([1.0, -1.0, 1.0], np.pi / 8)


@pytest.fixture(scope="module")
def renderer() -> Any:
    return render.RMPRenderer()


# Loads render.py by path in a fresh interpreter in which the package cannot be
# imported: it fails if the renderer imports rmp_gym (whose __init__ needs the compiled
# extension), which this module's own load could not show, the package being importable
# here.
_WITHOUT_PACKAGE = """
import importlib.abc, importlib.util, sys

class NoPackage(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "rmp_gym" or name.startswith("rmp_gym."):
            raise ImportError(f"blocked: {name}")
        return None

sys.meta_path.insert(0, NoPackage())
spec = importlib.util.spec_from_file_location("render_by_path", sys.argv[1])
module = importlib.util.module_from_spec(spec)
spec.loader.exec_module(module)
upright = [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]
eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
frame = module.RMPRenderer(width=64, height=64).render(0.35, upright, eye, [0.07, 0.05, 0.06])
assert frame.shape == (64, 64, 3), frame.shape
assert not [m for m in sys.modules if m == "rmp_gym" or m.startswith("rmp_gym.")]
print("ok")
"""


def test_loaded_by_path_without_package() -> None:
    out = subprocess.run(
        [sys.executable, "-c", _WITHOUT_PACKAGE, str(RENDER_PATH)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_frame_shape_and_dtype(renderer: Any) -> None:
    frame = renderer.render(0.35, E2, R_PL, S_E)
    assert frame.shape == (480, 480, 3)
    assert frame.dtype == np.uint8
    assert frame.flags.c_contiguous
    # Not blank: the scene has many colours.
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 200


@pytest.mark.parametrize(("width", "height"), [(320, 240), (200, 360), (64, 64)])
def test_custom_size(width: int, height: int) -> None:
    frame = render.RMPRenderer(width=width, height=height).render(0.35, E2, R_PL, S_E)
    assert frame.shape == (height, width, 3)
    assert frame.dtype == np.uint8


def test_upright_differs_from_tilted(renderer: Any) -> None:
    upright = renderer.render(0.35, E2, R_PL, S_E)
    tilted = renderer.render(0.35, rotation([1.0, -0.3, 0.0], np.radians(45)) @ E2, R_PL, S_E)
    assert changed_pixels(upright, tilted) > 2000


def test_masses_move_the_picture(renderer: Any) -> None:
    a = renderer.render(0.35, E2, R_PL, S_E)
    b = renderer.render(0.35, E2, R_PL, np.array([0.13, 0.02, 0.10]))
    assert changed_pixels(a, b) > 300


def test_pma_attitude_and_leg_length_move_the_picture(renderer: Any) -> None:
    a = renderer.render(0.35, E2, R_PL, S_E)
    b = renderer.render(0.35, E2, rotation([0.0, 0.0, 1.0], 0.7) @ R_PL, S_E)
    c = renderer.render(0.45, E2, R_PL, S_E)
    assert changed_pixels(a, b) > 300
    assert changed_pixels(a, c) > 300


def test_deterministic(renderer: Any) -> None:
    r_l = rotation([0.3, 1.0, 0.0], 0.6) @ E2
    a = renderer.render(0.41, r_l, R_PL, S_E)
    renderer.render(0.2, E2, np.eye(3), np.zeros(3))  # unrelated frame in between
    b = renderer.render(0.41, r_l, R_PL, S_E)
    c = render.RMPRenderer().render(0.41, r_l, R_PL, S_E)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)
    assert a is not b  # a fresh array each call


def test_upright_leg_is_drawn_above_the_ankle() -> None:
    """Up on screen is -e3: the upright body lies above the hanging one (tilt 180)."""
    quiet = render.RMPRenderer(show_tilt_bar=False)
    background = quiet.render(float("nan"), E2, R_PL, S_E).astype(int)

    def body_rows(r_l: np.ndarray) -> np.ndarray:
        frame = quiet.render(0.45, r_l, R_PL, S_E)
        changed = (np.abs(frame.astype(int) - background).sum(axis=2) > 60).any(axis=1)
        return np.nonzero(changed)[0]

    up = body_rows(E2)
    down = body_rows(rotation([1.0, 0.0, 0.0], np.pi) @ E2)
    assert np.median(up) < np.median(down)
    assert up.min() < 0.5 * quiet.height < down.max()


def test_fallen_states_fit_in_the_frame() -> None:
    """A fallen RMP (tilt 90 degrees, rho = 0.5 m) in any direction stays in view."""
    quiet = render.RMPRenderer(show_tilt_bar=False)
    background = quiet.render(float("nan"), E2, R_PL, S_E).astype(int)
    for heading in np.linspace(0.0, 2 * np.pi, 8, endpoint=False):
        axis = [np.cos(heading), np.sin(heading), 0.0]
        for r_pma in (R_PL, np.eye(3), rotation([1.0, 2.0, 3.0], 1.0)):
            frame = quiet.render(0.5, rotation(axis, np.pi / 2) @ E2, r_pma, S_E)
            diff = np.abs(frame.astype(int) - background).sum(axis=2) > 30
            assert diff.sum() > 500
            edges = np.concatenate([diff[0], diff[-1], diff[:, 0], diff[:, -1]])
            assert not edges.any()


def test_tilt_bar_follows_tilt(renderer: Any) -> None:
    a = renderer.render(0.35, E2, R_PL, S_E, tilt_deg=10.0)
    b = renderer.render(0.35, E2, R_PL, S_E, tilt_deg=60.0)
    top = slice(0, 40)
    assert changed_pixels(a[top], b[top]) > 100
    # Without the bar, the tilt argument changes nothing.
    quiet = render.RMPRenderer(show_tilt_bar=False)
    np.testing.assert_array_equal(
        quiet.render(0.35, E2, R_PL, S_E, tilt_deg=10.0),
        quiet.render(0.35, E2, R_PL, S_E, tilt_deg=60.0),
    )


def test_tilt_from_upright() -> None:
    assert render.tilt_from_upright_deg(E2) == pytest.approx(0.0, abs=1e-9)
    r_l = rotation([0.0, 1.0, 0.0], np.radians(48.6)) @ E2
    assert render.tilt_from_upright_deg(r_l) == pytest.approx(48.6)


def test_non_finite_state_does_not_raise(renderer: Any) -> None:
    bad = E2.copy()
    bad[0, 0] = np.nan
    frame = renderer.render(0.35, bad, R_PL, S_E)
    assert frame.shape == (480, 480, 3)
    frame = renderer.render(np.inf, E2, R_PL, S_E, tilt_deg=float("nan"))
    assert frame.dtype == np.uint8


def test_degenerate_and_large_states(renderer: Any) -> None:
    for rho in (0.0, 1e-9, 5.0, 1e3):
        frame = renderer.render(rho, E2, R_PL, S_E)
        assert frame.shape == (480, 480, 3)
    frame = renderer.render(0.35, E2, R_PL, np.zeros(3))
    assert frame.shape == (480, 480, 3)
