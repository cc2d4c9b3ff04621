"""rl-baselines3-zoo trains with the project's hyperparameter files
(``training/hyperparams/*.yml``) for a few thousand steps, on the native batch."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

# Only looked up, never imported here: importing rl_zoo3 patches Gymnasium's TimeLimit
# for the whole process (rl_zoo3.gym_patches adds "TimeLimit.truncated" to every info),
# which would change what the other tests see. Zoo runs in subprocesses below.
if importlib.util.find_spec("rl_zoo3") is None:
    pytest.skip("rl_zoo3 is not installed", allow_module_level=True)
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecMonitor

import rmp_gym
from rmp_gym.sb3 import RMPVecEnv
from rmp_gym.zoo import native_vec_env

ROOT = Path(__file__).resolve().parent.parent
HYPERPARAMS = ROOT / "training" / "hyperparams"


def test_native_vec_env_runs_the_same_episodes() -> None:
    """Zoo's DummyVecEnv of single envs and its native replacement, same seed: the same
    observations and rewards, episode ends included."""
    kwargs = {"start": {"max_tilt_deg": 30.0}}
    dummy = make_vec_env("RMPBalance-v0", n_envs=3, seed=7, env_kwargs=kwargs)
    native = native_vec_env(make_vec_env("RMPBalance-v0", n_envs=3, seed=7, env_kwargs=kwargs))
    assert isinstance(native, VecMonitor) and isinstance(native.venv, RMPVecEnv)
    assert native.venv.config["start"]["max_tilt_deg"] == 30.0
    assert native.venv.config["max_episode_steps"] == 1000
    np.testing.assert_array_equal(dummy.reset(), native.reset())
    rng = np.random.default_rng(0)
    for _ in range(60):
        a = rng.uniform(-1, 1, (3, 7)).astype(np.float32)
        o1, r1, d1, _ = dummy.step(a)
        o2, r2, d2, _ = native.step(a)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(d1, d2)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("algo", "steps", "overrides"),
    [
        ("ppo", 2048, ["n_envs:4", "n_steps:256", "batch_size:256", "n_epochs:2"]),
        ("sac", 600, ["learning_starts:200", "buffer_size:2000"]),
        ("td3", 600, ["learning_starts:200", "buffer_size:2000"]),
    ],
)
def test_zoo_trains(algo: str, steps: int, overrides: list[str], tmp_path: Path) -> None:
    conf = HYPERPARAMS / f"{algo}.yml"
    assert "RMPBalance-v0" in yaml.safe_load(conf.read_text())
    cmd = [
        sys.executable, "-m", "rl_zoo3.train", "--algo", algo, "--env", "RMPBalance-v0",
        "--gym-packages", "rmp_gym", "--conf-file", str(conf), "-n", str(steps),
        "--log-folder", str(tmp_path), "--eval-freq", "-1", "--seed", "0",
        "--hyperparams", *overrides,
    ]  # fmt: skip
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    runs = list((tmp_path / algo).glob("RMPBalance-v0_*"))
    assert len(runs) == 1
    assert (runs[0] / "RMPBalance-v0.zip").exists()
    assert (runs[0] / "RMPBalance-v0" / "vecnormalize.pkl").exists()
    assert rmp_gym.__name__ == "rmp_gym"


def test_hyperparams_are_generated_from_the_training_configs() -> None:
    """One source for the recipes: each zoo file is what ``training.zoo_hyperparams``
    writes from the training config of its name (``td3.yml``, zoo's own, aside)."""
    from training import zoo_hyperparams

    assert zoo_hyperparams.main(["--check"]) == 0
    configs = {p.name for p in zoo_hyperparams.CONFIGS.glob("*.yml")}
    assert {p.name for p in HYPERPARAMS.glob("*.yml")} == configs | {"td3.yml"}
    ppo = yaml.safe_load((HYPERPARAMS / "ppo.yml").read_text())["RMPBalance-v0"]
    train = yaml.safe_load((zoo_hyperparams.CONFIGS / "ppo.yml").read_text())["RMPBalance-v0"]
    for key, value in train["hyperparams"].items():
        if key != "policy_kwargs":
            assert ppo[key] == value, key
    assert ppo["policy_kwargs"].endswith("activation_fn=nn.Tanh)")
