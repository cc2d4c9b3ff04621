"""The policies, gains and benchmark conditions shipped with the package.

Learned policies live in the package, under ``rmp_gym/data/policies/``, as files per
policy ``<name>``: ``<name>.zip`` (the stable-baselines3 model), ``<name>.yml`` (how it
was trained: algorithm, env id, config, versions, command) and, if it was trained on
normalised observations, ``<name>_vecnormalize.npz`` (SB3's ``VecNormalize`` statistics
as data) beside SB3's own ``<name>_vecnormalize.pkl`` (to resume training). That
directory is the one copy: ``python -m training.train --ship`` writes there, and
:func:`available` lists whatever ``<name>.zip`` it finds there, so a new policy needs no
code. The wheel includes it (maturin packages every file under the python source).

``load(name)`` gives an object with SB3's ``predict(obs, state=None, episode_start=None,
deterministic=True)`` that takes **raw** observations, as every rmp_gym env returns
them: one ``(32,)`` observation (``RMPBalanceEnv``) or a batch ``(N, 32)``
(``RMPBalanceVectorEnv``, ``RMPVecEnv``); the normalisation happens inside, by
:class:`rmp_gym.artifacts.ObsNormalization`, the one place that turns saved statistics
into normalised observations. It needs stable-baselines3 (``pip install "rmp-gym[sb3]"``).

Security: SB3's ``PPO.load`` and ``pickle.load`` run whatever code a crafted file
carries. :func:`load` does neither: every file is checked against the folder's
``SHA256SUMS`` first, and :mod:`rmp_gym.artifacts` reads the weights and the statistics
as data only.

A residual policy (``ppo_residual``: trained with the env option ``residual``, so that
its network's action is added to Theorem 1's) computes that expert term itself, from the
observation: Theorem 1 with the gains of its card, plus ``scale`` times the network's
action, clipped to the box as the core clips. It therefore acts correctly on a plain
``gymnasium.make(policy.env_id)`` env, single or vector, and its actions are bit for bit
those that the env-side residual would apply (on an env with the card's action limits).
``load(name, expert="env")`` gives the network's action alone instead, for an env that
adds the expert itself (``make_env()`` then builds one); such a policy acts only through
those env options, and ``predict(obs, env=env)`` / :meth:`ShippedPolicy.check_env` refuse
an env without them, as the policy-side one refuses an env that adds the expert a
second time.

:func:`make_env` (``ShippedPolicy.make_env``) builds the env a policy was trained for:
its ``env_id`` with the card's ``env_kwargs`` (the training task: its rewards,
disturbances and randomisation), your overrides merged in.

Example::

    import gymnasium as gym
    from rmp_gym import policies
    policies.available()        # ['ppo_fast', 'ppo_residual', 'ppo_rmpbalance', ...]
    for name in ("ppo_rmpbalance", "ppo_residual"):
        policy = policies.load(name)
        env = gym.make(policy.env_id)           # the plain env of its id
        obs, _ = env.reset(seed=0)
        action, _ = policy.predict(obs, deterministic=True)
    trained_on = policies.make_env("ppo_residual")   # its training task
    venv = policies.make_env("ppo_residual", num_envs=16, obs_noise_std=0.0)

    from rmp_gym import Theorem1Policy
    expert = Theorem1Policy(env, gains=policies.theorem1_tuned_gains())
    robust = Theorem1Policy(env, gains=policies.theorem1_robust_gains())
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from rmp_gym.artifacts import (
    DIGESTS,
    ObsNormalization,
    _read_digests,
    load_normalization,
    load_policy,
    verify,
)
from rmp_gym.mlp import MLPActor

__all__ = [
    "DATA_DIR",
    "POLICY_DIR",
    "ShippedPolicy",
    "available",
    "check_files",
    "from_files",
    "load",
    "make_env",
    "metadata",
    "theorem1_robust",
    "theorem1_robust_gains",
    "theorem1_tuned",
    "theorem1_tuned_gains",
]

DATA_DIR = Path(str(resources.files("rmp_gym") / "data"))
"""The package's data directory (policies, tuned gains)."""
POLICY_DIR = DATA_DIR / "policies"
"""Where the shipped policies are, and where ``training.train --ship`` writes."""
TUNED_GAINS = DATA_DIR / "theorem1_tuned.yml"
"""Theorem 1's gains tuned for the task (written by ``python -m training.tune_expert``)."""
ROBUST_GAINS = DATA_DIR / "theorem1_robust.yml"
"""Theorem 1's gains tuned for the benchmark's disturbances (written by ``python -m
training.tune_expert --objective robust``)."""

