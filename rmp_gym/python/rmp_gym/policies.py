"""The policies, gains and benchmark conditions shipped with the package.

Learned policies live in the package, under ``rmp_gym/data/policies/``, as three files
per policy ``<name>``: ``<name>.zip`` (the stable-baselines3 model), ``<name>.yml`` (how
it was trained: env id, config, versions, command) and, if it was trained on normalised
observations, ``<name>_vecnormalize.pkl`` (SB3's ``VecNormalize`` statistics). That
directory is the one copy: ``python -m training.train --ship`` writes there, and
:func:`available` lists whatever ``<name>.zip`` it finds there, so a new policy needs no
code. The wheel includes it (maturin packages every file under the python source).

``load(name)`` gives an object with SB3's ``predict(obs, state=None, episode_start=None,
deterministic=True)`` that takes **raw** observations, as every rmp_gym env returns
them: one ``(32,)`` observation (``RMPBalanceEnv``) or a batch ``(N, 32)``
(``RMPBalanceVectorEnv``, ``RMPVecEnv``); the normalisation happens inside, by
:class:`ObsNormalizer`, the one place that turns saved statistics into normalised
observations. It needs stable-baselines3 (``pip install "rmp-gym[sb3]"``).

Security: a policy ``.zip`` and a ``VecNormalize`` ``.pkl`` are unpickled when loaded,
and unpickling can run arbitrary code. Load only the files shipped with the package or
files you trust; :func:`load` reads from the package directory alone (``name`` must be
one of :func:`available`), and :meth:`ObsNormalizer.from_vecnormalize_pickle` is the one
function that opens a pickle.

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
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "DATA_DIR",
    "POLICY_DIR",
    "ObsNormalizer",
    "ShippedPolicy",
    "available",
    "load",
    "metadata",
    "theorem1_tuned",
    "theorem1_tuned_gains",
]

DATA_DIR = Path(str(resources.files("rmp_gym") / "data"))
"""The package's data directory (policies, tuned gains)."""
POLICY_DIR = DATA_DIR / "policies"
"""Where the shipped policies are, and where ``training.train --ship`` writes."""
TUNED_GAINS = DATA_DIR / "theorem1_tuned.yml"
"""Theorem 1's gains tuned for the task (written by ``python -m training.tune_expert``)."""

MODEL_SUFFIX = ".zip"
VECNORMALIZE_SUFFIX = "_vecnormalize.pkl"
METADATA_SUFFIX = ".yml"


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


def metadata(name: str) -> dict[str, Any]:
    """How policy ``name`` was trained (its ``<name>.yml``: ``env_id``, ``config``,
    versions, command); ``{}`` if it has none."""
    path = _path(name, METADATA_SUFFIX)
    return _yaml(path) if path.exists() else {}


@dataclass(frozen=True)
class ObsNormalizer:
    """SB3 ``VecNormalize``'s observation transform, ``clip((obs − mean) / √(var + ε),
    ±clip_obs)`` in float32: the one place where shipped statistics normalise raw
    observations. ``None`` statistics (a policy trained on raw observations) pass
    observations through."""

    mean: NDArray[np.float64] | None
    var: NDArray[np.float64] | None
    clip_obs: float = 10.0
    epsilon: float = 1e-8

    @classmethod
    def from_vecnormalize_pickle(cls, path: Path) -> ObsNormalizer:
        """The statistics of a pickled SB3 ``VecNormalize``. Unpickling runs code: call
        this on trusted files only (the shipped ones)."""
        import pickle

        with open(path, "rb") as f:
            vn = pickle.load(f)
        if not getattr(vn, "norm_obs", True):
            return cls(None, None)
        return cls(
            np.asarray(vn.obs_rms.mean, dtype=np.float64),
            np.asarray(vn.obs_rms.var, dtype=np.float64),
            float(vn.clip_obs),
            float(vn.epsilon),
        )

    def __call__(self, obs: NDArray[np.float32]) -> NDArray[np.float32]:
        if self.mean is None or self.var is None:
            return np.asarray(obs, dtype=np.float32)
        z = (np.asarray(obs, dtype=np.float32) - self.mean) / np.sqrt(self.var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)


class ShippedPolicy:
    """A shipped SB3 policy that acts on raw observations (see the module).

    ``predict(obs, ...)`` follows SB3's signature and returns ``(actions, state)``, the
    actions clipped to the action box ``[-1, 1]``; calling the policy, ``policy(obs)``,
    gives the deterministic actions alone, as :class:`rmp_gym.Theorem1Policy`'s.
    """

    def __init__(self, name: str, model: Any, normalizer: ObsNormalizer, info: dict[str, Any]):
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
            self.normalizer(obs),
            state=state,
            episode_start=episode_start,
            deterministic=deterministic,
        )
        return np.clip(action, -1.0, 1.0).astype(np.float32), state

    def __call__(self, observation: Any) -> NDArray[np.float32]:
        return self.predict(observation, deterministic=True)[0]

    def __repr__(self) -> str:
        return f"ShippedPolicy({self.name!r}, env_id={self.env_id!r})"


_ALGORITHMS = ("PPO", "SAC", "TD3", "A2C", "DDPG")


def load(name: str, *, device: str = "cpu") -> ShippedPolicy:
    """Shipped policy ``name`` (one of :func:`available`), on ``device``.

    The algorithm is read from the metadata (``algo``, default PPO). Unpickles the
    shipped model and statistics: see the module's security note."""
    model_path = _path(name, MODEL_SUFFIX)
    info = metadata(name)
    try:
        import stable_baselines3 as sb3
    except ImportError as e:  # pragma: no cover - depends on the install
        raise ImportError(
            'rmp_gym.policies.load needs stable-baselines3: pip install "rmp-gym[sb3]"'
        ) from e
    algo = str(info.get("algo", "PPO")).upper()
    if algo not in _ALGORITHMS:
        raise ValueError(f"{name}.yml: algo {algo!r} is not one of {list(_ALGORITHMS)}")
    model = getattr(sb3, algo).load(str(model_path), device=device)
    vn_path = POLICY_DIR / (name + VECNORMALIZE_SUFFIX)
    normalizer = (
        ObsNormalizer.from_vecnormalize_pickle(vn_path)
        if vn_path.exists()
        else ObsNormalizer(None, None)
    )
    return ShippedPolicy(name, model, normalizer, info)


def theorem1_tuned() -> dict[str, Any]:
    """The tuned-gains record: ``gains``, ``how`` they were found, ``scales`` of the
    paper's gains, ``mean_return`` and ``success`` on the tuning seeds."""
    return _yaml(TUNED_GAINS)


def theorem1_tuned_gains() -> dict[str, Any]:
    """Theorem 1's gains tuned for RMPBalance-v0 (a ``gains`` dict for
    :class:`rmp_gym.Theorem1Policy` or ``make_gains``)."""
    return dict(theorem1_tuned()["gains"])
