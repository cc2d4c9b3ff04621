"""Reliability, third round (issue 21): threads, artefacts checked whole, inputs within
bounds that still broke, snapshots that contradict themselves, Ctrl-C inside one step.
Each test names the defect of the issue it covers; each failed on ``c508a01``. What could
kill, hang or exhaust the interpreter runs in a subprocess with a bounded wait and, where
it could allocate without bound, an ``RLIMIT_AS`` memory limit.
"""

from __future__ import annotations

import copy
import json
import pickle
import shutil
import signal
import subprocess
import sys
import textwrap
import threading
import time
import zipfile
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

# One subprocess runner for both reliability files (a hang fails the test at its bound).
from test_reliability import _set, assert_clean_exit, run_python

import rmp_gym
from rmp_gym import Theorem1Policy, _rmp_gym, physics, policies
from rmp_gym.artifacts import MAX_ENTRY_BYTES, load_normalization, load_policy
from rmp_gym.envs.common import spaces_for
from rmp_gym.sb3 import RMPVecEnv

# -- defect 1: threads and fork ------------------------------------------------------------


def test_calls_from_several_threads_serialise_instead_of_already_borrowed() -> None:
    """Defect 1: two threads stepping one batch, while a third resets, reads states,
    snapshots and changes the configuration: every call waits for the one inside
    (before: ``RuntimeError: Already borrowed``)."""
    n = 4096
    core = _rmp_gym.BatchEnv(None, n, 0, "next_step", 1)
    actions = np.zeros((n, 7), np.float32)
    errors: list[str] = []
    steps = [0, 0]

    def stepper(k: int) -> None:
        for _ in range(30):
            try:
                core.step(actions)
                steps[k] += 1
            except Exception as e:
                errors.append(repr(e))

    threads = [threading.Thread(target=stepper, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for _ in range(30):
        try:
            core.reset()
            core.states()
            core.state(0)
            core.snapshot()
            core.set_config({"dt": 0.02})
            _ = core.config, core.threads, core.num_envs
        except Exception as e:
            errors.append(repr(e))
    for t in threads:
        t.join(60)
    assert errors == []
    assert steps == [30, 30]


def test_a_gymnasium_env_can_be_pickled_while_another_thread_steps_it() -> None:
    """Defect 1, through the front end: ``pickle``, ``state`` and ``reset`` of an env
    another thread steps."""
    env: Any = gym.make("RMPBalance-v0", substeps=5000)  # a step of milliseconds
    env.reset(seed=0)
    errors: list[str] = []
    stop = threading.Event()

    def stepper() -> None:
        while not stop.is_set():
            try:
                _, _, term, trunc, _ = env.step(np.zeros(7, np.float32))
                if term or trunc:
                    env.reset()
            except Exception as e:
                errors.append(repr(e))
                return

    t = threading.Thread(target=stepper)
    t.start()
    try:
        for _ in range(20):
            again = pickle.loads(pickle.dumps(env))
            assert again.unwrapped.state.shape == (32,)
            _ = env.unwrapped.state
    finally:
        stop.set()
        t.join(60)
    assert errors == []


def test_a_fork_child_of_an_env_busy_in_another_thread_gets_an_error_naming_fork() -> None:
    """Defect 1: ``os.fork()`` while another thread is inside a step. The child's copy
    is half-stepped: every call raises a ``RuntimeError`` that names the fork (before:
    "Already borrowed" forever), and the parent's env goes on."""
    p = run_python(
        """
        import os, signal, threading, time
        import numpy as np
        from rmp_gym import _rmp_gym
        core = _rmp_gym.BatchEnv({"substeps": 10000}, 512, 0, "next_step", 1)
        a = np.zeros((512, 7), np.float32)
        t = threading.Thread(target=lambda: core.step(a))
        t.start()
        time.sleep(0.3)  # the step takes seconds
        pid = os.fork()
        if pid == 0:
            code = 1
            try:
                core.states()
            except RuntimeError as e:
                code = 7 if "forked" in str(e) else 2
            os._exit(code)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                break
            time.sleep(0.05)
        else:
            os.kill(pid, signal.SIGKILL)
            raise SystemExit("child hung")
        assert os.waitstatus_to_exitcode(status) == 7, status
        t.join(60)
        core.step(a)
        print("ok")
        """
    )
    assert_clean_exit(p)


# -- defects 2, 3, 5, 6: artefacts ---------------------------------------------------------

POLICY = "ppo_fast"


@pytest.fixture
def policy_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A copy of the shipped policies' folder that ``policies`` reads instead."""
    for f in policies.POLICY_DIR.iterdir():
        if f.name.startswith(POLICY) or f.name == "SHA256SUMS":
            shutil.copy(f, tmp_path / f.name)
    monkeypatch.setattr(policies, "POLICY_DIR", tmp_path)
    return tmp_path


def test_every_shipped_policy_passes_its_file_check() -> None:
    for name in policies.available():
        policies.check_files(name)


def test_a_listed_file_that_is_missing_is_refused(policy_dir: Path) -> None:
    """Defect 2: without its statistics, ``ppo_fast`` loaded and never balanced."""
    policies.load(POLICY)  # the copy loads
    (policy_dir / f"{POLICY}_vecnormalize.npz").unlink()
    with pytest.raises(ValueError, match=r"ppo_fast_vecnormalize\.npz: listed in SHA256SUMS"):
        policies.load(POLICY)


def test_an_edited_card_is_refused(policy_dir: Path) -> None:
    """Defect 3: an edited card loaded and reported ``env_id='Evil-v9'``."""
    card = policy_dir / f"{POLICY}.yml"
    card.write_text(card.read_text().replace("RMPBalance-v0", "Evil-v9"))
    with pytest.raises(ValueError, match=r"ppo_fast\.yml: SHA-256"):
        policies.load(POLICY)
    with pytest.raises(ValueError, match=r"ppo_fast\.yml: SHA-256"):
        policies.metadata(POLICY)


def test_a_deleted_card_is_refused(policy_dir: Path) -> None:
    """Defect 3: a deleted card loaded with ``env_id=None``."""
    (policy_dir / f"{POLICY}.yml").unlink()
    with pytest.raises(ValueError, match=r"ppo_fast\.yml: listed in SHA256SUMS but missing"):
        policies.load(POLICY)


def test_a_malformed_digest_line_names_the_file_and_line(policy_dir: Path) -> None:
    """Defect 6: a bad ``SHA256SUMS`` line was ``not enough values to unpack``."""
    sums = policy_dir / "SHA256SUMS"
    sums.write_text(sums.read_text() + "deadbeef\n")
    with pytest.raises(ValueError, match=r"SHA256SUMS: line \d+ is not"):
        policies.load(POLICY)


def _npz(path: Path, **changes: Any) -> Path:
    values: dict[str, Any] = {
        "mean": np.zeros(32),
        "var": np.ones(32),
        "count": 10.0,
        "clip_obs": 10.0,
        "epsilon": 1e-8,
        "norm_obs": True,
    }
    values.update(changes)
    np.savez(path, **{k: v for k, v in values.items() if v is not None})
    return path


@pytest.mark.parametrize(
    "changes, field",
    [
        ({"epsilon": -1.0, "var": np.zeros(32)}, "epsilon"),
        ({"epsilon": np.nan}, "epsilon"),
        ({"clip_obs": np.nan}, "clip_obs"),
        ({"clip_obs": -1.0}, "clip_obs"),
        ({"var": -np.ones(32)}, r"var\[0\]"),
        ({"var": np.ones(31)}, "var"),
        ({"mean": np.full(32, np.inf)}, r"mean\[0\]"),
        ({"mean": np.zeros((4, 8)), "var": np.ones((4, 8))}, "mean"),
        ({"epsilon": np.ones(3)}, "epsilon"),
        ({"clip_obs": None}, "clip_obs: missing"),
        ({"mean": np.array(["a"] * 32)}, "mean"),
    ],
)
def test_normalisation_statistics_are_validated(
    tmp_path: Path, changes: dict[str, Any], field: str
) -> None:
    """Defect 5: ``epsilon = -1`` with a zero variance, or ``clip_obs = nan``, loaded and
    made every observation NaN; ``clip_obs = -1`` made every value −1."""
    assert load_normalization(_npz(tmp_path / "ok.npz")) is not None
    with pytest.raises(ValueError, match=field):
        load_normalization(_npz(tmp_path / "bad.npz", **changes))


def _zip_with(tmp_path: Path, edit: Any, name: str = "edited.zip") -> Path:
    """The shipped ``ppo_fast.zip`` rewritten entry by entry through ``edit(name, bytes)``
    (``None``: drop the entry)."""
    src = policies.POLICY_DIR / f"{POLICY}.zip"
    out = tmp_path / name
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            blob = edit(info.filename, zin.read(info.filename))
            if blob is not None:
                zout.writestr(info.filename, blob)
    return out


def _edit_data(change: Any) -> Any:
    def edit(name: str, blob: bytes) -> bytes | None:
        if name != "data":
            return blob
        d = json.loads(blob)
        change(d)
        return json.dumps(d).encode()

    return edit


def _spaces() -> Any:
    return spaces_for(rmp_gym.EnvConfig())


@pytest.mark.parametrize(
    "edit, message",
    [
        (_edit_data(lambda d: d.pop("policy_class")), "entry 'data': policy_class"),
        (lambda n, b: b"\xff\xfe" + b if n == "data" else b, "entry 'data' is not UTF-8"),
        (lambda n, b: b"{not json" if n == "data" else b, "entry 'data' is not JSON"),
        (lambda n, b: None if n == "policy.pth" else b, "no entry 'policy.pth'"),
        (lambda n, b: b"junk" if n == "policy.pth" else b, "entry 'policy.pth'"),
        (
            _edit_data(lambda d: d["policy_kwargs"].update(net_arch=[-3])),
            r"policy_kwargs\.net_arch\[0\]",
        ),
        (
            _edit_data(lambda d: d["policy_kwargs"].update(net_arch={"pi": [64], "vf": [32]})),
            "entry 'policy.pth' does not fit",
        ),
    ],
)
def test_malformed_policy_zips_name_the_file_and_entry(
    tmp_path: Path, edit: Any, message: str
) -> None:
    """Defect 6: these gave ``KeyError: 'policy_class'``, ``UnicodeDecodeError``,
    ``KeyError: "There is no item named 'policy.pth'"``."""
    obs, act = _spaces()
    load_policy(_zip_with(tmp_path, lambda n, b: b, "same.zip"), obs, act)  # unchanged: loads
    path = _zip_with(tmp_path, edit)
    with pytest.raises(ValueError, match=message) as e:
        load_policy(path, obs, act)
    assert str(path) in str(e.value)


def test_not_a_zip_is_a_value_error_naming_the_file(tmp_path: Path) -> None:
    """Defect 6."""
    path = tmp_path / "x.zip"
    path.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a zip file"):
        load_policy(path, *_spaces())


_LIMITED = """
    import resource, sys
    import torch, stable_baselines3  # loaded before the limit
    from rmp_gym.artifacts import load_policy
    from rmp_gym.envs.common import spaces_for
    import rmp_gym
    obs, act = spaces_for(rmp_gym.EnvConfig())
    with open("/proc/self/statm") as f:
        mapped = int(f.read().split()[0]) * resource.getpagesize()
    limit = mapped + (1 << 30)  # 1 GiB beyond what is mapped now
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    try:
        load_policy(sys.argv[1], obs, act)
    except ValueError as e:
        assert sys.argv[2] in str(e), e
        print("ValueError:", e)
    else:
        raise SystemExit("accepted")
"""


def _run_limited(path: Path, expect: str) -> None:
    p = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(_LIMITED), str(path), expect],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert_clean_exit(p)


def test_an_entry_that_inflates_past_the_bound_is_refused_before_it_is_read(
    tmp_path: Path,
) -> None:
    """Defect 6: a 1.75 MB zip whose ``data`` inflated to 1.6 GB loaded at 3.76 GB RSS.
    Under a 1 GiB allowance it is a ``ValueError`` naming the entry and the bound."""
    path = tmp_path / "bomb.zip"
    src = policies.POLICY_DIR / f"{POLICY}.zip"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            if info.filename != "data":
                zout.writestr(info.filename, zin.read(info.filename))
        with zout.open("data", "w", force_zip64=True) as f:
            chunk = b" " * (1 << 24)
            for _ in range(MAX_ENTRY_BYTES // len(chunk) + 2):
                f.write(chunk)
    assert path.stat().st_size < 2 << 20
    _run_limited(path, "MAX_ENTRY_BYTES")


def test_a_net_arch_past_the_parameter_bound_is_refused_before_it_is_built(
    tmp_path: Path,
) -> None:
    """Defect 6: ``net_arch = [20000, 20000]`` allocated 5.3 GB before torch failed."""
    path = _zip_with(
        tmp_path, _edit_data(lambda d: d["policy_kwargs"].update(net_arch=[20000, 20000]))
    )
    _run_limited(path, "MAX_PARAMETERS")


# -- defect 4: Theorem 1 behind action wrappers ----------------------------------------------


def _box(v: float) -> np.ndarray:
    return np.full(7, v, np.float32)


@pytest.mark.parametrize(
    "wrap",
    [
        lambda e: gym.wrappers.RescaleAction(e, _box(-10.0), _box(10.0)),
        lambda e: gym.wrappers.TransformAction(e, lambda a: 2 * a, e.action_space),
        lambda e: gym.wrappers.RecordEpisodeStatistics(
            gym.wrappers.RescaleAction(e, _box(-2.0), _box(2.0))
        ),
    ],
)
def test_theorem1_refuses_wrappers_that_change_the_actions(wrap: Any) -> None:
    """Defect 4: behind ``RescaleAction(-10, 10)`` the expert scored 0 of 5."""
    with pytest.raises(ValueError, match="changes what an action means"):
        Theorem1Policy(wrap(gym.make("RMPBalance-v0")))


def test_theorem1_refuses_a_vector_action_wrapper_and_accepts_clip_action() -> None:
    """Defect 4, for vector envs; ``ClipAction`` clips to the env's own box, which the
    expert's actions are in, so it changes nothing and is accepted."""
    venv = gym.make_vec("RMPBalance-v0", num_envs=2)
    with pytest.raises(ValueError, match="changes what an action means"):
        Theorem1Policy(gym.wrappers.vector.RescaleAction(venv, _box(-10.0), _box(10.0)))
    Theorem1Policy(gym.wrappers.vector.ClipAction(venv))
    env = gym.wrappers.RecordEpisodeStatistics(gym.wrappers.ClipAction(gym.make("RMPBalance-v0")))
    expert = Theorem1Policy(env)
    obs, _ = env.reset(seed=0)
    for _ in range(200):
        obs, _, terminated, _, _ = env.step(expert(obs))
        assert not terminated


# -- defect 7: dt -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "make",
    [
        lambda: rmp_gym.EnvConfig(dt=5e-324),
        lambda: gym.make("RMPBalance-v0", dt=5e-324),
        lambda: gym.make_vec("RMPBalance-v0", num_envs=2, dt=1e-9),
        lambda: RMPVecEnv(num_envs=2, dt=1e-7),
    ],
)
def test_a_dt_too_short_to_advance_time_is_refused(make: Any) -> None:
    """Defect 7: ``dt = 5e-324`` passed the validator, then every constructor raised
    ``OverflowError`` from ``render_fps``."""
    with pytest.raises(ValueError, match="dt"):
        make()


def test_the_shortest_dt_builds_an_env_with_a_finite_render_fps() -> None:
    from rmp_gym.envs.common import EpisodeDurationWarning

    with pytest.warns(EpisodeDurationWarning):  # 1000 steps of 1 µs: a valid, short task
        env = gym.make("RMPBalance-v0", dt=1e-6)
    env.reset(seed=0)
    env.step(np.zeros(7, np.float32))
    assert env.metadata["render_fps"] == 1_000_000


def test_render_fps_follows_set_config() -> None:
    """Defect 7: after ``set_config(dt=...)`` and ``reset()``, ``render_fps`` kept the
    old value."""
    env: Any = gym.make("RMPBalance-v0")
    env.unwrapped.set_config(dt=0.01)
    env.reset(seed=0)
    assert env.unwrapped.config["dt"] == 0.01
    assert env.metadata["render_fps"] == 100
    venv: Any = gym.make_vec("RMPBalance-v0", num_envs=2)
    venv.unwrapped.set_config(dt=0.04)
    venv.reset(seed=0)
    assert venv.metadata["render_fps"] == 25


# -- defects 8, 9: the physics API and humanoid --------------------------------------------


def _fast(x: Any) -> Any:
    """A state whose leg spins at 1e200 rad/s: one step overflows."""
    a = x.to_array()
    a[11] = 1e200
    return a


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda x: physics.step(x, np.zeros(7), 1e300), "dt"),
        (lambda x: physics.step(x, np.zeros(7), 1e-300), "dt"),
        (lambda x: physics.step(x, np.full(7, 1e300), 0.01), r"input\[0\]"),
        (lambda x: physics.step(x, np.zeros(7), 50.0, substeps=10000), "dt"),
        (lambda x: physics.step(_fast(x), np.zeros(7), 0.01), "result"),
        (lambda x: physics.power(x, np.full(7, 1e300)), r"input\[0\]"),
    ],
)
def test_physics_results_are_finite_or_raise(call: Any, field: str) -> None:
    """Defect 9: these gave ``rho = nan``, an all-NaN state, ``rho = 11884`` (which
    ``energy`` then refused), and an overflowing step returned its NaN state."""
    with pytest.raises(ValueError, match=field):
        call(physics.paper_initial_state())