MODEL_SUFFIX = ".zip"
VECNORMALIZE_SUFFIX = "_vecnormalize.npz"
METADATA_SUFFIX = ".yml"
POLICY_SUFFIXES = (
    MODEL_SUFFIX,
    METADATA_SUFFIX,
    VECNORMALIZE_SUFFIX,
    "_vecnormalize.pkl",
    "_summary.json",
)
"""The files of a policy ``<name>``: ``<name><suffix>``."""
REQUIRED_SUFFIXES = (MODEL_SUFFIX, METADATA_SUFFIX)
"""The files every shipped policy has, so ``SHA256SUMS`` must list them."""


def _yaml(path: Path) -> dict[str, Any]:
    import yaml

    with open(path) as f:
        data = yaml.safe_load(f)
    if not isinstance(data, dict):
        raise ValueError(f"{path.name}: expected a mapping")
    return data


def available() -> list[str]:
    """The names of the shipped policies (every ``<name>.zip`` in :data:`POLICY_DIR`)."""
    if not POLICY_DIR.is_dir():
        return []
    return sorted(p.name[: -len(MODEL_SUFFIX)] for p in POLICY_DIR.glob("*" + MODEL_SUFFIX))


def _path(name: str, suffix: str) -> Path:
    if not isinstance(name, str):
        raise TypeError(f"name: expected a str, got {type(name).__name__}")
    names = available()
    if name not in names:
        raise ValueError(f"name: no shipped policy {name!r}; available: {names}")
    return POLICY_DIR / (name + suffix)


def check_files(name: str) -> None:
    """Check policy ``name``'s files against the folder's ``SHA256SUMS``: its model and
    card must be listed there, every file of the policy that it lists must exist and
    match, and every file of the policy that exists must be listed (``ValueError``
    naming the file otherwise)."""
    _path(name, MODEL_SUFFIX)  # a known name
    listed = _read_digests(POLICY_DIR)
    for suffix in POLICY_SUFFIXES:
        file = POLICY_DIR / (name + suffix)
        if file.name in listed:
            if not file.is_file():
                raise ValueError(f"{file}: listed in {DIGESTS} but missing")
            verify(file)
        elif suffix in REQUIRED_SUFFIXES or file.exists():
            raise ValueError(f"{file}: not listed in {POLICY_DIR / DIGESTS}")


def metadata(name: str) -> dict[str, Any]:
    """How policy ``name`` was trained (its ``<name>.yml``: ``env_id``, ``config``,
    versions, command), checked against its digest first."""
    path = _path(name, METADATA_SUFFIX)
    verify(path)
    return _yaml(path)


def env_kwargs_of(info: Mapping[str, Any]) -> dict[str, Any]:
    """The env keywords a policy's card records (``config.env_kwargs``; the newer cards
    also repeat them at the top level)."""
    from rmp_gym.config import thaw

    kw = (info.get("config") or {}).get("env_kwargs") or info.get("env_kwargs") or {}
    return dict(thaw(kw))


ExpertSide = Literal["policy", "env"]


