"""The envs' Python-facing contracts, as Gymnasium and SB3 define them (issue 12, bugs
1–8): render rate, a faithful and read-only configuration with a real ``set_config``,
the expert on every kind of vector env, the per-env attribute contract, reward dtype,
the fixed proof masses' free actions, and the expert refusing normalised observations."""

from __future__ import annotations

import copy
import pickle
import re
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AsyncVectorEnv, SyncVectorEnv
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor, VecNormalize

import rmp_gym
from rmp_gym import RMPBalanceEnv, RMPBalanceVectorEnv, Theorem1Policy
from rmp_gym.envs.common import EpisodeDurationWarning
from rmp_gym.sb3 import RMPVecEnv

ENV_ID = "RMPBalance-v0"


def _rollout_length(env: Any, seed: int, limit: int) -> int:
    """Steps until the episode ends under the expert (``limit`` + 1 if it does not)."""
    expert = Theorem1Policy(env)
    obs, _ = env.reset(seed=seed)
    for t in range(1, limit + 1):
        obs, _, terminated, truncated, _ = env.step(expert(obs))
        assert not terminated
        if truncated:
            return t
    return limit + 1


# -- 1: render_fps ------------------------------------------------------------------------


@pytest.mark.parametrize(("dt", "fps"), [(0.02, 50), (0.01, 100), (0.04, 25), (0.03, 1 / 0.03)])
def test_render_fps_follows_dt(dt: float, fps: float) -> None:
    """One frame per control step: a simulated second is a second of video."""
    with warnings.catch_warnings():
        # dt alone changes the episode's duration, which is not what this is about.
        warnings.simplefilter("ignore", EpisodeDurationWarning)
        envs = [
            RMPBalanceEnv(dt=dt),
            gym.make(ENV_ID, dt=dt),
            RMPBalanceVectorEnv(2, dt=dt),
            gym.make_vec(ENV_ID, num_envs=2, dt=dt),
            RMPVecEnv(2, dt=dt),
        ]
    for env in envs:
        assert env.metadata["render_fps"] == pytest.approx(fps, rel=1e-12), type(env)
    # The class default is untouched by an instance's dt.
    assert RMPBalanceEnv.metadata["render_fps"] == 50


# -- 2: a faithful, round-trippable configuration -----------------------------------------


def _configs() -> list[Any]:
    return [
        RMPBalanceEnv().config,
        gym.make(ENV_ID).unwrapped.config,
        RMPBalanceVectorEnv(2).config,
        gym.make_vec(ENV_ID, num_envs=2).config,
        RMPVecEnv(2).config,
    ]


def test_reported_config_rebuilds_the_task() -> None:
    default = rmp_gym.EnvConfig().to_dict()
    for cfg in _configs():
        assert cfg["max_episode_steps"] == 1000
        assert copy.deepcopy(cfg) == default
        assert RMPVecEnv(2, **cfg).config == cfg
        assert RMPBalanceEnv(**cfg).config == cfg
        assert RMPBalanceVectorEnv(2, **cfg).config == cfg
    custom = RMPBalanceEnv(max_episode_steps=30, start={"max_tilt_deg": 5.0}).config
    assert RMPVecEnv(2, **custom).config == custom


def test_env_made_directly_truncates_as_documented() -> None:
    assert _rollout_length(RMPBalanceEnv(), seed=0, limit=1001) == 1000
    assert _rollout_length(RMPBalanceEnv(max_episode_steps=40), seed=0, limit=100) == 40
    # Rebuilt from the reported configuration: the same length.
    venv = RMPVecEnv(1, seed=0, **RMPBalanceEnv(max_episode_steps=40).config)
    expert = Theorem1Policy(venv)
    obs: Any = venv.reset()
    for t in range(1, 41):
        obs, _, dones, infos = venv.step(expert.predict(obs)[0])
        assert dones[0] == (t == 40)
    assert infos[0]["TimeLimit.truncated"]


def test_gymnasium_make_time_limit_is_obeyed_beyond_the_default() -> None:
    """Under ``gymnasium.make`` the TimeLimit truncates, also past the default 1000."""
    assert _rollout_length(gym.make(ENV_ID, max_episode_steps=1200), seed=1, limit=1201) == 1200
    assert _rollout_length(gym.make(ENV_ID), seed=1, limit=1001) == 1000


