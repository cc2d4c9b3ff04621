"""A native stable-baselines3 ``VecEnv`` over the Rust batch.

``RMPVecEnv`` is the whole batch in one object (not a ``DummyVecEnv`` of single envs):
one Rust call steps every env and resets the ended ones in the same step, as SB3
expects. ``step`` returns SB3's list of ``num_envs`` info dicts, built only where SB3
reads them: the dict of an env whose episode ended at this step carries
``terminal_observation``, ``TimeLimit.truncated``, and ``is_success``, ``tilt_deg``,
``lyapunov``, ``energy``, ``reason`` and ``reward_terms`` (a dict of the terms that sum
to the reward, see :class:`rmp_gym.RMPBalanceEnv`) of its final state; the dict of an env still
running is empty (what SB3's algorithms, ``VecMonitor``, ``VecNormalize``,
``evaluate_policy`` and ``EvalCallback`` read exists only for ended envs). The per-step
quantities of every env are arrays in :attr:`RMPVecEnv.step_infos`, built when read
(``full_infos=True`` also puts them in every dict, at the cost of ``num_envs`` dicts of seven
entries per step: about as long as the Rust step itself at 4096 envs). Rewards are float64
(as ``SubprocVecEnv``'s and Gymnasium's vector envs'). ``VecMonitor``, ``VecNormalize``
and ``evaluate_policy`` work on it.

SB3's per-env contract holds: ``get_attr``, ``set_attr`` and ``env_method`` with
``indices`` address env ``i`` as a ``DummyVecEnv`` of single ``RMPBalanceEnv`` would
(``get_attr("state", indices=[1])``, ``env_method("states", indices=[1])``,
``env_method("render", indices=[0])``); attributes and methods of the whole batch
(``config``, ``threads``, ``set_config``) answer the same for every env and are set or
called for all envs at once (``ValueError`` naming ``indices`` for a strict subset).
``env_method("set_config", ...)`` changes the task for a curriculum (see
:meth:`rmp_gym.RMPBalanceEnv.set_config`).

Example::

    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor
    from rmp_gym.sb3 import RMPVecEnv
    venv = VecMonitor(RMPVecEnv(num_envs=16, seed=0))
    PPO("MlpPolicy", venv).learn(10_000)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from copy import deepcopy
from typing import TYPE_CHECKING, Any, SupportsIndex

import gymnasium as gym
import numpy as np
from numpy.typing import NDArray
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from rmp_gym import _rmp_gym
from rmp_gym._config_kwargs import EnvConfigKwargs
from rmp_gym.config import EnvConfig
from rmp_gym.envs.base import PerEnvAccess
from rmp_gym.envs.checks import (
    check_actions,
    check_count,
    check_options,
    check_seed,
    checked_state,
)
from rmp_gym.envs.common import (
    INFO_KEYS,
    REASONS,
    config_from,
    random_seed,
    reason_strings,
    render_fps,
    spaces_for,
)

if TYPE_CHECKING:
    from typing_extensions import Unpack

__all__ = ["RMPVecEnv", "StepInfos"]


class _Running(dict):  # type: ignore[type-arg]
    """The empty info of every running env in a fresh :class:`StepInfos`, never handed
    out through Python's list protocol (which gives a new dict instead); refuses Python
    mutation, since all the running envs of a step share it."""

    def _refuse(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError("a StepInfos placeholder is read-only: index the list for the env's dict")

    __setitem__ = __delitem__ = update = setdefault = pop = popitem = clear = _refuse  # type: ignore[assignment]


_RUNNING = _Running()


class StepInfos(list):  # type: ignore[type-arg]
    """SB3's list of ``num_envs`` info dicts, each made when first read.

    A ``list`` of length ``num_envs`` whose entries are dicts: indexing, slicing, iteration,
    ``copy``, pickling and ``deepcopy`` give every env its own dict (an empty one for a
    running env, made at that moment and kept, so mutations stick), while a step that no one
    reads builds none. Building ``num_envs`` dicts per step would cost as much as the Rust
    step itself at a few thousand envs.
    """

    def __init__(self, num_envs: int) -> None:
        super().__init__([_RUNNING] * num_envs)

    def _at(self, i: int) -> dict[str, Any]:
        d = list.__getitem__(self, i)
        if d is _RUNNING:
            d = {}
            list.__setitem__(self, i, d)
        return d  # type: ignore[no-any-return]

    def _materialised(self) -> list[dict[str, Any]]:
        return [self._at(i) for i in range(len(self))]

    def __getitem__(self, index: Any) -> Any:
        if isinstance(index, slice):
            return [self._at(i) for i in range(len(self))[index]]
        n = len(self)
        i = index.__index__()
        return self._at(i + n if i < 0 else i)

    def __iter__(self) -> Any:
        for i in range(len(self)):
            yield self._at(i)

    def __reversed__(self) -> Any:
        for i in reversed(range(len(self))):
            yield self._at(i)

    def copy(self) -> list[dict[str, Any]]:
        return self._materialised()

    def pop(self, index: Any = -1) -> dict[str, Any]:
        n = len(self)
        i = index.__index__()
        d = self._at(i + n if i < 0 else i)
        list.pop(self, i)
        return d

    def __add__(self, other: Any) -> list[Any]:
        return self._materialised() + list(other)

    def __radd__(self, other: Any) -> list[Any]:
        return list(other) + self._materialised()

    def __mul__(self, k: SupportsIndex) -> list[Any]:
        return self._materialised() * k

    __rmul__ = __mul__

    def __reduce_ex__(self, protocol: Any) -> Any:
        # A plain list of the dicts: nothing of the placeholder survives a copy.
        return (list, (self._materialised(),))


class RMPVecEnv(PerEnvAccess, VecEnv):
    """``num_envs`` RMPBalance-v0 envs for stable-baselines3.

    :param num_envs: batch size (an int).
    :param seed: seed of env 0 (env ``i`` gets ``seed + i``), an int in
        ``[0, 2**64 − num_envs]``; ``None``: random. ``seed()`` reseeds at the next
        ``reset()``, as SB3 defines it, with the same bounds.
    :param threads: worker threads of the Rust step (results do not depend on it).
    :param render_mode: ``None`` or ``"rgb_array"``.
    :param render_options: frame options (``width``, ``height``, ``camera``, ``overlay``,
        ``views``, ...), as :class:`rmp_gym.RMPBalanceEnv`'s; not part of ``config``.
    :param full_infos: every env's info dict carries the per-step quantities (``tilt_deg``,
        ``lyapunov``, ``energy``, ``is_success``, ``reason``, ``TimeLimit.truncated``), not
        only the ended envs' (default ``False``: see the module; the same quantities are
        always in :attr:`step_infos`).
    :param config: a whole configuration (an ``EnvConfig`` or a dict), keyword-only.
    :param overrides: one keyword per ``EnvConfig`` field, as
        :class:`rmp_gym.RMPBalanceEnv`'s (its table; ``None``: the default).

    ``set_options({"state": s})`` (or a list of one dict per env) starts those envs from
    the given states at the next ``reset()``; the options are validated when set
    (``ValueError`` naming the field, nothing stored) and consumed by that reset.
    """

    def __init__(
        self,
        num_envs: int = 1,
        seed: int | None = None,
        threads: int = 1,
        render_mode: str | None = None,
        render_options: Mapping[str, Any] | None = None,
        full_infos: bool = False,
        *,
        config: EnvConfig | Mapping[str, Any] | None = None,
        **overrides: Unpack[EnvConfigKwargs],
    ) -> None:
        env_config = config_from(config, overrides)
        num_envs = check_count(num_envs, "num_envs")
        if not isinstance(full_infos, bool):
            raise TypeError(f"full_infos: expected a bool, got {type(full_infos).__name__}")
        self.full_infos = full_infos
        threads = check_count(threads, "threads")
        checked_seed = check_seed(seed, num_envs - 1)
        self._init_config(env_config)
        self.render_mode = render_mode
        obs_space, act_space = spaces_for(self._env_config)
        base = random_seed() if checked_seed is None else checked_seed
        self._core = _rmp_gym.BatchEnv(self._env_config, num_envs, base, "same_step", threads)
        self._actions: NDArray[np.float32] | None = None
        self._renderer: Any = None
        self._init_render_options(render_options)
        self._init_env_attrs(num_envs)
        super().__init__(num_envs, obs_space, act_space)
        self.metadata = {**self.metadata, "render_fps": render_fps(self._config["dt"])}  # type: ignore[dict-item]
        # The first reset() starts env i's episode of seed `base + i`, as a single env's
        # reset(seed=base + i) and SB3's `venv.seed(base)` do.
        self._seeds = [base + i for i in range(num_envs)]
        self._obs: NDArray[np.float32] | None = None
        self._core_info: dict[str, Any] | None = None

    def _observation_box(self) -> Any:
        return self.observation_space

    # -- seeds and options: validated when given --------------------------------------

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Seed env ``i`` with ``seed + i`` at the next ``reset()`` (SB3's semantics);
        ``None`` draws a random uint32 base, as SB3 does. ``ValueError`` naming ``seed``,
        and nothing changed, for a non-int or one outside ``[0, 2**64 − num_envs]``."""
        if seed is None:
            # SB3's own draw, from NumPy's global generator (so np.random.seed repeats it).
            seed = int(np.random.randint(0, np.iinfo(np.uint32).max, dtype=np.uint32))  # noqa: NPY002
        base = check_seed(seed, self.num_envs - 1)
        assert base is not None
        self._seeds = [base + i for i in range(self.num_envs)]
        return self._seeds

    def set_options(self, options: list[dict[str, Any]] | dict[str, Any] | None = None) -> None:
        """Options for the next ``reset()`` (SB3's semantics): one dict for every env, or a
        list of one per env. ``{"state": s}`` starts that env from ``s``. Checked now,
        against the configuration that reset will run: a bad option raises and is not
        stored."""
        if options is None:
            options = {}
        per_env = [options] * self.num_envs if isinstance(options, dict) else options
        if not isinstance(per_env, list | tuple) or len(per_env) != self.num_envs:
            raise ValueError(f"options: expected a dict or a list of {self.num_envs} dicts")
        self._check_options(per_env)
        self._options = deepcopy(list(per_env))

    def _check_options(self, per_env: Sequence[Any]) -> list[NDArray[np.float64] | None]:
        config = self._config_for_reset()
        states: list[NDArray[np.float64] | None] = []
        for i, opts in enumerate(per_env):
            o = check_options(opts, {"state"})
            s = o.get("state")
            states.append(None if s is None else checked_state(s, config, f"options[{i}].state"))
        return states

    # -- the VecEnv protocol ----------------------------------------------------------

    def reset(self) -> NDArray[np.float32]:
        # Options and seeds were checked when set; check the states again against the
        # configuration this reset runs, before anything changes.
        states = self._check_options(self._options)
        self._apply_pending()
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        obs, info = self._core.reset(seeds, None)
        given = [i for i, x in enumerate(states) if x is not None]
        if given:
            rows = np.stack([x for x in states if x is not None])
            obs, info = self._core.reset_to_states(given, rows)
        self.reset_infos = self._infos(info, None)
        self._core_info = info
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
        self._core_info = info
        dones = terminated | truncated
        ended = np.flatnonzero(dones)
        final_obs = info["final_obs"]
        time_limit = (truncated & ~terminated)[ended].tolist()
        infos: list[dict[str, Any]]
        if self.full_infos:
            infos = self._infos(info, dones)
            for i, limit in zip(ended.tolist(), time_limit, strict=True):
                infos[i]["terminal_observation"] = final_obs[i]
                infos[i]["TimeLimit.truncated"] = limit
        else:
            # SB3 reads nothing of a running env's info: an empty dict each, made when
            # read (see StepInfos). An ended env's: its final state's.
            infos = StepInfos(self.num_envs)
            if len(ended):
                fin = info["final_info"]
                names = list(fin["reward_terms"])
                terms = np.column_stack([fin["reward_terms"][k][ended] for k in names]).tolist()
                columns = zip(
                    ended.tolist(),
                    fin["tilt_deg"][ended].tolist(),
                    fin["lyapunov"][ended].tolist(),
                    fin["energy"][ended].tolist(),
                    fin["is_success"][ended].tolist(),
                    fin["reason"][ended].tolist(),
                    terms,
                    time_limit,
                    strict=True,
                )
                for i, t, v, e, ok, r, row, limit in columns:
                    list.__setitem__(
                        infos,
                        i,
                        {
                            "tilt_deg": t,
                            "lyapunov": v,
                            "energy": e,
                            "is_success": ok,
                            "reason": REASONS[r],
                            "reward_terms": dict(zip(names, row, strict=True)),
                            "terminal_observation": final_obs[i],
                            "TimeLimit.truncated": limit,
                        },
                    )
        self._obs = obs
        # The core computes rewards in float32; returned as float64 (see the module).
        return obs, reward.astype(np.float64), dones, infos

    @property
    def step_infos(self) -> dict[str, Any]:
        """The quantities of the last ``reset`` or ``step``, one array entry per env:
        ``tilt_deg``, ``lyapunov``, ``energy``, ``is_success``, ``reason`` (strings) and
        ``reward_terms`` (a dict of arrays) of each env's current observation (after a
        same-step reset: the new episode's first), and ``final_tilt_deg``, ... of the ended
        episodes' final states (valid where ``has_final``). Built when read; empty before
        the first reset."""
        info = self._core_info
        if info is None:
            return {}
        out: dict[str, Any] = {}
        for key in INFO_KEYS:
            out[key] = reason_strings(info[key]) if key == "reason" else info[key]
        out["reward_terms"] = info["reward_terms"]
        if "final_info" in info:
            out["has_final"] = info["has_final"]
            for key in INFO_KEYS:
                v = info["final_info"][key]
                out["final_" + key] = reason_strings(v) if key == "reason" else v
            out["final_reward_terms"] = info["final_info"]["reward_terms"]
        return out

    def _infos(self, info: dict[str, Any], dones: NDArray[np.bool_] | None) -> list[dict[str, Any]]:
        columns = {key: info[key] for key in INFO_KEYS}
        terms = info["reward_terms"]
        if dones is not None and dones.any():
            # For an ended episode SB3 reads the info of its final state.
            fin = info["final_info"]
            columns = {k: np.where(dones, fin[k], v) for k, v in columns.items()}
            terms = {k: np.where(dones, fin["reward_terms"][k], v) for k, v in terms.items()}
        columns["reason"] = reason_strings(columns["reason"])
        # Python floats, bools and strings, one row per env, keys in the core's order.
        rows = zip(*(columns[k].tolist() for k in INFO_KEYS), strict=True)
        infos = [
            {**dict(zip(INFO_KEYS, row, strict=True)), "TimeLimit.truncated": False} for row in rows
        ]
        # The reward's terms, one dict per env (rows of the core's columns).
        names = list(terms)
        rows = np.column_stack([terms[k] for k in names]).tolist()
        for d, row in zip(infos, rows, strict=True):
            d["reward_terms"] = dict(zip(names, row, strict=True))
        return infos

    def close(self) -> None:
        self._renderer = None

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return self._get_attrs(attr_name, self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        self._set_attrs(attr_name, dict.fromkeys(self._indices(indices), value))

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        return self._call(method_name, self._indices(indices), method_args, method_kwargs)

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
