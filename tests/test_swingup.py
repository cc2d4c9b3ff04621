"""RMPSwingUp-v0, the almost-global task: its registration and configuration, its starts
over the whole sphere, the absence of a fall, Theorem 1's success on held-out seeds,
determinism, and the vector, SB3 and render paths."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from rmp_gym import (
    EnvConfig,
    RMPBalanceVectorEnv,
    RMPSwingUpEnv,
    RMPSwingUpVectorEnv,
    Theorem1Policy,
    physics,
)
from rmp_gym.sb3 import RMPVecEnv

ENV_ID = "RMPSwingUp-v0"
# Seeds used nowhere else (training/swingup.py chose the preset on seeds 0+i and reports
# on 1_000_000+i and 1_500_000+i).
HELDOUT = 7_000_000
E2 = np.diag([-1.0, 1.0, -1.0])


def _rotation(axis: Any, angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


def _at_rest(r_l: np.ndarray) -> np.ndarray:
    """A state at rest with leg attitude ``r_l``, on the targets ρ_e and s_e."""
    t = EnvConfig.preset("swing_up").to_dict()["targets"]
    x = physics.paper_initial_state().to_array().copy()
    sl = physics.STATE_SLICES
    x[sl["rho"]], x[sl["rho_dot"]] = t["rho_e"], 0.0
    x[sl["r_l"]] = r_l.ravel()
    x[sl["omega_l"]] = 0.0
    x[sl["r_pl"]] = np.eye(3).ravel()
    x[sl["omega_pl"]] = 0.0
    x[sl["s"]] = t["s_e"]
    x[sl["s_dot"]] = 0.0
    return x


def _hanging(heading: float = 0.3) -> np.ndarray:
    """Hanging straight down (tilt 180°), turned by ``heading`` about the vertical, which
    keeps it off the closed loop's hanging saddles (R_L = I, diag(−1, −1, 1))."""
    return _rotation([0, 0, 1], heading) @ _rotation([1, 0, 0], math.pi) @ E2


# -- registration and configuration ---------------------------------------------------


def test_registered_like_rmpbalance() -> None:
    spec = gym.spec(ENV_ID)
    assert spec.entry_point == "rmp_gym.envs:RMPSwingUpEnv"
    assert spec.vector_entry_point == "rmp_gym.envs:RMPSwingUpVectorEnv"
    assert spec.max_episode_steps == EnvConfig.preset("swing_up").max_episode_steps == 2000
    env = gym.make(ENV_ID)
    assert isinstance(env.unwrapped, RMPSwingUpEnv)
    assert env.unwrapped.config == EnvConfig.preset("swing_up").to_dict()
    env.close()
    venv = gym.make_vec(ENV_ID, num_envs=3)
    assert isinstance(venv.unwrapped, RMPSwingUpVectorEnv)
    venv.close()


def test_is_rmpbalance_with_other_defaults() -> None:
    swing, balance = EnvConfig.preset("swing_up").to_dict(), EnvConfig().to_dict()
    assert balance == EnvConfig.preset("balance").to_dict()
    assert not swing["terminate_on_fall"] and balance["terminate_on_fall"]
    assert swing["start"]["max_tilt_deg"] == 180.0
    assert swing["start"]["tilt_sampling"] == "sphere"
    # The same success criterion, observation and action layout.
    assert swing["success"] == balance["success"]
    a, b = RMPSwingUpEnv(), gym.make("RMPBalance-v0").unwrapped
    assert a.observation_space == b.observation_space
    assert a.action_space == b.action_space
    # Keywords merge into the task's defaults, not RMPBalance-v0's.
    env = RMPSwingUpEnv(start={"rho_spread": 0.01})
    assert env.config["start"]["max_tilt_deg"] == 180.0
    assert env.config["start"]["rho_spread"] == 0.01
    made = gym.make(ENV_ID, start={"rho_spread": 0.01})
    assert made.unwrapped.config["start"]["tilt_sampling"] == "sphere"