def test_assigning_spec_changes_nothing_until_the_next_reset() -> None:
    """``gymnasium.make`` sets ``spec``; setting it is no reconfiguration of the core. From
    the next reset the outer TimeLimit owns truncation, and without ``spec`` (an env made
    directly, or its spec taken away) the env truncates itself again."""
    env = RMPBalanceEnv(max_episode_steps=30)
    env.reset(seed=1)
    before = env._core.snapshot()
    env.spec = gym.spec(ENV_ID)
    assert env._core.snapshot() == before
    assert _rollout_length(env, seed=1, limit=40) == 41  # not truncated: a TimeLimit would
    env.spec = None
    assert _rollout_length(env, seed=1, limit=40) == 30


@pytest.mark.parametrize("reset_first", [False, True])
def test_a_made_env_pickles_before_and_after_its_first_reset(reset_first: bool) -> None:
    """The core learns who truncates at a reset: a pickle taken before it and one taken
    after both restore, and both leave truncation to the TimeLimit."""
    env = gym.make(ENV_ID, max_episode_steps=1200).unwrapped
    if reset_first:
        env.reset(seed=3)
    restored = pickle.loads(pickle.dumps(env))
    assert restored.config == env.config
    assert _rollout_length(gym.wrappers.TimeLimit(restored, 1200), seed=1, limit=1201) == 1200


# -- 3: the expert on Gymnasium's vector envs ---------------------------------------------


@pytest.mark.parametrize("kind", [SyncVectorEnv, AsyncVectorEnv])
def test_expert_on_gymnasium_vector_envs(kind: type) -> None:
    venv = kind([lambda: gym.make(ENV_ID, gains={"k": 3.0})] * 2)
    try:
        expert = Theorem1Policy(venv)
        assert expert.gains["k"] == 3.0
        obs, _ = venv.reset(seed=5)
        actions, _ = expert.predict(obs)
        np.testing.assert_array_equal(actions, Theorem1Policy(RMPBalanceEnv(gains={"k": 3.0}))(obs))
    finally:
        venv.close()


def test_expert_refuses_vector_envs_of_different_tasks() -> None:
    venv = SyncVectorEnv([lambda: gym.make(ENV_ID), lambda: gym.make(ENV_ID, gains={"k": 3.0})])
    with pytest.raises(ValueError, match="different tasks"):
        Theorem1Policy(venv)


def test_expert_on_sb3_vec_envs_of_single_envs() -> None:
    venv = DummyVecEnv([lambda: gym.make(ENV_ID)] * 2)
    assert Theorem1Policy(venv).config == RMPBalanceEnv().config


# -- 4: read-only config, set_config applied at the next reset ----------------------------


@pytest.mark.parametrize(
    "edit",
    [
        lambda c: c["start"].__setitem__("max_tilt_deg", 1.0),
        lambda c: c["gains"].__setitem__("k", 1000.0),
        lambda c: c.__setitem__("dt", 0.01),
        lambda c: c.update(dt=0.01),
        lambda c: c["params"]["j_l0"][0].__setitem__(0, 1.0),
        lambda c: c["gains"]["a"].append(1.0),
        lambda c: c.pop("dt"),
    ],
)
def test_reported_config_is_read_only(edit: Any) -> None:
    for env in (gym.make(ENV_ID).unwrapped, RMPBalanceVectorEnv(2), RMPVecEnv(2)):
        before = copy.deepcopy(env.config)
        with pytest.raises(TypeError, match="read-only"):
            edit(env.config)
        assert env.config == before
        # A deep copy is an editable plain dict.
        mine = copy.deepcopy(env.config)
        mine["start"]["max_tilt_deg"] = 1.0
        assert env.config["start"]["max_tilt_deg"] == before["start"]["max_tilt_deg"]


def test_set_config_start_applies_at_the_next_reset() -> None:
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    env.unwrapped.set_config(start={"max_tilt_deg": 1.0})
    assert env.unwrapped.config["start"]["max_tilt_deg"] == 1.0
    for seed in range(20):
        _, info = env.reset(seed=seed)
        assert info["tilt_deg"] <= 1.0 + 1e-9


def test_set_config_dynamics_wait_for_the_next_reset() -> None:
    env = gym.make(ENV_ID)
    obs, _ = env.reset(seed=0)
    twin = copy.deepcopy(env)
    env.unwrapped.set_config(gains={"k": 5.0}, obs_noise_std=0.01)
    # Nothing changes in the episode under way, nor for the expert built now.
    assert env.unwrapped.config["gains"]["k"] != 5.0
    assert env.unwrapped.pending_config["gains"]["k"] == 5.0
    assert Theorem1Policy(env).gains["k"] != 5.0
    a = np.full(7, 0.1, np.float32)
    for _ in range(3):
        out, ref = env.step(a), twin.step(a)
        np.testing.assert_array_equal(out[0], ref[0])
        assert out[1] == ref[1]
    obs, _ = env.reset(seed=1)
    assert env.unwrapped.pending_config is None
    assert env.unwrapped.config["gains"]["k"] == 5.0
    assert Theorem1Policy(env).gains["k"] == 5.0
    # The noise is on: the observation differs from the noiseless twin's.
    ref, _ = twin.reset(seed=1)
    assert not np.array_equal(obs, ref)


