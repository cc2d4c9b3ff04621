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
import itertools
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
    "MAX_ENTRY_BYTES",
    "MAX_PARAMETERS",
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
MAX_ENTRY_BYTES = 256 << 20
"""The largest decompressed entry of a policy zip that :func:`load_policy` reads (256 MiB;
the shipped zips' largest entry is under 0.5 MB). Checked against the zip's directory
before reading, and again while inflating (a directory may lie)."""
MAX_PARAMETERS = 10_000_000
"""The most parameters a policy network may have, counted from the zip's ``net_arch``
and the spaces before any network is built (10⁷: 40 MB of float32; the shipped ones have
under 10⁵)."""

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
    path = folder / DIGESTS
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not UTF-8 text ({e.reason} at byte {e.start})") from None
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        parts = line.split(maxsplit=1)
        if len(parts) != 2 or not re.fullmatch(r"[0-9a-fA-F]{64}", parts[0]):
            raise ValueError(
                f"{path}: line {number} is not '<64 hex digits>  <file name>': {line[:80]!r}"
            )
        out[parts[1].lstrip("*")] = parts[0].lower()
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


def _npz_entry(f: Any, path: str | Path, key: str) -> NDArray[Any]:
    if key not in f.files:
        raise ValueError(f"{path}: {key}: missing (entries: {sorted(f.files)})")
    try:
        a = np.asarray(f[key])
    except ValueError as e:  # an object array: it would need pickle
        raise ValueError(f"{path}: {key}: {e}") from None
    if a.dtype.kind not in "biuf":
        raise ValueError(f"{path}: {key}: expected real numbers, got dtype {a.dtype}")
    return a


def _npz_scalar(f: Any, path: str | Path, key: str) -> float:
    a = _npz_entry(f, path, key)
    if a.shape != ():
        raise ValueError(f"{path}: {key}: expected a number, got shape {a.shape}")
    return float(a)


def load_normalization(path: str | Path) -> ObsNormalization | None:
    """Read :func:`save_normalization`'s file (never unpickling: ``allow_pickle=False``);
    ``None`` if the statistics were saved with ``norm_obs=False``. Checked before use,
    naming the entry it refuses: ``mean`` and ``var`` finite vectors of one shape,
    ``var ≥ 0``, ``epsilon`` finite and ``> 0``, ``clip_obs > 0`` (``inf``: no clip)."""
    try:
        f = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as e:
        if isinstance(e, FileNotFoundError):
            raise
        raise ValueError(f"{path}: not a data-only .npz ({e})") from None
    if not hasattr(f, "files"):
        raise ValueError(f"{path}: not an .npz archive (a single array)")
    with f:
        try:
            return _normalization(f, path)
        except (zipfile.BadZipFile, OSError, EOFError) as e:
            raise ValueError(f"{path}: a damaged .npz ({e})") from None


