"""The typed configuration objects (issue 10 §1): ``Params``, ``Gains``, ``Targets`` and
``EnvConfig`` are validated once, when made; they merge keywords into the defaults,
``replace`` into themselves, give ``to_dict()``, compare by value, pickle, and read
fields as attributes. Every rejected value names its field path, type errors and NaN
included. A typed object and the same values as a dict give the same bits in the
physics functions, the expert and the envs."""

from __future__ import annotations

import copy
import math
import pickle
import re
from collections.abc import Iterator
from types import MappingProxyType
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import rmp_gym
from rmp_gym import (
    EnvConfig,
    Gains,
    Params,
    RMPBalanceEnv,
    RMPBalanceVectorEnv,
    Targets,
    Theorem1Policy,
    _rmp_gym,
    physics,
)
from rmp_gym.envs.common import EpisodeDurationWarning
from rmp_gym.sb3 import RMPVecEnv

CLASSES = [Params, Gains, Targets, EnvConfig]
ROOTS = {Params: "params.", Gains: "gains.", Targets: "targets.", EnvConfig: ""}


def _leaves(d: Any, prefix: str = "") -> Iterator[tuple[str, Any]]:
    for k, v in d.items():
        p = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            yield from _leaves(v, p)
        else:
            yield p, v


def _nested(path: str, value: Any) -> dict[str, Any]:
    """``{"a": {"b": value}}`` for ``"a.b"``."""
    *head, last = path.split(".")
    out: dict[str, Any] = {last: value}
    for part in reversed(head):
        out = {part: out}
    return out


def _with_first(value: Any, bad: float) -> Any:
    """``value`` (a float, a vector or a matrix) with its first entry set to ``bad``."""
    if isinstance(value, float):
        return bad
    arr = np.array(value, dtype=float)
    arr.reshape(-1)[0] = bad
    return arr.tolist()


# -- construction, replace, to_dict, equality, pickling --------------------------------


@pytest.mark.parametrize("cls", CLASSES)
def test_defaults_round_trip_through_to_dict_and_pickle(cls: Any) -> None:
    obj = cls()
    d = obj.to_dict()
    assert isinstance(d, dict) and d
    assert cls(d) == obj and cls(**d) == obj
    assert pickle.loads(pickle.dumps(obj)) == obj
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        assert pickle.loads(pickle.dumps(obj, protocol)) == obj
    assert copy.copy(obj) == obj and copy.deepcopy(obj) == obj
    assert repr(obj) == f"{cls.__name__}()"
    assert obj.to_dict() is not obj.to_dict()  # a fresh dict: editing it changes nothing


def test_keywords_merge_into_the_defaults() -> None:
    p = Params(m_l=0.9)
    assert p.m_l == 0.9 and p.m_p == Params().m_p
    assert p == Params({"m_l": 0.9}) == Params(MappingProxyType({"m_l": 0.9}))
    assert p != Params() and not (p == Params())
    assert Params({"m_l": 0.5}, m_l=0.9) == p  # keywords after the dict
    assert repr(p) == "Params(m_l=0.9)" and eval(repr(p), {"Params": Params}) == p
    c = EnvConfig(action={"tau_l": [5, 5, 5]}, dt=0.01)
    assert c.action["tau_l"] == [5.0, 5.0, 5.0]
    assert c.action["f_l"] == EnvConfig().action["f_l"]  # the rest of the section kept
    assert c.dt == 0.01 and isinstance(c.params, Params) and c.params == Params()
    assert eval(repr(c), {"EnvConfig": EnvConfig}) == c
    # numpy values are read as their Python values
    assert Params(j_l0=np.eye(3) * 0.3, m_l=np.float32(0.5)).j_l0 == (np.eye(3) * 0.3).tolist()
    assert EnvConfig(substeps=np.int64(3)).substeps == 3
    # a section given as a typed object
    assert EnvConfig(params=Params(m_l=0.7)).params.m_l == 0.7
    assert EnvConfig(params=Params(m_l=0.7)) == EnvConfig(params={"m_l": 0.7})


def test_replace_gives_a_new_validated_object() -> None:
    base = EnvConfig.preset("swing_up")
    new = base.replace(action={"tau_l": [5, 5, 5]})
    assert new.action["f_l"] == [-55.0, 55.0]  # merged into the preset, not the defaults
    assert base.action["tau_l"] == [15.0, 15.0, 15.0]  # unchanged
    assert new == EnvConfig.preset("swing_up", action={"tau_l": [5, 5, 5]})
    assert base.replace() == base
    with pytest.raises(ValueError, match=re.escape("action.tau_l[0]")):
        base.replace(action={"tau_l": [-1, 5, 5]})
    p = Params(m_l=0.9)
    assert p.replace(m_p=0.4) == Params(m_l=0.9, m_p=0.4)
    with pytest.raises(ValueError, match=r"params\.rho_max"):
        p.replace(rho_max=0.1)


