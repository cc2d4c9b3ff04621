"""A native stable-baselines3 ``VecEnv`` over the Rust batch.

``RMPVecEnv`` is the whole batch in one object (not a ``DummyVecEnv`` of single envs):
one Rust call steps every env and resets the ended ones in the same step, as SB3
expects. Infos carry ``terminal_observation``, ``TimeLimit.truncated``, ``is_success``
(of the final state when an episode ends), ``tilt_deg``, ``lyapunov``, ``energy`` and
``reason``. ``VecMonitor``, ``VecNormalize`` and ``evaluate_policy`` work on it.

Example::

    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor
    from rmp_gym.sb3 import RMPVecEnv
    venv = VecMonitor(RMPVecEnv(num_envs=16, seed=0))
    PPO("MlpPolicy", venv).learn(10_000)
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from rmp_gym import _rmp_gym
from rmp_gym.config import dumps, make_config
from rmp_gym.envs.rmp_balance import (
    REASONS,
    CoreBacked,
    check_actions,
    random_seed,
    spaces_for,
)
from rmp_gym.physics import as_state_array

__all__ = ["RMPVecEnv"]


class RMPVecEnv(CoreBacked, VecEnv):
    """``num_envs`` RMPBalance-v0 envs for stable-baselines3.

    :param num_envs: batch size.
    :param seed: seed of env 0 (env ``i`` gets ``seed + i``); ``None``: random. ``seed()``
        reseeds at the next ``reset()``, as SB3 defines it.
    :param threads: worker threads of the Rust step (results do not depend on it).
    :param render_mode: ``None`` or ``"rgb_array"``.
    :param config: any ``EnvConfig`` field (see :class:`rmp_gym.RMPBalanceEnv`).
    """

    def __init__(
        self,
        num_envs: int = 1,
        seed: int | None = None,
        threads: int = 1,
        render_mode: str | None = None,
        **config: Any,
    ) -> None:
        self.config = make_config(**config)
        self.render_mode = render_mode
        obs_space, act_space = spaces_for(self.config)
        base = random_seed() if seed is None else int(seed)
        self._core = _rmp_gym.BatchEnv(dumps(self.config), num_envs, base, "same_step", threads)
        self._actions: NDArray[np.float32] | None = None
        self._renderer: Any = None
        super().__init__(num_envs, obs_space, act_space)
        # The first reset() starts env i's episode of seed `base + i`, as a single env's
        # reset(seed=base + i) and SB3's `venv.seed(base)` do.
        self._seeds = [base + i for i in range(num_envs)]
        self._obs: NDArray[np.float32] | None = None

    # -- the VecEnv protocol ----------------------------------------------------------

    def reset(self) -> NDArray[np.float32]:
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        obs, info = self._core.reset(seeds, None)
        # Per-env options (``set_options``): ``{"state": s}`` starts env i from state s.
        for i, opts in enumerate(self._options):
            if opts.get("state") is not None:
                obs_i, info_i = self._core.reset_to_state(i, as_state_array(opts["state"]))
                obs[i] = obs_i[i]
                for key in info:
                    info[key][i] = info_i[key][i]
        self.reset_infos = self._infos(info, None)
        self._reset_seeds()
        self._reset_options()
        self._obs = obs
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = check_actions(actions, (self.num_envs, _rmp_gym.ACT_DIM))

    def step_wait(self) -> VecEnvStepReturn:
        assert self._actions is not None, "step_async must come first"
        obs, reward, terminated, truncated, info = self._core.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        infos = self._infos(info, dones)
        final_obs = info["final_obs"]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = final_obs[i]
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        self._obs = obs
        return obs, reward, dones, infos

    def _infos(self, info: dict[str, Any], dones: NDArray[np.bool_] | None) -> list[dict[str, Any]]:
        tilt, lyap, energy = info["tilt_deg"], info["lyapunov"], info["energy"]
        success, reason = info["is_success"], info["reason"]
        if dones is not None and dones.any():
            # For an ended episode SB3 reads the info of its final state.
            fin = info["final_info"]
            tilt = np.where(dones, fin["tilt_deg"], tilt)
            lyap = np.where(dones, fin["lyapunov"], lyap)
            energy = np.where(dones, fin["energy"], energy)
            success = np.where(dones, fin["is_success"], success)
            reason = np.where(dones, fin["reason"], reason)
        return [
            {
                "tilt_deg": t,
                "lyapunov": v,
                "energy": e,
                "is_success": bool(s),
                "reason": REASONS[r],
                "TimeLimit.truncated": False,
            }
            for t, v, e, s, r in zip(
                tilt.tolist(),
                lyap.tolist(),
                energy.tolist(),
                success.tolist(),
                reason.tolist(),
                strict=True,
            )
        ]

    def close(self) -> None:
        self._renderer = None

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        if indices is not None and sorted(self._get_indices(indices)) != list(range(self.num_envs)):
            raise ValueError("indices: RMPVecEnv's attributes belong to the whole batch")
        setattr(self, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        if method_name == "render":
            return [self._render(i) for i in self._get_indices(indices)]
        method = getattr(self, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            return [None for _ in range(self.num_envs)]
        return [self._render(i) for i in range(self.num_envs)]

    # -- extras -----------------------------------------------------------------------

    def _render(self, index: int) -> NDArray[np.uint8] | None:
        return self._frame(index) if self.render_mode == "rgb_array" else None

    def _get_indices(self, indices: VecEnvIndices) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices
