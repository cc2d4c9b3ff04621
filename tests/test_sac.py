"""SAC on the native vec env (issue 9, section 4): ``training.train`` trains the algorithm
a config names, records it in the run's config.yml and the shipped card, and a SAC zip
loads as data (``rmp_gym.artifacts.load_policy``, ``rmp_gym.policies.from_files``, the
benchmark's shipped rows) acting exactly as ``SAC.load(...).predict``."""

from __future__ import annotations

import json
import pickle
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

from stable_baselines3 import SAC

import rmp_gym
from rmp_gym.artifacts import load_normalization, load_policy
from rmp_gym.policies import from_files
from training import train as train_mod
from training.common import ROOT

SAC_CONFIG = ROOT / "configs" / "sac.yml"


@pytest.fixture(scope="module")
def sac_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A SAC run of a few hundred steps, on sac.yml with smaller numbers."""
    run = tmp_path_factory.mktemp("sac") / "sac_seed0"
    argv = ["--config", str(SAC_CONFIG), "--seed", "0", "--run-dir", str(run)]
    argv += ["--timesteps", "640", "--n-envs", "4", "--no-progress"]
    for s in (
        "hyperparams.learning_starts=256",
        "hyperparams.batch_size=64",
        "hyperparams.buffer_size=4000",
        "eval_freq=320",
        "n_eval_episodes=2",
    ):
        argv += ["--set", s]
    train_mod.main(argv)
    return run


def test_the_config_names_sac_and_the_run_records_it(sac_run: Path) -> None:
    cfg = yaml.safe_load(SAC_CONFIG.read_text())["RMPBalance-v0"]
    assert cfg["algo"] == "sac"
    meta = yaml.safe_load((sac_run / "config.yml").read_text())
    assert meta["algo"] == "sac"
    assert meta["config"]["hyperparams"]["learning_starts"] == 256  # --set took effect
    assert meta["config"]["n_envs"] == 4
    with zipfile.ZipFile(sac_run / "model.zip") as z:
        data = json.loads(z.read("data"))
    assert data["policy_class"]["__module__"] == "stable_baselines3.sac.policies"
    assert data["num_timesteps"] >= 640
    curve = json.loads((sac_run / "curve.json").read_text())
    assert [c["timesteps"] for c in curve] == [320, 640]
    summary = json.loads((sac_run / "summary.json").read_text())
    assert summary["timesteps"] == data["num_timesteps"]


def test_sac_loads_as_data_and_acts_as_sac_load(sac_run: Path) -> None:
    env = rmp_gym.RMPBalanceEnv()
    model = SAC.load(str(sac_run / "model.zip"), device="cpu")
    policy = load_policy(sac_run / "model.zip", env.observation_space, env.action_space)
    assert type(policy) is type(model.policy)
    rng = np.random.default_rng(1)
    obs = rng.uniform(-3, 3, (512, 32)).astype(np.float32)
    want, _ = model.predict(obs, deterministic=True)
    got, _ = policy.predict(obs, deterministic=True)
    np.testing.assert_array_equal(got, want)
    # On raw observations, through the data-only statistics, as SB3's VecNormalize.
    with open(sac_run / "vecnormalize.pkl", "rb") as f:
        vn = pickle.load(f)  # made by this test
    ours = from_files(sac_run / "model.zip", sac_run / "vecnormalize.npz")
    want, _ = model.predict(vn.normalize_obs(obs), deterministic=True)
    # Deterministic actions in float64 (rmp_gym.mlp): SB3's to float32 rounding.
    np.testing.assert_allclose(ours.predict(obs)[0], np.clip(want, -1, 1), rtol=0, atol=2.0**-19)
    norm = load_normalization(sac_run / "vecnormalize.npz")
    assert norm is not None


def test_a_shipped_sac_policy_is_a_benchmark_row(
    sac_run: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from training import benchmark

    shipped = tmp_path / "policies" / "ppo_rmpbalance.zip"
    monkeypatch.setattr(train_mod, "SHIPPED_MODEL", shipped)
    monkeypatch.setattr(benchmark, "SHIPPED_MODEL", shipped)
    meta = yaml.safe_load((sac_run / "config.yml").read_text())
    summary = json.loads((sac_run / "summary.json").read_text())
    train_mod.ship(sac_run, "sac", meta, summary)
    card = yaml.safe_load((shipped.parent / "sac.yml").read_text())
    assert card["algo"] == "sac"
    assert card["hyperparams"]["gradient_steps"] == meta["config"]["hyperparams"]["gradient_steps"]
    assert "sac" in benchmark.SHIPPED_METHODS
    pol = benchmark.shipped_method("sac")  # checked against the written SHA256SUMS
    assert pol.env_options == {}
    model = SAC.load(str(sac_run / "model.zip"), device="cpu")
    with open(sac_run / "vecnormalize.pkl", "rb") as f:
        vn = pickle.load(f)
    obs = np.random.default_rng(2).uniform(-1, 1, (64, 32)).astype(np.float32)
    want, _ = model.predict(vn.normalize_obs(obs), deterministic=True)
    np.testing.assert_allclose(pol.predict(obs)[0], np.clip(want, -1, 1), rtol=0, atol=2.0**-19)


def test_overrides() -> None:
    cfg = {"n_envs": 4, "hyperparams": {"gamma": 0.9}}
    train_mod.apply_overrides(
        cfg, ["hyperparams.learning_rate=1e-4", "n_envs=64", "hyperparams.train_freq=[1, episode]"]
    )
    assert cfg == {
        "n_envs": 64,
        "hyperparams": {"gamma": 0.9, "learning_rate": 1e-4, "train_freq": [1, "episode"]},
    }
    assert train_mod.algo_kwargs("sac", cfg["hyperparams"])["train_freq"] == (1, "episode")
    with pytest.raises(ValueError, match="KEY=VALUE"):
        train_mod.apply_overrides(cfg, ["n_envs"])
    with pytest.raises(ValueError, match="not a mapping"):
        train_mod.apply_overrides(cfg, ["n_envs.x=1"])