def test_objects_are_immutable() -> None:
    p = Params()
    with pytest.raises(AttributeError, match="immutable"):
        p.m_l = 1.0
    with pytest.raises(AttributeError, match="immutable"):
        del p.m_l
    with pytest.raises(AttributeError, match="nope"):
        _ = p.nope
    p.j_l0[0][0] = 99.0  # a fresh copy each time
    assert p.j_l0[0][0] == Params().j_l0[0][0]
    assert "m_l" in dir(p) and "replace" in dir(p)
    with pytest.raises(TypeError):
        hash(p)


def test_presets_and_their_errors() -> None:
    assert EnvConfig.preset("balance") == EnvConfig()
    assert EnvConfig.preset("swing_up") == EnvConfig.preset("balance").replace(
        EnvConfig.preset("swing_up").to_dict()
    )
    with pytest.raises(ValueError, match="preset"):
        EnvConfig.preset("cartwheel")
    with pytest.raises(TypeError, match="preset"):
        EnvConfig.preset(3)  # type: ignore[arg-type]


# -- every rejected value names its field -----------------------------------------------


TYPE_ERRORS = [
    ({"dt": "0.02"}, ValueError, "dt: invalid type: string"),
    ({"action": {"tau_l": 10.0}}, ValueError, "action.tau_l: invalid type"),
    ({"model": 1}, ValueError, "model: expected one of"),
    ({"model": "nope"}, ValueError, "model: unknown variant"),
    ({"substeps": 2.0}, ValueError, "substeps: invalid type"),
    ({"substeps": -1}, ValueError, "substeps: invalid value"),
    ({"terminate_on_fall": 1}, ValueError, "terminate_on_fall: invalid type"),
    ({"dt": True}, ValueError, "dt: invalid type: boolean"),
    ({"dt": None}, ValueError, "dt: invalid type"),
    ({"dt": object()}, ValueError, "dt: invalid type: object"),
    ({"params": {"j_l0": [[1, 2], [3]]}}, ValueError, "params.j_l0[0]: invalid length"),
    ({"params": {"m_l": [1.0]}}, ValueError, "params.m_l: invalid type"),
    ({"gains": {"phi": 3}}, ValueError, "gains.phi: expected one of"),
    ({"start": {"tilt_sampling": "cone"}}, ValueError, "start.tilt_sampling: unknown variant"),
    ({"bogus": 1}, ValueError, "bogus: unknown field"),
    ({"start": {"nope": 1}}, ValueError, "start.nope: unknown field"),
    ({"start": [1]}, TypeError, "start: expected a dict"),
    ({"params": None}, TypeError, "params: expected a dict"),
    ({"params": {0: 1.0}}, TypeError, "params: keys must be strings"),
    ({"pushes": "x"}, TypeError, "pushes: expected a dict"),
]


@pytest.mark.parametrize(("kwargs", "kind", "message"), TYPE_ERRORS)
def test_every_type_error_names_its_field(kwargs: dict[str, Any], kind: type, message: str) -> None:
    with pytest.raises(kind) as err:
        EnvConfig(**kwargs)
    assert str(err.value).startswith(message), str(err.value)
    # the same through an env (where None is the task's default) and a dict-taking binding
    if None not in kwargs.values():
        with pytest.raises(kind, match=re.escape(message)):
            rmp_gym.RMPBalanceEnv(**kwargs)
    with pytest.raises(kind, match=re.escape(message)):
        _rmp_gym.observation_bounds(kwargs)


def test_a_whole_config_that_is_not_a_dict_names_config() -> None:
    with pytest.raises(TypeError, match=r"^config: expected a dict"):
        EnvConfig([1, 2])  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^params: expected a dict"):
        Params(3)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^params: expected a dict"):
        physics.energy(physics.paper_initial_state(), params=[0.9])  # type: ignore[arg-type]


def test_nan_and_inf_in_every_float_field_are_named() -> None:
    """Floats cross as they are (no JSON), so the core's validate() sees NaN and names
    the field: every float leaf of the configuration, one at a time."""
    checked = 0
    for path, value in _leaves(EnvConfig().to_dict()):
        if isinstance(value, bool) or not isinstance(value, float | list):
            continue
        for bad in (math.nan, math.inf, -math.inf):
            with pytest.raises(ValueError) as err:
                EnvConfig(**_nested(path, _with_first(value, bad)))
            head = re.split(r"[\s:=]", str(err.value), maxsplit=1)[0]
            assert re.sub(r"\[\d+\]", "", head) == path, (path, bad, str(err.value))
            checked += 1
    assert checked >= 40
    with pytest.raises(ValueError, match=r"^params\.m_l"):
        Params(m_l=math.nan)
    with pytest.raises(ValueError, match=r"^gains\.a"):
        Gains(a=[math.nan, 1.0, 2.0])
    with pytest.raises(ValueError, match=r"^targets\.s_e"):
        Targets(s_e=[0.07, math.inf, 0.05])