class ShippedPolicy:
    """A saved SB3 policy that acts on raw observations (see the module): a shipped one
    (:func:`load`), or your own (:func:`from_files`).

    ``predict(obs, ...)`` follows SB3's signature and returns ``(actions, state)``, the
    actions clipped to the action box ``[-1, 1]``; calling the policy, ``policy(obs)``,
    gives the deterministic actions alone, as :class:`rmp_gym.Theorem1Policy`'s.

    A policy trained over the residual expert (its card's ``residual.enabled``) adds
    Theorem 1's action itself (``expert="policy"``, the default of :func:`load`): the
    action is ``clip(a_T1(o) + scale · a_net(o), −1, 1)``, with ``a_T1`` Theorem 1 on the
    observation ``o`` with the card's gains and nominal task, mapped into the card's action
    box, and the sum in float64 rounded to float32, as the core computes it. With
    ``expert="env"`` it gives ``a_net`` alone and needs an env with the card's
    ``residual`` and ``gains`` options (:attr:`env_options`).
    """

    def __init__(
        self,
        name: str,
        model: Any,
        normalizer: ObsNormalization | None,
        info: dict[str, Any],
        expert: ExpertSide = "policy",
    ):
        if expert not in ("policy", "env"):
            raise ValueError(f"expert: expected 'policy' or 'env', got {expert!r}")
        self.name = name
        self.model = model
        self.normalizer = normalizer
        self.metadata = info
        self.expert_side: ExpertSide = expert
        kw = env_kwargs_of(info)
        self._trained_residual = dict(kw.get("residual") or {})
        self._expert: Any = None
        self._scale = 1.0
        if self.trained_with_residual and expert == "policy":
            from rmp_gym.experts import Theorem1Policy

            config = self.trained_config()
            self._expert = Theorem1Policy(config)
            self._scale = float(config["residual"]["scale"])

    @property
    def env_id(self) -> str | None:
        """The env id the policy was trained on (from its metadata)."""
        return self.metadata.get("env_id")

    @property
    def trained_with_residual(self) -> bool:
        """Whether the policy was trained over the residual expert (env option
        ``residual``), so that its network's action is a correction to Theorem 1's."""
        return bool(self._trained_residual.get("enabled", False))

    @property
    def env_options(self) -> dict[str, Any]:
        """The env options the policy acts through, which an env must have for it to act
        as it was trained: the card's ``residual`` and ``gains`` for a residual policy
        loaded with ``expert="env"``; ``{}`` for every other (it acts on any env of its
        task, the plain ``gymnasium.make(env_id)`` included)."""
        if not (self.trained_with_residual and self.expert_side == "env"):
            return {}
        kw = env_kwargs_of(self.metadata)
        return {k: kw[k] for k in ("residual", "gains") if k in kw}

    def trained_config(self) -> dict[str, Any]:
        """The complete configuration of the task the policy was trained on: its env id's
        preset with the card's ``env_kwargs`` merged in."""
        from rmp_gym import TASKS
        from rmp_gym.config import EnvConfig

        task = TASKS.get(self.env_id or "", "balance")
        return EnvConfig.preset(task, **env_kwargs_of(self.metadata)).to_dict()

    def make_env(self, num_envs: int | None = None, **overrides: Any) -> Any:
        """The env the policy was trained for, see :func:`make_env`."""
        return _make_env(self.name, self.metadata, self._expert is not None, num_envs, overrides)

    def check_env(self, env: Any) -> None:
        """Refuse (``ValueError``) an env the policy cannot act on as trained: one without
        the env options it acts through (:attr:`env_options`), or, for a policy that adds
        Theorem 1's action itself, an env whose residual option would add it again (and a
        warning where the env's model, parameters, targets or action limits are not the
        trained task's: the policy's expert term is then not the env's). The env is any
        that :class:`rmp_gym.Theorem1Policy` takes (wrapped or not, single or vector,
        Gymnasium's or SB3's), with raw observations."""
        from rmp_gym.config import Gains
        from rmp_gym.experts import _config_of

        config = _config_of(env)
        if self._expert is not None and config["residual"]["enabled"]:
            raise ValueError(
                f"env: its residual option adds Theorem 1's action, and {self.name} adds it "
                f"itself; use an env without it (gymnasium.make({self.env_id!r}) or "
                f"policies.make_env({self.name!r})), or load({self.name!r}, expert='env')"
            )
        if self._expert is not None:
            trained = self.trained_config()
            other = [k for k in ("model", "params", "targets", "action") if config[k] != trained[k]]
            if other:
                import warnings

                warnings.warn(
                    f"env: its {', '.join(other)} differ from the task {self.name} was trained "
                    "on; the policy's Theorem 1 term uses the trained task's nominal values "
                    "(and action box), so it is not what the env's own residual option would "
                    f"add; load({self.name!r}, expert='env') on an env with that option "
                    "adds the env's",
                    stacklevel=3,
                )
        want = self.env_options
        if not want:
            return
        missing = []
        residual = {"enabled": False, "scale": 1.0, **want.get("residual", {})}
        if config["residual"] != residual:
            missing.append(f"residual={residual}")
        if "gains" in want and config["gains"] != Gains(want["gains"]).to_dict():
            missing.append("gains=<the card's>")
        if missing:
            raise ValueError(
                f"env: {self.name} (expert='env') acts only through the env options "
                f"{', '.join(missing)}, which this env lacks; build it with "
                f"policies.make_env({self.name!r}, ...) or load the policy with "
                "expert='policy', which adds Theorem 1's action itself"
            )

    @functools.cached_property
    def actor(self) -> MLPActor:
        """The network's deterministic actor in float64, evaluated in one fixed order
        (:class:`rmp_gym.mlp.MLPActor`): ``predict(deterministic=True)`` acts through it, so
        that its actions are the same bits on every run and with any thread count."""
        return MLPActor.from_sb3(self.model)

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
        *,
        env: Any = None,
    ) -> tuple[NDArray[np.float32], Any]:
        """Actions for one raw observation ``(32,)`` or a batch ``(N, 32)`` (SB3's
        signature); ``env``, if given, is checked first (:meth:`check_env`)."""
        if env is not None:
            self.check_env(env)
        obs = np.asarray(observation, dtype=np.float32)
        if obs.shape[-1:] != (32,) or obs.ndim not in (1, 2):
            raise ValueError(f"observation: expected shape (32,) or (N, 32), got {obs.shape}")
        z = obs if self.normalizer is None else self.normalizer(obs)
        if deterministic:  # the same bits on every run (rmp_gym.mlp), clipped to the box
            action = self.actor(z)
        else:
            action, state = self.model.predict(
                z, state=state, episode_start=episode_start, deterministic=False
            )
            # As the env's own input check: clipped to the box, then float32.
            action = np.clip(action, -1.0, 1.0).astype(np.float32)
        if self._expert is not None:
            # The core's residual (env/action.rs, applied_action_within): the sum in f64,
            # rounded to f32, then clipped (action_to_input clamps in f32).
            expert = self._expert(obs)
            total = expert.astype(np.float64) + self._scale * action.astype(np.float64)
            action = np.clip(total.astype(np.float32), np.float32(-1.0), np.float32(1.0))
        return action, state

    def __call__(self, observation: Any) -> NDArray[np.float32]:
        return self.predict(observation, deterministic=True)[0]

    def __repr__(self) -> str:
        extra = f", expert={self.expert_side!r}" if self.trained_with_residual else ""
        return f"ShippedPolicy({self.name!r}, env_id={self.env_id!r}{extra})"


