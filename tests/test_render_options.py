"""Rendering options (issue 12 item 10): named cameras, sizes, several views, a state in,
and the envs' ``configure_renderer``."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from rmp_gym import physics
from rmp_gym.render import CAMERAS, RMPMultiViewRenderer, RMPRenderer


def test_render_takes_a_state() -> None:
    x = physics.paper_initial_state()
    a = x.to_array()
    r = RMPRenderer(64, 48)
    sl = physics.STATE_SLICES
    r_l, r_pl = a[sl["r_l"]].reshape(3, 3), a[sl["r_pl"]].reshape(3, 3)
    parts = r.render(a[sl["rho"]][0], r_l, r_pl, a[sl["s"]])
    np.testing.assert_array_equal(r.render(x), parts)
    np.testing.assert_array_equal(r.render(a), parts)
    assert parts.shape == (48, 64, 3) and parts.dtype == np.uint8
    with pytest.raises(ValueError, match="state"):
        r.render(np.zeros(31))


def test_named_views_differ_and_bad_options_are_refused() -> None:
    x = physics.paper_initial_state()
    frames = {c: RMPRenderer(64, 64, camera=c).render(x) for c in CAMERAS}
    names = list(frames)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            assert np.abs(frames[a].astype(int) - frames[b].astype(int)).mean() > 1.0, (a, b)
    with pytest.raises(ValueError, match="camera"):
        RMPRenderer(camera="nope")
    with pytest.raises(TypeError, match="width"):
        RMPRenderer(width=64.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="distance"):
        RMPRenderer(distance=0.1)


def test_tilt_about_either_axis_shows_in_front_or_side() -> None:
    """A 54° tilt about e1 and one about e2: the hip moves by ρ sin 54° across the
    image in one of the two views, whichever the axis."""
    m = RMPMultiViewRenderer(128, 64)
    upright = m.render(physics.State(rho=0.35))
    for axis in (0, 1):
        th = np.radians(54.0)
        c, s = np.cos(th), np.sin(th)
        rot = np.eye(3)
        j, k = [(1, 2), (0, 2)][axis]
        rot[j, j], rot[j, k], rot[k, j], rot[k, k] = c, -s, s, c
        tilted = m.render(physics.State(rho=0.35, r_l=rot @ np.diag([-1.0, 1.0, -1.0])))
        halves = [np.abs(tilted[:, h].astype(int) - upright[:, h].astype(int)).sum()
                  for h in (slice(0, 64), slice(64, 128))]  # fmt: skip
        assert max(halves) > 0


def test_env_configure_renderer() -> None:
    env = gym.make("RMPBalance-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.unwrapped.configure_renderer(width=100, height=60, camera="side")
    assert env.render().shape == (60, 100, 3)
    env.unwrapped.configure_renderer(width=200, height=50, views=("front", "side", "top"))
    assert env.render().shape == (50, 200, 3)
    with pytest.raises(ValueError, match="camera"):
        env.unwrapped.configure_renderer(camera="nope")
    venv = gym.make_vec("RMPBalance-v0", num_envs=2, render_mode="rgb_array")
    venv.reset(seed=0)
    venv.call("configure_renderer", width=40, height=30)
    assert all(f.shape == (30, 40, 3) for f in venv.render())


# -- the overlay (time, tilt, V) and the constructors' render_options -------------------


def read_overlay(frame: np.ndarray, renderer: RMPRenderer, n_lines: int) -> list[str]:
    """The overlay's text read back from a frame: each character cell thresholded and
    matched exactly against the font (so every glyph must be drawn where it belongs)."""
    from rmp_gym.render import _GLYPH_BITS

    ov = renderer._overlay
    k, pad = ov.scale, 2 * ov.scale
    ink = frame.astype(int).min(axis=2) > 200  # white text on the dark box
    lines = []
    for j in range(n_lines):
        text = ""
        for i in range(40):
            y = ov.y0 + pad + j * ov.line
            x = ov.x0 + pad + i * ov.advance
            cell = ink[y : y + 7 * k : k, x : x + 5 * k : k]
            if cell.shape != (7, 5):
                break
            match = [c for c, g in _GLYPH_BITS.items() if np.array_equal(g > 0, cell)]
            if not match:
                break
            text += match[0]
        lines.append(text.rstrip())
    return lines


def test_overlay_writes_time_tilt_and_v() -> None:
    x = physics.paper_initial_state()
    plain = RMPRenderer(480, 480)
    r = RMPRenderer(480, 480, overlay=True)
    frame = r.render(x, time_s=1.25, lyapunov=1.9597)
    assert read_overlay(frame, r, 3) == ["t = 1.25 s", "tilt = 48.6°", "V = 1.96"]
    # Only the box differs from the plain frame.
    diff = np.any(frame != plain.render(x), axis=2)
    ys, xs = np.nonzero(diff)
    assert diff.any() and ys.max() < 120 and xs.max() < 200
    # Without time and V only the tilt is written; small frames use the unscaled font.
    small = RMPRenderer(120, 100, overlay=True, camera="front")
    assert read_overlay(small.render(x), small, 1) == ["tilt = 48.6°"]
    assert read_overlay(r.render(x, lyapunov=3e-7), r, 2) == ["tilt = 48.6°", "V = 3.00e-07"]
    # A diverged state: the empty scene, and the overlay says so.
    bad = r.render(np.full(32, np.nan), time_s=2.0, lyapunov=float("nan"))
    assert read_overlay(bad, r, 3) == ["t = 2.00 s", "tilt = nan°", "V = nan"]


def test_overlay_options_are_checked() -> None:
    with pytest.raises(TypeError, match="overlay"):
        RMPRenderer(overlay="yes")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="views"):
        RMPMultiViewRenderer(views="front")  # type: ignore[arg-type]
    m = RMPMultiViewRenderer(480, 240, overlay=True)
    frame = m.render(physics.paper_initial_state(), time_s=0.0, lyapunov=1.0)
    assert read_overlay(frame[:, :240], m._renderers[0], 3)[1] == "tilt = 48.6°"


def test_env_render_options_keyword() -> None:
    from rmp_gym import Theorem1Policy

    opts = {"width": 320, "height": 240, "camera": "front", "overlay": True}
    env = gym.make("RMPBalance-v0", render_mode="rgb_array", render_options=opts)
    assert "render_options" not in env.unwrapped.config
    obs, _ = env.reset(seed=0, options={"state": physics.paper_initial_state()})
    policy = Theorem1Policy(env)
    for _ in range(10):
        obs, _, _, _, info = env.step(policy(obs))
    frame = env.render()
    assert frame.shape == (240, 320, 3)
    r = env.unwrapped._renderer
    v = info["lyapunov"]
    want = ["t = 0.20 s", f"tilt = {info['tilt_deg']:.1f}°", f"V = {v:.3g}"]
    assert read_overlay(frame, r, 3) == want
    # Pickling keeps the options (the renderer itself is rebuilt).
    import pickle

    again = pickle.loads(pickle.dumps(env.unwrapped))
    np.testing.assert_array_equal(again.render(), frame)

    venv = gym.make_vec(
        "RMPBalance-v0",
        num_envs=2,
        render_mode="rgb_array",
        render_options={"width": 64, "height": 48},
    )
    venv.reset(seed=0)
    assert [f.shape for f in venv.render()] == [(48, 64, 3)] * 2
    assert "render_options" not in venv.unwrapped.config


@pytest.mark.parametrize(
    ("options", "error", "field"),
    [
        ([("width", 64)], TypeError, "render_options"),
        ({"colour": "red"}, ValueError, "render_options.colour"),
        ({"camera": "nope"}, ValueError, "render_options.camera"),
        ({"overlay": 1}, TypeError, "render_options.overlay"),
        ({"width": 64.5}, TypeError, "render_options.width"),
        ({"views": ("front",), "camera": "side"}, ValueError, "render_options.camera"),
    ],
)
def test_env_render_options_are_validated(options: object, error: type, field: str) -> None:
    for make in (
        lambda: gym.make("RMPBalance-v0", render_mode="rgb_array", render_options=options),
        lambda: gym.make_vec("RMPBalance-v0", num_envs=2, render_options=options),
    ):
        with pytest.raises(error, match=field.replace(".", r"\.")):
            make()


def test_sb3_vec_env_render_options() -> None:
    pytest.importorskip("stable_baselines3")
    from rmp_gym.sb3 import RMPVecEnv

    venv = RMPVecEnv(
        2,
        seed=0,
        render_mode="rgb_array",
        render_options={"width": 96, "height": 64, "overlay": True},
    )
    venv.reset()
    assert [f.shape for f in venv.get_images()] == [(64, 96, 3)] * 2
    assert "render_options" not in venv.config
    with pytest.raises(ValueError, match=r"render_options\.camera"):
        RMPVecEnv(2, render_options={"camera": "nope"})
