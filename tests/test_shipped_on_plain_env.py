"""Every shipped policy acts as trained on the plain env of its own ``env_id``
(``gymnasium.make(policy.env_id)``, no options): the residual policy adds Theorem 1's
action itself, bit for bit as the env-side residual would, and each policy meets its
benchmark nominal figure (``results/benchmark.csv``) there."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import rmp_gym
from rmp_gym import policies

pytest.importorskip("stable_baselines3")

RESIDUAL = "ppo_residual"
BENCHMARK_CSV = Path(__file__).resolve().parents[1] / "results" / "benchmark.csv"
#: The benchmark's row of a shipped policy, where its name there is not the policy's
#: (``training.benchmark`` calls the original PPO policies ``ppo`` and ``ppo_swingup``).
ROW_NAME = {"ppo_rmpbalance": "ppo", "ppo_rmpswingup": "ppo_swingup"}
EPISODES = 32
SEED = 5000  # not the benchmark's seeds 0..199: fresh episodes


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def benchmark_row(name: str, env_id: str) -> dict[str, Any]:
    condition = "swingup_nominal" if env_id == rmp_gym.SWINGUP_ID else "nominal"
    with open(BENCHMARK_CSV) as f:
        rows = list(csv.DictReader(f))
    want = ROW_NAME.get(name, name)
    (row,) = [r for r in rows if r["policy"] == want and r["condition"] == condition]
    return row


@pytest.fixture(scope="module", autouse=True)
def one_torch_thread() -> Any:
    """One torch thread: these small batches only lose time to more, on a shared machine."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="module")
def residual() -> policies.ShippedPolicy:
    return policies.load(RESIDUAL)


def _rollout(policy: Any, env: Any, steps: int, seed: int) -> list[Any]:
    """Observations and rewards of ``steps`` steps from a seeded reset (reset again at a
    single env's episode end; the vector env resets itself)."""
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, term, trunc, _ = env.step(policy(obs))
        out += [obs, reward]
        if np.ndim(term) == 0 and (term or trunc):
            obs, _ = env.reset()
            out.append(obs)
    return out


@pytest.mark.parametrize(
    "options",
    [{}, {"obs_noise_std": 0.02, "pushes": {"probability": 0.05, "impulse": [0.5, 1.5]}}],
    ids=["plain", "noise_and_pushes"],
)
def test_policy_side_residual_is_the_env_side_bit_for_bit(
    residual: policies.ShippedPolicy, options: dict[str, Any]
) -> None:
    """On a plain env the policy's own expert term gives exactly what the env's residual
    option applies for the network's action: the same observations, step after step, on
    the single env and on the vector env (whose episodes end and reset inside)."""
    card = policies.metadata(RESIDUAL)["env_kwargs"]
    assert card["residual"]["enabled"]
    env_side = policies.load(RESIDUAL, expert="env")
    on = {"residual": card["residual"], "gains": card["gains"], **options}
    # Short episodes, so that both rollouts cross an episode's end and a reset.
    a = _rollout(residual, gym.make("RMPBalance-v0", max_episode_steps=60, **options), 150, 11)
    b = _rollout(env_side, gym.make("RMPBalance-v0", max_episode_steps=60, **on), 150, 11)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    # The network's action differs from the applied one: the expert term is really in.
    obs = a[0]
    assert not np.array_equal(residual(obs), env_side(obs))

    mode = "vector_entry_point"
    kw: dict[str, Any] = {"max_episode_steps": 80}
    a = _rollout(residual, gym.make_vec("RMPBalance-v0", 6, mode, **kw, **options), 200, 3)
    b = _rollout(env_side, gym.make_vec("RMPBalance-v0", 6, mode, **kw, **on), 200, 3)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


def test_policy_side_residual_is_the_core_sum(residual: policies.ShippedPolicy) -> None:
    """The applied action is clip(f32(a_T1 + scale · a_net), −1, 1) with Theorem 1 on the
    card's gains: the zero network action would be Theorem 1's own."""
    card = policies.metadata(RESIDUAL)["env_kwargs"]
    env = rmp_gym.RMPBalanceVectorEnv(num_envs=16)
    obs, _ = env.reset(seed=2)
    expert = rmp_gym.Theorem1Policy(env, gains=card["gains"])
    net = policies.load(RESIDUAL, expert="env")(obs)
    want = np.clip(
        (expert(obs).astype(np.float64) + card["residual"]["scale"] * net).astype(np.float32),
        -1,
        1,
    )
    got = residual(obs)
    assert got.dtype == np.float32
    np.testing.assert_array_equal(got, want)