def load(name: str, *, expert: ExpertSide = "policy") -> ShippedPolicy:
    """Shipped policy ``name`` (one of :func:`available`), on the CPU: its files checked
    against their SHA-256 digests (:func:`check_files`: every file ``SHA256SUMS`` lists for
    it must be there and match, its ``.yml`` card included, since ``load`` builds the
    spaces from it), then read as data (see the module's security note).
    The policy class (PPO's, SAC's, TD3's) is the one the zip records.

    ``expert`` matters only for a policy trained over the residual expert: ``"policy"``
    (default), it adds Theorem 1's action itself and acts on a plain env; ``"env"``, it
    gives its network's action alone, for an env with the card's ``residual`` and
    ``gains`` options (:func:`make_env` builds one)."""
    if expert not in ("policy", "env"):
        raise ValueError(f"expert: expected 'policy' or 'env', got {expert!r}")
    model_path = _path(name, MODEL_SUFFIX)
    check_files(name)
    info = _yaml(_path(name, METADATA_SUFFIX))
    try:
        import stable_baselines3  # noqa: F401
    except ImportError as e:  # pragma: no cover - depends on the install
        raise ImportError(
            'rmp_gym.policies.load needs stable-baselines3: pip install "rmp-gym[sb3]"'
        ) from e
    from rmp_gym.config import EnvConfig
    from rmp_gym.envs.common import spaces_for

    obs_space, act_space = spaces_for(EnvConfig(**env_kwargs_of(info)))
    model = load_policy(model_path, obs_space, act_space)
    vn_path = POLICY_DIR / (name + VECNORMALIZE_SUFFIX)
    # check_files: the statistics exist exactly when SHA256SUMS lists them.
    normalizer = load_normalization(vn_path) if vn_path.exists() else None
    return ShippedPolicy(name, model, normalizer, info, expert=expert)