def test_set_config_through_call_and_env_method() -> None:
    native = gym.make_vec(ENV_ID, num_envs=3)
    native.reset(seed=0)
    assert native.call("set_config", start={"max_tilt_deg": 2.0}) == (None, None, None)
    sync = SyncVectorEnv([lambda: gym.make(ENV_ID)] * 3)
    sync.call("set_config", start={"max_tilt_deg": 2.0})
    sb3 = VecMonitor(RMPVecEnv(3, seed=0, max_episode_steps=5))
    sb3.reset()
    sb3.env_method("set_config", start={"max_tilt_deg": 2.0})
    assert sb3.get_attr("config")[0]["start"]["max_tilt_deg"] == 2.0
    # Autoresets start the new episodes under the new start distribution.
    tilts = []
    for _ in range(5):
        _, _, dones, _ = sb3.step(np.zeros((3, 7), np.float32))
    assert dones.all()
    tilts = [physics_tilt(x) for x in sb3.unwrapped.states()]
    assert max(tilts) <= 2.0 + 1e-9
    for venv in (native, sync):
        _, info = venv.reset(seed=1)
        assert info["tilt_deg"].max() <= 2.0 + 1e-9


def physics_tilt(x: np.ndarray) -> float:
    from rmp_gym import physics

    return physics.tilt_deg(x)


def _assert_unchanged(env: Any, call: Any, exc: type[Exception], field: str) -> None:
    snapshot = env._core.snapshot()
    config = copy.deepcopy(env.config)
    pending = env.pending_config
    with pytest.raises(exc, match=re.escape(field)):
        call()
    assert env._core.snapshot() == snapshot
    assert env.config == config
    assert env.pending_config == pending


def test_set_config_rejects_bad_changes_without_change() -> None:
    for env in (gym.make(ENV_ID).unwrapped, RMPBalanceVectorEnv(2), RMPVecEnv(2)):
        _assert_unchanged(env, lambda e=env: e.set_config(dt=-1.0), ValueError, "dt")
        _assert_unchanged(env, lambda e=env: e.set_config(start=[1]), TypeError, "start")
        _assert_unchanged(env, lambda e=env: e.set_config(start={"tilt": 3}), ValueError, "tilt")
        _assert_unchanged(
            env,
            lambda e=env: e.set_config(params={"rho_max": 1.2}),
            ValueError,
            "params.rho_max",
        )  # the observation bounds would change
    made = gym.make(ENV_ID).unwrapped
    _assert_unchanged(
        made, lambda: made.set_config(max_episode_steps=5), ValueError, "max_episode_steps"
    )


# -- 5: the per-env contract --------------------------------------------------------------


def test_sb3_per_env_contract() -> None:
    venv = RMPVecEnv(3, seed=0)
    venv.reset()
    states = venv.states()
    got = venv.env_method("states", indices=[1])
    assert len(got) == 1
    np.testing.assert_array_equal(got[0], states[1:2])
    np.testing.assert_array_equal(venv.get_attr("state", indices=2)[0], states[2])
    # An attribute of env 0 only, as setattr on a DummyVecEnv's env 0.
    venv.set_attr("level", 3, indices=[0])
    assert venv.get_attr("level", indices=[0]) == [3]
    with pytest.raises(AttributeError):
        venv.get_attr("level", indices=[1])
    venv.set_attr("level", 4)
    assert venv.get_attr("level") == [4, 4, 4]
    # Attributes and methods of the whole batch: for all envs at once, or refused.
    venv.set_attr("threads", 2)
    assert venv.get_attr("threads") == [2, 2, 2]
    with pytest.raises(ValueError, match="indices"):
        venv.set_attr("threads", 1, indices=[0])
    with pytest.raises(ValueError, match="indices"):
        venv.env_method("set_config", indices=[0], start={"max_tilt_deg": 1.0})
    assert venv.get_attr("threads") == [2, 2, 2]
    with pytest.raises(ValueError, match="indices"):
        venv.get_attr("state", indices=[3])
    # As DummyVecEnv of single envs answers.
    dummy = DummyVecEnv([lambda: RMPBalanceEnv()] * 3)
    assert len(dummy.env_method("states", indices=[1])) == 1
    assert dummy.env_method("states", indices=[1])[0].shape == got[0].shape


