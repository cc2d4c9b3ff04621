"""Shipped policies, tuned gains and conditions as package data (``rmp_gym.policies``):
``load(name).predict`` takes raw observations of the single env, the vector env and
``RMPVecEnv``, and normalises them exactly as SB3's own ``VecNormalize`` does."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import rmp_gym
from rmp_gym import RMPBalanceVectorEnv, Theorem1Policy, conditions, policies

pytest.importorskip("stable_baselines3")
from stable_baselines3.common.vec_env import VecNormalize

from rmp_gym.sb3 import RMPVecEnv

NAME = "ppo_rmpbalance"


@pytest.fixture(scope="module")
def policy() -> policies.ShippedPolicy:
    return policies.load(NAME)


def test_discovery_is_by_file() -> None:
    names = policies.available()
    assert NAME in names
    for name in names:
        assert (policies.POLICY_DIR / f"{name}.zip").is_file()
    assert policies.POLICY_DIR.is_relative_to(rmp_gym.policies.DATA_DIR)
    with pytest.raises(ValueError, match="available"):
        policies.load("no_such_policy")
    with pytest.raises(ValueError, match="available"):
        policies.load("../policies/" + NAME)
    with pytest.raises(TypeError, match="name"):
        policies.load(3)  # type: ignore[arg-type]


def test_normalisation_is_vecnormalizes(policy: policies.ShippedPolicy) -> None:
    venv = RMPVecEnv(num_envs=4, seed=0)
    vn = VecNormalize.load(str(policies.POLICY_DIR / f"{NAME}_vecnormalize.pkl"), venv)
    obs = venv.reset()
    assert policy.normalizer is not None
    np.testing.assert_allclose(policy.normalizer(obs), vn.normalize_obs(obs), rtol=1e-6, atol=1e-6)
    want, _ = policy.model.predict(vn.normalize_obs(obs), deterministic=True)
    got, _ = policy.predict(obs, deterministic=True)
    np.testing.assert_allclose(got, np.clip(want, -1, 1), atol=1e-5)
    assert got.dtype == np.float32 and got.shape == (4, 7)


def test_predict_on_every_front_end(policy: policies.ShippedPolicy) -> None:
    # The single env: 200 steps from seed 0 without falling, as the benchmark found.
    env = gym.make("RMPBalance-v0")
    obs, _ = env.reset(seed=0)
    for _ in range(200):
        action, _ = policy.predict(obs, deterministic=True)
        assert action.shape == (7,)
        obs, _, terminated, _, info = env.step(action)
        assert not terminated, info["reason"]
    assert info["tilt_deg"] < 10.0
    single = policy(obs)
    # The native vector env and RMPVecEnv: the same observations give the same actions.
    venv = RMPBalanceVectorEnv(num_envs=3)
    vobs, _ = venv.reset(seed=0)
    sb3 = RMPVecEnv(num_envs=3, seed=0)
    sobs = sb3.reset()
    np.testing.assert_array_equal(vobs, sobs)
    va, _ = policy.predict(vobs)
    np.testing.assert_array_equal(va, policy.predict(sobs)[0])
    # A row alone: the same to torch's batched round-off.
    np.testing.assert_allclose(va[0], policy.predict(vobs[0])[0], atol=1e-5)
    assert single.shape == (7,)
    with pytest.raises(ValueError, match="observation"):
        policy.predict(np.zeros(31))


def test_tuned_gains_and_conditions() -> None:
    record = policies.theorem1_tuned()
    assert record["success"] == 1.0 and set(record["gains"]) >= {"k", "gamma", "l_omega"}
    gains = policies.theorem1_tuned_gains()
    assert rmp_gym.Gains(gains).to_dict()["k"] == gains["k"]
    env = gym.make("RMPBalance-v0")
    obs, _ = env.reset(seed=1)
    expert = Theorem1Policy(env, gains=gains)
    for _ in range(100):
        obs, _, terminated, _, _ = env.step(expert(obs))
        assert not terminated
    assert set(conditions.CONDITIONS) >= {"nominal", "saturation", "pushes", "mismatch", "noise"}
    for _, overrides, _ in conditions.CONDITIONS.values():
        rmp_gym.EnvConfig(**overrides)  # every condition is a valid configuration
    # The benchmark runs the package's conditions (one source).
    from training import benchmark

    assert benchmark.CONDITIONS is conditions.CONDITIONS


def test_robust_gains_reproduce_their_record() -> None:
    """The robust gains' record is what ``tune_expert --objective robust`` measures for
    them (the same seeded episodes, bit for bit), and their noise success is above the
    nominally tuned gains' on those episodes: the reason they exist."""
    from training.tune_expert import score

    record = policies.theorem1_robust()
    gains = policies.theorem1_robust_gains()
    assert rmp_gym.Gains(gains).to_dict() == gains  # a complete, valid set
    _, seen = score(gains, "robust")
    assert seen["success"] == record["success"]
    assert round(seen["mean_success"], 4) == record["mean_success"]
    _, tuned = score(policies.theorem1_tuned_gains(), "robust")
    assert seen["mean_success"] >= tuned["mean_success"]
    assert seen["success"]["noise"] > tuned["success"]["noise"]


def test_residual_policy_acts_over_the_robust_gains() -> None:
    """``ppo_residual``'s recipe and its shipped card name the robust gains' record (one
    source: a retuning shows up here), and the benchmark builds each Theorem 1 variant
    with its own gains."""
    from training.benchmark import expert_variants
    from training.common import ROOT, load_config

    gains = rmp_gym.Gains(policies.theorem1_robust_gains()).to_dict()
    cfg = load_config(ROOT / "configs" / "ppo_residual.yml", "RMPBalance-v0")
    assert rmp_gym.Gains(cfg["env_kwargs"]["gains"]).to_dict() == gains
    assert (
        rmp_gym.Gains(policies.metadata("ppo_residual")["env_kwargs"]["gains"]).to_dict() == gains
    )
    env = rmp_gym.RMPBalanceVectorEnv(num_envs=1)
    variants = {name: make(env) for name, make in expert_variants().items()}
    obs, _ = env.reset(seed=3)
    actions = {name: tuple(v(obs)[0]) for name, v in variants.items()}
    assert len(set(actions.values())) == 3  # paper, tuned and robust differ
    assert actions["theorem1_robust"] == tuple(Theorem1Policy(env, gains=gains)(obs)[0])
