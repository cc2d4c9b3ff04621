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
    parts = r.render(a[0], a[2:11].reshape(3, 3), a[14:23].reshape(3, 3), a[26:29])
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
