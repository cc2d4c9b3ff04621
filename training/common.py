"""Shared pieces of training and evaluation: configs, env construction, policy loading."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent
DEFAULT_CONFIG = ROOT / "configs" / "ppo.yml"
SHIPPED_MODEL = ROOT / "policies" / "ppo_rmpbalance.zip"
SHIPPED_VECNORM = ROOT / "policies" / "ppo_rmpbalance_vecnormalize.pkl"


def load_config(path: str | Path, env_id: str) -> dict[str, Any]:
    """The hyperparameters of ``env_id`` in a YAML file keyed by env id."""
    with open(path) as f:
        all_cfg = yaml.safe_load(f)
    if env_id not in all_cfg:
        raise ValueError(f"env: {env_id!r} not in {path} (has {sorted(all_cfg)})")
    return copy.deepcopy(all_cfg[env_id])


def policy_kwargs(raw: dict[str, Any]) -> dict[str, Any]:
    """Resolve names in ``policy_kwargs`` (``activation_fn: tanh``) to torch objects."""
    import torch.nn as nn

    kw = dict(raw)
    act = kw.get("activation_fn")
    if isinstance(act, str):
        kw["activation_fn"] = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}[act.lower()]
    return kw


class LearnedPolicy:
    """An SB3 model that acts on *raw* observations: the saved ``VecNormalize`` statistics
    normalise them first, so that it and :class:`rmp_gym.Theorem1Policy` are evaluated
    on the same envs alike. ``predict`` follows SB3's signature."""

    def __init__(self, model_path: str | Path, vecnormalize_path: str | Path | None = None):
        from stable_baselines3 import PPO

        self.model = PPO.load(str(model_path), device="cpu")
        # Env options the policy acts through (e.g. the residual expert), merged into
        # the configuration of the envs it is evaluated on.
        self.env_overrides: dict[str, Any] = {}
        self.obs_rms = None
        if vecnormalize_path is not None and Path(vecnormalize_path).exists():
            import pickle

            with open(vecnormalize_path, "rb") as f:
                vn = pickle.load(f)
            self.obs_rms = vn.obs_rms
            self.clip_obs = vn.clip_obs
            self.epsilon = vn.epsilon

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        if self.obs_rms is None:
            return obs
        z = (obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        action, state = self.model.predict(
            self.normalize(np.asarray(observation, dtype=np.float32)),
            state=state,
            episode_start=episode_start,
            deterministic=deterministic,
        )
        return np.clip(action, -1.0, 1.0).astype(np.float32), state


def shipped_policy() -> LearnedPolicy:
    """The PPO policy shipped in ``training/policies``."""
    if not SHIPPED_MODEL.exists():
        raise FileNotFoundError(f"no shipped policy at {SHIPPED_MODEL}; train one first")
    return LearnedPolicy(SHIPPED_MODEL, SHIPPED_VECNORM)
