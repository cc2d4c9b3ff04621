"""Shared pieces of training and evaluation: configs, env construction, policy loading."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from rmp_gym.policies import POLICY_DIR

ROOT = Path(__file__).resolve().parent
DEFAULT_CONFIG = ROOT / "configs" / "ppo.yml"
# Shipped policies are package data (rmp_gym/data/policies, see rmp_gym.policies): the
# one copy, which `train.py --ship` writes and `rmp_gym.policies.load` reads.
SHIPPED_MODEL = POLICY_DIR / "ppo_rmpbalance.zip"
SHIPPED_VECNORM = POLICY_DIR / "ppo_rmpbalance_vecnormalize.npz"
SHIPPED_VECNORM_PICKLE = SHIPPED_VECNORM.with_suffix(".pkl")  # SB3's own, to resume training
# RMPSwingUp-v0's PPO policy (python -m training.train --env RMPSwingUp-v0; docs/training.md).
SHIPPED_SWINGUP_MODEL = POLICY_DIR / "ppo_rmpswingup.zip"
SHIPPED_SWINGUP_VECNORM = POLICY_DIR / "ppo_rmpswingup_vecnormalize.npz"


#: One colour per method, shared by every plot (the benchmark's envelope and time plots,
#: the seeds' performance profile), so that a method looks the same in each: the learned
#: policies in the tab10 colours, Theorem 1's variants in greens and greys, the zero action
#: in black. A method not listed gets a colour of :data:`SPARE_COLORS` (see
#: :func:`method_colors`).
METHOD_COLORS: dict[str, str] = {
    "ppo": "tab:blue",
    "ppo_fast": "tab:orange",
    "ppo_robust": "tab:purple",
    "ppo_residual": "tab:red",
    "sac": "tab:brown",
    "theorem1_paper": "tab:green",
    "theorem1_tuned": "tab:olive",
    "theorem1_robust": "tab:cyan",
    "zero": "black",
    "ppo_swingup": "tab:pink",
    "theorem1_swingup": "tab:gray",
}
SPARE_COLORS = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02")


def method_colors(names: Any) -> dict[str, str]:
    """The colour of each method of ``names`` (:data:`METHOD_COLORS`); a method not
    listed there takes the first spare colour that no other method of ``names`` has."""
    names = list(dict.fromkeys(names))
    out = {n: METHOD_COLORS[n] for n in names if n in METHOD_COLORS}
    spare = [c for c in SPARE_COLORS if c not in out.values()]
    for n in names:
        if n not in out:
            if not spare:
                raise ValueError(f"method_colors: no colour left for {n!r}")
            out[n] = spare.pop(0)
    return {n: out[n] for n in names}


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
    on the same envs alike. ``predict`` follows SB3's signature.

    Nothing is unpickled (:mod:`rmp_gym.artifacts`): the policy's weights and its readable
    architecture come from the zip, the statistics from a data-only ``.npz``. A ``.pkl``
    of ``VecNormalize`` is read only with ``allow_pickle=True``, for a file you made
    yourself: a pickle runs whatever code it carries. ``check_digest``: verify every file
    against its folder's ``SHA256SUMS`` first (the shipped policies have one).
    ``predict(deterministic=True)`` acts through :class:`rmp_gym.mlp.MLPActor`: the same
    actions on every run, whatever the load and the threads.
    """

    def __init__(
        self,
        model_path: str | Path,
        vecnormalize_path: str | Path | None = None,
        *,
        check_digest: bool = False,
        allow_pickle: bool = False,
    ):
        import rmp_gym
        from rmp_gym.artifacts import load_normalization, load_policy, verify
        from rmp_gym.mlp import MLPActor

        # Env options the policy acts through (e.g. the residual expert), merged into
        # the configuration of the envs it is evaluated on.
        self.env_overrides: dict[str, Any] = {}
        spaces = rmp_gym.RMPBalanceEnv()
        self.policy = load_policy(
            model_path,
            spaces.observation_space,
            spaces.action_space,
            check_digest=check_digest,
        )
        # Deterministic actions in float64 in one fixed order, bit-identical between runs
        # and thread counts (SB3's float32 torch forward is not; they agree to float32
        # rounding).
        self.actor = MLPActor.from_sb3(self.policy)
        self.normalize: Any = None
        if vecnormalize_path is not None:
            vn = Path(vecnormalize_path)
            if check_digest:
                verify(vn)
            if vn.suffix == ".npz":
                self.normalize = load_normalization(vn)
            elif allow_pickle:
                self.normalize = _normalization_from_pickle(vn)
            else:
                raise ValueError(
                    f"vecnormalize: {vn} is a pickle, which can run code when loaded; pass a "
                    "data-only .npz (rmp_gym.artifacts.save_normalization), or allow_pickle="
                    "True (--allow-pickle) for a file you made yourself"
                )

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.float32)
        if self.normalize is not None:
            obs = self.normalize(obs)
        if deterministic:  # the same actions on every run (rmp_gym.mlp)
            return self.actor(obs), state
        action, state = self.policy.predict(
            obs, state=state, episode_start=episode_start, deterministic=deterministic
        )
        return np.clip(action, -1.0, 1.0).astype(np.float32), state


def _normalization_from_pickle(path: Path) -> Any:
    """The observation statistics of a trusted ``VecNormalize`` pickle."""
    import pickle

    from rmp_gym.artifacts import ObsNormalization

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


def shipped_policy() -> LearnedPolicy:
    """The PPO policy shipped in ``rmp_gym/data/policies`` (package data), checked
    against its digests."""
    if not SHIPPED_MODEL.exists():
        raise FileNotFoundError(f"no shipped policy at {SHIPPED_MODEL}; train one first")
    return LearnedPolicy(SHIPPED_MODEL, SHIPPED_VECNORM, check_digest=True)