def test_physics_energy_of_a_state_with_enormous_rates_raises_instead_of_inf() -> None:
    """Defect 9: the result of a physics call is finite or raises."""
    x = physics.paper_initial_state().to_array()
    x[11] = 1e300
    for f in (physics.energy, physics.lyapunov):
        with pytest.raises(ValueError, match="state"):
            f(x)


@pytest.mark.parametrize("index, field", [(11, "omega_l"), (1, "rho_dot"), (30, "s_dot")])
def test_reset_to_a_state_past_the_velocity_limits_is_refused(index: int, field: str) -> None:
    """Defect 9: ``omega_l = 1e300`` was accepted, with inf energy and Lyapunov, and the
    next step ended ``non_finite``. The env is unchanged by the refusal."""
    env: Any = gym.make("RMPBalance-v0")
    env.reset(seed=0)
    before = env.unwrapped._core.snapshot()
    x = physics.paper_initial_state().to_array()
    x[index] = 1e300
    with pytest.raises(ValueError, match=f"state.{field}"):
        env.reset(options={"state": x})
    assert env.unwrapped._core.snapshot() == before
    x[index] = 0.5  # within the limits: fine
    env.reset(options={"state": x})


def test_actuator_limits_are_bounded() -> None:
    """Defect 9: the env's inputs are bounded as the physics API's are."""
    with pytest.raises(ValueError, match=r"action.tau_l\[0\]"):
        gym.make("RMPBalance-v0", action={"tau_l": [1e300, 15.0, 15.0]})