def test_each_side_refuses_the_other_env(residual: policies.ShippedPolicy) -> None:
    """A policy that acts only through env options refuses an env without them; the
    policy that adds the expert itself refuses an env that adds it again."""
    plain = gym.make("RMPBalance-v0")
    obs, _ = plain.reset(seed=0)
    env_side = policies.load(RESIDUAL, expert="env")
    assert env_side.env_options and not residual.env_options
    with pytest.raises(ValueError, match="acts only through the env options"):
        env_side.predict(obs, env=plain)
    trained = env_side.make_env()
    assert trained.unwrapped.config["residual"]["enabled"]
    env_side.predict(obs, env=trained)  # accepted
    with pytest.raises(ValueError, match="adds it itself"):
        residual.predict(obs, env=trained)
    residual.predict(obs, env=plain)
    # Every other shipped policy acts on any env of its task, with no options.
    other = policies.load("ppo_fast")
    assert other.env_options == {}
    other.check_env(plain)
    with pytest.raises(ValueError, match="expert"):
        policies.load(RESIDUAL, expert="both")  # type: ignore[arg-type]


def test_make_env_builds_the_training_task() -> None:
    """``make_env`` is the card's ``env_id`` with its ``env_kwargs`` and the overrides
    merged in; for the residual policy without the env's residual option (the policy
    adds the expert), with it for ``residual="env"``."""
    card = policies.metadata(RESIDUAL)["env_kwargs"]
    env = policies.make_env(RESIDUAL)
    cfg = env.unwrapped.config
    assert env.spec.id == "RMPBalance-v0"
    assert cfg["obs_noise_std"] == card["obs_noise_std"]
    assert cfg["randomization"]["actuator_frac"] == card["randomization"]["actuator_frac"]
    assert cfg["reward"]["tilt_scale_deg"] == card["reward"]["tilt_scale_deg"]
    assert not cfg["residual"]["enabled"]
    assert policies.make_env(RESIDUAL, expert="env").unwrapped.config["residual"]["enabled"]
    venv = policies.make_env(RESIDUAL, num_envs=3, obs_noise_std=0.0, pushes={"probability": 0})
    assert venv.num_envs == 3 and venv.unwrapped.config["obs_noise_std"] == 0.0
    assert venv.unwrapped.config["pushes"]["impulse"] == card["pushes"]["impulse"]  # merged
    with pytest.raises(ValueError, match="second time"):
        policies.make_env(RESIDUAL, residual={"enabled": True})
    swing = policies.make_env("ppo_rmpswingup")
    assert swing.spec.id == "RMPSwingUp-v0"
    assert swing.unwrapped.config == rmp_gym.EnvConfig.preset("swing_up").to_dict()


@pytest.mark.parametrize("name", policies.available())
def test_shipped_policy_meets_its_benchmark_figure_on_the_plain_env(name: str) -> None:
    """On ``gymnasium.make_vec(env_id)`` with no options, ``EPISODES`` fresh episodes:
    the success rate's 95 % interval meets the benchmark's nominal one. (The residual
    policy scored 0 % here before it added its own expert term.)"""
    policy = policies.load(name)
    assert policy.env_id is not None
    row = benchmark_row(name, policy.env_id)
    env = gym.make_vec(policy.env_id, EPISODES, "vector_entry_point", autoreset_mode="disabled")
    obs, _ = env.reset(seed=SEED)
    alive = np.ones(EPISODES, dtype=bool)
    success = np.zeros(EPISODES, dtype=bool)
    while alive.any():
        obs, _, term, trunc, info = env.step(policy(obs))
        ended = alive & (term | trunc)
        success[ended] = info["is_success"][ended]
        alive &= ~ended
    k = int(success.sum())
    lo, hi = wilson(k, EPISODES)
    bench_lo, bench_hi = float(row["success_lo"]), float(row["success_hi"])
    print(f"{name}: {k}/{EPISODES} [{lo:.3f}, {hi:.3f}]; benchmark {float(row['success']):.3f}")
    assert lo <= bench_hi and bench_lo <= hi, (
        f"{name} on the plain {policy.env_id}: {k}/{EPISODES} successes, 95 % interval "
        f"[{lo:.3f}, {hi:.3f}], against the benchmark's [{bench_lo:.3f}, {bench_hi:.3f}]"
    )


def test_policy_side_expert_warns_on_another_task(residual: policies.ShippedPolicy) -> None:
    """Under other actuator limits (the benchmark's saturation condition) the policy's
    own expert term maps into the trained box, not the env's: ``check_env`` says so."""
    halved = gym.make("RMPBalance-v0", **rmp_gym.conditions.CONDITIONS["saturation"][1])
    obs, _ = halved.reset(seed=0)
    with pytest.warns(UserWarning, match="action"):
        residual.predict(obs, env=halved)