def test_a_fall_start_needs_the_fall_off() -> None:
    with pytest.raises(ValueError, match=r"start\.max_tilt_deg"):
        EnvConfig(start={"max_tilt_deg": 120.0})  # falls at 90° by default
    assert EnvConfig(terminate_on_fall=False, start={"max_tilt_deg": 120.0}).to_dict()
    with pytest.raises(ValueError, match=r"start\.max_tilt_deg"):
        RMPSwingUpEnv(start={"max_tilt_deg": 180.5})
    with pytest.raises(ValueError, match="preset"):
        EnvConfig.preset("cartwheel")
    with pytest.raises(TypeError, match="preset"):
        EnvConfig.preset(3)  # type: ignore[arg-type]


def test_gymnasium_check_env() -> None:
    check_env(gym.make(ENV_ID).unwrapped)


def test_sb3_check_env() -> None:
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    sb3_check_env(gym.make(ENV_ID).unwrapped, warn=True)


# -- starts ---------------------------------------------------------------------------


def test_starts_cover_the_sphere_on_heldout_seeds() -> None:
    n = 20_000
    venv = RMPSwingUpVectorEnv(num_envs=n, threads=2)
    _, info = venv.reset(seed=HELDOUT)
    tilt = info["tilt_deg"]
    assert (tilt > 150).sum() > 0.05 * n  # the cap past 150° is 6.7 % of the sphere
    assert tilt.max() > 178.0  # next to the hanging pole
    # Uniform on the sphere: cos Φ uniform in [−1, 1] (Kolmogorov–Smirnov at 1 %).
    c = np.sort(np.cos(np.radians(tilt)))
    cdf = (c + 1.0) / 2.0
    ks = max(np.max(np.arange(1, n + 1) / n - cdf), np.max(cdf - np.arange(n) / n))
    assert ks < 1.63 / math.sqrt(n)
    # Rates, leg length and track positions as RMPBalance-v0 draws them.
    x, st, t = venv.states(), venv.config["start"], venv.config["targets"]
    assert np.abs(x[:, 0] - t["rho_e"]).max() <= st["rho_spread"]
    assert np.abs(x[:, 11:14]).max() <= st["omega_l_max"]
    assert np.abs(x[:, 26:29] - np.asarray(t["s_e"])).max() <= st["s_spread"]


def test_the_lyapunov_bound_keeps_the_leg_within_its_limits() -> None:
    # The preset's k is chosen so that ½ k (ρ − ρ_e)² ≤ V(0) < 7.2 keeps ρ in its limits
    # along the unsaturated closed loop (V never increases, eq. 39).
    cfg = EnvConfig.preset("swing_up").to_dict()
    venv = RMPSwingUpVectorEnv(num_envs=50_000)
    _, info = venv.reset(seed=HELDOUT + 400_000)
    v0 = info["lyapunov"].max()
    assert 6.6 < v0 < 7.2  # hanging starts: Φ up to 2 (a2 + a3) = 6.6
    p, t = cfg["params"], cfg["targets"]
    room = min(t["rho_e"] - p["rho_min"], p["rho_max"] - t["rho_e"])
    assert math.sqrt(2 * 7.2 / cfg["gains"]["k"]) < room


def test_the_hanging_pole_is_a_valid_start() -> None:
    env = RMPSwingUpEnv()
    _, info = env.reset(seed=0, options={"state": _at_rest(_hanging())})
    assert info["tilt_deg"] == pytest.approx(180.0, abs=1e-9)


def test_rmpbalance_starts_are_unchanged() -> None:
    # RMPBalance-v0 still draws the tilt uniformly in [0°, 50°].
    venv = RMPBalanceVectorEnv(num_envs=4000)
    _, info = venv.reset(seed=HELDOUT)
    assert info["tilt_deg"].max() <= 50.0
    assert np.mean(info["tilt_deg"]) == pytest.approx(25.0, abs=1.0)


# -- no fall --------------------------------------------------------------------------