def test_targets_are_checked_against_the_parameters_they_meet() -> None:
    far = Targets(rho_e=0.8)  # beyond the paper's leg: no parameters to say so yet
    far.validate(Params(rho_max=1.0))
    with pytest.raises(ValueError, match=r"targets\.rho_e"):
        far.validate()
    x = physics.State(rho=0.8)
    with pytest.raises(ValueError, match=r"targets\.rho_e"):
        physics.lyapunov(physics.State(rho=0.35), targets=far)  # the paper's parameters
    v = physics.lyapunov(x, params=Params(rho_max=1.0), targets=far)
    assert v == physics.lyapunov(x, params={"rho_max": 1.0}, targets={"rho_e": 0.8})
    with pytest.raises(ValueError, match=r"targets\.rho_e"):
        EnvConfig(targets=far)


# -- typed and dict give the same bits --------------------------------------------------


def test_physics_calls_give_the_same_bits_typed_or_dict() -> None:
    rng = np.random.default_rng(0)
    x = physics.paper_initial_state()
    batch = np.stack([x.to_array()] * 3)
    pd, gd, td = {"m_l": 0.9, "m_p": 0.3}, {"k": 1.3, "gamma": 2.0}, {"rho_e": 0.36}
    pt, gt, tt = Params(pd), Gains(gd), Targets(td)
    u = (27.0, rng.normal(size=3), rng.normal(size=3))
    for f, kw_d, kw_t in [
        (physics.energy, {"params": pd}, {"params": pt}),
        (
            physics.lyapunov,
            dict(params=pd, gains=gd, targets=td),
            dict(params=pt, gains=gt, targets=tt),
        ),
        (physics.lyapunov_rate, dict(params=pd, gains=gd), dict(params=pt, gains=gt)),
        (physics.com, {"params": pd}, {"params": pt}),
        (physics.centroidal_inertia, {"params": pd}, {"params": pt}),
    ]:
        for s in (x, batch):
            a, b = f(s, **kw_d), f(s, **kw_t)
            np.testing.assert_array_equal(a, b)
    f_d = physics.theorem1(x, params=pd, gains=gd, targets=td)
    f_t = physics.theorem1(x, params=pt, gains=gt, targets=tt)
    for a, b in zip(f_d, f_t, strict=True):
        np.testing.assert_array_equal(a, b)
    assert f_d[0] != physics.theorem1(x)[0]  # the override does change the answer
    np.testing.assert_array_equal(
        physics.step(x, u, 0.01, params=pd).to_array(),
        physics.step(x, u, 0.01, params=pt).to_array(),
    )
    np.testing.assert_array_equal(
        physics.step(batch, u, 0.01, params=pd), physics.step(batch, u, 0.01, params=pt)
    )
    loop_d = physics.closed_loop(params=pd, gains=gd, targets=td, duration=0.2)
    loop_t = physics.closed_loop(params=pt, gains=gt, targets=tt, duration=0.2)
    np.testing.assert_array_equal(loop_d["states"], loop_t["states"])
    np.testing.assert_array_equal(
        physics.proposition2_rates(params=pd), physics.proposition2_rates(params=pt)
    )


def _rollout(env: Any, steps: int = 20) -> list[Any]:
    obs, _ = env.reset(seed=4)
    out = [obs]
    a = np.full(env.action_space.shape, 0.1, dtype=np.float32)
    for _ in range(steps):
        obs, r, *_ = env.step(a)
        out += [obs, r]
    return out


