"""The environments step exactly the model that ``rmp_gym.physics`` exposes: the
action mapped to the inputs and integrated by ``physics.step`` with the env's ``dt``
and ``substeps`` gives the env's next state bit for bit; ``info`` reports
``physics.energy`` / ``lyapunov`` / ``tilt_deg``; and the expert is Theorem 1 mapped
into the action box."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import rmp_gym
from rmp_gym import RMPBalanceVectorEnv, Theorem1Policy, physics


def action_to_input(action: np.ndarray, cfg: dict[str, Any]) -> np.ndarray:
    """rmp_core/src/env/action.rs: clip in float32, then, in float64,
    ``f_L = f_min + (a0 + 1)/2 (f_max − f_min)``, ``τ = a τ_max``, ``u = a u_max``."""
    a = np.clip(np.asarray(action, dtype=np.float32), np.float32(-1), np.float32(1))
    c = a.astype(np.float64)
    f0, f1 = cfg["action"]["f_l"]
    tau_max = np.asarray(cfg["action"]["tau_l"], dtype=np.float64)
    u_max = np.asarray(cfg["action"]["u_s"], dtype=np.float64)
    return np.concatenate([[f0 + 0.5 * (c[0] + 1.0) * (f1 - f0)], c[1:4] * tau_max, c[4:7] * u_max])


def input_to_action(f_l: float, tau_l: np.ndarray, u_s: np.ndarray, cfg: dict[str, Any]) -> Any:
    """The inverse map of the expert, clipped to the box, rounded to float32."""
    f0, f1 = cfg["action"]["f_l"]
    a = np.concatenate(
        [
            [2.0 * (f_l - f0) / (f1 - f0) - 1.0],
            np.asarray(tau_l) / np.asarray(cfg["action"]["tau_l"]),
            np.asarray(u_s) / np.asarray(cfg["action"]["u_s"]),
        ]
    )
    return np.clip(a, -1.0, 1.0).astype(np.float32)


def decode(obs: np.ndarray, cfg: dict[str, Any]) -> np.ndarray:
    """The state an observation describes (rmp_core/src/env/observation.rs)."""
    x = np.asarray(obs, dtype=np.float32).astype(np.float64)
    x[0] += cfg["targets"]["rho_e"]
    x[26:29] += np.asarray(cfg["targets"]["s_e"], dtype=np.float64)
    return x


def physics_step(x: np.ndarray, action: np.ndarray, cfg: dict[str, Any], **params: Any) -> Any:
    """One control step: ``physics.step`` over ``dt``, then back onto the joints."""
    x1 = physics.step(
        x,
        action_to_input(action, cfg),
        cfg["dt"],
        substeps=cfg["substeps"],
        integrator=cfg["integrator"],
        model=cfg["model"],
        params=params.get("params", cfg["params"]),
    )
    return physics.project_onto_joint(
        x1, params=params.get("params", cfg["params"]), model=cfg["model"]
    ).to_array()


def _assert_info_matches(
    info: dict[str, Any], x: np.ndarray, cfg: dict[str, Any], **kw: Any
) -> None:
    params = kw.get("params", cfg["params"])
    assert info["energy"] == physics.energy(x, params=params)
    assert info["lyapunov"] == physics.lyapunov(
        x, params=params, gains=cfg["gains"], targets=cfg["targets"]
    )
    assert info["tilt_deg"] == physics.tilt_deg(x)


CASES: dict[str, dict[str, Any]] = {
    "default": {},
    "fixed_masses": {"model": "fixed_masses"},
    "two_dof_ankle": {"model": "two_dof_ankle"},
    # (a dt with its episode length, which gym.make would take for its TimeLimit)
    "rk4": {"integrator": "rk4", "dt": 0.01, "substeps": 3, "config": {"max_episode_steps": 2000}},
    "params": {
        "params": {"m_l": 3.1, "j_l0": [[0.6, 0.0, 0.0], [0.0, 0.5, 0.01], [0.0, 0.01, 0.3]]}
    },
}


@pytest.mark.parametrize("case", [*CASES, "swing_up", "limits"])
def test_actions_to_inputs_is_the_env_map(case: str) -> None:
    """``physics.actions_to_inputs`` is the map the envs apply (the reference above, bit
    for bit), for one action or a batch, under each task's actuator limits."""
    if case == "swing_up":
        cfg = rmp_gym.EnvConfig.preset("swing_up").to_dict()
    elif case == "limits":
        cfg = rmp_gym.EnvConfig(action={"f_l": [-3.0, 40.0], "tau_l": [1.0, 2.0, 3.0]}).to_dict()
    else:
        cfg = gym.make("RMPBalance-v0", **CASES[case]).unwrapped.config
    a = np.random.default_rng(2).uniform(-1.5, 1.5, (50, 7)).astype(np.float32)
    u = physics.actions_to_inputs(a, cfg)
    assert u.shape == (50, 7) and u.dtype == np.float64
    for k in range(50):
        np.testing.assert_array_equal(u[k], action_to_input(a[k], cfg))
        np.testing.assert_array_equal(physics.actions_to_inputs(a[k], cfg), u[k])
    # Keyword overrides merge into the defaults as EnvConfig's.
    np.testing.assert_array_equal(
        physics.actions_to_inputs(a, **{k: cfg[k] for k in ("action", "model")}), u
    )


