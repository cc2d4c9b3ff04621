"""The native vector env against Gymnasium's SyncVectorEnv over single envs, in every
autoreset mode: the same seeds give exactly the same run, episode ends included."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

from rmp_gym import RMPBalanceVectorEnv, _rmp_gym

N_ENVS = 8
MAX_STEPS = 30
N_STEPS = 240
SEED = 2024


def _pair(mode: AutoresetMode) -> tuple[RMPBalanceVectorEnv, SyncVectorEnv]:
    ours = RMPBalanceVectorEnv(num_envs=N_ENVS, autoreset_mode=mode, max_episode_steps=MAX_STEPS)
    ref = SyncVectorEnv(
        [lambda: gym.make("RMPBalance-v0", max_episode_steps=MAX_STEPS)] * N_ENVS,
        autoreset_mode=mode,
    )
    return ours, ref


def _assert_infos_equal(ours: dict[str, Any], ref: dict[str, Any], keys: tuple[str, ...]) -> None:
    """Equal masks ``_key``, and equal values where the mask is set (elsewhere the
    fill values differ: SyncVectorEnv leaves ``None`` in object arrays)."""
    for key in keys:
        mask = ref["_" + key]
        np.testing.assert_array_equal(ours["_" + key], mask, err_msg="_" + key)
        np.testing.assert_array_equal(ours[key][mask], ref[key][mask], err_msg=key)


INFO_KEYS = _rmp_gym.INFO_KEYS


@pytest.mark.parametrize("mode", list(AutoresetMode), ids=lambda m: m.name)
def test_matches_sync_vector_env(mode: AutoresetMode) -> None:
    ours, ref = _pair(mode)
    obs, info = ours.reset(seed=SEED)
    obs_ref, info_ref = ref.reset(seed=SEED)
    np.testing.assert_array_equal(obs, obs_ref)
    _assert_infos_equal(info, info_ref, INFO_KEYS)

    rng = np.random.default_rng(SEED)
    n_terminated = n_truncated = n_finals = n_resets = 0
    for t in range(N_STEPS):
        actions = rng.uniform(-1.0, 1.0, (N_ENVS, 7)).astype(np.float32)
        obs, reward, terminated, truncated, info = ours.step(actions)
        obs_r, reward_r, terminated_r, truncated_r, info_r = ref.step(actions)
        msg = f"step {t}"
        np.testing.assert_array_equal(obs, obs_r, err_msg=msg)
        np.testing.assert_array_equal(reward, reward_r, err_msg=msg)
        np.testing.assert_array_equal(terminated, terminated_r, err_msg=msg)
        np.testing.assert_array_equal(truncated, truncated_r, err_msg=msg)
        _assert_infos_equal(info, info_r, INFO_KEYS)
        n_terminated += int(terminated.sum())
        n_truncated += int(truncated.sum())

        if mode == AutoresetMode.SAME_STEP:
            assert ("final_obs" in info) == ("final_obs" in info_r), msg
            if "final_obs" in info:
                mask = info["_final_obs"]
                np.testing.assert_array_equal(mask, info_r["_final_obs"], err_msg=msg)
                np.testing.assert_array_equal(mask, terminated | truncated, err_msg=msg)
                for i in np.flatnonzero(mask):
                    np.testing.assert_array_equal(
                        info["final_obs"][i], info_r["final_obs"][i], err_msg=msg
                    )
                _assert_infos_equal(info["final_info"], info_r["final_info"], INFO_KEYS)
                n_finals += int(mask.sum())
        elif mode == AutoresetMode.DISABLED:
            done = terminated | truncated
            if done.any():
                obs, info = ours.reset(options={"reset_mask": done.copy()})
                obs_r, info_r = ref.reset(options={"reset_mask": done.copy()})
                np.testing.assert_array_equal(obs, obs_r, err_msg=msg)
                for key in INFO_KEYS:
                    # SyncVectorEnv reports only the reset envs' infos.
                    np.testing.assert_array_equal(info[key][done], info_r[key][done], err_msg=key)
                n_resets += int(done.sum())
        elif mode == AutoresetMode.NEXT_STEP:
            n_resets += int((reward == 0).sum())

    # The run covered both kinds of episode end, several times.
    assert n_terminated >= 5, n_terminated
    assert n_truncated >= 3, n_truncated
    if mode == AutoresetMode.SAME_STEP:
        # Every end had its final observation (an episode both terminated and
        # truncated counts once).
        assert n_finals >= max(n_terminated, n_truncated)
    if mode == AutoresetMode.DISABLED:
        assert n_resets >= n_terminated


def test_next_step_reset_step() -> None:
    """NEXT_STEP: the step after an end ignores its action, resets, and reports
    reward 0 with both flags down (Gymnasium's convention)."""
    ours, _ = _pair(AutoresetMode.NEXT_STEP)
    ours.reset(seed=SEED)
    rng = np.random.default_rng(0)
    ended = np.zeros(N_ENVS, dtype=bool)
    for _ in range(N_STEPS):
        actions = rng.uniform(-1.0, 1.0, (N_ENVS, 7)).astype(np.float32)
        _, reward, terminated, truncated, _ = ours.step(actions)
        if ended.any():
            np.testing.assert_array_equal(reward[ended], 0.0)
            assert not terminated[ended].any() and not truncated[ended].any()
            np.testing.assert_array_equal(ours._core.episode_steps()[ended], 0)
        ended = terminated | truncated


def test_truncated_also_when_terminated_at_the_limit() -> None:
    """An episode that terminates on its last allowed step is both terminated and
    truncated, as Gymnasium's TimeLimit reports it for the single env."""
    ours = RMPBalanceVectorEnv(
        num_envs=64, autoreset_mode=AutoresetMode.DISABLED, max_episode_steps=MAX_STEPS
    )
    ours.reset(seed=0)
    rng = np.random.default_rng(1)
    both = 0
    for _ in range(4 * MAX_STEPS):
        steps = ours._core.episode_steps()
        _, _, terminated, truncated, _ = ours.step(rng.uniform(-1, 1, (64, 7)).astype(np.float32))
        at_limit = steps + 1 >= MAX_STEPS
        np.testing.assert_array_equal(truncated, at_limit)
        both += int((terminated & truncated).sum())
        done = terminated | truncated
        if done.any():
            ours.reset(options={"reset_mask": done})
    assert both > 0


def test_reset_mask_validation() -> None:
    ours, _ = _pair(AutoresetMode.DISABLED)
    ours.reset(seed=0)
    with pytest.raises(ValueError, match="reset_mask"):
        ours.reset(options={"reset_mask": np.ones(N_ENVS + 1, dtype=bool)})
    with pytest.raises(ValueError, match="reset_mask"):
        ours.reset(options={"reset_mask": np.ones(N_ENVS, dtype=int)})