def test_envs_give_the_same_bits_typed_or_dict() -> None:
    d = {
        "params": {"m_l": 0.9},
        "dt": 0.01,
        "max_episode_steps": 1000,
        "action": {"tau_l": [5.0, 5.0, 5.0]},
    }
    typed = EnvConfig(d)
    runs = [
        _rollout(RMPBalanceEnv(**d)),
        _rollout(RMPBalanceEnv(config=typed)),
        _rollout(
            RMPBalanceEnv(
                params=Params(m_l=0.9), dt=0.01, max_episode_steps=1000, action={"tau_l": [5.0] * 3}
            )
        ),
        _rollout(gym.make("RMPBalance-v0", config=typed)),
    ]
    for r in runs[1:]:
        for a, b in zip(runs[0], r, strict=True):
            np.testing.assert_array_equal(a, b)
    assert RMPBalanceEnv(config=typed).config == typed.to_dict()
    assert RMPBalanceEnv(config=typed).env_config == typed
    v1, v2 = RMPBalanceVectorEnv(3, **d), RMPBalanceVectorEnv(3, config=typed)
    for a, b in zip(_rollout(v1), _rollout(v2), strict=True):
        np.testing.assert_array_equal(a, b)
    s1, s2 = RMPVecEnv(2, seed=1, **d), RMPVecEnv(2, seed=1, config=typed)
    s1.reset(), s2.reset()
    acts = np.full((2, 7), 0.2, np.float32)
    np.testing.assert_array_equal(s1.step(acts)[0], s2.step(acts)[0])
    swing = gym.make("RMPSwingUp-v0", config=EnvConfig.preset("swing_up", dt=0.01))
    assert swing.unwrapped.env_config == EnvConfig.preset("swing_up", dt=0.01)
    with pytest.warns(EpisodeDurationWarning):  # dt alone: the episode is half as long
        alone = gym.make("RMPSwingUp-v0", dt=0.01)
    assert alone.unwrapped.env_config == swing.unwrapped.env_config


def test_expert_takes_typed_configs_and_gains() -> None:
    cfg = EnvConfig(gains={"k": 1.3})
    obs = RMPBalanceVectorEnv(4, config=cfg).reset(seed=0)[0]
    a = Theorem1Policy(cfg).predict(obs)[0]
    b = Theorem1Policy(cfg.to_dict()).predict(obs)[0]
    np.testing.assert_array_equal(a, b)
    c = Theorem1Policy(None, gains=Gains(k=1.3)).predict(obs)[0]
    d = Theorem1Policy(None, gains={"k": 1.3}).predict(obs)[0]
    np.testing.assert_array_equal(c, d)
    np.testing.assert_array_equal(a, c)
    assert Theorem1Policy(cfg).gains == cfg.gains.to_dict()


def test_raw_bindings_take_typed_objects() -> None:
    core = _rmp_gym.BatchEnv(EnvConfig(dt=0.01), 2, 0, "next_step", 1)
    assert core.config == EnvConfig(dt=0.01)
    core.set_config({"dt": 0.02})
    assert core.config == EnvConfig()
    assert core.episode_params(0) == Params()
    with pytest.raises(ValueError, match="index"):
        core.episode_params(5)
    assert _rmp_gym.BatchEnv.from_snapshot(core.snapshot()).config == core.config


# -- set_config ----------------------------------------------------------------------------


def test_rejected_set_config_leaves_the_env_unchanged() -> None:
    env = RMPBalanceEnv(obs_noise_std=0.01)
    env.reset(seed=3)
    env.step(np.zeros(7, np.float32))
    snapshot, config = env._core.snapshot(), env.config
    for call, kind, field in [
        (lambda: env.set_config(dt="fast"), ValueError, "dt"),
        (
            lambda: env.set_config(start={"max_tilt_deg": math.nan}),
            ValueError,
            "start.max_tilt_deg",
        ),
        (lambda: env.set_config(params={"j_l0": [[1.0]]}), ValueError, "params.j_l0"),
        (lambda: env.set_config(reward=[1]), TypeError, "reward"),
        (lambda: env.set_config([1]), TypeError, "config"),  # type: ignore[arg-type]
        (lambda: env.set_config(bogus=1), ValueError, "bogus"),
    ]:
        with pytest.raises(kind, match=re.escape(field)):
            call()
        assert env._core.snapshot() == snapshot
        assert env.config == config and env.pending_config is None
    env.set_config(EnvConfig(obs_noise_std=0.01, start={"max_tilt_deg": 20.0}))
    assert env.config["start"]["max_tilt_deg"] == 20.0
    env.set_config(dt=0.01)
    assert env.pending_config is not None and env.pending_config["dt"] == 0.01
    env.reset(seed=0)
    assert env.env_config.dt == 0.01 and env._core.config.dt == 0.01


def test_env_pickles_with_its_typed_config() -> None:
    env = RMPBalanceVectorEnv(2, dt=0.01, max_episode_steps=2000)
    env.reset(seed=0)
    env.set_config(substeps=4)
    clone = pickle.loads(pickle.dumps(env))
    assert clone.env_config == env.env_config
    assert clone.pending_config == env.pending_config
    clone.reset(seed=1), env.reset(seed=1)
    assert clone._core.snapshot() == env._core.snapshot()