@pytest.fixture
def humanoid_model() -> Any:
    pytest.importorskip("mujoco")
    from rmp_gym import humanoid

    return humanoid, humanoid.gymnasium_asset("humanoid.xml")


def test_arms_motion_count_is_bounded_and_strict(humanoid_model: Any) -> None:
    """Defect 8: ``n = 10**9`` had no bound (killed at 21 GB); ``n = 2.5`` was coerced."""
    humanoid, path = humanoid_model
    assert humanoid.arms_motion(path, 3).shape[0] == 3
    with pytest.raises(ValueError, match="n"):
        humanoid.arms_motion(path, 10**9)
    for bad in (2.5, True, "5"):
        with pytest.raises(TypeError, match="n"):
            humanoid.arms_motion(path, bad)


def test_fit_refuses_complex_and_huge_postures_naming_qpos(humanoid_model: Any) -> None:
    """Defect 8: complex entries were cast with a warning; ``1e300`` gave
    ``LinAlgError: Eigenvalues did not converge``."""
    humanoid, path = humanoid_model
    import mujoco as mj

    nq = mj.MjModel.from_xml_path(path).nq
    q0 = mj.MjModel.from_xml_path(path).qpos0.copy()
    with pytest.raises(TypeError, match="qpos"):
        humanoid.fit(path, q0.astype(complex) + 1j)
    with pytest.raises(ValueError, match=r"qpos\[0\]"):
        humanoid.fit(path, np.full(nq, 1e300))


