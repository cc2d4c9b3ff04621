"""Theorem 1 of the paper as an expert policy with stable-baselines3's ``predict``.

The law (eqs. 28–30) is evaluated in Rust for the whole batch, from the observation
(so with whatever noise it carries) and the task's *nominal* parameters, and mapped into
the action box, where it saturates like any policy. Evaluation code can treat learned and
expert policies alike::

    from stable_baselines3.common.evaluation import evaluate_policy
    from rmp_gym.experts import Theorem1Policy
    from rmp_gym.sb3 import RMPVecEnv
    env = RMPVecEnv(num_envs=8, seed=0)
    mean, std = evaluate_policy(Theorem1Policy(env), env, n_eval_episodes=16)

The law needs raw observations. Given an env whose observations a wrapper changes (SB3's
``VecNormalize`` with ``norm_obs``, Gymnasium's ``NormalizeObservation`` or any
observation wrapper, a changed observation space), the expert refuses to be built
(``ValueError``): build it on the env under the wrapper and feed it raw observations
(e.g. ``VecNormalize.get_original_obs()``).

Its actions are in the task's action box, so a wrapper that changes what an action means
(Gymnasium's ``RescaleAction``, ``TransformAction`` or any other action wrapper, a
changed action space, in a single or a vector env, or an SB3 wrapper with another action
space) is refused as well, not adapted to. ``ClipAction`` alone is accepted: it clips to
the env's own box, where the expert's actions already are.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray

from rmp_gym import _rmp_gym
from rmp_gym.config import EnvConfig, Gains, thaw

__all__ = ["Theorem1Policy"]


def _sb3_vec_env_types() -> tuple[Any, ...]:
    try:
        from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper, VecNormalize
    except ImportError:  # SB3 is an optional dependency
        return ()
    return VecEnv, VecEnvWrapper, VecNormalize


def _refuse(what: str, who: str = "Theorem 1") -> None:
    raise ValueError(
        f"env: {what} changes the observations, but {who} needs raw ones; build the "
        "expert on the env under that wrapper and give it raw observations "
        "(e.g. VecNormalize.get_original_obs())"
    )


def _refuse_action(what: str, who: str = "Theorem 1") -> None:
    raise ValueError(
        f"env: {what} changes what an action means, but {who}'s actions are in the "
        "task's action box; build the expert on the env under that wrapper and give the "
        "env its actions directly"
    )


def _keeps_actions(wrapper: Any, clip: type[Any]) -> bool:
    """``ClipAction`` clips to the inner env's box: the expert's actions pass unchanged."""
    return isinstance(wrapper, clip)


def _check_single(
    env: gym.Env[Any, Any], box: gym.spaces.Box, act: gym.spaces.Box, who: str = "Theorem 1"
) -> None:
    """A Gymnasium wrapper chain leaves the observations as the env makes them, and the
    actions as the env reads them."""
    from gymnasium.wrappers import ClipAction

    while isinstance(env, gym.Wrapper):
        if isinstance(env, gym.ObservationWrapper):
            _refuse(type(env).__name__, who)
        if env.observation_space != box:
            _refuse(f"{type(env).__name__} (a changed observation space)", who)
        if not _keeps_actions(env, ClipAction):
            if isinstance(env, gym.ActionWrapper):
                _refuse_action(type(env).__name__, who)
            if env.action_space != env.env.action_space:
                _refuse_action(f"{type(env).__name__} (a changed action space)", who)
        env = env.env
    if env.action_space != act:
        _refuse_action(f"{type(env).__name__} (a changed action space)", who)


def _check_raw(source: Any, config: Mapping[str, Any], who: str = "Theorem 1") -> None:
    """Refuse a source whose observations are not the env's raw ones."""
    from gymnasium.wrappers.vector import ClipAction as VectorClipAction

    from rmp_gym.envs.common import spaces_for

    box, act = spaces_for(config)
    sb3 = _sb3_vec_env_types()
    if sb3 and isinstance(source, sb3[0]):  # an SB3 VecEnv, wrappers first
        venv: Any = source
        while isinstance(venv, sb3[1]):
            if isinstance(venv, sb3[2]) and venv.norm_obs:
                _refuse("VecNormalize (norm_obs=True)", who)
            if venv.observation_space != box:
                _refuse(f"{type(venv).__name__} (a changed observation space)", who)
            if venv.action_space != venv.venv.action_space:
                _refuse_action(f"{type(venv).__name__} (a changed action space)", who)
            venv = venv.venv
        if venv.observation_space != box:
            _refuse(f"{type(venv).__name__} (a changed observation space)", who)
        if venv.action_space != act:
            _refuse_action(f"{type(venv).__name__} (a changed action space)", who)
        for env in getattr(venv, "envs", ()):  # DummyVecEnv's single envs
            _check_single(env, box, act, who)
    elif isinstance(source, gym.vector.VectorEnv):
        env = source
        while isinstance(env, gym.vector.VectorWrapper):
            if isinstance(env, gym.vector.VectorObservationWrapper):
                _refuse(type(env).__name__, who)
            if env.single_observation_space != box:
                _refuse(f"{type(env).__name__} (a changed observation space)", who)
            if not _keeps_actions(env, VectorClipAction):
                if isinstance(env, gym.vector.VectorActionWrapper):
                    _refuse_action(type(env).__name__, who)
                if env.single_action_space != env.env.single_action_space:
                    _refuse_action(f"{type(env).__name__} (a changed action space)", who)
            env = env.env
        if env.single_observation_space != box:
            _refuse(f"{type(env).__name__} (a changed observation space)", who)
        if env.single_action_space != act:
            _refuse_action(f"{type(env).__name__} (a changed action space)", who)
        for sub in getattr(env, "envs", ()):  # SyncVectorEnv's single envs
            _check_single(sub, box, act, who)
    elif isinstance(source, gym.Env):
        _check_single(source, box, act, who)


