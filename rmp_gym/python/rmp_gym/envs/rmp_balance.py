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

With ``model="fixed_masses"`` the box keeps its seven components, so that one policy
shape fits every model, but ``a_4..a_6`` move nothing and cost nothing (see Rewards).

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
``c_effort = ‖a‖²/7`` (``model="fixed_masses"``: ``(a_0² + … + a_3²)/7``, the proof-mass
actions being free). The heading does not enter. Weights: ``reward`` keyword; two more
terms are off by default: ``action_rate`` (``w min(1, ‖a_k − a_{k−1}‖²/7)``, chatter) and
``success`` (``w`` at each step whose state fails the success test of ``info["is_success"]``,
0 at one that passes it). The single
env returns a Python ``float``; the vector envs return float64 arrays, as Gymnasium's
``SyncVectorEnv`` (the core computes in float32, so the values are float32 numbers).

## Starting State

Tilt uniform in [0°, 50°] about a uniformly random horizontal axis, uniform heading,
uniform PMA attitude; ``ρ − ρ_e ∈ ±0.05``, ``s_i − s_e,i ∈ ±0.02``, rates uniform in
``ρ̇ ∈ ±0.05``, ``Ω_L,i ∈ ±0.1``, ``Ω_PL,i ∈ ±0.2``, ``ṡ_i ∈ ±0.01`` (``start`` keyword).
``reset(options={"state": s})`` starts from a given state (a ``physics.State``, a dict
of its fields, or 32 real numbers), validated; any other option key is refused.

## Episode End

Terminated when the leg falls (tilt ≥ 90°: the CoM reaches the ground plane), ρ or s
leave their limits, a rate leaves the observation bounds, or the state goes non-finite;
``info["reason"]`` says which (``"fell"``, ``"leg_limit"``, ``"mass_limit"``,
``"velocity_limit"``, ``"non_finite"``). Truncated after ``max_episode_steps`` steps
(1000: 20 s at 50 Hz). Made directly (``RMPBalanceEnv()``) the env truncates itself, as
its vector envs do, so ``config`` describes the task exactly and ``RMPVecEnv(**config)``
rebuilds it. Made by ``gymnasium.make``, whose ``TimeLimit`` (the registered 1000 steps,
or ``gymnasium.make(..., max_episode_steps=N)``) truncates it, the env leaves truncation to
that wrapper, so that ``N`` is obeyed beyond 1000 too; ``config["max_episode_steps"]``
then still reports the task's own value (1000), not ``N``, which only the wrapper knows
(give it in ``config={"max_episode_steps": N}`` too for both to agree). An episode lasts
``max_episode_steps · dt`` seconds: a ``dt`` given without ``max_episode_steps`` changes
its duration, and the constructors warn (``EpisodeDurationWarning``).

## Info

``tilt_deg``, ``lyapunov`` (Theorem 1's V), ``energy``, ``is_success`` (tilt ≤ 2°,
‖Ω_L‖ ≤ 0.1 rad/s, |ρ − ρ_e| ≤ 0.02 m), ``reason``, and ``reward_terms``, a dict of the
reward's terms that sum to it, as Gymnasium's MuJoCo envs report ``reward_ctrl``:
``alive`` (the constant 1) and, per ``reward`` weight, its contribution ``−w_k c_k``:
``tilt``, ``rho``, ``s``, ``velocity`` (the motion cost), ``effort``, ``action_rate`` and
``success``. They are
float64, computed by the core with the reward: ``sum(info["reward_terms"].values())``
is the reward before its rounding to float32 (within 2⁻²⁴ of the returned reward).
After a reset (no reward yet) every term is 0. The vector envs give a dict of arrays
(with ``_alive``, ... masks, as ``SyncVectorEnv`` nests a dict); ``RMPVecEnv`` one dict
per env, of the final step for an ended episode.

## Arguments

