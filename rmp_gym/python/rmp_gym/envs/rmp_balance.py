"""RMPBalance-v0: balance the Reaction Mass Pendulum upright.

## Description

The Reaction Mass Pendulum (Sanyal & Goswami) is a reduced model of a humanoid: a
telescopic leg of length ρ and attitude R_L on a spherical ankle, carrying at its tip (the
CoM) a damped ball joint with a proof-mass assembly (PMA, attitude R_PL) whose three
pairs of masses slide on orthogonal tracks (positions s). Ten degrees of freedom, seven
inputs, a variable body inertia. The task is to bring the leg upright (``R_L e3 = −e3``)
at the leg length ``ρ_e`` with the masses at ``s_e``, and hold it there, from a start
tilted up to 50°. The physics is Proposition 1 of the paper, integrated by a fourth-order
Runge–Kutta–Munthe-Kaas method in the Rust core.

## Action Space

``Box(-1, 1, (7,), float32)``, clipped, mapped onto the actuator limits
(``action`` keyword):

| Num | Input | Map | Default range |
|-----|-------|-----|---------------|
| 0 | leg force ``f_L`` (N) | ``f_min + (a+1)/2 (f_max − f_min)`` | [0, 55] (``a = 0``: ≈ m g) |
| 1–3 | ankle torque ``τ_L`` in {L} (N·m) | ``a τ_max`` | ±15 |
| 4–6 | proof-mass forces ``u_s`` in {P} (N) | ``a u_max`` | ±2 |

## Observation Space

``Box((32,), float32)`` with finite bounds:

| Num | Observation | Bounds |
|-----|-------------|--------|
| 0 | ``ρ − ρ_e`` (m) | [ρ_min − ρ_e, ρ_max − ρ_e] |
| 1 | ``ρ̇`` (m/s) | ±5 |
| 2–10 | ``R_L`` row-major | ±1 |
| 11–13 | ``Ω_L`` in {L} (rad/s) | ±50 |
| 14–22 | ``R_PL`` row-major | ±1 |
| 23–25 | ``Ω_PL`` in {P} (rad/s) | ±50 |
| 26–28 | ``s − s_e`` (m) | [s_min − s_e, s_max − s_e] |
| 29–31 | ``ṡ`` (m/s) | ±5 |

## Rewards

``r = 1 − 0.5 c_tilt − 0.1 c_ρ − 0.1 c_s − 0.15 c_motion − 0.15 c_effort ∈ [0, 1]`` with
``c_tilt = min(1, Φ/90°)``, ``c_ρ = min(1, ((ρ−ρ_e)/0.05)²)``,
``c_s = min(1, ‖s−s_e‖²/0.03²)``,
``c_motion = min(1, (ρ̇/0.5)² + ‖Ω_L‖² + ‖Ω_PL/2‖² + ‖ṡ/0.5‖²)``,
``c_effort = ‖a‖²/7``. The heading does not enter. Weights: ``reward`` keyword.

## Starting State

Tilt uniform in [0°, 50°] about a uniformly random horizontal axis, uniform heading,
uniform PMA attitude; ``ρ − ρ_e ∈ ±0.05``, ``s_i − s_e,i ∈ ±0.02``, rates uniform in
``ρ̇ ∈ ±0.05``, ``Ω_L,i ∈ ±0.1``, ``Ω_PL,i ∈ ±0.2``, ``ṡ_i ∈ ±0.01`` (``start`` keyword).
``reset(options={"state": s})`` starts from a given state (a ``physics.State``, a dict
of its fields, or 32 values), validated.

## Episode End

Terminated when the leg falls (tilt ≥ 90°: the CoM reaches the ground plane), ρ or s
leave their limits, a rate leaves the observation bounds, or the state goes non-finite;
``info["reason"]`` says which (``"fell"``, ``"leg_limit"``, ``"mass_limit"``,
``"velocity_limit"``, ``"non_finite"``). Truncated after 1000 steps (20 s at 50 Hz).

## Info

``tilt_deg``, ``lyapunov`` (Theorem 1's V), ``energy``, ``is_success`` (tilt ≤ 2°,
‖Ω_L‖ ≤ 0.1 rad/s, |ρ − ρ_e| ≤ 0.02 m), ``reason``.

## Arguments

Any field of the Rust ``EnvConfig`` as a keyword, nested dicts merged into the defaults:
``model`` (``"full"``, ``"fixed_masses"``, ``"two_dof_ankle"``), ``params``, ``targets``,
``gains``, ``integrator``, ``dt`` (0.02), ``substeps`` (2), ``max_episode_steps``,
``action``, ``start``, ``randomization`` (``mass_frac``, ``inertia_frac``), ``pushes``
(``probability``, ``impulse``), ``obs_noise_std``, ``reward``, ``success``; and
``render_mode="rgb_array"``. ``env.unwrapped.config`` reports the complete configuration.

## Vectorized environment

``gymnasium.make_vec("RMPBalance-v0", num_envs=N)`` returns the native
:class:`RMPBalanceVectorEnv` (one Rust batch, optionally on several threads), with
``autoreset_mode`` NEXT_STEP (default), SAME_STEP or DISABLED. For stable-baselines3 use
``rmp_gym.sb3.RMPVecEnv``.

## Version History

* v0: initial release.
"""