# -- defect 10: snapshots and the Python half of a pickle ------------------------------------


def _snapshot(mode: str, edit: Any) -> str:
    core = _rmp_gym.BatchEnv(None, 3, 0, mode, 1)
    core.step(np.zeros((3, 7), np.float32))
    snap = json.loads(core.snapshot())
    edit(snap)
    return json.dumps(snap)


@pytest.mark.parametrize(
    "mode, edit, why",
    [
        ("next_step", _set(["slots", 0, "done"], True), "done = true but terminated = false"),
        ("next_step", _set(["outputs", 0, "terminated"], True), "done = false but terminated"),
        ("disabled", _set(["outputs", 0, "terminated"], True), "done = false but terminated"),
        ("next_step", _set(["outputs", 0, "has_final"], True), "has_final outside same-step"),
        ("same_step", _set(["outputs", 0, "has_final"], True), "has_final = true but"),
        ("same_step", _set(["slots", 0, "done"], True), "done in same-step mode"),
        ("next_step", _set(["outputs", 0, "info", "tilt_deg"], -400.0), "info.tilt_deg"),
        ("next_step", _set(["outputs", 0, "info", "lyapunov"], -1e300), "info.lyapunov"),
        ("next_step", _set(["outputs", 0, "info", "energy"], "nan"), "info.energy"),
        ("next_step", _set(["slots", 0, "state", "omega_l"], [1e300, 0, 0]), "state.omega_l"),
    ],
)
def test_snapshots_that_contradict_themselves_are_refused(mode: str, edit: Any, why: str) -> None:
    """Defect 10: each of these loaded (``done`` without ``terminated`` silently reset
    at the next step)."""
    _rmp_gym.BatchEnv.from_snapshot(_snapshot(mode, lambda s: None))  # unedited: loads
    with pytest.raises(ValueError, match=why):
        _rmp_gym.BatchEnv.from_snapshot(_snapshot(mode, edit))