def from_files(
    model: str | Path,
    vecnormalize: str | Path | None = None,
    *,
    env_id: str = "RMPBalance-v0",
    check_digest: bool = False,
    allow_pickle: bool = False,
) -> ShippedPolicy:
    """Your own saved SB3 policy, read as data as :func:`load` reads the shipped ones, and
    acting on raw observations of ``env_id``'s envs (SB3's ``predict``; deterministic
    actions through :class:`rmp_gym.mlp.MLPActor`).

    :param model: the ``.zip`` that ``model.save`` (or ``python -m training.train``) wrote.
    :param vecnormalize: the ``VecNormalize`` statistics it was trained with, if any: a
        data-only ``.npz`` (:func:`rmp_gym.artifacts.save_normalization`; ``training.train``
        writes one), or with ``allow_pickle=True`` SB3's ``.pkl`` of a file you made
        yourself (a pickle runs whatever code it carries).
    :param env_id: the env id it acts on (its spaces; :attr:`ShippedPolicy.env_id`).
    :param check_digest: verify each file against its folder's ``SHA256SUMS`` first.
    :raises ValueError: a ``.pkl`` without ``allow_pickle``, or a malformed file, naming it.
    """
    from rmp_gym import TASKS
    from rmp_gym.config import EnvConfig
    from rmp_gym.envs.common import spaces_for

    if env_id not in TASKS:
        raise ValueError(f"env_id: {env_id!r} is not one of {sorted(TASKS)}")
    obs_space, act_space = spaces_for(EnvConfig.preset(TASKS[env_id]))
    policy = load_policy(model, obs_space, act_space, check_digest=check_digest)
    normalizer: ObsNormalization | None = None
    if vecnormalize is not None:
        vn = Path(vecnormalize)
        if check_digest:
            verify(vn)
        if vn.suffix == ".npz":
            normalizer = load_normalization(vn)
        elif allow_pickle:
            normalizer = _normalization_from_pickle(vn)
        else:
            raise ValueError(
                f"vecnormalize: {vn} is a pickle, which can run code when loaded; pass a "
                "data-only .npz (rmp_gym.artifacts.save_normalization), or allow_pickle="
                "True (--allow-pickle) for a file you made yourself"
            )
    return ShippedPolicy(Path(model).stem, policy, normalizer, {"env_id": env_id})


