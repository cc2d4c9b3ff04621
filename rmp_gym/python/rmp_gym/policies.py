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

Example::

    import gymnasium as gym
    from rmp_gym import policies
    policies.available()                      # ['ppo_rmpbalance']
    policy = policies.load("ppo_rmpbalance")
    env = gym.make("RMPBalance-v0")
    obs, _ = env.reset(seed=0)
    action, _ = policy.predict(obs, deterministic=True)

    from rmp_gym import Theorem1Policy
    expert = Theorem1Policy(env, gains=policies.theorem1_tuned_gains())
    robust = Theorem1Policy(env, gains=policies.theorem1_robust_gains())
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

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

__all__ = [
    "DATA_DIR",
    "POLICY_DIR",
    "ShippedPolicy",
    "available",
    "check_files",
    "load",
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


class ShippedPolicy:
    """A shipped SB3 policy that acts on raw observations (see the module).

    ``predict(obs, ...)`` follows SB3's signature and returns ``(actions, state)``, the
    actions clipped to the action box ``[-1, 1]``; calling the policy, ``policy(obs)``,
    gives the deterministic actions alone, as :class:`rmp_gym.Theorem1Policy`'s.
    """

    def __init__(
        self, name: str, model: Any, normalizer: ObsNormalization | None, info: dict[str, Any]
    ):
        self.name = name
        self.model = model
        self.normalizer = normalizer
        self.metadata = info

    @property
    def env_id(self) -> str | None:
        """The env id the policy was trained on (from its metadata)."""
        return self.metadata.get("env_id")

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        obs = np.asarray(observation, dtype=np.float32)
        if obs.shape[-1:] != (32,) or obs.ndim not in (1, 2):
            raise ValueError(f"observation: expected shape (32,) or (N, 32), got {obs.shape}")
        action, state = self.model.predict(
            obs if self.normalizer is None else self.normalizer(obs),
            state=state,
            episode_start=episode_start,
            deterministic=deterministic,
        )
        return np.clip(action, -1.0, 1.0).astype(np.float32), state

    def __call__(self, observation: Any) -> NDArray[np.float32]:
        return self.predict(observation, deterministic=True)[0]

    def __repr__(self) -> str:
        return f"ShippedPolicy({self.name!r}, env_id={self.env_id!r})"


def load(name: str) -> ShippedPolicy:
    """Shipped policy ``name`` (one of :func:`available`), on the CPU: its files checked
    against their SHA-256 digests (:func:`check_files`: every file ``SHA256SUMS`` lists for
    it must be there and match, its ``.yml`` card included, since ``load`` builds the
    spaces from it), then read as data (see the module's security note).
    The policy class (PPO's, SAC's, TD3's) is the one the zip records."""
    model_path = _path(name, MODEL_SUFFIX)
    check_files(name)
    info = _yaml(_path(name, METADATA_SUFFIX))
    try:
        import stable_baselines3  # noqa: F401
    except ImportError as e:  # pragma: no cover - depends on the install
        raise ImportError(
            'rmp_gym.policies.load needs stable-baselines3: pip install "rmp-gym[sb3]"'
        ) from e
    from rmp_gym.config import make_config
    from rmp_gym.envs.base import spaces_for

    env_kwargs = dict((info.get("config") or {}).get("env_kwargs") or {})
    obs_space, act_space = spaces_for(make_config(**env_kwargs))
    model = load_policy(model_path, obs_space, act_space)
    vn_path = POLICY_DIR / (name + VECNORMALIZE_SUFFIX)
    # check_files: the statistics exist exactly when SHA256SUMS lists them.
    normalizer = load_normalization(vn_path) if vn_path.exists() else None
    return ShippedPolicy(name, model, normalizer, info)


def theorem1_tuned() -> dict[str, Any]:
    """The tuned-gains record: ``gains``, ``how`` they were found, ``scales`` of the
    paper's gains, ``mean_return`` and ``success`` on the tuning seeds."""
    return _yaml(TUNED_GAINS)


def theorem1_tuned_gains() -> dict[str, Any]:
    """Theorem 1's gains tuned for RMPBalance-v0 (a ``gains`` dict for
    :class:`rmp_gym.Theorem1Policy` or ``make_gains``)."""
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
    ``make_gains``."""
    return dict(theorem1_robust()["gains"])