def _normalization(f: Any, path: str | Path) -> ObsNormalization | None:
    if not _npz_scalar(f, path, "norm_obs"):
        return None
    mean = np.array(_npz_entry(f, path, "mean"), np.float64)
    var = np.array(_npz_entry(f, path, "var"), np.float64)
    if mean.ndim != 1 or mean.size == 0:
        raise ValueError(f"{path}: mean: expected a vector, got shape {mean.shape}")
    if var.shape != mean.shape:
        raise ValueError(f"{path}: var: shape {var.shape} is not mean's {mean.shape}")
    for key, a in (("mean", mean), ("var", var)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{path}: {key}[{int(np.argmin(np.isfinite(a)))}] is not finite")
    if np.any(var < 0):
        i = int(np.argmax(var < 0))
        raise ValueError(f"{path}: var[{i}] = {var[i]} is negative")
    epsilon = _npz_scalar(f, path, "epsilon")
    if not (np.isfinite(epsilon) and epsilon > 0):
        raise ValueError(f"{path}: epsilon = {epsilon} must be finite and > 0")
    clip_obs = _npz_scalar(f, path, "clip_obs")
    if not clip_obs > 0:  # NaN too
        raise ValueError(f"{path}: clip_obs = {clip_obs} must be > 0")
    return ObsNormalization(mean, var, clip_obs, epsilon)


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


def _entry(z: zipfile.ZipFile, path: str | Path, name: str) -> bytes:
    """Entry ``name`` of the zip, at most :data:`MAX_ENTRY_BYTES` once inflated."""
    try:
        info = z.getinfo(name)
    except KeyError:
        raise ValueError(f"{path}: no entry {name!r} in the zip") from None
    if info.file_size > MAX_ENTRY_BYTES:
        raise ValueError(
            f"{path}: entry {name!r} inflates to {info.file_size} bytes, "
            f"over MAX_ENTRY_BYTES = {MAX_ENTRY_BYTES}"
        )
    try:
        with z.open(info) as f:
            blob = f.read(MAX_ENTRY_BYTES + 1)
    except (zipfile.BadZipFile, OSError, EOFError, NotImplementedError) as e:
        raise ValueError(f"{path}: entry {name!r} cannot be read: {e}") from None
    if len(blob) > MAX_ENTRY_BYTES:
        raise ValueError(
            f"{path}: entry {name!r} inflates past MAX_ENTRY_BYTES = {MAX_ENTRY_BYTES}"
        )
    return blob


def _flat_dim(space: Any) -> int:
    shape = getattr(space, "shape", None) or ()
    return int(np.prod(shape)) if shape else 1


def _layer_sizes(key: str, value: Any) -> list[int]:
    if not isinstance(value, list):
        raise ValueError(f"{key}: expected a list of layer sizes, got {type(value).__name__}")
    for i, n in enumerate(value):
        if not isinstance(n, int) or isinstance(n, bool) or n < 1:
            raise ValueError(f"{key}[{i}]: expected a positive int, got {n!r}")
    return value


def parameter_count_bound(kwargs: dict[str, Any], observation_space: Any, action_space: Any) -> int:
    """An upper bound on the parameters of the networks ``kwargs`` (a policy's
    ``policy_kwargs``) describe, from ``net_arch`` and the spaces alone: every chain of
    layers from the observation to the action (or value), counted for the actor, its
    critics and their target copies."""
    obs, act = _flat_dim(observation_space), _flat_dim(action_space)
    arch = kwargs.get("net_arch")
    if arch is None:
        chains = [[256, 256]]  # larger than any SB3 default
    elif isinstance(arch, dict):
        chains = [_layer_sizes(f"policy_kwargs.net_arch.{k}", v) for k, v in arch.items()]
    else:
        chains = [_layer_sizes("policy_kwargs.net_arch", arch)]
    n_critics = kwargs.get("n_critics", 2)
    if not isinstance(n_critics, int) or isinstance(n_critics, bool) or not 1 <= n_critics <= 100:
        raise ValueError(f"policy_kwargs.n_critics: expected an int in [1, 100], got {n_critics!r}")
    total = 0
    for chain in chains:
        sizes = [obs + act, *chain, 2 * act + 1]  # a critic's input, a mean and log std
        total += sum((a + 1) * b for a, b in itertools.pairwise(sizes))
    return total * 2 * (1 + n_critics)


def load_policy(
    path: str | Path, observation_space: Any, action_space: Any, *, check_digest: bool = False
) -> Any:
    """The SB3 policy (PPO's ``ActorCriticPolicy``, ``SACPolicy``, ``TD3Policy``) saved in
    an SB3 ``.zip``, on the CPU in evaluation mode, loaded as data only (see the module
    docstring); its ``predict(obs, deterministic=True)`` is the model's. ``check_digest``:
    :func:`verify` the file first.

    Bounded: an entry that inflates past :data:`MAX_ENTRY_BYTES` is refused before it is
    read, and a ``net_arch`` past :data:`MAX_PARAMETERS` (:func:`parameter_count_bound`)
    before a network is built. A malformed file is a ``ValueError`` that names the file
    and the entry."""
    import torch

    if check_digest:
        verify(path)
    try:
        z = zipfile.ZipFile(path)
    except zipfile.BadZipFile as e:
        raise ValueError(f"{path}: not a zip file ({e})") from None
    with z:
        raw = _entry(z, path, "data")
        try:
            data = json.loads(raw.decode("utf-8"))
        except UnicodeDecodeError as e:
            raise ValueError(
                f"{path}: entry 'data' is not UTF-8 ({e.reason} at byte {e.start})"
            ) from None
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}: entry 'data' is not JSON ({e})") from None
        if not isinstance(data, dict):
            raise ValueError(f"{path}: entry 'data' is not a JSON object")
        if not isinstance(data.get("policy_class"), dict):
            raise ValueError(f"{path}: entry 'data': policy_class is missing or not an object")
        kwargs_entry = data.get("policy_kwargs", {})
        if not isinstance(kwargs_entry, dict):
            raise ValueError(f"{path}: entry 'data': policy_kwargs is not an object")
        try:
            policy_class = _policy_class(data["policy_class"])
            kwargs = _policy_kwargs(kwargs_entry)
            count = parameter_count_bound(kwargs, observation_space, action_space)
        except ValueError as e:
            raise ValueError(f"{path}: entry 'data': {e}") from None
        if count > MAX_PARAMETERS:
            raise ValueError(
                f"{path}: entry 'data': policy_kwargs.net_arch describes up to {count} parameters, "
                f"over MAX_PARAMETERS = {MAX_PARAMETERS}"
            )
        blob = io.BytesIO(_entry(z, path, "policy.pth"))
    try:
        weights = torch.load(blob, map_location="cpu", weights_only=True)
    except Exception as e:  # torch raises many types for a damaged or crafted file
        raise ValueError(
            f"{path}: entry 'policy.pth' is not a weights-only state dict ({e})"
        ) from None
    if not isinstance(weights, dict):
        raise ValueError(f"{path}: entry 'policy.pth' is not a state dict")
    if data.get("use_sde"):
        kwargs["use_sde"] = True
    try:
        policy = policy_class(observation_space, action_space, lambda _: 0.0, **kwargs)
    except (TypeError, ValueError, RuntimeError) as e:
        raise ValueError(
            f"{path}: entry 'data': policy_kwargs do not build a policy: {e}"
        ) from None
    try:
        policy.load_state_dict(weights)
    except (RuntimeError, TypeError, ValueError) as e:
        raise ValueError(
            f"{path}: entry 'policy.pth' does not fit the network of 'data': {e}"
        ) from None
    policy.set_training_mode(False)
    return policy