def _config_of(source: Any, who: str = "Theorem 1") -> dict[str, Any]:
    """The configuration of a config dict or ``EnvConfig``, an env, a Gymnasium vector
    env or an SB3 ``VecEnv`` (wrapped or not); every env of a vector env must run the
    same task. ``who``: the controller named when a wrapper is refused."""
    if source is None:
        return EnvConfig().to_dict()
    if isinstance(source, EnvConfig):
        return source.to_dict()
    if isinstance(source, Mapping):
        return EnvConfig(thaw(source)).to_dict()
    sb3 = _sb3_vec_env_types()
    configs: list[Any]
    unwrapped: Any
    if sb3 and isinstance(source, sb3[0]):
        configs = list(source.get_attr("config"))  # SB3: a list over all envs
    elif isinstance(source, gym.vector.VectorEnv):
        unwrapped = source.unwrapped
        own = getattr(unwrapped, "config", None)
        # Gymnasium's Sync/AsyncVectorEnv: a tuple over all envs, no `indices`.
        configs = [own] if isinstance(own, Mapping) else list(unwrapped.get_attr("config"))
    elif isinstance(getattr(getattr(source, "unwrapped", None), "config", None), Mapping):
        configs = [source.unwrapped.config]
    else:
        raise ValueError(f"env: cannot find an RMP configuration on {type(source).__name__}")
    if not configs or not all(isinstance(c, Mapping) for c in configs):
        raise ValueError(f"env: cannot find an RMP configuration on {type(source).__name__}")
    if any(thaw(c) != thaw(configs[0]) for c in configs[1:]):
        raise ValueError("env: its envs run different tasks; build one expert per task")
    config: dict[str, Any] = thaw(configs[0])
    _check_raw(source, config, who)
    return config


def observation_batch(observation: Any) -> tuple[NDArray[np.float32], bool]:
    """One observation ``(32,)`` or a batch ``(N, 32)`` as a contiguous float32 batch, and
    whether it was one; ``ValueError`` for another dtype, shape or a non-finite value."""
    obs = np.asarray(observation)
    if obs.dtype.kind != "f":
        raise ValueError(f"observation: expected a floating-point array, got {obs.dtype}")
    if obs.ndim not in (1, 2) or obs.shape[-1] != _rmp_gym.OBS_DIM:
        raise ValueError(
            f"observation: expected shape ({_rmp_gym.OBS_DIM},) or "
            f"(N, {_rmp_gym.OBS_DIM}), got {obs.shape}"
        )
    single = obs.ndim == 1
    with np.errstate(over="ignore"):
        batch = np.ascontiguousarray(obs.reshape(1, -1) if single else obs, dtype=np.float32)
    # Checked after the conversion: a float64 value beyond float32's range is inf.
    if not np.all(np.isfinite(batch)):
        raise ValueError("observation: contains a non-finite value (as float32)")
    return batch, single


class Theorem1Policy:
    """The Lyapunov controller of Theorem 1 acting through the action box.

    :param env: an RMP env (wrapped or not), its native vector env, Gymnasium's
        ``SyncVectorEnv``/``AsyncVectorEnv`` of it, an SB3 ``VecEnv`` (``RMPVecEnv``,
        ``DummyVecEnv``, ``SubprocVecEnv``, wrapped or not), or a configuration (an
        :class:`rmp_gym.EnvConfig` or a dict); ``None``: the default task. An env whose
        observations a wrapper changes is refused, and so is one whose actions a wrapper
        rescales, transforms or otherwise changes (``ClipAction`` alone is accepted: see
        the module).
    :param gains: Theorem 1 gains (a :class:`rmp_gym.Gains`, or a dict merged into the
        task's); ``None``: the task's ``gains`` (by default the paper's).

    ``config`` and ``gains`` are the complete values, as dicts.
    """

    def __init__(self, env: Any = None, gains: Gains | Mapping[str, Any] | None = None) -> None:
        self.config = _config_of(env)
        typed = Gains(self.config["gains"]).replace(gains)
        self.gains = typed.to_dict()
        self._expert = _rmp_gym.Theorem1Expert(self.config, typed)

    def predict(
        self,
        observation: NDArray[np.floating] | dict[str, Any],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], tuple[np.ndarray, ...] | None]:
        """Actions for one observation ``(32,)`` or a batch ``(N, 32)``; ``state`` is
        passed through (the law is memoryless)."""
        batch, single = observation_batch(observation)
        actions = self._expert.actions(batch)
        return (actions[0] if single else actions), state

    def __call__(self, observation: NDArray[np.floating]) -> NDArray[np.float32]:
        return self.predict(observation)[0]

    def __getstate__(self) -> dict[str, Any]:
        return {"config": self.config, "gains": self.gains}

    def __setstate__(self, d: dict[str, Any]) -> None:
        self.config, self.gains = d["config"], d["gains"]
        self._expert = _rmp_gym.Theorem1Expert(self.config, self.gains)