def test_native_vector_env_get_set_call_like_sync() -> None:
    native = RMPBalanceVectorEnv(3)
    sync = SyncVectorEnv([lambda: gym.make(ENV_ID)] * 3)
    native.reset(seed=4)
    sync.reset(seed=4)
    for a, b in zip(native.get_attr("state"), sync.get_attr("state"), strict=True):
        np.testing.assert_array_equal(a, b)
    for a, b in zip(native.call("states"), sync.call("states"), strict=True):
        np.testing.assert_array_equal(a, b)
    assert native.get_attr("config") == sync.get_attr("config")
    native.set_attr("level", [1, 2, 3])
    sync.set_attr("level", [1, 2, 3])
    assert native.get_attr("level") == sync.get_attr("level") == (1, 2, 3)
    native.set_attr("threads", 2)
    assert native.get_attr("threads") == (2, 2, 2)
    with pytest.raises(ValueError, match="threads"):
        native.set_attr("threads", [1, 2, 2])
    with pytest.raises(ValueError, match="values"):
        native.set_attr("level", [1, 2])


# -- 6: reward dtype ----------------------------------------------------------------------


def test_vector_rewards_are_float64_like_sync() -> None:
    a = np.full((2, 7), 0.1, np.float32)
    sync = SyncVectorEnv([lambda: gym.make(ENV_ID)] * 2)
    native = gym.make_vec(ENV_ID, num_envs=2)
    sync.reset(seed=0)
    native.reset(seed=0)
    r_sync = sync.step(a)[1]
    r_native = native.step(a)[1]
    assert r_sync.dtype == r_native.dtype == np.float64
    np.testing.assert_array_equal(r_native, r_sync)
    sb3 = RMPVecEnv(2, seed=0)
    sb3.reset()
    r_sb3 = sb3.step(a)[1]
    assert r_sb3.dtype == np.float64
    np.testing.assert_array_equal(r_sb3, r_sync)


# -- 7: the fixed proof masses' forces cost nothing ---------------------------------------


def test_fixed_masses_u_s_actions_cost_nothing() -> None:
    def rewards(model: str, u_s: float) -> np.ndarray:
        venv = RMPBalanceVectorEnv(2, model=model)
        venv.reset(seed=7)
        a = np.zeros((2, 7), np.float32)
        a[:, 1:4] = 0.3
        a[:, 4:] = u_s
        return venv.step(a)[1]

    np.testing.assert_array_equal(rewards("fixed_masses", 1.0), rewards("fixed_masses", 0.0))
    # In the full model they cost their share of the effort term: 0.15 · 3/7.
    full = rewards("full", 0.0) - rewards("full", 1.0)
    assert np.all(full > 0.15 * 3 / 7 - 1e-3)


# -- 8: the expert refuses observations a wrapper changed ---------------------------------


@pytest.mark.parametrize(
    "make",
    [
        lambda: VecNormalize(RMPVecEnv(2, seed=0)),
        lambda: VecNormalize(VecMonitor(RMPVecEnv(2, seed=0))),
        lambda: VecNormalize(DummyVecEnv([lambda: gym.make(ENV_ID)])),
        lambda: DummyVecEnv([lambda: gym.wrappers.NormalizeObservation(gym.make(ENV_ID))]),
        lambda: gym.wrappers.NormalizeObservation(gym.make(ENV_ID)),
        lambda: gym.wrappers.TransformObservation(gym.make(ENV_ID), lambda o: 2 * o, None),
        lambda: gym.wrappers.vector.NormalizeObservation(gym.make_vec(ENV_ID, num_envs=2)),
        lambda: SyncVectorEnv([lambda: gym.wrappers.NormalizeObservation(gym.make(ENV_ID))]),
    ],
)
def test_expert_refuses_changed_observations(make: Any) -> None:
    with pytest.raises(ValueError, match="raw"):
        Theorem1Policy(make())


def test_expert_accepts_wrappers_that_keep_observations() -> None:
    for env in (
        VecNormalize(RMPVecEnv(2, seed=0), norm_obs=False),
        VecMonitor(RMPVecEnv(2, seed=0)),
        gym.wrappers.RecordEpisodeStatistics(gym.make(ENV_ID)),
        gym.wrappers.vector.RecordEpisodeStatistics(gym.make_vec(ENV_ID, num_envs=2)),
    ):
        assert Theorem1Policy(env).config == RMPBalanceEnv().config
