"""The deterministic actor (:mod:`rmp_gym.mlp`, issue 20, section 5): the shipped policies'
actions in float64 in one fixed order equal SB3's float32 ``predict`` to float32 rounding,
and are the same bits in another process with other thread counts, for a row alone or in
any batch; layers it cannot evaluate exactly are refused by name."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
import torch.nn as nn
from stable_baselines3 import PPO, SAC, TD3

from rmp_gym import policies
from rmp_gym.mlp import MLPActor

# SB3's float32 forward rounds at every multiply and add: over a hidden layer of 256 units
# its error reaches a few float32 ulps of the O(1) pre-activations; float64's is far below.
F32_ROUNDING = 2.0**-19  # 16 ulps of 1.0 in float32


def _observations(env_id: str, n: int = 64, seed: int = 3) -> np.ndarray:
    env = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    obs, _ = env.reset(seed=seed)
    for _ in range(5):  # off the start, with nonzero rates
        obs, *_ = env.step(np.random.default_rng(seed).uniform(-1, 1, (n, 7)).astype(np.float32))
    return obs


@pytest.mark.parametrize("name", policies.available())
def test_the_actor_is_sb3s_deterministic_predict_to_float32_rounding(name: str) -> None:
    p = policies.load(name)
    obs = _observations(p.env_id or "RMPBalance-v0")
    z = obs if p.normalizer is None else p.normalizer(obs)
    want, _ = p.model.predict(z, deterministic=True)
    got = MLPActor.from_sb3(p.model)(z)
    assert got.dtype == np.float32 and got.shape == want.shape
    np.testing.assert_allclose(got, np.clip(want, -1, 1), rtol=0, atol=F32_ROUNDING)


def test_a_row_acts_alike_alone_in_any_batch_and_after_pickling() -> None:
    actor = MLPActor.from_sb3(policies.load("ppo_fast").model)
    obs = _observations("RMPBalance-v0", n=33)
    batch = actor(obs)
    for i in (0, 7, 32):
        assert actor(obs[i]).tobytes() == batch[i].tobytes()
    assert actor(obs[5:9]).tobytes() == batch[5:9].tobytes()
    assert pickle.loads(pickle.dumps(actor))(obs).tobytes() == batch.tobytes()


_SCRIPT = """
import pickle, sys, numpy as np
rng = np.random.default_rng(0)
obs = rng.normal(0, 1, (512, 32)).astype(np.float32)
for path in sys.argv[1:]:
    with open(path, "rb") as f:
        sys.stdout.write(pickle.load(f)(obs).tobytes().hex())
"""


def test_actions_are_bit_identical_between_processes_with_other_thread_counts(
    tmp_path: Path,
) -> None:
    paths = []
    for name in ("ppo_fast", "sac"):  # a PPO and a SAC actor, pickled as their arrays
        paths.append(str(tmp_path / f"{name}.pkl"))
        Path(paths[-1]).write_bytes(pickle.dumps(MLPActor.from_sb3(policies.load(name).model)))
    outs = []
    for threads in ("1", "2"):
        env = dict(os.environ, OMP_NUM_THREADS=threads, OPENBLAS_NUM_THREADS=threads)
        r = subprocess.run(
            [sys.executable, "-c", _SCRIPT, *paths],
            capture_output=True,
            text=True,
            timeout=120,
            cwd=tmp_path,
            env={**env, "MKL_NUM_THREADS": threads},
        )
        assert r.returncode == 0, r.stderr[-2000:]
        outs.append(r.stdout)
    assert len(outs[0]) == 2 * 512 * 7 * 4 * 2 and outs[0] == outs[1]


@pytest.mark.parametrize(
    ("algo", "kwargs"),
    [
        (PPO, {"net_arch": [16, 8], "activation_fn": nn.ReLU}),
        (PPO, {"net_arch": [8], "activation_fn": nn.ELU}),
        (SAC, {"net_arch": [16, 16]}),
        (TD3, {"net_arch": [16], "activation_fn": nn.SiLU}),
    ],
)
def test_fresh_policies_of_each_kind_and_activation(algo: type, kwargs: dict) -> None:
    env = gym.make("RMPBalance-v0")
    extra = {} if algo is PPO else {"buffer_size": 100}  # no 1 M-step replay buffer
    model = algo("MlpPolicy", env, policy_kwargs=kwargs, seed=0, device="cpu", **extra)
    obs = _observations("RMPBalance-v0", n=16)
    want, _ = model.predict(obs, deterministic=True)
    np.testing.assert_allclose(MLPActor.from_sb3(model.policy)(obs), want, atol=F32_ROUNDING)


def test_what_it_cannot_evaluate_exactly_is_refused_by_name() -> None:
    env = gym.make("RMPBalance-v0")
    gelu = PPO("MlpPolicy", env, policy_kwargs={"activation_fn": nn.GELU}, device="cpu")
    with pytest.raises(ValueError, match="GELU is not a layer"):
        MLPActor.from_sb3(gelu.policy)
    with pytest.raises(ValueError, match="not a policy MLPActor evaluates"):
        MLPActor.from_sb3(object())
    actor = MLPActor.from_sb3(policies.load("ppo_fast").model)
    with pytest.raises(ValueError, match=r"observation: expected shape \(32,\)"):
        actor(np.zeros(31, np.float32))
    with pytest.raises(ValueError, match="floating-point"):
        actor(np.zeros(32, np.int64))
    with pytest.raises(ValueError, match="obs: non-finite value at row 0, component 3"):
        actor(np.array([0, 0, 0, np.nan, *[0] * 28], np.float32))