def _hold_hanging_action(config: dict[str, Any]) -> np.ndarray:
    """The action that holds the hanging RMP at rest: f_L = −m g (tension), no torque."""
    p, (f0, f1) = config["params"], config["action"]["f_l"]
    m_g = (p["m_l"] + 6 * p["m_p"]) * p["g"]
    a = np.zeros(7, dtype=np.float32)
    a[0] = 2.0 * (-m_g - f0) / (f1 - f0) - 1.0
    return a


def test_no_fall_termination() -> None:
    swing = RMPSwingUpEnv()
    swing.reset(seed=0, options={"state": _at_rest(_hanging())})
    a = _hold_hanging_action(swing.config)
    for _ in range(200):
        _, _, terminated, truncated, info = swing.step(a)
        assert not terminated and not truncated
    assert info["tilt_deg"] > 179.0 and info["reason"] == ""
    # The same state ends RMPBalance-v0 at once: it fell.
    balance = gym.make("RMPBalance-v0").unwrapped
    balance.reset(seed=0, options={"state": _at_rest(_hanging())})
    *_, terminated, _, info = balance.step(np.zeros(7, dtype=np.float32))
    assert terminated and info["reason"] == "fell"


def test_the_limits_on_rho_still_end_it() -> None:
    env = RMPSwingUpEnv()
    env.reset(seed=0, options={"state": _at_rest(_hanging())})
    push = np.zeros(7, dtype=np.float32)
    push[0] = 1.0  # +55 N hanging: the leg extends past ρ_max
    reasons = set()
    for _ in range(200):
        *_, terminated, _, info = env.step(push)
        if terminated:
            reasons.add(info["reason"])
            break
    assert reasons == {"leg_limit"}


# -- Theorem 1 ------------------------------------------------------------------------


def _theorem1_episodes(n: int, seed: int, **config: Any) -> tuple[np.ndarray, np.ndarray]:
    venv = RMPSwingUpVectorEnv(num_envs=n, autoreset_mode="disabled", threads=2, **config)
    expert = Theorem1Policy(venv)
    obs, info = venv.reset(seed=seed)
    tilt0 = info["tilt_deg"].copy()
    alive = np.ones(n, dtype=bool)
    success = np.zeros(n, dtype=bool)
    while alive.any():
        obs, _, term, trunc, info = venv.step(expert.predict(obs)[0])
        ended = alive & (term | trunc)
        success[ended] = info["is_success"][ended]
        alive &= ~ended
    return tilt0, success


def test_theorem1_swings_up_heldout_starts() -> None:
    tilt0, success = _theorem1_episodes(1000, HELDOUT + 100_000)
    assert (tilt0 > 150).sum() >= 40
    assert success.mean() >= 0.9
    assert success[tilt0 > 150].mean() >= 0.9


def test_theorem1_swings_up_from_hanging() -> None:
    env = RMPSwingUpEnv()
    obs, _ = env.reset(seed=0, options={"state": _at_rest(_hanging())})
    expert = Theorem1Policy(env)
    for _ in range(env.config["max_episode_steps"]):
        obs, _, terminated, truncated, info = env.step(expert(obs))
        assert not terminated
        if truncated:
            break
    assert info["is_success"] and info["lyapunov"] < 1e-3


def test_saturated_ankle_cannot_lift_it() -> None:
    # Below m g ρ_e = 9.6 N·m the ankle cannot hold the leg level: saturated, Theorem 1
    # loses its almost-global basin (the preset's 15 N·m never saturates; docs/tasks.md).
    tilt0, success = _theorem1_episodes(
        200, HELDOUT + 200_000, action={"tau_l": [7.5, 7.5, 7.5]}, start={"tilt_sampling": "angle"}
    )
    assert success[tilt0 < 30].all()
    assert success[tilt0 > 60].mean() < 0.5


# -- determinism, vector, SB3, render ---------------------------------------------------


