"""Rendering through the environments (the renderer itself: test_render.py)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from conftest import changed_pixels

from rmp_gym import RMPBalanceVectorEnv, physics
from rmp_gym.sb3 import RMPVecEnv

UPRIGHT = physics.State(rho=0.35, r_l=np.diag([-1.0, 1.0, -1.0]))
HAS_MOVIEPY = importlib.util.find_spec("moviepy") is not None


def _check_frame(frame: object) -> np.ndarray:
    assert isinstance(frame, np.ndarray)
    assert frame.shape == (480, 480, 3)
    assert frame.dtype == np.uint8
    return frame


def test_rgb_array_frames() -> None:
    env = gym.make("RMPBalance-v0", render_mode="rgb_array")
    assert env.metadata["render_fps"] == 50
    env.reset(seed=0)
    frame = _check_frame(env.render())
    assert frame.std() > 0  # not a blank canvas
    env.step(env.action_space.sample())
    _check_frame(env.render())


def test_frame_shows_the_tilt() -> None:
    env = gym.make("RMPBalance-v0", render_mode="rgb_array")
    env.reset(options={"state": UPRIGHT})
    r_l = env.unwrapped.state[physics.STATE_SLICES["r_l"]]
    assert r_l.tolist() == [-1.0, 0, 0, 0, 1.0, 0, 0, 0, -1.0]
    upright = _check_frame(env.render())
    # Rendering is a pure function of the state.
    np.testing.assert_array_equal(env.render(), upright)
    env.reset(options={"state": physics.paper_initial_state()})  # tilted by 48.6°
    tilted = _check_frame(env.render())
    assert changed_pixels(upright, tilted) > 1000
    env.reset(options={"state": UPRIGHT})
    np.testing.assert_array_equal(env.render(), upright)


def test_no_render_mode_warns() -> None:
    env = gym.make("RMPBalance-v0").unwrapped
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


def test_vector_env_frames() -> None:
    venv = RMPBalanceVectorEnv(3, render_mode="rgb_array")
    venv.reset(seed=0)
    frames = venv.render()
    assert isinstance(frames, tuple) and len(frames) == 3
    for f in frames:
        _check_frame(f)
    assert changed_pixels(frames[0], frames[1]) > 0  # different starts


def test_sb3_images() -> None:
    venv = RMPVecEnv(2, seed=0, render_mode="rgb_array")
    venv.reset()
    images = venv.get_images()
    assert len(images) == 2
    for img in images:
        _check_frame(img)
    assert RMPVecEnv(2, seed=0).get_images() == [None, None]


@pytest.mark.skipif(
    not HAS_MOVIEPY, reason="moviepy is not installed: gymnasium's RecordVideo needs it"
)
def test_record_video(tmp_path: Path) -> None:
    env = gym.make("RMPBalance-v0", render_mode="rgb_array", max_episode_steps=10)
    folder = tmp_path / "videos"  # RecordVideo warns about an existing folder
    env = gym.wrappers.RecordVideo(env, str(folder), episode_trigger=lambda ep: True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        done = terminated or truncated
    env.close()
    videos = list(folder.glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 0
