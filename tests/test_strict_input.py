"""Nothing is coerced or silently ignored, and seeds follow the single env's rule
(issue 11, defects 8 and 9): a bad value raises ``ValueError``/``TypeError`` naming the
field, before anything changes (the core's snapshot is the same after the call)."""

from __future__ import annotations

import copy
import re
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import rmp_gym
from rmp_gym import RMPBalanceEnv, RMPBalanceVectorEnv, Theorem1Policy, _rmp_gym, physics
from rmp_gym.sb3 import RMPVecEnv

ENV_ID = "RMPBalance-v0"


def rejected(env: Any, call: Any, exc: type[Exception], field: str) -> None:
    """``call`` raises ``exc`` naming ``field``; the env's core is exactly as before, and
    so are its pending seeds and options (SB3)."""
    core = env.unwrapped._core
    snapshot = core.snapshot()
    seeds = copy.deepcopy(getattr(env, "_seeds", None))
    options = copy.deepcopy(getattr(env, "_options", None))
    with pytest.raises(exc, match=re.escape(field)):
        call()
    assert core.snapshot() == snapshot
    assert getattr(env, "_seeds", None) == seeds
    assert repr(getattr(env, "_options", None)) == repr(options)


def _stepped_sb3(n: int = 3) -> RMPVecEnv:
    venv = RMPVecEnv(n, seed=0)
    venv.reset()
    venv.step(np.full((n, 7), 0.1, np.float32))
    return venv


# -- 8: RMPVecEnv and seeds ---------------------------------------------------------------


@pytest.mark.parametrize("seed", [-1, 2**64 - 1, 2**64, 1.5, "5", True, np.bool_(True)])
def test_sb3_bad_seed_is_refused(seed: Any) -> None:
    with pytest.raises(ValueError, match="seed"):
        RMPVecEnv(2, seed=seed)
    venv = _stepped_sb3(2)
    rejected(venv, lambda: venv.seed(seed), ValueError, "seed")
    venv.reset()  # resets still work


def test_sb3_largest_seeds_work() -> None:
    venv = RMPVecEnv(2, seed=2**64 - 2)
    first = venv.reset()
    venv.seed(2**64 - 2)
    again = venv.reset()
    np.testing.assert_array_equal(again, first)
    # Env 1 got seed 2**64 - 1, as a single env reset with it.
    np.testing.assert_array_equal(again[1], RMPBalanceEnv().reset(seed=2**64 - 1)[0])


def test_sb3_bad_state_option_changes_nothing_and_is_not_kept() -> None:
    venv = _stepped_sb3()
    bad = physics.paper_initial_state().to_array()
    bad[0] = 5.0  # ρ beyond ρ_max
    rejected(venv, lambda: venv.set_options([{}, {"state": bad}, {}]), ValueError, "state.rho")
    rejected(venv, lambda: venv.set_options({"stat": bad}), ValueError, "stat")
    rejected(venv, lambda: venv.set_options([1, {}, {}]), TypeError, "options")  # type: ignore[list-item]
    rejected(venv, lambda: venv.set_options([{}, {}]), ValueError, "options")
    venv.reset()  # no bad option stayed behind
    good = physics.paper_initial_state().to_array()
    venv.set_options([{}, {"state": good}, {}])
    venv.reset()
    np.testing.assert_array_equal(venv.states()[1], good)
    # Options are consumed by that reset (SB3's semantics).
    venv.reset()
    assert not np.array_equal(venv.states()[1], good)


# -- 9: silent coercion or ignoring -------------------------------------------------------


@pytest.mark.parametrize("value", [2.5, "4", True, 4.0, None])
@pytest.mark.parametrize("field", ["num_envs", "threads"])
def test_counts_must_be_ints(field: str, value: Any) -> None:
    with pytest.raises(TypeError, match=field):
        gym.make_vec(ENV_ID, **{"num_envs": 2, field: value})
    with pytest.raises(TypeError, match=field):
        RMPVecEnv(**{"num_envs": 2, field: value})
    venv = RMPBalanceVectorEnv(2)
    rejected(venv, lambda: setattr(venv, "threads", value), TypeError, "threads")


def test_counts_accept_numpy_ints() -> None:
    venv = RMPBalanceVectorEnv(np.int64(3), threads=np.int32(2))
    assert venv.num_envs == 3 and venv.threads == 2


def test_vector_env_honours_state_options() -> None:
    x = physics.paper_initial_state().to_array()
    xs = np.stack([x, x, x])
    xs[1, 0] += 0.01
    venv = RMPBalanceVectorEnv(3, obs_noise_std=0.01)
    obs, info = venv.reset(seed=5, options={"state": xs})
    np.testing.assert_array_equal(venv.states(), xs)
    # Env i is the single env reset(seed=5 + i, options={"state": xs[i]}).
    for i in range(3):
        one = RMPBalanceEnv(obs_noise_std=0.01)
        o, inf = one.reset(seed=5 + i, options={"state": xs[i]})
        np.testing.assert_array_equal(obs[i], o)
        assert info["tilt_deg"][i] == inf["tilt_deg"]
    # With a mask, only the masked envs start from their rows.
    d = RMPBalanceVectorEnv(3, autoreset_mode="Disabled")
    d.reset(seed=0)
    before = d.states()
    mask = np.array([False, True, False])
    d.reset(options={"state": xs, "reset_mask": mask})
    np.testing.assert_array_equal(d.states()[1], xs[1])
    np.testing.assert_array_equal(d.states()[[0, 2]], before[[0, 2]])


