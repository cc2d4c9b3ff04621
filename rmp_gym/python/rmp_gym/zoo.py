"""rl-baselines3-zoo support: run zoo's training on the native batch.

rl-zoo3 builds its envs with SB3's ``make_vec_env``: a ``DummyVecEnv`` of single
``gymnasium.make`` envs, each with its own ``Monitor``, stepped one by one in Python.
:func:`native_vec_env`, named as the ``vec_env_wrapper`` in the zoo hyperparameter files
(``training/hyperparams/*.yml``), replaces that ``DummyVecEnv`` by one
:class:`rmp_gym.sb3.RMPVecEnv` of the same size, configuration, time limit and seed,
inside a ``VecMonitor`` (which gives zoo its episode statistics); zoo then adds its
``VecNormalize`` on top as usual. Env ``i`` runs the same episodes either way (seeded
``seed + i``): only the speed differs.

Example (from the repository root)::

    python -m rl_zoo3.train --algo ppo --env RMPBalance-v0 --gym-packages rmp_gym \\
        --conf-file training/hyperparams/ppo.yml
"""

from __future__ import annotations

from typing import Any

from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecMonitor

from rmp_gym.envs.common import NO_LIMIT
from rmp_gym.sb3 import RMPVecEnv

__all__ = ["native_vec_env"]


def native_vec_env(venv: VecEnv, threads: int = 1) -> VecEnv:
    """The ``RMPVecEnv`` (in a ``VecMonitor``) that does what ``venv``, zoo's
    ``DummyVecEnv`` of RMPBalance-v0 envs, would; ``venv`` is closed. Any other vec env
    is returned as it is."""
    if not isinstance(venv, DummyVecEnv):
        return venv
    first = venv.envs[0]
    config: dict[str, Any] = {**first.unwrapped.config}  # type: ignore[attr-defined]
    spec = first.unwrapped.spec
    if spec is not None and spec.max_episode_steps is not None:
        # gymnasium.make's TimeLimit truncated these envs; the batch does it itself.
        config["max_episode_steps"] = min(int(spec.max_episode_steps), NO_LIMIT)
    seeds = getattr(venv, "_seeds", None) or [None]
    seed = seeds[0]
    n = venv.num_envs
    venv.close()
    return VecMonitor(RMPVecEnv(num_envs=n, seed=seed, threads=threads, **config))