def test_snapshots_of_ended_episodes_in_every_mode_still_load() -> None:
    """The new rules hold for what a batch writes: 60 steps of full actions end many
    episodes (falls, limits) in every autoreset mode."""
    for mode in ("next_step", "same_step", "disabled"):
        core = _rmp_gym.BatchEnv({"max_episode_steps": 25}, 9, 3, mode, 1)
        for k in range(60):
            core.step(np.full((9, 7), 0.9 if k % 2 else -0.9, np.float32))
            again = _rmp_gym.BatchEnv.from_snapshot(core.snapshot())
            assert again.snapshot() == core.snapshot()


def _restored(env: Any, edit: Any) -> Any:
    state = env.__getstate__()
    edit(state)
    fresh = object.__new__(type(env))
    fresh.__setstate__(state)
    return fresh


def test_the_python_half_of_a_pickle_is_checked_against_the_core() -> None:
    """Defect 10: after ``__setstate__``, ``config["dt"]`` could read 0.5 while the core
    ran 0.02, and a ``single_observation_space`` of shape (5,) was accepted."""
    env = gym.make("RMPBalance-v0").unwrapped
    env.reset(seed=0)
    copy.deepcopy(env)  # unedited: fine
    with pytest.raises(ValueError, match="dt"):
        _restored(env, lambda d: d.update(_env_config=d["_env_config"].replace(dt=0.5)))
    with pytest.raises(ValueError, match="observation space"):
        _restored(
            env,
            lambda d: d.update(observation_space=gym.spaces.Box(-1, 1, (5,), np.float32)),
        )
    venv = gym.make_vec("RMPBalance-v0", num_envs=3).unwrapped
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="observation space"):
        _restored(
            venv,
            lambda d: d.update(single_observation_space=gym.spaces.Box(-1, 1, (5,), np.float32)),
        )
    with pytest.raises(ValueError, match="num_envs"):
        _restored(venv, lambda d: d.update(num_envs=5))
    # The reported configuration is rebuilt from the checked one, never taken as saved.
    again = _restored(env, lambda d: d.update(_config={"dt": 0.5}))
    assert again.config["dt"] == 0.02