Every field of the core's ``EnvConfig`` as a keyword (the table below, made from
``EnvConfig.fields()``), nested dicts merged into the defaults, or a whole configuration
as ``config=`` (an ``EnvConfig`` or a dict); and ``render_mode="rgb_array"``
(``metadata["render_fps"]`` is ``1/dt``: one frame per control step, as Gymnasium's
MuJoCo envs) with ``render_options``, a dict of frame options (not
part of ``config``): ``width``, ``height`` (pixels, default 480), ``camera`` (``"oblique"``,
``"front"``, ``"side"``, ``"top"``) or ``azimuth_deg``/``elevation_deg``/``distance``,
``show_tilt_bar``, ``overlay=True`` (the episode's time, the tilt in degrees and
Theorem 1's V written on the frame), or ``views=("front", "side")`` (several views side by
side, with ``width``, ``height``, ``overlay``). An unknown option or a bad value is a
``ValueError``/``TypeError`` naming ``render_options.<option>``;
``env.unwrapped.configure_renderer(**options)`` changes them later. Example::

    gym.make("RMPBalance-v0", render_mode="rgb_array",
             render_options={"width": 640, "height": 480, "camera": "front", "overlay": True})

``env.unwrapped.config`` reports the complete
configuration, read-only (``TypeError`` on an edit, which the env would not see;
``copy.deepcopy`` gives a plain copy). ``env.unwrapped.set_config(...)`` changes the task
from the next reset (see :meth:`CoreBacked.set_config`), for curricula; it cannot change
the observation space, nor, under ``gymnasium.make``, ``max_episode_steps``.

## Vectorized environment

``gymnasium.make_vec("RMPBalance-v0", num_envs=N)`` returns the native
:class:`RMPBalanceVectorEnv` (one Rust batch, optionally on several threads), with
``autoreset_mode`` NEXT_STEP (default), SAME_STEP or DISABLED, ``SyncVectorEnv``'s
``call``/``get_attr``/``set_attr`` and float64 rewards. ``num_envs`` and ``threads`` must
be ints. For stable-baselines3 use ``rmp_gym.sb3.RMPVecEnv``.

## Version History

* v0: initial release.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from rmp_gym import _rmp_gym
from rmp_gym._config_kwargs import EnvConfigKwargs
from rmp_gym.config import EnvConfig
from rmp_gym.envs.base import CoreBacked, PerEnvAccess
from rmp_gym.envs.checks import (
    check_actions,
    check_count,
    check_options,
    check_seed,
    checked_state,
    checked_state_batch,
)
from rmp_gym.envs.common import (
    INFO_KEYS,
    NO_LIMIT,
    REASONS,
    config_from,
    random_seed,
    reason_strings,
    render_fps,
    spaces_for,
    with_keyword_table,
)

if TYPE_CHECKING:
    from typing_extensions import Unpack

__all__ = ["RMPBalanceEnv", "RMPBalanceVectorEnv", "autoreset_mode_of", "vector_infos"]

_DEFAULTS = EnvConfig()
"""The core's default task: the defaults the constructors' keyword table shows."""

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


