"""``info["reward_terms"]``: the reward's terms, which sum to it, recomputed here from the
state and the action with NumPy (an independent computation of the formula in the env's
docstring), in the single env, the native vector env (Gymnasium's nested layout, against
``SyncVectorEnv``) and SB3's ``RMPVecEnv``."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

from rmp_gym import RMPBalanceEnv, RMPBalanceVectorEnv
from rmp_gym.physics import STATE_SLICES

NAMES = ["alive", "tilt", "rho", "s", "velocity", "effort", "action_rate", "success"]
# The reward is rounded to float32; the terms are the float64 values it was rounded from.
F32_HALF_ULP = 2.0**-24


def numpy_terms(
    config: Any, x: np.ndarray, action: np.ndarray, prev: np.ndarray | None = None
) -> dict[str, float]:
    """The terms of the env's reward for state ``x`` after the step and the action
    (``prev``: the episode's previous action, ``None`` at its first step)."""
    w, t = config["reward"], config["targets"]
    f = {k: x[v] for k, v in STATE_SLICES.items()}
    r_l = f["r_l"].reshape(3, 3)
    tilt = np.arctan2(np.hypot(r_l[0, 2], r_l[1, 2]), -r_l[2, 2])
    rho, rho_dot = f["rho"][0], f["rho_dot"][0]
    omega_l, omega_pl, s, s_dot = f["omega_l"], f["omega_pl"], f["s"], f["s_dot"]
    a = np.clip(action.astype(np.float64), -1.0, 1.0)
    rate = 0.0
    if prev is not None:
        d = a - np.clip(prev.astype(np.float64), -1.0, 1.0)
        rate = -w["action_rate"] * min(1.0, float(d @ d) / 7)
    if config["model"] == "fixed_masses":
        a = a[:4]
    motion = (rho_dot / 0.5) ** 2 + omega_l @ omega_l + omega_pl @ omega_pl / 4 + 4 * s_dot @ s_dot
    ds = np.sum((s - np.asarray(t["s_e"])) ** 2) / w["s_scale"] ** 2
    crit = config["success"]
    balanced = (
        np.degrees(tilt) <= crit["tilt_deg"]
        and np.linalg.norm(omega_l) <= crit["omega_l"]
        and abs(rho - t["rho_e"]) <= crit["rho_error"]
    )
    return {
        "alive": 1.0,
        "tilt": -w["tilt"] * min(1.0, tilt / (np.pi / 2)),
        "rho": -w["rho"] * min(1.0, ((rho - t["rho_e"]) / w["rho_scale"]) ** 2),
        "s": -w["s"] * min(1.0, ds),
        "velocity": -w["velocity"] * min(1.0, motion),
        "effort": -w["effort"] * min(1.0, float(a @ a) / 7),
        "action_rate": rate,
        "success": 0.0 if balanced else -w["success"],
    }


@pytest.mark.parametrize("model", ["full", "fixed_masses", "two_dof_ankle"])
def test_single_env_terms_sum_to_reward(model: str) -> None:
    env = RMPBalanceEnv(
        model=model, reward={"tilt": 0.25, "effort": 0.25, "action_rate": 0.1, "success": 0.05}
    )
    _, info = env.reset(seed=3)
    prev = None
    assert info["reward_terms"] == dict.fromkeys(NAMES, 0.0)
    rng = np.random.default_rng(0)
    seen = 0
    for _ in range(200):
        action = rng.uniform(-1.3, 1.3, 7).astype(np.float32)
        _, reward, terminated, truncated, info = env.step(action)
        terms = info["reward_terms"]
        assert list(terms) == NAMES
        assert all(type(v) is float for v in terms.values())
        assert abs(sum(terms.values()) - reward) <= F32_HALF_ULP
        assert np.float32(sum(terms.values())) == np.float32(reward)
        want = numpy_terms(env.unwrapped.config, env.unwrapped.state, action, prev)
        for k in NAMES:
            assert terms[k] == pytest.approx(want[k], abs=1e-12, rel=1e-12), k
        assert all(terms[k] <= 0.0 for k in NAMES[1:])
        seen += 1
        prev = action
        if terminated or truncated:
            env.reset()
            prev = None
    assert seen == 200


def test_success_term_charges_the_steps_outside_the_success_set() -> None:
    """``reward.success``: −w at each step whose state fails the success test and 0 at one
    that passes it, so the expert, which settles, meets both; off, it is 0 throughout."""
    from rmp_gym import Theorem1Policy

    w = 0.3
    on = RMPBalanceVectorEnv(2, reward={"tilt": 0.2, "success": w}, autoreset_mode="disabled")
    off = RMPBalanceVectorEnv(2, reward={"tilt": 0.2}, autoreset_mode="disabled")
    expert = Theorem1Policy(on)
    obs, _ = on.reset(seed=4)
    off.reset(seed=4)
    seen = set()
    for _ in range(500):
        a = expert(obs)
        obs, r_on, *_, info = on.step(a)
        _, r_off, *_, info_off = off.step(a)
        want = np.where(info["is_success"], 0.0, -w)
        np.testing.assert_array_equal(info["reward_terms"]["success"], want)
        np.testing.assert_array_equal(info_off["reward_terms"]["success"], 0.0)
        np.testing.assert_allclose(r_on - r_off, want, atol=2 * F32_HALF_ULP)
        seen |= set(info["is_success"].tolist())
    assert seen == {False, True}


def test_fixed_masses_proof_mass_actions_cost_nothing() -> None:
    env = RMPBalanceEnv(model="fixed_masses")
    env.reset(seed=1)
    *_, info = env.step(np.array([0, 0, 0, 0, 1, 1, 1], dtype=np.float32))
    assert info["reward_terms"]["effort"] == 0.0


def _compare(ours: dict[str, Any], ref: dict[str, Any]) -> None:
    """Same keys, masks and masked values, nested dicts included."""
    assert set(ref) <= set(ours), set(ref) - set(ours)
    for key, value in ref.items():
        if key.startswith("_") or key in ("final_obs", "final_info"):
            continue  # final observations: see test_autoreset; final infos: compared apart
        mask = ref["_" + key]
        np.testing.assert_array_equal(ours["_" + key], mask, err_msg="_" + key)
        if isinstance(value, dict):
            _compare(ours[key], value)
        else:
            np.testing.assert_array_equal(ours[key][mask], value[mask], err_msg=key)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_env_layout_is_sync_vector_envs(mode: AutoresetMode) -> None:
    n = 4
    ours = RMPBalanceVectorEnv(num_envs=n, autoreset_mode=mode, max_episode_steps=15)
    ref = SyncVectorEnv(
        [lambda: gym.make("RMPBalance-v0", max_episode_steps=15)] * n, autoreset_mode=mode
    )
    _, info = ours.reset(seed=5)
    _, info_r = ref.reset(seed=5)
    _compare(info, info_r)
    rng = np.random.default_rng(1)
    finals = 0
    for _ in range(40):
        a = rng.uniform(-1, 1, (n, 7)).astype(np.float32)
        _, reward, _, _, info = ours.step(a)
        _, reward_r, _, _, info_r = ref.step(a)
        np.testing.assert_array_equal(reward, reward_r)
        _compare(info, info_r)
        if "final_info" in info_r:
            finals += 1
            _compare(info["final_info"], info_r["final_info"])
            done = info["_final_info"]
            total = np.sum([info["final_info"]["reward_terms"][k] for k in NAMES], axis=0)
            np.testing.assert_allclose(total[done], reward[done], rtol=0, atol=F32_HALF_ULP)
        else:
            total = np.sum([info["reward_terms"][k] for k in NAMES], axis=0)
            np.testing.assert_allclose(total, reward, rtol=0, atol=F32_HALF_ULP)
    if mode == AutoresetMode.SAME_STEP:
        assert finals >= 2


@pytest.mark.parametrize("full_infos", [False, True])
def test_sb3_infos_carry_the_terms_of_the_final_step(full_infos: bool) -> None:
    """An ended env's dict carries its final step's terms (every env's with
    ``full_infos``); ``step_infos`` has every env's, as arrays, either way."""
    pytest.importorskip("stable_baselines3")
    from rmp_gym.sb3 import RMPVecEnv

    n = 3
    venv = RMPVecEnv(num_envs=n, seed=2, max_episode_steps=10, full_infos=full_infos)
    venv.reset()
    assert all(i["reward_terms"] == dict.fromkeys(NAMES, 0.0) for i in venv.reset_infos)
    rng = np.random.default_rng(2)
    ended = 0
    for _ in range(25):
        _, reward, dones, infos = venv.step(rng.uniform(-1, 1, (n, 7)).astype(np.float32))
        columns = venv.step_infos
        for i, info in enumerate(infos):
            if dones[i] or full_infos:
                assert list(info["reward_terms"]) == NAMES
                assert abs(sum(info["reward_terms"].values()) - reward[i]) <= F32_HALF_ULP
            else:
                assert info == {}
            key = "final_reward_terms" if dones[i] else "reward_terms"
            row = {k: float(v[i]) for k, v in columns[key].items()}
            assert list(row) == NAMES
            assert abs(sum(row.values()) - reward[i]) <= F32_HALF_ULP
            ended += int(dones[i])
    assert ended >= 2 * n