def test_actions_to_inputs_checks_its_input() -> None:
    # A float64 beyond float32's range is clipped, as the envs do, not rounded to inf.
    u = physics.actions_to_inputs(np.array([1e300, -1e300, 0, 0, 0, 0, 0]))
    np.testing.assert_array_equal(u[:3], [55.0, -15.0, 0.0])
    for bad, match in [
        (np.full(7, np.nan), "non-finite"),
        (np.zeros(7, dtype=int), "floating-point"),
        (np.zeros(6), r"shape \(7,\) or \(N, 7\)"),
        (np.zeros((2, 2, 7)), r"shape \(7,\) or \(N, 7\)"),
    ]:
        with pytest.raises(ValueError, match=match):
            physics.actions_to_inputs(bad)
    with pytest.raises(ValueError, match="action"):
        physics.actions_to_inputs(np.zeros(7), action={"f_l": [1.0]})


@pytest.mark.parametrize("case", CASES)
def test_single_env_step_is_physics_step(case: str) -> None:
    env = gym.make("RMPBalance-v0", **CASES[case])
    cfg = env.unwrapped.config
    rng = np.random.default_rng(1)
    n_checked = 0
    for seed in range(4):
        _, info = env.reset(seed=seed)
        x = env.unwrapped.state
        _assert_info_matches(info, x, cfg)
        for _ in range(25):
            # Beyond the box half of the time, to check the clipping too.
            action = rng.uniform(-1.5, 1.5, 7).astype(np.float32)
            expected = physics_step(x, action, cfg)
            _, _, terminated, _, info = env.step(action)
            x = env.unwrapped.state
            np.testing.assert_array_equal(x, expected)
            n_checked += 1
            if terminated:
                break
            _assert_info_matches(info, x, cfg)
    assert n_checked >= 40


def test_episode_params_under_domain_randomisation() -> None:
    """With randomised masses and inertias the step is physics.step with the
    episode's parameters (as the core reports them)."""
    venv = RMPBalanceVectorEnv(4, randomization={"mass_frac": 0.3, "inertia_frac": 0.3})
    cfg = venv.config
    venv.reset(seed=5)
    params = [venv._core.episode_params(i).to_dict() for i in range(4)]
    assert params[0]["m_l"] != cfg["params"]["m_l"]
    rng = np.random.default_rng(2)
    for _ in range(10):
        x = venv.states()
        actions = rng.uniform(-0.3, 0.3, (4, 7)).astype(np.float32)
        _, _, terminated, _, info = venv.step(actions)
        assert not terminated.any()
        for i in range(4):
            np.testing.assert_array_equal(
                venv.states()[i], physics_step(x[i], actions[i], cfg, params=params[i])
            )
            assert info["energy"][i] == physics.energy(venv.states()[i], params=params[i])