from __future__ import annotations

import secrets
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from rmp_gym import _rmp_gym
from rmp_gym.config import dumps, make_config
from rmp_gym.physics import as_state_array

REASONS = _rmp_gym.BatchEnv.reason_names()
INFO_KEYS = ("tilt_deg", "lyapunov", "energy", "is_success", "reason")
_NO_LIMIT = 2**32 - 1
# Gymnasium's AutoresetMode values are "NextStep", ...; the core's names are snake_case.
_CORE_MODES = {
    AutoresetMode.NEXT_STEP: "next_step",
    AutoresetMode.SAME_STEP: "same_step",
    AutoresetMode.DISABLED: "disabled",
}


def autoreset_mode_of(mode: AutoresetMode | str) -> AutoresetMode:
    """An ``AutoresetMode`` from the enum, its value (``"NextStep"``) or the core's name
    (``"next_step"``); ``ValueError`` naming ``autoreset_mode`` otherwise."""
    if isinstance(mode, AutoresetMode):
        return mode
    for m, core in _CORE_MODES.items():
        if mode in (m.value, core):
            return m
    raise ValueError(f"autoreset_mode: {mode!r} is not one of {[m.value for m in AutoresetMode]}")


def check_actions(actions: Any, shape: tuple[int, ...]) -> NDArray[np.float32]:
    """Validate an action batch: a floating array of ``shape``; returns it as contiguous
    float32. Non-finite values are rejected by the core, before any state changes."""
    a = np.asarray(actions)
    if a.dtype.kind != "f":
        raise ValueError(f"actions: expected a floating-point array, got dtype {a.dtype}")
    if a.shape != shape:
        raise ValueError(f"actions: expected shape {shape}, got {a.shape}")
    return np.ascontiguousarray(a, dtype=np.float32)


_REASON_ARRAY = np.asarray(REASONS, dtype=object)


def reason_strings(codes: NDArray[np.uint8]) -> NDArray[np.object_]:
    """Termination codes as their names (``""`` while running)."""
    return _REASON_ARRAY[codes]


