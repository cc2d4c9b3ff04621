"""Shared pieces of training and evaluation: configs, env construction, policy loading."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import yaml

from rmp_gym import policies
from rmp_gym.policies import POLICY_DIR, ShippedPolicy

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


def shipped_policy() -> ShippedPolicy:
    """The PPO policy shipped in ``rmp_gym/data/policies`` (package data), checked
    against its digests."""
    if not SHIPPED_MODEL.exists():
        raise FileNotFoundError(f"no shipped policy at {SHIPPED_MODEL}; train one first")
    return policies.from_files(SHIPPED_MODEL, SHIPPED_VECNORM, check_digest=True)
