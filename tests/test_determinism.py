"""Seeding: the same seed gives a bit-identical run, whatever the thread count and the
split of the envs into batches (env ``i`` of a batch seeded ``s`` is the single env
seeded ``s + i``), for the Gymnasium vector env and for SB3's ``RMPVecEnv``."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from rmp_gym import RMPBalanceVectorEnv, _rmp_gym
from rmp_gym.sb3 import RMPVecEnv

SEED = 77
INFO_KEYS = ("tilt_deg", "lyapunov", "energy", "is_success", "reason")
MAX_STEPS = 25

# Every random draw in use: start states, domain randomisation, pushes, noise.
NOISY: dict[str, Any] = {
    "obs_noise_std": 0.01,
    "randomization": {"mass_frac": 0.2, "inertia_frac": 0.2},
    "pushes": {"probability": 0.1, "impulse": [0.5, 3.0]},
}
# The residual expert acts on each env's last observation (noise included).
RESIDUAL: dict[str, Any] = {**NOISY, "residual": {"enabled": True, "scale": 0.5}}
CONFIGS = {"default": {}, "noisy": NOISY, "residual": RESIDUAL}


def _actions(n_envs: int, n_steps: int, seed: int = 0) -> np.ndarray:
    # Half the time near zero so that some episodes last until truncation.
    rng = np.random.default_rng(seed)
    scale = np.where(rng.random((n_steps, 1, 1)) < 0.5, 0.1, 1.0)
    return (scale * rng.uniform(-1, 1, (n_steps, n_envs, 7))).astype(np.float32)


def _run_vector(venv: RMPBalanceVectorEnv, seed: int, actions: np.ndarray) -> dict[str, Any]:
    obs, _ = venv.reset(seed=seed)
    out: dict[str, list[Any]] = {"obs": [obs], "reward": [], "term": [], "trunc": [], "x": []}
    for key in INFO_KEYS:
        out[key] = []
    for a in actions:
        obs, reward, terminated, truncated, info = venv.step(a)
        for key in INFO_KEYS:
            out[key].append(info[key])
        out["obs"].append(obs)
        out["reward"].append(reward)
        out["term"].append(terminated)
        out["trunc"].append(truncated)
        out["x"].append(venv.states())
    return {k: np.stack(v) for k, v in out.items()}


def _assert_runs_equal(a: dict[str, Any], b: dict[str, Any]) -> None:
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


def _concat(*runs: dict[str, Any]) -> dict[str, Any]:
    return {k: np.concatenate([r[k] for r in runs], axis=1) for k in runs[0]}


@pytest.mark.parametrize("name", CONFIGS)
def test_same_seed_same_run(name: str) -> None:
    cfg = CONFIGS[name]
    actions = _actions(16, 120)
    runs = [
        _run_vector(RMPBalanceVectorEnv(16, max_episode_steps=MAX_STEPS, **cfg), SEED, actions)
        for _ in range(2)
    ]
    _assert_runs_equal(*runs)
    assert runs[0]["term"].any() and runs[0]["trunc"].any()
    # A different seed gives a different run.
    other = _run_vector(RMPBalanceVectorEnv(16, max_episode_steps=MAX_STEPS, **cfg), 0, actions)
    assert not np.array_equal(other["obs"][0], runs[0]["obs"][0])


def test_same_seed_same_run_single_env() -> None:
    def run() -> list[np.ndarray]:
        env = gym.make("RMPBalance-v0", max_episode_steps=MAX_STEPS, **NOISY)
        obs, _ = env.reset(seed=SEED)
        env.action_space.seed(SEED)
        out = [obs]
        for _ in range(100):
            obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
            out += [obs, np.float32(reward), env.unwrapped.state]
            if terminated or truncated:
                obs, _ = env.reset()
                out.append(obs)
        return out

    a, b = run(), run()
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


def test_reseeding_repeats_the_run() -> None:
    venv = RMPBalanceVectorEnv(8, max_episode_steps=MAX_STEPS, **NOISY)
    actions = _actions(8, 60)
    _assert_runs_equal(_run_vector(venv, SEED, actions), _run_vector(venv, SEED, actions))


@pytest.mark.parametrize("name", CONFIGS)
def test_thread_count_does_not_matter(name: str) -> None:
    # N ≥ 64 so that the threaded path runs.
    n = 128
    cfg = CONFIGS[name]
    actions = _actions(n, 100)
    one = RMPBalanceVectorEnv(n, threads=1, max_episode_steps=MAX_STEPS, **cfg)
    two = RMPBalanceVectorEnv(n, threads=2, max_episode_steps=MAX_STEPS, **cfg)
    assert (one.threads, two.threads) == (1, 2)
    run_two = _run_vector(two, SEED, actions)
    _assert_runs_equal(_run_vector(one, SEED, actions), run_two)
    # Changing the thread count mid-run changes nothing either.
    two.threads = 1
    three = RMPBalanceVectorEnv(n, threads=2, max_episode_steps=MAX_STEPS, **cfg)
    obs, _ = three.reset(seed=SEED)
    for t, a in enumerate(actions):
        three.threads = 1 + t % 2
        obs, *_ = three.step(a)
    np.testing.assert_array_equal(obs, run_two["obs"][-1])


@pytest.mark.parametrize("name", CONFIGS)
def test_kernel_does_not_matter(name: str) -> None:
    # Scalar, baseline SIMD lanes and AVX2 lanes (where the CPU has it): bit-identical.
    kernels = _rmp_gym.BatchEnv.supported_kernels()
    assert kernels[:2] == ["scalar", "lanes"]
    cfg = CONFIGS[name]
    actions = _actions(10, 80)  # two groups of four lanes and a tail of two
    runs = []
    for kernel in kernels:
        venv = RMPBalanceVectorEnv(10, max_episode_steps=MAX_STEPS, **cfg)
        venv.kernel = kernel
        assert venv.kernel == kernel
        runs.append(_run_vector(venv, SEED, actions))
    for run in runs[1:]:
        _assert_runs_equal(runs[0], run)


@pytest.mark.parametrize("name", CONFIGS)
def test_batch_split_does_not_matter(name: str) -> None:
    cfg = CONFIGS[name]
    actions = _actions(8, 120)
    whole = _run_vector(RMPBalanceVectorEnv(8, max_episode_steps=MAX_STEPS, **cfg), SEED, actions)
    halves = _concat(
        _run_vector(
            RMPBalanceVectorEnv(4, max_episode_steps=MAX_STEPS, **cfg), SEED, actions[:, :4]
        ),
        _run_vector(
            RMPBalanceVectorEnv(4, max_episode_steps=MAX_STEPS, **cfg), SEED + 4, actions[:, 4:]
        ),
    )
    _assert_runs_equal(whole, halves)
    assert whole["term"].any() and whole["trunc"].any()

    # Single envs seeded SEED + i, stepped with NEXT_STEP's convention by hand.
    for i in range(8):
        env = gym.make("RMPBalance-v0", max_episode_steps=MAX_STEPS, **cfg)
        obs, _ = env.reset(seed=SEED + i)
        reward: Any
        np.testing.assert_array_equal(obs, whole["obs"][0, i])
        done = False
        for t, a in enumerate(actions[:, i]):
            if done:
                obs, _ = env.reset()
                reward, terminated, truncated = 0.0, False, False
            else:
                obs, reward, terminated, truncated, _ = env.step(a)
            done = terminated or truncated
            np.testing.assert_array_equal(obs, whole["obs"][t + 1, i], err_msg=f"env {i}, {t}")
            assert np.float32(reward) == whole["reward"][t, i]
            assert terminated == whole["term"][t, i]
            assert truncated == whole["trunc"][t, i]
            np.testing.assert_array_equal(env.unwrapped.state, whole["x"][t, i])


def test_explicit_seed_list() -> None:
    actions = _actions(4, 50)
    a = _run_vector(RMPBalanceVectorEnv(4, **NOISY), SEED, actions)
    venv = RMPBalanceVectorEnv(4, **NOISY)
    obs, _ = venv.reset(seed=[SEED + i for i in range(4)])
    np.testing.assert_array_equal(obs, a["obs"][0])
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=[1, 2])


# -- stable-baselines3's RMPVecEnv ------------------------------------------------------


def _run_sb3(venv: RMPVecEnv, actions: np.ndarray) -> dict[str, Any]:
    out: dict[str, list[Any]] = {"obs": [venv.reset()], "reward": [], "done": [], "x": []}
    term = []
    for a in actions:
        obs, reward, done, infos = venv.step(a)
        out["obs"].append(obs)
        out["reward"].append(reward)
        out["done"].append(done)
        out["x"].append(venv.states())
        term.append(
            [
                info["terminal_observation"] if "terminal_observation" in info else np.zeros(32)
                for info in infos
            ]
        )
    res = {k: np.stack(v) for k, v in out.items()}
    res["terminal"] = np.asarray(term)
    return res


@pytest.mark.parametrize("name", CONFIGS)
def test_sb3_same_seed_threads_and_split(name: str) -> None:
    cfg = CONFIGS[name]
    actions = _actions(128, 80)
    kw = {"max_episode_steps": MAX_STEPS, **cfg}
    one = _run_sb3(RMPVecEnv(128, seed=SEED, threads=1, **kw), actions)
    _assert_runs_equal(one, _run_sb3(RMPVecEnv(128, seed=SEED, threads=1, **kw), actions))
    _assert_runs_equal(one, _run_sb3(RMPVecEnv(128, seed=SEED, threads=2, **kw), actions))
    assert one["done"].any()
    split = _concat(
        _run_sb3(RMPVecEnv(100, seed=SEED, **kw), actions[:, :100]),
        _run_sb3(RMPVecEnv(28, seed=SEED + 100, **kw), actions[:, 100:]),
    )
    _assert_runs_equal(one, split)


def test_sb3_matches_gymnasium_vector_env_same_step() -> None:
    """RMPVecEnv is the SAME_STEP batch: same seeds, same observations and rewards."""
    actions = _actions(8, 100)
    sb3 = _run_sb3(RMPVecEnv(8, seed=SEED, max_episode_steps=MAX_STEPS, **NOISY), actions)
    gym_run = _run_vector(
        RMPBalanceVectorEnv(8, autoreset_mode="SameStep", max_episode_steps=MAX_STEPS, **NOISY),
        SEED,
        actions,
    )
    np.testing.assert_array_equal(sb3["obs"], gym_run["obs"])
    np.testing.assert_array_equal(sb3["reward"], gym_run["reward"])
    np.testing.assert_array_equal(sb3["done"], gym_run["term"] | gym_run["trunc"])
    np.testing.assert_array_equal(sb3["x"], gym_run["x"])