# -- defect 11: Ctrl-C inside one batch step -------------------------------------------------

# One step at the bounds the issue names: 8192 envs × 10 000 substeps, about 20 s in one
# piece on one core. Each front end reaches the core's step through its own path; `core`
# is its batch, `twin` an untouched copy, `step` one step returning what it compares.
_LONG_STEP = {
    "BatchEnv, 2 threads": """
        env = _rmp_gym.BatchEnv({"substeps": S}, N, 0, "next_step", 2)
        core = env
        twin = twin_core = _rmp_gym.BatchEnv.from_snapshot(env.snapshot())
        def step(e):
            return e.step(a)[:2]
        """,
    "gymnasium vector env": """
        env = gym.make_vec("RMPBalance-v0", num_envs=N, substeps=S, threads=1)
        env.reset(seed=0)
        twin = pickle.loads(pickle.dumps(env))
        core, twin_core = env.unwrapped._core, twin.unwrapped._core
        def step(e):
            return e.step(a)[:2]
        """,
    "SB3 RMPVecEnv, same-step autoreset": """
        from rmp_gym.sb3 import RMPVecEnv
        env = RMPVecEnv(num_envs=N, seed=0, substeps=S, threads=1)
        env.reset()
        twin = pickle.loads(pickle.dumps(env))
        core, twin_core = env._core, twin._core
        def step(e):
            return e.step(a)[:2]
        """,
}