def check_seed(seed: Any, offset: int = 0) -> int | None:
    """A seed as an int in ``[0, 2**64 − offset)`` (``None`` passes); ``ValueError``
    naming ``seed`` otherwise, before anything is reset."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ValueError(f"seed: expected a non-negative int, got {seed!r}")
    if not 0 <= int(seed) < 2**64 - offset:
        raise ValueError(f"seed: {seed} is outside [0, 2**64 - {offset + 1}]")
    return int(seed)


def spaces_for(config: dict[str, Any]) -> tuple[spaces.Box, spaces.Box]:
    """Observation and action spaces of a configuration."""
    lo, hi = _rmp_gym.observation_bounds(dumps(config))
    obs = spaces.Box(lo, hi, dtype=np.float32)
    act = spaces.Box(-1.0, 1.0, (_rmp_gym.ACT_DIM,), dtype=np.float32)
    return obs, act


def random_seed() -> int:
    """A fresh 63-bit seed from the OS, for envs created without one."""
    return secrets.randbits(63)


class CoreBacked:
    """What every front end over a core ``BatchEnv`` shares: drawing env ``index`` as an
    ``rgb_array`` frame, and pickling through the core's exact snapshot."""

    render_mode: str | None
    _core: Any
    _renderer: Any = None

    @property
    def threads(self) -> int:
        """Worker threads of the batch step (results do not depend on it)."""
        return self._core.threads

    @threads.setter
    def threads(self, n: int) -> None:
        self._core.threads = n

    @property
    def kernel(self) -> str:
        """The kernel of the batch step: ``"scalar"``, ``"lanes"`` or ``"lanes_avx2"``
        (results do not depend on it; the default is the fastest this CPU runs, see
        ``rmp_gym._rmp_gym.BatchEnv.supported_kernels()``)."""
        return self._core.kernel

    @kernel.setter
    def kernel(self, name: str) -> None:
        self._core.kernel = name

    def states(self) -> NDArray[np.float64]:
        """Current states, ``num_envs × 32`` (see :mod:`rmp_gym.physics`)."""
        return self._core.states()

    def _frame(self, index: int) -> NDArray[np.uint8]:
        if self._renderer is None:
            from rmp_gym.render import RMPRenderer

            self._renderer = RMPRenderer()
        x = self._core.states()[index]
        return self._renderer.render(
            float(x[0]), x[2:11].reshape(3, 3), x[14:23].reshape(3, 3), x[26:29]
        )

    def _render_env(self, index: int) -> NDArray[np.uint8] | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode; use render_mode='rgb_array'")
            return None
        return self._frame(index)

    def __getstate__(self) -> dict[str, Any]:
        d = self.__dict__.copy()
        d["_core"] = self._core.snapshot()
        d["_renderer"] = None
        return d

    def __setstate__(self, d: dict[str, Any]) -> None:
        d["_core"] = _rmp_gym.BatchEnv.from_snapshot(d["_core"])
        self.__dict__.update(d)


class RMPBalanceEnv(gym.Env[NDArray[np.float32], NDArray[np.float32]], CoreBacked):
    __doc__ = __doc__

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, render_mode: str | None = None, **config: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: {render_mode!r} is not one of ['rgb_array']")
        self.render_mode = render_mode
        # Truncation is TimeLimit's job for the single env (as for Gymnasium's classic
        # control envs), so that `gymnasium.make(..., max_episode_steps=N)` is obeyed.
        if "max_episode_steps" not in config:
            config["max_episode_steps"] = _NO_LIMIT
        self.config = make_config(**config)
        self.observation_space, self.action_space = spaces_for(self.config)  # type: ignore[assignment]
        self._core = _rmp_gym.BatchEnv(dumps(self.config), 1, random_seed(), "disabled", 1)
        self._renderer = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        seed = check_seed(seed)
        state = (options or {}).get("state")
        if state is not None:
            x = as_state_array(state)
            # The core validates before it changes anything, so a rejected state leaves
            # the env as it was; only then reseed (if asked) and start from it.
            obs, info = self._core.reset_to_state(0, x)
            super().reset(seed=seed)
            if seed is not None:
                self._core.reset([seed], None)
                obs, info = self._core.reset_to_state(0, x)
        else:
            super().reset(seed=seed)
            obs, info = self._core.reset(None if seed is None else [seed], None)
        return obs[0], self._info(info)

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        a = check_actions(action, (_rmp_gym.ACT_DIM,)).reshape(1, _rmp_gym.ACT_DIM)
        obs, reward, terminated, truncated, info = self._core.step(a)
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), self._info(info)

    def render(self) -> NDArray[np.uint8] | None:  # type: ignore[override]
        return self._render_env(0)

    @property
    def state(self) -> NDArray[np.float64]:
        """The current state, flat (see :mod:`rmp_gym.physics`)."""
        return self._core.states()[0]

    @staticmethod
    def _info(info: dict[str, Any]) -> dict[str, Any]:
        return {
            "tilt_deg": float(info["tilt_deg"][0]),
            "lyapunov": float(info["lyapunov"][0]),
            "energy": float(info["energy"][0]),
            "is_success": bool(info["is_success"][0]),
            "reason": REASONS[int(info["reason"][0])],
        }