def _normalization_from_pickle(path: Path) -> ObsNormalization | None:
    """The observation statistics of a trusted ``VecNormalize`` pickle."""
    import pickle

    with open(path, "rb") as f:
        vn = pickle.load(f)  # trusted by the caller (allow_pickle)
    if not vn.norm_obs:
        return None
    return ObsNormalization(
        np.asarray(vn.obs_rms.mean, np.float64),
        np.asarray(vn.obs_rms.var, np.float64),
        float(vn.clip_obs),
        float(vn.epsilon),
    )


def _make_env(
    name: str,
    info: Mapping[str, Any],
    adds_expert: bool,
    num_envs: int | None,
    overrides: Mapping[str, Any],
) -> Any:
    import gymnasium as gym

    from rmp_gym.config import _merge

    env_id = info.get("env_id")
    if env_id is None:
        raise ValueError(f"{name}: its card names no env_id")
    kw = env_kwargs_of(info)
    if adds_expert:
        kw.pop("residual", None)  # the policy adds Theorem 1's action itself
    kw = _merge(kw, overrides)
    if adds_expert and (kw.get("residual") or {}).get("enabled"):
        raise ValueError(
            f"residual: {name} adds Theorem 1's action itself (expert='policy'); an env "
            "with the residual option would add it a second time"
        )
    if num_envs is None:
        return gym.make(env_id, **kw)
    return gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kw)


def make_env(
    name: str, num_envs: int | None = None, *, expert: ExpertSide = "policy", **overrides: Any
) -> Any:
    """The env policy ``name`` was trained for: ``gymnasium.make(env_id, **env_kwargs)``
    with the card's ``env_kwargs`` and ``overrides`` merged in key by key
    (``make_env("ppo_robust", pushes={"probability": 0.0})``); with ``num_envs``, the
    native vector env of ``gymnasium.make_vec`` (its keywords, ``autoreset_mode``,
    ``threads``, among the overrides). For a residual policy the env's ``residual``
    option is left out with ``expert="policy"`` (the default, as :func:`load`'s: the
    policy adds Theorem 1's action itself) and kept with ``expert="env"``. Needs no
    stable-baselines3."""
    if expert not in ("policy", "env"):
        raise ValueError(f"expert: expected 'policy' or 'env', got {expert!r}")
    info = metadata(name)
    trained = bool((env_kwargs_of(info).get("residual") or {}).get("enabled"))
    return _make_env(name, info, trained and expert == "policy", num_envs, overrides)


def theorem1_tuned() -> dict[str, Any]:
    """The tuned-gains record: ``gains``, ``how`` they were found, ``scales`` of the
    paper's gains, ``mean_return`` and ``success`` on the tuning seeds."""
    return _yaml(TUNED_GAINS)


def theorem1_tuned_gains() -> dict[str, Any]:
    """Theorem 1's gains tuned for RMPBalance-v0 (a ``gains`` dict for
    :class:`rmp_gym.Theorem1Policy` or ``Gains``)."""
    return dict(theorem1_tuned()["gains"])


def theorem1_robust() -> dict[str, Any]:
    """The robust-gains record: ``gains``, ``how`` they were found, ``scales`` of the
    paper's gains, ``mean_success`` over the benchmark's five randomised conditions,
    ``mean_return`` and ``success`` per condition, on the tuning seeds."""
    return _yaml(ROBUST_GAINS)


def theorem1_robust_gains() -> dict[str, Any]:
    """Theorem 1's gains tuned for the benchmark's disturbances on RMPBalance-v0 (a
    smaller attitude gain than :func:`theorem1_tuned_gains`, so less ankle torque from
    sensor noise); a ``gains`` dict for :class:`rmp_gym.Theorem1Policy` or
    ``Gains``."""
    return dict(theorem1_robust()["gains"])
