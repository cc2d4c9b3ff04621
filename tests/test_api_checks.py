"""RMPBalance-v0 against the API checkers of Gymnasium and stable-baselines3, its
registration, its spaces, and its configuration keywords."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from gymnasium.vector import AutoresetMode

import rmp_gym
from rmp_gym import RMPBalanceEnv, RMPBalanceVectorEnv, Theorem1Policy
from rmp_gym.envs.common import EpisodeDurationWarning

ENV_ID = "RMPBalance-v0"
MODELS = ("full", "fixed_masses", "two_dof_ankle")


def test_gymnasium_check_env_unwrapped() -> None:
    env = gym.make(ENV_ID).unwrapped
    assert isinstance(env, RMPBalanceEnv)
    gym_check_env(env)


# check_env warns, by design, when given a wrapped env.
@pytest.mark.filterwarnings("ignore:.*is different from the unwrapped version:UserWarning")
def test_gymnasium_check_env_made() -> None:
    env = gym.make(ENV_ID)
    assert isinstance(env, gym.wrappers.TimeLimit)
    gym_check_env(env)


def test_sb3_check_env() -> None:
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    sb3_check_env(gym.make(ENV_ID).unwrapped, warn=True)


def test_make_with_module_prefix_in_fresh_process() -> None:
    code = (
        "import sys, gymnasium as gym\n"
        "assert 'rmp_gym' not in sys.modules\n"
        "env = gym.make('rmp_gym:RMPBalance-v0')\n"
        "obs, info = env.reset(seed=0)\n"
        "assert obs.shape == (32,), obs.shape\n"
        "env.step(env.action_space.sample())\n"
        "print(type(env.unwrapped).__name__)\n"
    )
    out = subprocess.run(
        [sys.executable, "-W", "error", "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "RMPBalanceEnv"


def test_registration() -> None:
    spec = gym.spec(ENV_ID)
    assert spec.max_episode_steps == 1000
    assert spec.entry_point == "rmp_gym.envs:RMPBalanceEnv"
    assert spec.vector_entry_point == "rmp_gym.envs:RMPBalanceVectorEnv"


@pytest.mark.parametrize("mode", [None, "vector_entry_point"])
def test_make_vec_uses_native_vector_env(mode: str | None) -> None:
    kwargs = {} if mode is None else {"vectorization_mode": mode}
    venv = gym.make_vec(ENV_ID, num_envs=3, **kwargs)
    assert isinstance(venv, RMPBalanceVectorEnv)
    assert venv.num_envs == 3
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert venv.config["max_episode_steps"] == 1000  # from the registration
    obs, info = venv.reset(seed=0)
    assert obs.shape == (3, 32)
    assert set(info) >= {"tilt_deg", "_tilt_deg", "is_success", "reason"}


def test_make_vec_autoreset_mode_keyword() -> None:
    for mode in AutoresetMode:
        venv = gym.make_vec(ENV_ID, num_envs=2, autoreset_mode=mode)
        assert venv.metadata["autoreset_mode"] == mode
        assert venv.autoreset_mode == mode
    # The enum's values and the core's names are accepted, anything else is not.
    assert RMPBalanceVectorEnv(2, autoreset_mode="SameStep").autoreset_mode is (
        AutoresetMode.SAME_STEP
    )
    assert RMPBalanceVectorEnv(2, autoreset_mode="same_step").autoreset_mode is (
        AutoresetMode.SAME_STEP
    )
    with pytest.raises(ValueError, match="autoreset_mode"):
        RMPBalanceVectorEnv(2, autoreset_mode="sometimes")


def test_make_vec_respects_max_episode_steps() -> None:
    venv = gym.make_vec(ENV_ID, num_envs=4, max_episode_steps=7)
    assert isinstance(venv, RMPBalanceVectorEnv)
    assert venv.config["max_episode_steps"] == 7
    expert = Theorem1Policy(venv)
    obs, _ = venv.reset(seed=3)
    for t in range(1, 8):
        obs, _, terminated, truncated, _ = venv.step(expert.predict(obs)[0])
        assert not terminated.any()
        assert truncated.all() == (t == 7), t
        assert not truncated.any() or t == 7
    # NEXT_STEP: the following step resets.
    obs, reward, terminated, truncated, _ = venv.step(expert.predict(obs)[0])
    np.testing.assert_array_equal(reward, 0.0)
    assert not (terminated | truncated).any()
    np.testing.assert_array_equal(venv._core.episode_steps(), 0)


def test_make_respects_max_episode_steps() -> None:
    env = gym.make(ENV_ID, max_episode_steps=5)
    obs, _ = env.reset(seed=1)
    expert = Theorem1Policy(env)
    for t in range(1, 6):
        obs, _, terminated, truncated, _ = env.step(expert(obs))
        assert not terminated
        assert truncated == (t == 5)


def _check_box(box: gym.spaces.Box, shape: tuple[int, ...]) -> None:
    assert isinstance(box, gym.spaces.Box)
    assert box.shape == shape
    assert box.dtype == np.float32
    assert box.low.dtype == np.float32 and box.high.dtype == np.float32
    assert np.all(np.isfinite(box.low)) and np.all(np.isfinite(box.high))
    assert np.all(box.low < box.high)
    assert box.is_bounded("both")


def test_spaces() -> None:
    env = gym.make(ENV_ID)
    _check_box(env.observation_space, (32,))
    _check_box(env.action_space, (7,))
    np.testing.assert_array_equal(env.action_space.low, -1.0)
    np.testing.assert_array_equal(env.action_space.high, 1.0)
    lo, hi = env.observation_space.low, env.observation_space.high
    cfg = env.unwrapped.config
    p, t = cfg["params"], cfg["targets"]
    np.testing.assert_array_equal(lo[2:11], -1.0)
    np.testing.assert_array_equal(hi[14:23], 1.0)
    assert lo[0] == np.float32(p["rho_min"] - t["rho_e"])
    assert hi[0] == np.float32(p["rho_max"] - t["rho_e"])
    np.testing.assert_array_equal(hi[11:14], 50.0)
    np.testing.assert_array_equal(hi[26:29], (p["s_max"] - np.asarray(t["s_e"])).astype(np.float32))

    venv = RMPBalanceVectorEnv(num_envs=5)
    assert venv.single_observation_space == env.observation_space
    assert venv.single_action_space == env.action_space
    _check_box(venv.observation_space, (5, 32))
    _check_box(venv.action_space, (5, 7))


def test_observations_lie_in_the_box() -> None:
    venv = RMPBalanceVectorEnv(num_envs=64, obs_noise_std=0.05)
    obs, _ = venv.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(50):
        assert venv.observation_space.contains(obs)
        obs, *_ = venv.step(rng.uniform(-1, 1, (64, 7)).astype(np.float32))


def test_config_reports_keyword_overrides() -> None:
    with pytest.warns(EpisodeDurationWarning, match="dt"):
        env = gym.make(ENV_ID, obs_noise_std=0.01, params={"m_l": 1.0}, dt=0.01)
    cfg = env.unwrapped.config
    default = rmp_gym.EnvConfig().to_dict()
    assert cfg["obs_noise_std"] == 0.01
    assert cfg["params"]["m_l"] == 1.0
    assert cfg["dt"] == 0.01
    # The nested dict was merged: the other parameters keep their defaults.
    for key, value in default["params"].items():
        if key != "m_l":
            assert cfg["params"][key] == value, key
    assert cfg["gains"] == default["gains"]
    # The complete configuration round-trips through the core.
    assert rmp_gym.EnvConfig(cfg).to_dict() == cfg

    venv = gym.make_vec(ENV_ID, num_envs=2, obs_noise_std=0.02, start={"max_tilt_deg": 10.0})
    assert venv.config["obs_noise_std"] == 0.02
    assert venv.config["start"]["max_tilt_deg"] == 10.0
    assert venv.config["start"]["rho_spread"] == default["start"]["rho_spread"]


@pytest.mark.parametrize("model", MODELS)
def test_models_construct_and_step(model: str) -> None:
    env = gym.make(ENV_ID, model=model)
    assert env.unwrapped.config["model"] == model
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    expert = Theorem1Policy(env)
    for _ in range(20):
        obs, reward, terminated, _, info = env.step(expert(obs))
        assert env.observation_space.contains(obs)
        assert 0.0 <= float(reward) <= 1.0
        assert not terminated, info["reason"]
    assert set(info) == {"tilt_deg", "lyapunov", "energy", "is_success", "reason", "reward_terms"}
    if model == "fixed_masses":
        np.testing.assert_array_equal(obs[29:32], 0.0)  # the masses do not move

    venv = RMPBalanceVectorEnv(num_envs=4, model=model)
    obs, _ = venv.reset(seed=0)
    obs, reward, *_ = venv.step(venv.action_space.sample())
    assert obs.shape == (4, 32) and reward.shape == (4,)
    assert np.all(np.isfinite(obs))


def test_config_floats_cross_exactly() -> None:
    """Configurations cross to the core as typed objects read straight from Python
    floats: every float comes back bit for bit."""
    rng = np.random.default_rng(0)
    for v in rng.uniform(0.5, 5.0, 300).tolist():
        assert rmp_gym.Params(m_l=v).to_dict()["m_l"] == v
    odd = 0.1 + 0.2  # 0.30000000000000004
    cfg = gym.make(ENV_ID, obs_noise_std=odd, params={"m_p": 1 / 3}).unwrapped.config
    assert cfg["obs_noise_std"] == odd and cfg["params"]["m_p"] == 1 / 3
    venv = RMPBalanceVectorEnv(2, obs_noise_std=odd)
    assert venv._core.config.obs_noise_std == odd
