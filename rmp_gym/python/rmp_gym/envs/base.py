"""The base classes of every front end over a core ``BatchEnv`` (the envs and
:mod:`rmp_gym.sb3` build on them; their helpers are in :mod:`rmp_gym.envs.common`):
``CoreBacked``, the reported configuration (read-only) and its runtime
changes (``set_config``), frames, pickling, and, for the batches, the per-env attribute
contract of Gymnasium's ``call``/``get_attr``/``set_attr`` and SB3's
``env_method``/``get_attr``/``set_attr`` (``PerEnvAccess``)."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from rmp_gym import _rmp_gym
from rmp_gym.config import EnvConfig, freeze
from rmp_gym.envs.common import (
    RESET_ONLY_FIELDS,
    changed_fields,
    make_renderer,
    render_fps,
    spaces_for,
)

if TYPE_CHECKING:
    from rmp_gym.render import RMPMultiViewRenderer, RMPRenderer

__all__ = ["PER_ENV_ATTRIBUTES", "PER_ENV_METHODS", "CoreBacked", "PerEnvAccess"]


class CoreBacked:
    """A front end over one core ``BatchEnv``.

    ``config`` is the task's complete configuration, read-only (``env_config`` the same,
    typed); ``set_config`` changes it from the next reset (see :meth:`set_config`)."""

    render_mode: str | None
    metadata: dict[str, Any]
    _core: _rmp_gym.BatchEnv
    _env_config: EnvConfig
    _config: dict[str, Any]
    _frozen: dict[str, Any]
    _pending: EnvConfig | None = None
    _renderer: RMPRenderer | RMPMultiViewRenderer | None = None

    # -- configuration ----------------------------------------------------------------

    def _init_config(self, config: EnvConfig | Mapping[str, Any]) -> None:
        """The configuration, read once: the typed object the core gets, and its dict."""
        self._env_config = config if isinstance(config, EnvConfig) else EnvConfig(config)
        self._config = self._env_config.to_dict()
        self._frozen = freeze(self._config)
        self._pending = None
        # One frame per control step, whichever dt the task runs now.
        self.metadata = {
            **getattr(self, "metadata", {}),
            "render_fps": render_fps(self._config["dt"]),
        }

    @property
    def config(self) -> dict[str, Any]:
        """The complete configuration of the task (every ``EnvConfig`` field), read-only:
        ``RMPVecEnv(**config)`` or ``RMPBalanceEnv(**config)`` builds the same task.
        ``copy.deepcopy(config)`` gives an editable copy; :meth:`set_config` changes it."""
        return self._frozen

    @property
    def env_config(self) -> EnvConfig:
        """The configuration of the task as an :class:`rmp_gym.EnvConfig` (immutable;
        equal to ``EnvConfig(config)``): ``RMPBalanceEnv(config=env.env_config)``
        builds the same task."""
        return self._env_config

    @property
    def pending_config(self) -> dict[str, Any] | None:
        """The configuration ``set_config`` asked for that waits for the next reset of
        every env (``None`` when none waits)."""
        return None if self._pending is None else freeze(self._pending.to_dict())

    def _core_config(self, config: EnvConfig) -> EnvConfig:
        """The configuration the core runs for ``config`` (the same, unless overridden)."""
        return config

    def _observation_box(self) -> spaces.Box:
        raise NotImplementedError

    def _check_config_change(self, new: EnvConfig) -> None:
        """Refuse what an env cannot change once made: its observation space (wrappers
        and policies were built for it)."""
        obs, _ = spaces_for(new)
        if obs != self._observation_box():
            fields = changed_fields(self._config, new.to_dict())
            raise ValueError(
                f"set_config: {', '.join(fields)} would change the observation space; "
                "make a new env for that task"
            )

    def set_config(
        self, config: EnvConfig | Mapping[str, Any] | None = None, **overrides: Any
    ) -> None:
        """Change the task from the next reset, for curricula: ``config`` (a dict, or a
        whole ``EnvConfig``) and keyword overrides are merged into the current (or
        already pending) configuration as at construction, and validated at once
        (``ValueError``/``TypeError`` naming the field, nothing changed). Changing the
        observation space is refused.

        A change of ``start`` and ``randomization`` alone (which only shape new
        episodes) applies at every env's next reset, autoresets included. Any other
        change waits for the next ``reset()`` that resets every env, so that no episode
        under way changes its dynamics or reward; ``pending_config`` shows it meanwhile.
        Reachable as ``call("set_config", ...)`` (Gymnasium's vector envs) and
        ``env_method("set_config", ...)`` (SB3).

        Example::

            env.set_config(start={"max_tilt_deg": 20.0})  # applies at the next reset
            env.unwrapped.config["start"]["max_tilt_deg"]  # 20.0
        """
        base = self._pending if self._pending is not None else self._env_config
        new = base.replace(config, **overrides)
        self._check_config_change(new)
        fields = changed_fields(self._config, new.to_dict())
        if not fields:
            self._pending = None
        elif {f.split(".")[0] for f in fields} <= RESET_ONLY_FIELDS:
            self._core.set_config(self._core_config(new))
            self._init_config(new)
        else:
            self._pending = new

    def _config_for_reset(self) -> EnvConfig:
        """The configuration the next full reset will run (the pending one, if any)."""
        return self._pending if self._pending is not None else self._env_config

    def _apply_pending(self) -> None:
        """At a reset of every env: the pending configuration takes effect."""
        if self._pending is not None:
            self._core.set_config(self._core_config(self._pending))
            self._init_config(self._pending)

    # -- threads, kernel, states ------------------------------------------------------

    @property
    def threads(self) -> int:
        """Worker threads of the batch step (results do not depend on it)."""
        return self._core.threads

    @threads.setter
    def threads(self, n: int) -> None:
        from rmp_gym.envs.checks import check_count

        self._core.threads = check_count(n, "threads")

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

    def _state_of(self, index: int) -> NDArray[np.float64]:
        """The current state of env ``index`` alone (the core copies no other)."""
        return self._core.state(index)

    # -- frames and pickling ----------------------------------------------------------

    _render_options: dict[str, Any] | None = None

    def configure_renderer(self, **options: Any) -> None:
        """Frame options for ``render()``: ``width``, ``height`` (pixels), ``camera`` (a
        name of :data:`rmp_gym.render.CAMERAS`) or ``azimuth_deg``, ``elevation_deg``,
        ``distance``, ``show_tilt_bar``, ``overlay`` (write the episode's time, the tilt
        and Theorem 1's V on the frame), or ``views=("front", "side")`` for several views
        side by side (:class:`rmp_gym.render.RMPMultiViewRenderer`; with ``width``,
        ``height`` and ``overlay`` only). Checked at once (``ValueError``/``TypeError``
        naming the option); ``call("configure_renderer", ...)`` on vector envs. The
        constructors' ``render_options={...}`` keyword passes the same options."""
        self._renderer = make_renderer(options)
        self._render_options = dict(options)

    def _init_render_options(self, options: Any) -> None:
        """The constructors' ``render_options`` keyword (``None``: the defaults)."""
        if options is None:
            self._render_options, self._renderer = None, None
            return
        if not isinstance(options, Mapping):
            raise TypeError(f"render_options: expected a dict, got {type(options).__name__}")
        try:
            self.configure_renderer(**dict(options))
        except (TypeError, ValueError) as e:
            raise type(e)(f"render_options.{e}") from None

    def _frame(self, index: int) -> NDArray[np.uint8]:
        if self._renderer is None:
            self.configure_renderer(**(self._render_options or {}))
        renderer = self._renderer
        assert renderer is not None
        x = self._state_of(index)
        if not renderer.overlay:
            return renderer.render(x)
        t = float(self._core.episode_steps()[index]) * self._config["dt"]
        with np.errstate(all="ignore"):
            try:
                cfg = self._env_config
                v = _rmp_gym.lyapunov(x, self._core.episode_params(index), cfg.gains, cfg.targets)
            except ValueError:  # a diverged state
                v = float("nan")
        return renderer.render(x, time_s=t, lyapunov=v)

    def _render_env(self, index: int) -> NDArray[np.uint8] | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode; use render_mode='rgb_array'")
            return None
        return self._frame(index)

    def __getstate__(self) -> dict[str, Any]:
        d = self.__dict__.copy()
        d["_core"] = self._core.snapshot()
        d["_renderer"] = None
        d.pop("_frozen", None)
        return d

    def __setstate__(self, d: dict[str, Any]) -> None:
        d["_core"] = _rmp_gym.BatchEnv.from_snapshot(d["_core"])
        if not isinstance(d.get("_env_config"), EnvConfig):
            raise ValueError("pickle: _env_config is not an EnvConfig")
        if not isinstance(d.get("_pending"), EnvConfig | None):
            raise ValueError("pickle: _pending is neither None nor an EnvConfig")
        self.__dict__.update(d)
        self._check_restored()
        # One source of truth: what the front end reports is rebuilt from the typed
        # configuration that the core was just checked to run.
        self._init_config(self._env_config)
        self._pending = d.get("_pending")

    def _check_restored(self) -> None:
        """The Python half of a pickle agrees with its core half: the core runs the
        configuration the front end reports, for as many envs, and the spaces are the
        ones that configuration makes (``ValueError`` naming what differs)."""
        want = self._core_config(self._env_config).to_dict()
        got = self._core.config.to_dict()
        if want != got:
            fields = changed_fields(want, got)
            raise ValueError(
                f"pickle: the front end's configuration differs from its core's in "
                f"{', '.join(fields)}"
            )
        n = getattr(self, "num_envs", 1)
        if n != self._core.num_envs:
            raise ValueError(f"pickle: num_envs = {n!r} but the core has {self._core.num_envs}")
        obs, act = spaces_for(self._env_config)
        if self._observation_box() != obs:
            raise ValueError("pickle: the observation space is not the configuration's")
        for name in ("action_space", "single_action_space"):
            space = getattr(self, name, None)
            if name == "action_space" and hasattr(self, "single_action_space"):
                continue  # the batched space, checked below
            if space is not None and space != act:
                raise ValueError(f"pickle: {name} is not the configuration's")
        if hasattr(self, "single_observation_space"):
            from gymnasium.vector.utils import batch_space

            for name, single in (("observation_space", obs), ("action_space", act)):
                if getattr(self, name) != batch_space(single, n):
                    raise ValueError(f"pickle: {name} is not the configuration's, batched")


# -- the per-env contract of a batch ------------------------------------------------------

PER_ENV_ATTRIBUTES: dict[str, Callable[[Any, int], Any]] = {
    "state": lambda env, i: env._state_of(i),
}
"""Attributes that differ between the envs of a batch: what a single ``RMPBalanceEnv``
of a ``SyncVectorEnv``/``DummyVecEnv`` would answer for env ``i``."""

PER_ENV_METHODS: dict[str, Callable[..., Any]] = {
    "states": lambda env, i: env._state_of(i)[np.newaxis],
    "render": lambda env, i: env._frame(i) if env.render_mode == "rgb_array" else None,
}
"""Methods whose answer differs between the envs of a batch (as a single env's)."""


def _same(a: Any, b: Any) -> bool:
    if a is b:
        return True
    try:
        return bool(np.all(a == b)) and type(a) is type(b)
    except Exception:
        return False


class PerEnvAccess(CoreBacked):
    """Attributes and methods of env ``i`` of a batch, as its vector front ends address
    them. An attribute or method that depends on the env (``state``, ``states``,
    ``render``) answers for env ``i``; one of the whole batch (``config``, ``threads``,
    ``set_config``, ...) answers the same for every env, and can only be set or called
    for every env at once (``ValueError`` naming ``indices`` otherwise); any other
    attribute set on some envs is kept per env, as ``setattr`` on a single env would."""

    num_envs: int
    _env_attrs: list[dict[str, Any]]

    def _init_env_attrs(self, num_envs: int) -> None:
        self._env_attrs = [{} for _ in range(num_envs)]

    def _indices(self, indices: Any) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        idx = [indices] if isinstance(indices, int | np.integer) else list(indices)
        for i in idx:
            if isinstance(i, bool) or not isinstance(i, int | np.integer):
                raise TypeError(f"indices: expected ints, got {i!r}")
            if not 0 <= int(i) < self.num_envs:
                raise ValueError(f"indices: {i} is outside [0, {self.num_envs - 1}]")
        return [int(i) for i in idx]

    def _attr_of(self, name: str, i: int) -> Any:
        if name in self._env_attrs[i]:
            return self._env_attrs[i][name]
        if name in PER_ENV_ATTRIBUTES:
            return PER_ENV_ATTRIBUTES[name](self, i)
        if name in PER_ENV_METHODS:
            return lambda *a, **k: PER_ENV_METHODS[name](self, i, *a, **k)
        return getattr(self, name)

    def _get_attrs(self, name: str, indices: Iterable[int]) -> list[Any]:
        return [self._attr_of(name, i) for i in indices]

    def _set_attrs(self, name: str, values: dict[int, Any]) -> None:
        if name in PER_ENV_ATTRIBUTES or name in PER_ENV_METHODS:
            raise ValueError(f"{name}: cannot be set (use reset options for start states)")
        if all(name not in self._env_attrs[i] for i in range(self.num_envs)) and hasattr(
            self, name
        ):
            vals = list(values.values())
            if sorted(values) != list(range(self.num_envs)) or not all(
                _same(v, vals[0]) for v in vals
            ):
                raise ValueError(
                    f"indices: {name!r} belongs to the whole batch; set it to one value "
                    "for every env (indices=None)"
                )
            setattr(self, name, vals[0])
            return
        for i, v in values.items():
            self._env_attrs[i][name] = v

    def _call(
        self, name: str, indices: list[int], args: tuple[Any, ...], kwargs: dict[str, Any]
    ) -> list[Any]:
        """Call method ``name`` of envs ``indices``; a method of the whole batch is
        called once, for all of them."""
        if (
            name in PER_ENV_METHODS
            or name in PER_ENV_ATTRIBUTES
            or any(name in self._env_attrs[i] for i in indices)
        ):
            out = []
            for i in indices:
                f = self._attr_of(name, i)
                out.append(f(*args, **kwargs) if callable(f) else f)
            return out
        f = getattr(self, name)
        if not callable(f):
            return [f for _ in indices]
        if indices != list(range(self.num_envs)):
            raise ValueError(
                f"indices: {name}() acts on the whole batch; call it for every env (indices=None)"
            )
        result = f(*args, **kwargs)
        return [result for _ in indices]
