"""Saved policies load as data: no file can run code by being loaded. The shipped files
match their SHA-256 digests; the data-only loaders act exactly as SB3's own loaders do;
a crafted zip or pickle is refused without executing anything."""

from __future__ import annotations

import base64
import json
import pickle
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

from rmp_gym.artifacts import (
    DIGESTS,
    load_normalization,
    load_policy,
    save_normalization,
    verify,
    write_digests,
)
from rmp_gym.policies import from_files
from training.common import SHIPPED_MODEL, SHIPPED_VECNORM, SHIPPED_VECNORM_PICKLE

POLICIES = SHIPPED_MODEL.parent


def test_every_shipped_file_is_listed_and_matches_its_digest() -> None:
    listed = {line.split()[1] for line in (POLICIES / DIGESTS).read_text().splitlines()}
    present = {p.name for p in POLICIES.iterdir() if p.is_file() and p.name != DIGESTS}
    assert listed == present, "run rmp_gym.artifacts.write_digests('training/policies')"
    for name in present:
        verify(POLICIES / name)


def test_a_changed_file_fails_its_digest(tmp_path: Path) -> None:
    for f in POLICIES.iterdir():
        shutil.copy(f, tmp_path / f.name)
    data = bytearray((tmp_path / SHIPPED_MODEL.name).read_bytes())
    data[len(data) // 2] ^= 1
    (tmp_path / SHIPPED_MODEL.name).write_bytes(bytes(data))
    with pytest.raises(ValueError, match="does not match"):
        verify(tmp_path / SHIPPED_MODEL.name)
    with pytest.raises(ValueError, match="not listed"):
        (tmp_path / "extra.zip").write_bytes(b"x")
        verify(tmp_path / "extra.zip")
    write_digests(tmp_path)
    verify(tmp_path / "extra.zip")


def test_data_only_loaders_act_exactly_as_sb3s_own() -> None:
    from stable_baselines3 import PPO

    model = PPO.load(str(SHIPPED_MODEL), device="cpu")
    with open(SHIPPED_VECNORM_PICKLE, "rb") as f:
        vn = pickle.load(f)  # our own file, to compare with
    ours = from_files(SHIPPED_MODEL, SHIPPED_VECNORM, check_digest=True)
    rng = np.random.default_rng(0)
    obs = rng.uniform(-1, 1, (512, 32)).astype(np.float32)
    norm = load_normalization(SHIPPED_VECNORM)
    assert norm is not None
    np.testing.assert_array_equal(norm(obs), vn.normalize_obs(obs))
    want, _ = model.predict(vn.normalize_obs(obs), deterministic=True)
    # The network read as data is SB3's own, bit for bit ...
    net, _ = ours.model.predict(norm(obs), deterministic=True)
    np.testing.assert_array_equal(net, want)
    # ... and the deterministic actions, evaluated in float64 (rmp_gym.mlp), are its
    # float32 forward's to float32 rounding (16 ulps of 1.0).
    got, _ = ours.predict(obs, deterministic=True)
    np.testing.assert_allclose(got, np.clip(want, -1, 1), rtol=0, atol=2.0**-19)


class _Payload:
    """Unpickling this would create a file: the proof that code ran."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):  # type: ignore[no-untyped-def]
        return (Path.touch, (self.marker,))


def _crafted_zip(tmp_path: Path, key: str, marker: Path) -> Path:
    """The shipped zip with ``key`` of its data replaced by a pickled payload."""
    out = tmp_path / "crafted.zip"
    with zipfile.ZipFile(SHIPPED_MODEL) as z, zipfile.ZipFile(out, "w") as w:
        for item in z.namelist():
            blob = z.read(item)
            if item == "data":
                data = json.loads(blob)
                payload = base64.b64encode(pickle.dumps(_Payload(marker))).decode()
                data[key] = {":type:": "<class 'dict'>", ":serialized:": payload}
                blob = json.dumps(data).encode()
            w.writestr(item, blob)
    return out


@pytest.mark.parametrize("key", ["policy_kwargs", "policy_class"])
def test_a_crafted_zip_is_refused_without_running_its_code(tmp_path: Path, key: str) -> None:
    marker = tmp_path / "pwned"
    crafted = _crafted_zip(tmp_path, key, marker)
    from gymnasium import spaces

    obs, act = spaces.Box(-1, 1, (32,), np.float32), spaces.Box(-1, 1, (7,), np.float32)
    with pytest.raises(ValueError, match=key):
        load_policy(crafted, obs, act)
    assert not marker.exists()


def test_a_pickle_is_read_only_when_allowed(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    crafted = tmp_path / "vecnormalize.pkl"
    crafted.write_bytes(pickle.dumps(_Payload(marker)))
    with pytest.raises(ValueError, match="pickle"):
        from_files(SHIPPED_MODEL, crafted)
    assert not marker.exists()


def test_normalization_round_trips_and_refuses_pickled_arrays(tmp_path: Path) -> None:
    with open(SHIPPED_VECNORM_PICKLE, "rb") as f:
        vn = pickle.load(f)
    save_normalization(vn, tmp_path / "n.npz")
    n = load_normalization(tmp_path / "n.npz")
    assert n is not None
    np.testing.assert_array_equal(n.mean, vn.obs_rms.mean)
    np.testing.assert_array_equal(n.var, vn.obs_rms.var)
    assert (n.clip_obs, n.epsilon) == (vn.clip_obs, vn.epsilon)
    objects = np.array([_Payload(tmp_path / "pwned")], dtype=object)
    np.savez(tmp_path / "bad.npz", mean=objects, var=objects, norm_obs=True)
    with pytest.raises(ValueError):
        load_normalization(tmp_path / "bad.npz")
    assert not (tmp_path / "pwned").exists()
