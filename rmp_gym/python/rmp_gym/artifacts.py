"""Saved policies, loaded without running code from the file.

An SB3 ``.zip`` keeps some entries as cloudpickle (its policy class, its spaces, its
schedules) and a ``VecNormalize`` ``.pkl`` is a pickle: ``PPO.load`` and ``pickle.load``
run whatever code a crafted file carries. This module loads what acting needs as data
only:

- the policy's weights from the zip's ``policy.pth`` (``torch.load(weights_only=True)``),
  into a network built from the zip's *readable* description of its architecture
  (``net_arch``, the activation by name from a short list, ``log_std_init``, ...), with
  the spaces of the env it will act in; an entry that cannot be read without unpickling
  is refused by name;
- the observation statistics of ``VecNormalize`` from an ``.npz`` of arrays and numbers
  (:func:`save_normalization` writes one from a ``VecNormalize`` you trust);
- and, for shipped files, their SHA-256 digests in the folder's ``SHA256SUMS``
  (``sha256sum`` format), checked before anything is read (:func:`verify`).

Example::

    from rmp_gym.artifacts import load_policy, load_normalization
    policy = load_policy("my.zip", env.observation_space, env.action_space)
    norm = load_normalization("my_vecnormalize.npz")
    action, _ = policy.predict(norm(obs), deterministic=True)

Loading a ``.pkl`` is still possible where you trust it
(``stable_baselines3.common.vec_env.VecNormalize.load``); never load one you did not make.
"""

from __future__ import annotations

import hashlib
import io
import json
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "DIGESTS",
    "ObsNormalization",
    "load_normalization",
    "load_policy",
    "save_normalization",
    "sha256_of",
    "verify",
    "write_digests",
]

DIGESTS = "SHA256SUMS"
"""The digest file of a folder of artefacts, one ``<sha256>  <name>`` line a file."""

# The activations an SB3 zip may name (`<class 'torch.nn.modules.activation.Tanh'>`).
_ACTIVATIONS = ("Tanh", "ReLU", "ELU", "LeakyReLU", "GELU", "SiLU", "Softplus")
# Policy classes by the module and name an SB3 zip records for them.
_POLICIES = {
    ("stable_baselines3.common.policies", "ActorCriticPolicy"): ("ppo", "ActorCriticPolicy"),
    ("stable_baselines3.sac.policies", "SACPolicy"): ("sac", "SACPolicy"),
    ("stable_baselines3.td3.policies", "TD3Policy"): ("td3", "TD3Policy"),
}


def sha256_of(path: str | Path) -> str:
    """The SHA-256 of a file, hex."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _read_digests(folder: Path) -> dict[str, str]:
    out = {}
    for line in (folder / DIGESTS).read_text().splitlines():
        if line.strip():
            digest, name = line.split(maxsplit=1)
            out[name.lstrip("*")] = digest
    return out


def verify(path: str | Path) -> None:
    """Check ``path`` against its folder's ``SHA256SUMS``; ``ValueError`` if it is not
    listed there or its digest differs (a changed or substituted file)."""
    p = Path(path)
    if not (p.parent / DIGESTS).is_file():
        raise ValueError(f"{p}: no {DIGESTS} beside it to check it against")
    want = _read_digests(p.parent).get(p.name)
    if want is None:
        raise ValueError(f"{p}: not listed in {p.parent / DIGESTS}")
    got = sha256_of(p)
    if got != want:
        raise ValueError(f"{p}: SHA-256 {got} does not match {want} in {DIGESTS}")


def write_digests(folder: str | Path) -> Path:
    """(Re)write ``folder/SHA256SUMS`` for every other file in it, sorted by name."""
    d = Path(folder)
    names = sorted(f.name for f in d.iterdir() if f.is_file() and f.name != DIGESTS)
    (d / DIGESTS).write_text("".join(f"{sha256_of(d / n)}  {n}\n" for n in names))
    return d / DIGESTS


@dataclass(frozen=True)
class ObsNormalization:
    """``VecNormalize``'s observation normalisation as data: ``clip((obs − mean) /
    sqrt(var + epsilon), ±clip_obs)`` in float32, as ``VecNormalize.normalize_obs``."""

    mean: NDArray[np.float64]
    var: NDArray[np.float64]
    clip_obs: float
    epsilon: float

    def __call__(self, obs: NDArray[Any]) -> NDArray[np.float32]:
        z = (np.asarray(obs) - self.mean) / np.sqrt(self.var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)


def save_normalization(vecnormalize: Any, path: str | Path) -> None:
    """Write the observation statistics of a ``VecNormalize`` as a data-only ``.npz``."""
    rms = vecnormalize.obs_rms
    np.savez(
        path,
        mean=np.asarray(rms.mean, dtype=np.float64),
        var=np.asarray(rms.var, dtype=np.float64),
        count=np.float64(rms.count),
        clip_obs=np.float64(vecnormalize.clip_obs),
        epsilon=np.float64(vecnormalize.epsilon),
        norm_obs=np.bool_(vecnormalize.norm_obs),
    )


def load_normalization(path: str | Path) -> ObsNormalization | None:
    """Read :func:`save_normalization`'s file (never unpickling: ``allow_pickle=False``);
    ``None`` if the statistics were saved with ``norm_obs=False``."""
    with np.load(path, allow_pickle=False) as f:
        if not bool(f["norm_obs"]):
            return None
        mean, var = np.array(f["mean"], np.float64), np.array(f["var"], np.float64)
        if mean.shape != var.shape or not (np.all(np.isfinite(mean)) and np.all(var >= 0)):
            raise ValueError(f"{path}: mean and var must be finite arrays of one shape, var ≥ 0")
        return ObsNormalization(mean, var, float(f["clip_obs"]), float(f["epsilon"]))


def _readable(key: str, value: Any) -> Any:
    """A value of the zip's JSON that is plain data; ``ValueError`` naming ``key`` else."""
    if isinstance(value, dict):
        if ":serialized:" in value:
            raise ValueError(f"{key}: stored pickled; it cannot be loaded as data")
        return {k: _readable(f"{key}.{k}", v) for k, v in value.items()}
    if isinstance(value, list):
        return [_readable(f"{key}[{i}]", v) for i, v in enumerate(value)]
    if isinstance(value, str) and value.startswith("<"):
        raise ValueError(f"{key}: {value} is code, not data")
    return value