def test_vector_env_bad_state_options_change_nothing() -> None:
    venv = RMPBalanceVectorEnv(3)
    venv.reset(seed=0)
    x = physics.paper_initial_state().to_array()
    bad = np.stack([x, x, x])
    bad[2, 2:11] *= 2.0  # not a rotation
    rejected(venv, lambda: venv.reset(options={"state": bad}), ValueError, "options.state[2]")
    rejected(venv, lambda: venv.reset(options={"state": x}), ValueError, "options.state")
    rejected(venv, lambda: venv.reset(options={"sate": x}), ValueError, "sate")
    rejected(venv, lambda: venv.reset(options=[1]), TypeError, "options")


def test_single_env_options_must_be_a_dict_of_known_keys() -> None:
    env = gym.make(ENV_ID).unwrapped
    env.reset(seed=0)
    rejected(env, lambda: env.reset(options=[1]), TypeError, "options")
    rejected(env, lambda: env.reset(options={"stat": 1}), ValueError, "stat")


@pytest.mark.parametrize(
    "state",
    [
        {"rho": "0.4"},
        {"rho": 0.4, "omega_l": ["0", "0", "0"]},
        {"rho": True},
        physics.paper_initial_state().to_array().astype(complex) + 1e-3j,
        physics.paper_initial_state().to_array().astype(str),
        physics.paper_initial_state().to_array().astype(object),
    ],
)
def test_states_are_not_coerced(state: Any) -> None:
    env = gym.make(ENV_ID).unwrapped
    env.reset(seed=0)
    rejected(env, lambda: env.reset(options={"state": state}), TypeError, "state")
    with pytest.raises(TypeError, match="state"):
        physics.energy(state)


def test_physics_params_must_be_a_dict() -> None:
    x = physics.paper_initial_state()
    for call in (
        lambda: physics.energy(x, params=[1]),
        lambda: physics.lyapunov(x, gains=[1]),
        lambda: physics.lyapunov(x, targets=(1,)),
        lambda: rmp_gym.EnvConfig(start=[1]),
        lambda: RMPBalanceEnv(params="a"),
    ):
        with pytest.raises(TypeError, match="expected a dict"):
            call()
    with pytest.raises(TypeError, match="input"):
        physics.power(x, (1j, np.zeros(3), np.zeros(3)))


@pytest.mark.parametrize(
    ("r_l", "why"),
    [(-physics.paper_initial_state().r_l, "reflection"), (np.zeros((3, 3)), "zero")],
)
def test_tilt_needs_a_rotation(r_l: np.ndarray, why: str) -> None:
    x = physics.paper_initial_state()
    x.r_l = r_l
    assert np.linalg.det(r_l) < 0.5, why
    with pytest.raises(ValueError, match=re.escape("state.r_l")):
        physics.tilt_deg(x)
    assert physics.tilt_deg(physics.paper_initial_state()) == pytest.approx(48.6, abs=0.05)


def test_raw_bindings_read_fortran_ordered_arrays_by_index() -> None:
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (4, 7)).astype(np.float32)
    cfg = rmp_gym.EnvConfig()
    fortran = np.asfortranarray(actions)
    assert not fortran.flags.c_contiguous
    np.testing.assert_array_equal(
        _rmp_gym.actions_to_inputs(fortran, cfg), _rmp_gym.actions_to_inputs(actions, cfg)
    )
    a, b = (_rmp_gym.BatchEnv(cfg, 4, 3, "next_step", 1) for _ in range(2))
    np.testing.assert_array_equal(a.step(fortran)[0], b.step(actions)[0])
    obs = a.reset(None, None)[0]
    expert = _rmp_gym.Theorem1Expert(cfg, None)
    np.testing.assert_array_equal(
        expert.actions(np.asfortranarray(obs)), expert.actions(np.ascontiguousarray(obs))
    )
    # Strided 1-D views are read by index too.
    x = np.repeat(physics.paper_initial_state().to_array(), 2)[::2]
    assert _rmp_gym.tilt_deg(x) == pytest.approx(physics.tilt_deg(x[::1].copy()))


def test_raw_expert_and_action_map_refuse_nan() -> None:
    cfg = rmp_gym.EnvConfig()
    obs = np.zeros((2, 32), np.float32)
    obs[1, 5] = np.nan
    with pytest.raises(ValueError, match="obs"):
        _rmp_gym.Theorem1Expert(cfg, None).actions(obs)
    actions = np.zeros((2, 7), np.float32)
    actions[0, 3] = np.inf
    with pytest.raises(ValueError, match="actions"):
        _rmp_gym.actions_to_inputs(actions, cfg)


def test_expert_refuses_float64_beyond_float32() -> None:
    obs, _ = RMPBalanceEnv().reset(seed=0)
    big = obs.astype(np.float64)
    big[11] = 1e39  # finite in float64, inf in float32
    with pytest.raises(ValueError, match="observation"):
        Theorem1Policy().predict(big)
