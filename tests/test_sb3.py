"""stable-baselines3: PPO trains on the native RMPVecEnv under VecMonitor and
VecNormalize, evaluate_policy runs on PPO and on the Theorem 1 expert, infos follow
SB3's conventions, seeding reproduces, and SubprocVecEnv of Gymnasium envs works."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from conftest import start_method
from stable_baselines3 import PPO
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import (
    DummyVecEnv,
    SubprocVecEnv,
    VecEnv,
    VecMonitor,
    VecNormalize,
)

from rmp_gym import RMPBalanceVectorEnv, Theorem1Policy, physics
from rmp_gym.sb3 import RMPVecEnv

EPISODE = 1000


@pytest.fixture(scope="module")
def trained() -> tuple[PPO, VecNormalize]:
    venv = VecNormalize(VecMonitor(RMPVecEnv(num_envs=8, seed=0)))
    model = PPO(
        "MlpPolicy", venv, n_steps=64, batch_size=128, n_epochs=2, device="cpu", seed=0, verbose=0
    )
    model.learn(total_timesteps=2048)
    return model, venv


def test_ppo_trains(trained: tuple[PPO, VecNormalize]) -> None:
    model, venv = trained
    assert model.num_timesteps >= 2048
    assert len(model.ep_info_buffer) > 0  # VecMonitor saw episodes end
    assert all(np.isfinite(ep["r"]) and ep["l"] > 0 for ep in model.ep_info_buffer)
    assert venv.obs_rms.count > 2048  # VecNormalize was updated
    for p in model.policy.parameters():
        assert bool(p.detach().isfinite().all())
    obs = venv.reset()
    actions, _ = model.predict(obs, deterministic=True)
    assert actions.shape == (8, 7)
    assert np.all(np.abs(actions) <= 1.0)  # clipped into the Box


def test_evaluate_ppo(trained: tuple[PPO, VecNormalize]) -> None:
    model, venv = trained
    eval_env = VecNormalize(
        VecMonitor(RMPVecEnv(num_envs=4, seed=100, max_episode_steps=100)),
        training=False,
        norm_reward=False,
    )
    eval_env.obs_rms = venv.obs_rms.copy()
    rewards, lengths = evaluate_policy(
        model, eval_env, n_eval_episodes=4, warn=True, return_episode_rewards=True
    )
    assert len(rewards) == len(lengths) == 4
    # Episodes end at the 100-step limit at the latest, and each step's reward is in [0, 1].
    assert all(1 <= n <= 100 for n in lengths), lengths
    assert all(0.0 <= r <= n for r, n in zip(rewards, lengths, strict=True)), rewards


def test_evaluate_expert() -> None:
    env = VecMonitor(RMPVecEnv(num_envs=8, seed=1))
    rewards, lengths = evaluate_policy(
        Theorem1Policy(env), env, n_eval_episodes=8, return_episode_rewards=True
    )
    assert lengths == [EPISODE] * 8  # nobody fell
    mean = float(np.mean(rewards))
    print(f"\nTheorem1Policy mean episode reward: {mean:.1f} / {EPISODE}")
    assert mean > 0.8 * EPISODE


def test_expert_finds_config_through_wrappers() -> None:
    base = RMPVecEnv(num_envs=2, seed=0, gains={"k": 2.0})
    # Wrappers that leave the observations raw (VecNormalize only scaling rewards).
    wrapped = VecNormalize(VecMonitor(base), norm_obs=False)
    assert Theorem1Policy(wrapped).config == base.config
    assert Theorem1Policy(wrapped).gains["k"] == 2.0


@pytest.mark.parametrize("full", [False, True])
def test_infos(full: bool) -> None:
    venv = RMPVecEnv(num_envs=16, seed=4, max_episode_steps=25, full_infos=full)
    expert = Theorem1Policy(venv)
    obs: Any = venv.reset()
    assert len(venv.reset_infos) == 16
    rng = np.random.default_rng(0)
    wild = np.zeros(16, dtype=bool)
    wild[8:] = True  # these envs act at random, and fall or hit a limit
    seen_truncated = seen_terminated = 0
    for t in range(60):
        actions = expert(obs)
        actions[wild] = rng.uniform(-1, 1, (8, 7)).astype(np.float32)
        obs, rewards, dones, infos = venv.step(actions)
        assert obs.shape == (16, 32) and rewards.shape == (16,) and dones.dtype == bool
        assert len(infos) == 16
        arrays = venv.step_infos
        for i, info in enumerate(infos):
            assert isinstance(info, dict)
            if not dones[i]:
                assert "terminal_observation" not in info
                assert arrays["reason"][i] == ""
                if not full:
                    assert info == {}
                    continue
                assert info["TimeLimit.truncated"] is False
                assert info["reason"] == ""
                assert info["tilt_deg"] == arrays["tilt_deg"][i]
                continue
            assert {"tilt_deg", "lyapunov", "energy", "is_success", "reason"} <= info.keys()
            assert isinstance(info["is_success"], bool)
            # An ended env's info is about its final state, as step_infos' final_*.
            for key in ("tilt_deg", "lyapunov", "energy", "is_success", "reason"):
                assert info[key] == arrays["final_" + key][i], key
            terminal = info["terminal_observation"]
            assert terminal.shape == (32,) and terminal.dtype == np.float32
            assert not np.array_equal(terminal, obs[i])  # obs is the next episode's
            if info["TimeLimit.truncated"]:
                seen_truncated += 1
                assert info["reason"] == ""
                assert wild[i] or (t + 1) % 25 == 0
            else:
                seen_terminated += 1
                assert info["reason"] in {"fell", "leg_limit", "mass_limit", "velocity_limit"}
                assert wild[i]
    assert seen_truncated >= 8 and seen_terminated >= 8


def test_step_infos_are_a_list_of_own_dicts() -> None:
    """The lazy list keeps SB3's contract: a list of num_envs dicts, one per env, and
    what is written into one stays there (VecNormalize rewrites terminal observations)."""
    import copy
    import json
    import pickle

    venv = RMPVecEnv(num_envs=4, seed=0, max_episode_steps=3)
    venv.reset()
    zero = np.zeros((4, 7), dtype=np.float32)
    _, _, dones, infos = venv.step(zero)
    assert isinstance(infos, list) and len(infos) == 4 and not dones.any()
    assert all(type(d) is dict and d == {} for d in infos)
    assert len({id(d) for d in infos}) == 4  # each env its own dict
    infos[1]["mine"] = 1
    assert infos[1] == {"mine": 1} and infos[-3] is infos[1] and infos[0] == {}
    assert [d.get("mine") for d in infos[1:3]] == [1, None]
    assert json.loads(json.dumps(infos)) == [{}, {"mine": 1}, {}, {}]
    for other in (copy.copy(infos), copy.deepcopy(infos), pickle.loads(pickle.dumps(infos))):
        assert other == [{}, {"mine": 1}, {}, {}] and type(other[0]) is dict
    assert (infos + [{}])[4] == {} and len(infos * 2) == 8  # noqa: RUF005
    venv.step(zero)
    _, _, dones, infos = venv.step(zero)
    assert dones.all()  # the 3-step limit
    for info in list(infos[:]):
        assert info["TimeLimit.truncated"] is True and info["terminal_observation"].shape == (32,)


def _learn_with(full: bool) -> tuple[PPO, Any]:
    from stable_baselines3.common.callbacks import EvalCallback

    kw = {"max_episode_steps": 16, "full_infos": full}
    venv = VecNormalize(VecMonitor(RMPVecEnv(num_envs=4, seed=0, **kw)))
    eval_env = VecNormalize(
        VecMonitor(RMPVecEnv(num_envs=2, seed=9, **kw)), training=False, norm_reward=False
    )
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, device="cpu", seed=0)
    cb = EvalCallback(eval_env, n_eval_episodes=2, eval_freq=32, verbose=0)
    model.learn(total_timesteps=256, callback=cb)
    return model, cb


def test_lean_infos_train_as_full_ones() -> None:
    """VecMonitor, VecNormalize, PPO's episode and success buffers and EvalCallback see the
    same with the lean infos as with a full dict per env, and the same weights result."""
    lean, lean_cb = _learn_with(False)
    full, full_cb = _learn_with(True)
    assert len(lean.ep_info_buffer) >= 256 // 16
    assert all(1 <= ep["l"] <= 16 for ep in lean.ep_info_buffer)
    assert len(lean.ep_success_buffer) == len(lean.ep_info_buffer)
    strip = [{k: ep[k] for k in ("r", "l")} for ep in lean.ep_info_buffer]
    assert strip == [{k: ep[k] for k in ("r", "l")} for ep in full.ep_info_buffer]
    assert list(lean.ep_success_buffer) == list(full.ep_success_buffer)
    assert lean_cb.evaluations_length == full_cb.evaluations_length
    assert len(lean_cb._is_success_buffer) == 2
    for a, b in zip(lean.policy.parameters(), full.policy.parameters(), strict=True):
        assert bool((a == b).all())


def test_is_success_of_the_final_state() -> None:
    """When an episode ends, is_success describes its final state."""
    venv = RMPVecEnv(num_envs=4, seed=0, max_episode_steps=EPISODE)
    expert = Theorem1Policy(venv)
    obs: Any = venv.reset()
    for _ in range(EPISODE):
        obs, _, dones, infos = venv.step(expert(obs))
    assert dones.all()
    for i, info in enumerate(infos):
        assert info["TimeLimit.truncated"] and info["is_success"]
        assert info["tilt_deg"] < 2.0
        # obs and states() are the next episode's; the info is not about them.
        assert info["tilt_deg"] != physics.tilt_deg(venv.states()[i])


def test_seed_then_reset_is_reproducible() -> None:
    venv = RMPVecEnv(num_envs=4, obs_noise_std=0.01)
    assert venv.seed(21) == [21, 22, 23, 24]
    first = venv.reset()
    for _ in range(5):
        venv.step(np.zeros((4, 7), dtype=np.float32))
    assert not np.array_equal(venv.reset(), first)  # no seed queued: a new episode
    venv.seed(21)
    np.testing.assert_array_equal(venv.reset(), first)
    # The same episodes as Gymnasium's seeding, and as the constructor's seed.
    gym_obs, _ = RMPBalanceVectorEnv(4, obs_noise_std=0.01).reset(seed=21)
    np.testing.assert_array_equal(first, gym_obs)
    np.testing.assert_array_equal(RMPVecEnv(4, seed=21, obs_noise_std=0.01).reset(), first)


def test_vecenv_protocol() -> None:
    venv = RMPVecEnv(num_envs=3, seed=0)
    assert isinstance(venv, VecEnv)
    assert venv.get_attr("render_mode") == [None, None, None]
    assert venv.env_is_wrapped(gym.Wrapper) == [False] * 3
    assert venv.get_images() == [None] * 3
    venv.reset()
    obs, *_ = venv.step(np.zeros((3, 7), dtype=np.float32))
    assert obs.shape == (3, 32)
    with pytest.raises(ValueError, match="actions"):
        venv.step(np.zeros((2, 7), dtype=np.float32))
    venv.close()


def _make_env(max_episode_steps: int) -> Any:
    return lambda: gym.make("rmp_gym:RMPBalance-v0", max_episode_steps=max_episode_steps)


def test_subproc_vec_env_of_gymnasium_envs() -> None:
    n, steps = 2, 30
    sub = SubprocVecEnv([_make_env(12)] * n, start_method=start_method())
    try:
        dummy = DummyVecEnv([_make_env(12)] * n)
        native = RMPVecEnv(num_envs=n, seed=5, max_episode_steps=12)
        for venv in (sub, dummy):
            venv.seed(5)
        obs = [v.reset() for v in (sub, dummy, native)]
        for o in obs[1:]:
            np.testing.assert_array_equal(o, obs[0])
        expert = Theorem1Policy(native)
        n_done = 0
        for _ in range(steps):
            actions = expert(obs[0])
            out = [v.step(actions) for v in (sub, dummy, native)]
            for o, r, d, infos in out[1:]:
                np.testing.assert_array_equal(o, out[0][0])
                np.testing.assert_array_equal(r, out[0][1])
                np.testing.assert_array_equal(d, out[0][2])
                for i in np.flatnonzero(d):
                    np.testing.assert_array_equal(
                        infos[i]["terminal_observation"], out[0][3][i]["terminal_observation"]
                    )
                    assert infos[i]["TimeLimit.truncated"] == out[0][3][i]["TimeLimit.truncated"]
            obs = [o for o, *_ in out]
            n_done += int(out[0][2].sum())
        assert n_done == n * (steps // 12)
    finally:
        sub.close()


def test_set_options_state_starts_that_env_from_it() -> None:
    from rmp_gym import physics

    venv = RMPVecEnv(num_envs=3, seed=0)
    x0 = physics.paper_initial_state()
    venv.set_options([{}, {"state": x0}, {}])
    obs = venv.reset()
    np.testing.assert_allclose(venv.states()[1], x0.to_array())
    assert abs(venv.reset_infos[1]["tilt_deg"] - physics.tilt_deg(x0)) < 1e-12
    np.testing.assert_array_equal(obs[0], RMPVecEnv(num_envs=3, seed=0).reset()[0])
    with pytest.raises(ValueError, match="indices"):
        venv.set_attr("render_mode", None, indices=[0])