def _policy_kwargs(entry: dict[str, Any]) -> dict[str, Any]:
    """The readable fields of the zip's pickled ``policy_kwargs``, the activation by name."""
    import torch.nn as nn

    if ":serialized:" in entry and set(entry) <= {":type:", ":serialized:"}:
        raise ValueError("policy_kwargs: stored pickled only; it cannot be loaded as data")
    kwargs: dict[str, Any] = {}
    for key, value in entry.items():
        if key in (":type:", ":serialized:"):
            continue
        if key == "activation_fn":
            m = re.fullmatch(r"<class 'torch\.nn\.modules\.activation\.(\w+)'>", str(value))
            if not m or m.group(1) not in _ACTIVATIONS:
                raise ValueError(
                    f"policy_kwargs.activation_fn: {value} is not one of {_ACTIVATIONS}"
                )
            kwargs[key] = getattr(nn, m.group(1))
        else:
            kwargs[key] = _readable(f"policy_kwargs.{key}", value)
    return kwargs


def _policy_class(entry: dict[str, Any]) -> Any:
    module = entry.get("__module__")
    init = str(entry.get("__init__", ""))
    m = re.match(r"<function (\w+)\.__init__", init)
    found = _POLICIES.get((str(module), m.group(1) if m else ""))
    if found is None:
        raise ValueError(f"policy_class: {module}.{m.group(1) if m else '?'} is not a known policy")
    algo, name = found
    import importlib

    return getattr(importlib.import_module(f"stable_baselines3.{algo}.policies"), name)


def load_policy(
    path: str | Path, observation_space: Any, action_space: Any, *, check_digest: bool = False
) -> Any:
    """The SB3 policy (PPO's ``ActorCriticPolicy``, ``SACPolicy``, ``TD3Policy``) saved in
    an SB3 ``.zip``, on the CPU in evaluation mode, loaded as data only (see the module
    docstring); its ``predict(obs, deterministic=True)`` is the model's. ``check_digest``:
    :func:`verify` the file first."""
    import torch

    if check_digest:
        verify(path)
    with zipfile.ZipFile(path) as z:
        data = json.loads(z.read("data"))
        blob = io.BytesIO(z.read("policy.pth"))
        weights = torch.load(blob, map_location="cpu", weights_only=True)
    policy_class = _policy_class(data["policy_class"])
    kwargs = _policy_kwargs(data.get("policy_kwargs", {}))
    if data.get("use_sde"):
        kwargs["use_sde"] = True
    policy = policy_class(observation_space, action_space, lambda _: 0.0, **kwargs)
    policy.load_state_dict(weights)
    policy.set_training_mode(False)
    return policy
