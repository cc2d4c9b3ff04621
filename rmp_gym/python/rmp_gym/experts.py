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

The expert needs raw observations: give it an unnormalised env, not a ``VecNormalize``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from rmp_gym import _rmp_gym
from rmp_gym.config import dumps, make_config, make_gains

__all__ = ["Theorem1Policy"]


def _config_of(source: Any) -> dict[str, Any]:
    if source is None:
        return make_config()
    if isinstance(source, dict):
        return make_config(source)
    for obj in (source, getattr(source, "unwrapped", None)):
        cfg = getattr(obj, "config", None)
        if isinstance(cfg, dict):
            return cfg
    if hasattr(source, "get_attr"):  # an SB3 VecEnv wrapper chain
        return source.get_attr("config", indices=[0])[0]
    raise ValueError(f"env: cannot find an RMP configuration on {type(source).__name__}")


class Theorem1Policy:
    """The Lyapunov controller of Theorem 1 acting through the action box.

    :param env: an RMP env, vector env, SB3 ``RMPVecEnv`` (wrapped or not), or a config
        dict; ``None``: the default task.
    :param gains: Theorem 1 gains (dict, merged into the task's); ``None``: the task's
        ``gains`` (by default the paper's).
    """

    def __init__(self, env: Any = None, gains: dict[str, Any] | None = None) -> None:
        self.config = _config_of(env)
        self.gains = make_gains(self.config["gains"], **(gains or {}))
        self._expert = _rmp_gym.Theorem1Expert(dumps(self.config), dumps(self.gains))

    def predict(
        self,
        observation: NDArray[np.floating] | dict[str, Any],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], tuple[np.ndarray, ...] | None]:
        """Actions for one observation ``(32,)`` or a batch ``(N, 32)``; ``state`` is
        passed through (the law is memoryless)."""
        obs = np.asarray(observation)
        if obs.dtype.kind != "f":
            raise ValueError(f"observation: expected a floating-point array, got {obs.dtype}")
        if obs.ndim not in (1, 2) or obs.shape[-1] != _rmp_gym.OBS_DIM:
            raise ValueError(
                f"observation: expected shape ({_rmp_gym.OBS_DIM},) or "
                f"(N, {_rmp_gym.OBS_DIM}), got {obs.shape}"
            )
        if not np.all(np.isfinite(obs)):
            raise ValueError("observation: contains a non-finite value")
        single = obs.ndim == 1
        batch = np.ascontiguousarray(obs.reshape(1, -1) if single else obs, dtype=np.float32)
        actions = self._expert.actions(batch)
        return (actions[0] if single else actions), state

    def __call__(self, observation: NDArray[np.floating]) -> NDArray[np.float32]:
        return self.predict(observation)[0]

    def __getstate__(self) -> dict[str, Any]:
        return {"config": self.config, "gains": self.gains}

    def __setstate__(self, d: dict[str, Any]) -> None:
        self.config, self.gains = d["config"], d["gains"]
        self._expert = _rmp_gym.Theorem1Expert(dumps(self.config), dumps(self.gains))