@pytest.mark.parametrize("front_end", list(_LONG_STEP))
def test_ctrl_c_inside_one_batch_step_raises_and_leaves_the_batch_as_it_was(
    front_end: str,
) -> None:
    """Defect 11: SIGINT one second into a step at the bounds. The step stops between two
    segments with ``KeyboardInterrupt`` (before: after the whole step, 19 s), and every
    env is as it was before the step: the core's snapshot (states, generators, counters,
    last outputs) is the same text, and a step from there is the step of a copy taken
    before (both shortened to 2 substeps, so that the test need not run a 20 s step)."""
    # Tens of segments even on two threads, not one.
    assert 8192 * _rmp_gym.MAX_SUBSTEPS > 32 * _rmp_gym.SEGMENT_WORK
    code = (
        """
        import pickle, sys, time
        import gymnasium as gym, numpy as np
        import rmp_gym
        from rmp_gym import _rmp_gym
        N, S = 8192, _rmp_gym.MAX_SUBSTEPS
        a = np.full((N, 7), 0.1, np.float32)
        """
        + _LONG_STEP[front_end]
        + """
        before = core.snapshot()
        print("stepping", flush=True)
        t0 = time.monotonic()
        try:
            step(env)
        except KeyboardInterrupt:
            print(f"interrupted after {time.monotonic() - t0:.2f} s", flush=True)
        else:
            sys.exit("the step ended without KeyboardInterrupt")
        if core.snapshot() != before:
            sys.exit("the interrupted step changed the batch")
        for c in (core, twin_core):
            c.set_config(dict(c.config.to_dict(), substeps=2))
        for k in range(3):
            for x, y in zip(step(env), step(twin), strict=True):
                assert np.array_equal(x, y), k
        assert core.snapshot() == twin_core.snapshot()
        print("ok", flush=True)
        """
    )
    with subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    ) as proc:
        try:
            assert proc.stdout is not None
            if proc.stdout.readline().strip() == "stepping":
                time.sleep(1.0)  # well inside the step, which takes 20 s in one piece
                proc.send_signal(signal.SIGINT)
            # A hang guard only: interrupted, the child ends within seconds.
            out, err = proc.communicate(timeout=180)
        finally:
            proc.kill()
    assert proc.returncode == 0, f"rc {proc.returncode}\nstdout: {out}\nstderr: {err}"
    assert out.strip().endswith("ok"), out
    assert "internal error" not in err and "panicked" not in err, err