class RMPBalanceEnv(gym.Env[NDArray[np.float32], NDArray[np.float32]], CoreBacked):
    __doc__ = with_keyword_table(__doc__, _DEFAULTS)

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(
        self,
        render_mode: str | None = None,
        render_options: Mapping[str, Any] | None = None,
        *,
        config: EnvConfig | Mapping[str, Any] | None = None,
        **overrides: Unpack[EnvConfigKwargs],
    ) -> None:
        env_config = config_from(config, overrides)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: {render_mode!r} is not one of ['rgb_array']")
        self.render_mode = render_mode
        self._core_truncation_off = False
        self._init_config(env_config)
        self.metadata = {**self.metadata, "render_fps": render_fps(self._config["dt"])}
        self.observation_space, self.action_space = spaces_for(self._env_config)  # type: ignore[assignment]
        self._core = _rmp_gym.BatchEnv(self._env_config, 1, random_seed(), "disabled", 1)
        self._init_render_options(render_options)

    # -- who truncates ----------------------------------------------------------------
    # Made directly, the env truncates after `config["max_episode_steps"]` steps itself.
    # `gymnasium.make` always wraps it in a TimeLimit (the registered 1000 steps, or its
    # own `max_episode_steps=N`, or none for -1) and sets `spec` right after building it:
    # from the next reset on, the TimeLimit alone truncates, so that `make`'s argument is
    # obeyed. The core learns it where it learns every configuration change, at a reset.

    @property
    def _time_limit_outside(self) -> bool:
        """Whether an outer ``TimeLimit`` truncates: the env was made by ``gymnasium.make``."""
        return self.spec is not None

    def _core_config(self, config: EnvConfig) -> EnvConfig:
        # What the core runs: the reported configuration, without its own truncation
        # while an outer TimeLimit truncates.
        if self._core_truncation_off:
            return config.replace(max_episode_steps=NO_LIMIT)
        return config

    def _apply_pending(self) -> None:
        if self._core_truncation_off != self._time_limit_outside:
            self._core_truncation_off = self._time_limit_outside
            if self._pending is None:
                self._pending = self._env_config  # the same task, truncated by the other side
        super()._apply_pending()

    def _observation_box(self) -> Any:
        return self.observation_space

    def _check_config_change(self, new: EnvConfig) -> None:
        super()._check_config_change(new)
        if self._time_limit_outside and new.max_episode_steps != self._config["max_episode_steps"]:
            raise ValueError(
                "max_episode_steps: this env was made by gymnasium.make, whose TimeLimit "
                "truncates it; pass gymnasium.make(..., max_episode_steps=N) instead"
            )

    # -- the Env API ------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        seed = check_seed(seed)
        opts = check_options(options, {"state"})
        config = self._config_for_reset()
        # Everything is checked before anything changes: a rejected seed, option or
        # state leaves the env as it was.
        x = None if opts.get("state") is None else checked_state(opts["state"], config)
        self._apply_pending()
        super().reset(seed=seed)
        if x is None:
            obs, info = self._core.reset(None if seed is None else [seed], None)
        else:
            # From a given state the generator is only reseeded (if asked); it then
            # draws the observation noise.
            if seed is not None:
                self._core.reset([seed], None)
            obs, info = self._core.reset_to_state(0, x)
        return obs[0], self._info(info)

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        a = check_actions(action, (_rmp_gym.ACT_DIM,)).reshape(1, _rmp_gym.ACT_DIM)
        obs, reward, terminated, truncated, info = self._core.step(a)
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), self._info(info)

    def render(self) -> NDArray[np.uint8] | None:
        return self._render_env(0)

    @property
    def state(self) -> NDArray[np.float64]:
        """The current state, flat (see :mod:`rmp_gym.physics`)."""
        return self._state_of(0)

    @staticmethod
    def _info(info: dict[str, Any]) -> dict[str, Any]:
        out = {key: info[key][0].item() for key in INFO_KEYS}  # float, bool, int
        out["reason"] = REASONS[out["reason"]]
        out["reward_terms"] = {k: float(v[0]) for k, v in info["reward_terms"].items()}
        return out


def vector_infos(info: dict[str, Any], mask: NDArray[np.bool_] | None = None) -> dict[str, Any]:
    """Core info arrays in Gymnasium's vector layout: every key with its ``_key`` mask
    (``mask``, all true by default), and ``reward_terms`` a dict of arrays with masks of
    its own, as ``SyncVectorEnv`` nests a dict-valued info."""
    out: dict[str, Any] = {}
    n = len(info["tilt_deg"])

    def flag() -> NDArray[np.bool_]:
        return np.ones(n, dtype=bool) if mask is None else mask.copy()

    for key in INFO_KEYS:
        value = info[key]
        out[key] = reason_strings(value) if key == "reason" else value
        out["_" + key] = flag()
    terms: dict[str, Any] = {}
    for name, value in info["reward_terms"].items():
        terms[name] = value
        terms["_" + name] = flag()
    out["reward_terms"] = terms
    out["_reward_terms"] = flag()
    return out


