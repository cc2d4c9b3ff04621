"""Pickling and deep copies carry the whole env (states, generators, step counters,
pending autoresets): original and copy continue identically. AsyncVectorEnv, which
sends env factories to worker processes, matches SyncVectorEnv."""

from __future__ import annotations

import copy
import pickle
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from conftest import start_method
from gymnasium.vector import AsyncVectorEnv, SyncVectorEnv

from rmp_gym import RMPBalanceEnv, RMPBalanceVectorEnv
from rmp_gym.sb3 import RMPVecEnv

# Every random stream in use, and short episodes, so that the copy must carry the
# generators and the counters to continue like the original.
CONFIG: dict[str, Any] = {
    "obs_noise_std": 0.01,
    "randomization": {"mass_frac": 0.2, "inertia_frac": 0.2},
    "pushes": {"probability": 0.2, "impulse": [0.2, 1.0]},
}
MAX_STEPS = 15

COPIES: dict[str, Callable[[Any], Any]] = {
    "pickle": lambda env: pickle.loads(pickle.dumps(env)),
    "deepcopy": copy.deepcopy,
}


def _actions(shape: tuple[int, ...], n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return (0.3 * rng.uniform(-1, 1, (n, *shape))).astype(np.float32)


def _continue_single(env: Any, actions: np.ndarray) -> list[Any]:
    out: list[Any] = []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out += [obs, reward, terminated, truncated, info, env.unwrapped.state]
        if terminated or truncated:
            out += list(env.reset())
    return out


def _assert_same(a: Any, b: Any) -> None:
    """Exact equality of nested lists, dicts and arrays (object arrays included)."""
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            _assert_same(a[k], b[k])
    elif isinstance(a, list | tuple) or (isinstance(a, np.ndarray) and a.dtype == object):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            _assert_same(x, y)
    else:
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("how", COPIES)
@pytest.mark.parametrize("made", [True, False], ids=["made", "unwrapped"])
def test_single_env(how: str, made: bool) -> None:
    env: Any = gym.make("RMPBalance-v0", max_episode_steps=MAX_STEPS, **CONFIG)
    if not made:
        env = RMPBalanceEnv(max_episode_steps=MAX_STEPS, **CONFIG)
    env.reset(seed=4)
    warmup = _actions((7,), 2 * MAX_STEPS + 3, seed=1)
    _continue_single(env, warmup)  # mid-episode, after a few episode ends
    clone = COPIES[how](env)
    assert type(clone) is type(env)
    if made:
        assert clone._elapsed_steps == env._elapsed_steps  # TimeLimit's counter
    assert clone.unwrapped.config == env.unwrapped.config
    np.testing.assert_array_equal(clone.unwrapped.state, env.unwrapped.state)
    actions = _actions((7,), 4 * MAX_STEPS, seed=2)
    _assert_same(_continue_single(env, actions), _continue_single(clone, actions))
    # The copies are independent.
    clone.step(actions[0])
    assert not np.array_equal(clone.unwrapped.state, env.unwrapped.state)


def _continue_vector(venv: RMPBalanceVectorEnv, actions: np.ndarray) -> list[Any]:
    out: list[Any] = []
    for a in actions:
        out += list(venv.step(a))
        out.append(venv.states())
    return out


@pytest.mark.parametrize("how", COPIES)
@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_vector_env(how: str, mode: str) -> None:
    n = 16
    venv = RMPBalanceVectorEnv(
        n, autoreset_mode=mode, threads=2, max_episode_steps=MAX_STEPS, **CONFIG
    )
    venv.reset(seed=10)
    _continue_vector(venv, _actions((n, 7), MAX_STEPS, seed=1))  # ends pending (NEXT_STEP)
    clone = COPIES[how](venv)
    assert clone.autoreset_mode == venv.autoreset_mode
    assert clone.threads == venv.threads
    assert clone.config == venv.config
    np.testing.assert_array_equal(clone._core.episode_steps(), venv._core.episode_steps())
    actions = _actions((n, 7), 3 * MAX_STEPS, seed=2)
    _assert_same(_continue_vector(venv, actions), _continue_vector(clone, actions))


@pytest.mark.parametrize("how", COPIES)
def test_sb3_vec_env(how: str) -> None:
    n = 8
    venv = RMPVecEnv(n, seed=3, max_episode_steps=MAX_STEPS, **CONFIG)
    venv.reset()
    for a in _actions((n, 7), MAX_STEPS + 4, seed=1):
        venv.step(a)
    clone = COPIES[how](venv)
    for a in _actions((n, 7), 3 * MAX_STEPS, seed=2):
        obs, rew, done, infos = venv.step(a)
        obs_c, rew_c, done_c, infos_c = clone.step(a)
        np.testing.assert_array_equal(obs, obs_c)
        np.testing.assert_array_equal(rew, rew_c)
        np.testing.assert_array_equal(done, done_c)
        _assert_same(infos, infos_c)
    # SB3's queued seeds travel too.
    venv.seed(50)
    np.testing.assert_array_equal(COPIES[how](venv).reset(), venv.reset())


def test_masked_reset_after_unpickling_with_noise() -> None:
    venv = RMPBalanceVectorEnv(4, autoreset_mode="Disabled", obs_noise_std=0.01)
    venv.reset(seed=0)
    venv.step(np.zeros((4, 7), dtype=np.float32))
    clone = pickle.loads(pickle.dumps(venv))
    mask = np.array([True, False, False, False])
    obs, _ = venv.reset(options={"reset_mask": mask})
    obs_c, _ = clone.reset(options={"reset_mask": mask})
    np.testing.assert_array_equal(obs_c, obs)


def test_rendering_env_pickles() -> None:
    env = gym.make("RMPBalance-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.render()  # creates the renderer, which is not pickled
    clone = pickle.loads(pickle.dumps(env))
    np.testing.assert_array_equal(clone.render(), env.render())


def test_async_vector_env_matches_sync() -> None:
    n, steps = 3, 40

    def make() -> gym.Env:
        return gym.make("rmp_gym:RMPBalance-v0", max_episode_steps=MAX_STEPS, **CONFIG)

    async_env = AsyncVectorEnv([make] * n, context=start_method())
    try:
        sync_env = SyncVectorEnv([make] * n)
        obs_a, _ = async_env.reset(seed=8)
        obs_s, _ = sync_env.reset(seed=8)
        np.testing.assert_array_equal(obs_a, obs_s)
        # Our vector env gives the same run, too.
        native = RMPBalanceVectorEnv(n, max_episode_steps=MAX_STEPS, **CONFIG)
        np.testing.assert_array_equal(native.reset(seed=8)[0], obs_s)
        ends = 0
        for a in _actions((n, 7), steps, seed=3):
            out_a, out_s, out_n = async_env.step(a), sync_env.step(a), native.step(a)
            for k in range(4):
                np.testing.assert_array_equal(out_a[k], out_s[k])
                np.testing.assert_array_equal(out_n[k], out_s[k])
            for key in ("tilt_deg", "lyapunov", "energy", "is_success"):
                np.testing.assert_array_equal(out_a[4][key], out_s[4][key])
            ends += int((out_s[2] | out_s[3]).sum())
        assert ends >= n
    finally:
        async_env.close()