def _trajectory(venv: Any, seed: int, steps: int = 60, jitter: bool = True) -> np.ndarray:
    """States under Theorem 1 (plus seeded action noise if ``jitter``, which depends on
    the batch's shape), from ``reset(seed=seed)``."""
    expert = Theorem1Policy(venv)
    obs, _ = venv.reset(seed=seed)
    out = [venv.states().copy()]
    rng = np.random.default_rng(1)
    for _ in range(steps):
        a = expert.predict(obs)[0]
        if jitter:
            a = a + rng.normal(0, 0.3, a.shape).astype(np.float32)
        obs, *_ = venv.step(a.astype(np.float32))
        out.append(venv.states().copy())
    return np.stack(out)


NOISY = {
    "obs_noise_std": 0.01,
    "randomization": {"mass_frac": 0.2, "inertia_frac": 0.2},
    "pushes": {"probability": 0.1, "impulse": [0.5, 3.0]},
}


@pytest.mark.parametrize("config", [{}, NOISY], ids=["default", "noisy"])
def test_bit_identical_whatever_the_threads(config: dict[str, Any]) -> None:
    one = _trajectory(RMPSwingUpVectorEnv(num_envs=72, threads=1, **config), 5)
    three = _trajectory(RMPSwingUpVectorEnv(num_envs=72, threads=3, **config), 5)
    np.testing.assert_array_equal(one, three)
    again = _trajectory(RMPSwingUpVectorEnv(num_envs=72, threads=1, **config), 5)
    np.testing.assert_array_equal(one, again)


@pytest.mark.parametrize("config", [{}, NOISY], ids=["default", "noisy"])
def test_bit_identical_whatever_the_split(config: dict[str, Any]) -> None:
    # Env i of a batch seeded s is env i − 40 of a batch seeded s + 40.
    whole = _trajectory(RMPSwingUpVectorEnv(num_envs=72, **config), 5, jitter=False)
    tail = _trajectory(RMPSwingUpVectorEnv(num_envs=32, **config), 45, jitter=False)
    np.testing.assert_array_equal(whole[:, 40:], tail)


def test_single_env_matches_the_vector_env() -> None:
    venv = RMPSwingUpVectorEnv(num_envs=4, autoreset_mode="disabled")
    vobs, _ = venv.reset(seed=11)
    expert = Theorem1Policy(venv)
    for i in range(4):
        env = RMPSwingUpEnv()
        obs, _ = env.reset(seed=11 + i)
        np.testing.assert_array_equal(obs, vobs[i])
    actions = expert.predict(vobs)[0]
    vobs2, *_ = venv.step(actions)
    env = RMPSwingUpEnv()
    env.reset(seed=13)
    obs2, *_ = env.step(actions[2])
    np.testing.assert_array_equal(obs2, vobs2[2])


def test_sb3_vec_env_with_the_swingup_config() -> None:
    cfg = EnvConfig.preset("swing_up").to_dict()
    sb3 = RMPVecEnv(num_envs=6, seed=21, **cfg)
    assert sb3.get_attr("config")[0] == cfg
    native = RMPSwingUpVectorEnv(num_envs=6)
    nobs, _ = native.reset(seed=21)
    np.testing.assert_array_equal(sb3.reset(), nobs)
    expert = Theorem1Policy(sb3)
    a = expert.predict(nobs)[0]
    sobs, _, _, _ = sb3.step(a)
    np.testing.assert_array_equal(sobs, native.step(a)[0])


def test_renders_hanging() -> None:
    env = RMPSwingUpEnv(render_mode="rgb_array")
    env.reset(seed=0, options={"state": _at_rest(_hanging())})
    frame = env.render()
    assert frame is not None and frame.dtype == np.uint8 and frame.ndim == 3
    venv = RMPSwingUpVectorEnv(num_envs=2, render_mode="rgb_array")
    venv.reset(seed=0)
    frames = venv.render()
    assert frames is not None and len(frames) == 2


@pytest.mark.parametrize("model", ["fixed_masses", "two_dof_ankle"])
def test_other_models(model: str) -> None:
    tilt0, success = _theorem1_episodes(200, HELDOUT + 300_000, model=model)
    assert (tilt0 > 150).any()
    assert success.mean() >= 0.9