def test_vector_env_step_is_physics_step() -> None:
    n = 32
    venv = RMPBalanceVectorEnv(n, autoreset_mode="Disabled")
    cfg = venv.config
    _, info = venv.reset(seed=11)
    rng = np.random.default_rng(3)
    for _ in range(15):
        x = venv.states()
        for i in range(n):
            assert info["energy"][i] == physics.energy(x[i])
            assert info["lyapunov"][i] == physics.lyapunov(x[i])
            assert info["tilt_deg"][i] == physics.tilt_deg(x[i])
        actions = rng.uniform(-1.2, 1.2, (n, 7)).astype(np.float32)
        _, _, terminated, truncated, info = venv.step(actions)
        x1 = venv.states()
        for i in range(n):
            np.testing.assert_array_equal(x1[i], physics_step(x[i], actions[i], cfg))
        done = terminated | truncated
        if done.any():
            _, info = venv.reset(options={"reset_mask": done})


def test_reset_to_state_and_observation() -> None:
    """A given start is kept exactly, and the observation is its float32 encoding."""
    env = gym.make("RMPBalance-v0")
    cfg = env.unwrapped.config
    x0 = physics.paper_initial_state()
    obs, info = env.reset(options={"state": x0})
    np.testing.assert_array_equal(env.unwrapped.state, x0.to_array())
    expected = x0.to_array().astype(np.float32)
    expected[0] = np.float32(x0.rho - cfg["targets"]["rho_e"])
    expected[26:29] = (x0.s - np.asarray(cfg["targets"]["s_e"])).astype(np.float32)
    np.testing.assert_array_equal(obs, expected)
    assert info["tilt_deg"] == physics.tilt_deg(x0)
    assert info["energy"] == physics.energy(x0)


def test_expert_is_theorem1_in_the_box() -> None:
    venv = RMPBalanceVectorEnv(64)
    cfg = venv.config
    expert = Theorem1Policy(venv)
    obs, _ = venv.reset(seed=9)
    for _ in range(5):
        actions, state = expert.predict(obs)
        assert state is None
        assert actions.dtype == np.float32 and actions.shape == (64, 7)
        assert np.all(np.abs(actions) <= 1.0)
        for i in range(64):
            # Exactly Theorem 1 on the observed state...
            law = physics.theorem1(decode(obs[i], cfg))
            np.testing.assert_array_equal(actions[i], input_to_action(*law, cfg))
            # ... and the single-observation call agrees with the batch.
            np.testing.assert_array_equal(expert.predict(obs[i])[0], actions[i])
        obs, *_ = venv.step(actions)
    # Noise-free, Theorem 1 on the true state agrees to float32 rounding.
    venv = RMPBalanceVectorEnv(64)
    obs, _ = venv.reset(seed=9)
    actions = expert(obs)
    x = venv.states()
    for i in range(64):
        np.testing.assert_allclose(
            actions[i], input_to_action(*physics.theorem1(x[i]), cfg), rtol=0, atol=1e-5
        )


def test_expert_gains_and_config() -> None:
    venv = RMPBalanceVectorEnv(8, gains={"k": 3.0, "gamma": 2.0})
    obs, _ = venv.reset(seed=1)
    task_gains = venv.config["gains"]
    assert (task_gains["k"], task_gains["gamma"]) == (3.0, 2.0)
    paper_gains = rmp_gym.Gains().to_dict()
    # The expert takes the task's gains by default (from the env or its config);
    # explicit gains are merged into the task's.
    for expert, gains in [
        (Theorem1Policy(venv), task_gains),
        (Theorem1Policy(venv.config), task_gains),
        (Theorem1Policy(venv, gains={"k": 5.0}), {**task_gains, "k": 5.0}),
        (Theorem1Policy(None), paper_gains),
        (Theorem1Policy(), paper_gains),
    ]:
        assert expert.gains == rmp_gym.Gains(gains).to_dict()
        actions = expert(obs)
        for i in range(8):
            law = physics.theorem1(decode(obs[i], expert.config), gains=gains)
            np.testing.assert_array_equal(actions[i], input_to_action(*law, expert.config))