class RMPBalanceVectorEnv(VectorEnv, PerEnvAccess):
    """``num_envs`` RMPBalance-v0 envs as one Rust batch (see :class:`RMPBalanceEnv`).

    Env ``i`` of ``reset(seed=s)`` is seeded with ``s + i``, exactly as a single env
    ``reset(seed=s + i)``, so results do not depend on ``num_envs`` or ``threads``.
    Rewards are float64, as ``SyncVectorEnv``'s.

    Reset options: ``{"reset_mask": mask}`` resets a subset (DISABLED mode);
    ``{"state": X}`` with ``X`` of shape ``(num_envs, 32)`` starts env ``i`` from row
    ``i`` (of the envs reset), every row validated before anything changes. Any other
    key is refused.

    The configuration keywords (``config=`` and one per ``EnvConfig`` field,
    keyword-only) are :class:`RMPBalanceEnv`'s (see its table).

    ``call``, ``get_attr`` and ``set_attr`` behave as ``SyncVectorEnv``'s over single
    envs: ``get_attr("state")`` gives each env's state, ``call("set_config", ...)``
    changes the task (see :meth:`set_config`), and attributes of the whole batch
    (``config``, ``threads``, ...) can only be set to one value for every env.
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
        render_options: Mapping[str, Any] | None = None,
        threads: int = 1,
        *,
        config: EnvConfig | Mapping[str, Any] | None = None,
        **overrides: Unpack[EnvConfigKwargs],
    ) -> None:
        env_config = config_from(config, overrides)
        mode = autoreset_mode_of(autoreset_mode)
        if render_mode is not None and render_mode != "rgb_array":
            raise ValueError(f"render_mode: {render_mode!r} is not one of ['rgb_array']")
        self.num_envs = check_count(num_envs, "num_envs")
        threads = check_count(threads, "threads")
        self.render_mode = render_mode
        self.autoreset_mode = mode
        self._init_config(env_config)
        self.metadata = {
            **self.metadata,
            "autoreset_mode": mode,
            "render_fps": render_fps(self._config["dt"]),
        }
        self.single_observation_space, self.single_action_space = spaces_for(self._env_config)
        self._core = _rmp_gym.BatchEnv(
            self._env_config, self.num_envs, random_seed(), _CORE_MODES[mode], threads
        )
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._init_env_attrs(self.num_envs)
        self._init_render_options(render_options)

    def _observation_box(self) -> Any:
        return self.single_observation_space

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
        opts = check_options(options, {"reset_mask", "state"})
        mask = opts.get("reset_mask")
        if mask is not None:
            mask = np.asarray(mask)
            if mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
                raise ValueError(f"reset_mask: expected a bool array of shape ({self.num_envs},)")
        selected = np.ones(self.num_envs, dtype=bool) if mask is None else mask
        # A pending configuration waits for a reset of every env.
        config = self._config_for_reset() if mask is None else self._config
        states = None
        if opts.get("state") is not None:
            states = checked_state_batch(opts["state"], config, self.num_envs, selected)
        if mask is None:
            self._apply_pending()
        super().reset(seed=seed if isinstance(seed, int) else None)
        if states is None or seeds is not None:
            obs, info = self._core.reset(seeds, mask)
        if states is not None:
            # As the single env: from given states the generators are only reseeded
            # (if asked), and then draw the observation noise.
            idx = np.flatnonzero(selected)
            obs, info = self._core.reset_to_states(idx.tolist(), np.ascontiguousarray(states[idx]))
        return obs, vector_infos(info)

    def step(
        self, actions: Any
    ) -> tuple[
        NDArray[np.float32],
        NDArray[np.float64],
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
            final_info = vector_infos(info["final_info"], has_final)
            infos.update(
                final_obs=final_obs,
                _final_obs=has_final,
                final_info=final_info,
                _final_info=has_final.copy(),
            )
        # The core computes rewards in float32; Gymnasium's vector envs return float64.
        return obs, reward.astype(np.float64), terminated, truncated, infos

    def render(self) -> tuple[NDArray[np.uint8], ...] | None:
        if self.render_mode is None:
            self._render_env(0)  # warns
            return None
        frames = [self._render_env(i) for i in range(self.num_envs)]
        return tuple(f for f in frames if f is not None)

    # -- SyncVectorEnv's call / get_attr / set_attr ---------------------------------

    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """Call method ``name`` of every env with ``args`` and ``kwargs`` (or get the
        attribute, if it is not callable); a tuple of the answers, one per env."""
        return tuple(self._call(name, list(range(self.num_envs)), args, kwargs))

    def get_attr(self, name: str) -> tuple[Any, ...]:
        """Attribute ``name`` of every env (a tuple), as ``SyncVectorEnv.get_attr``."""
        return self.call(name)

    def set_attr(self, name: str, values: Any) -> None:
        """Set attribute ``name`` of every env: ``values`` a list or tuple of one value
        per env, or one value for all (as ``SyncVectorEnv.set_attr``)."""
        if not isinstance(values, list | tuple):
            values = [values for _ in range(self.num_envs)]
        if len(values) != self.num_envs:
            raise ValueError(
                f"values: expected {self.num_envs} values (one per env), got {len(values)}"
            )
        self._set_attrs(name, dict(enumerate(values)))