def vector_infos(info: dict[str, Any]) -> dict[str, Any]:
    """Core info arrays in Gymnasium's vector layout (every key with its ``_key`` mask)."""
    out: dict[str, Any] = {}
    n = len(info["tilt_deg"])
    for key in INFO_KEYS:
        value = info[key]
        out[key] = reason_strings(value) if key == "reason" else value
        out["_" + key] = np.ones(n, dtype=bool)
    return out


class RMPBalanceVectorEnv(VectorEnv, CoreBacked):
    """``num_envs`` RMPBalance-v0 envs as one Rust batch (see :class:`RMPBalanceEnv`).

    Env ``i`` of ``reset(seed=s)`` is seeded with ``s + i``, exactly as a single env
    ``reset(seed=s + i)``, so results do not depend on ``num_envs`` or ``threads``.
    ``options={"reset_mask": mask}`` resets a subset (DISABLED mode).
    """

    metadata = {
        "render_modes": ["rgb_array"],
        "render_fps": 50,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: str | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        threads: int = 1,
        **config: Any,
    ) -> None:
        mode = autoreset_mode_of(autoreset_mode)
        if render_mode is not None and render_mode != "rgb_array":
            raise ValueError(f"render_mode: {render_mode!r} is not one of ['rgb_array']")
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.autoreset_mode = mode
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.config = make_config(**config)
        self.single_observation_space, self.single_action_space = spaces_for(self.config)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._core = _rmp_gym.BatchEnv(
            dumps(self.config), self.num_envs, random_seed(), _CORE_MODES[mode], threads
        )
        self._renderer = None

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        seeds: list[int | None] | None
        if seed is None:
            seeds = None
        elif not isinstance(seed, list | tuple | np.ndarray):
            base = check_seed(seed, self.num_envs - 1)
            assert base is not None
            seed = base
            seeds = [base + i for i in range(self.num_envs)]
        else:
            seeds = [check_seed(s) for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: expected {self.num_envs} seeds, got {len(seeds)}")
        mask = (options or {}).get("reset_mask")
        if mask is not None:
            mask = np.asarray(mask)
            if mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
                raise ValueError(f"reset_mask: expected a bool array of shape ({self.num_envs},)")
        super().reset(seed=seed if isinstance(seed, int) else None)
        obs, info = self._core.reset(seeds, mask)
        return obs, vector_infos(info)

    def step(
        self, actions: Any
    ) -> tuple[
        NDArray[np.float32],
        NDArray[np.float32],
        NDArray[np.bool_],
        NDArray[np.bool_],
        dict[str, Any],
    ]:
        a = check_actions(actions, (self.num_envs, _rmp_gym.ACT_DIM))
        obs, reward, terminated, truncated, info = self._core.step(a)
        infos = vector_infos(info)
        if self.autoreset_mode == AutoresetMode.SAME_STEP and info["has_final"].any():
            has_final = info["has_final"]
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(has_final):
                final_obs[i] = info["final_obs"][i]
            final_info = vector_infos(info["final_info"])
            for key in INFO_KEYS:
                final_info["_" + key] = has_final.copy()
            infos.update(
                final_obs=final_obs,
                _final_obs=has_final,
                final_info=final_info,
                _final_info=has_final.copy(),
            )
        return obs, reward, terminated, truncated, infos

    def render(self) -> tuple[NDArray[np.uint8], ...] | None:  # type: ignore[override]
        if self.render_mode is None:
            self._render_env(0)  # warns
            return None
        frames = [self._render_env(i) for i in range(self.num_envs)]
        return tuple(f for f in frames if f is not None)
