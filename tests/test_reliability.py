"""Reliability: what no input may do to the process. No abort (a `MemoryError` or a
`ValueError` naming the field instead), no hang or deadlock (after `fork`, under
Ctrl-C), no "internal error", no snapshot that cannot be loaded, no value that passes
validation and fails later. Whatever could kill or hang the interpreter runs in a
subprocess with a bounded wait, so that a regression fails the test instead of the run.
"""

from __future__ import annotations

import copy
import json
import os
import pickle
import signal
import subprocess
import sys
import textwrap
import threading
import time
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from rmp_gym import Theorem1Policy, _rmp_gym, physics
from rmp_gym.sb3 import RMPVecEnv


def run_python(code: str, timeout: float = 180.0) -> subprocess.CompletedProcess[str]:
    """Run ``code`` in a fresh interpreter; a hang fails the test at ``timeout`` (a hang
    never ends, so the bound only needs to exceed a start-up of rmp_gym, SB3 and torch on
    a loaded 2-core machine, which took over 30 s under pytest -n 2 at a load of 8)."""
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def assert_clean_exit(p: subprocess.CompletedProcess[str]) -> None:
    assert p.returncode == 0, f"rc {p.returncode}\nstdout: {p.stdout}\nstderr: {p.stderr}"
    assert "internal error" not in p.stderr and "panicked" not in p.stderr, p.stderr


# -- 1. fork ---------------------------------------------------------------------------


def test_fork_after_a_multithread_step_does_not_deadlock_the_child() -> None:
    p = run_python(
        """
        import os, signal, time
        import gymnasium as gym, numpy as np
        import rmp_gym
        e = gym.make_vec("RMPBalance-v0", num_envs=256, threads=2)
        e.reset(seed=0)
        a = np.zeros((256, 7), np.float32)
        e.step(a)
        pid = os.fork()
        if pid == 0:
            e.step(a)  # deadlocked before: the pool's workers are not in the child
            os._exit(0)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                break
            time.sleep(0.05)
        else:
            os.kill(pid, signal.SIGKILL)
            raise SystemExit("child hung")
        assert os.waitstatus_to_exitcode(status) == 0, status
        e.step(a)  # and the parent's pool still works
        print("ok")
        """
    )
    assert_clean_exit(p)


def test_fork_start_method_workers_step_in_parallel() -> None:
    """A multiprocessing worker forked from a process whose batch already ran on two
    threads (as AsyncVectorEnv and SubprocVecEnv's fork context do)."""
    p = run_python(
        """
        import multiprocessing as mp
        import numpy as np
        from rmp_gym.sb3 import RMPVecEnv
        venv = RMPVecEnv(num_envs=128, seed=0, threads=2)
        venv.reset()
        venv.step(np.zeros((128, 7), np.float32))

        def work(q):
            obs, *_ = venv.step(np.zeros((128, 7), np.float32))
            q.put(obs.shape)

        ctx = mp.get_context("fork")
        q = ctx.Queue()
        w = ctx.Process(target=work, args=(q,))
        w.start()
        print(q.get(timeout=30))
        w.join(10)
        assert w.exitcode == 0, w.exitcode
        """
    )
    assert_clean_exit(p)
    assert "(128, 32)" in p.stdout


# -- 2. sizes and counts: bounded, allocated fallibly ------------------------------------


@pytest.mark.parametrize(
    "code, field",
    [
        ("RMPVecEnv(num_envs=10**9)", "num_envs"),
        ("_rmp_gym.BatchEnv(None, 10**9)", "num_envs"),
        ("physics.closed_loop(duration=100, h=1e-9, record_every=1e-9)", "duration"),
        ("physics.closed_loop(duration=1e300)", "duration"),
        ("physics.closed_loop(duration=1e9)", "duration"),
        ("physics.closed_loop(h=1e-12)", "duration"),
        ("physics.closed_loop(duration=2e5, h=1e-3)", "record_every"),  # 2e7 samples
        ("_rmp_gym.BatchEnv(None, 300, threads=4096)", "threads"),
        ("_rmp_gym.BatchEnv(None, 4, threads=0)", "threads"),
        ("gym.make('RMPBalance-v0', substeps=2**32 - 1)", "substeps"),
        ("gym.make('RMPBalance-v0', dt=2.0)", "dt"),
        (
            "physics.step(physics.paper_initial_state(), np.zeros(7), 0.01, substeps=2**32 - 1)",
            "substeps",
        ),
    ],
)
def test_oversized_requests_are_value_errors_not_aborts_or_hangs(code: str, field: str) -> None:
    p = run_python(
        f"""
        import gymnasium as gym, numpy as np
        import rmp_gym
        from rmp_gym import _rmp_gym, physics
        from rmp_gym.sb3 import RMPVecEnv
        try:
            {code}
        except ValueError as e:
            assert {field!r} in str(e), e
            print("ValueError:", e)
        else:
            raise SystemExit("accepted")
        """,
    )
    assert_clean_exit(p)


def test_memory_that_is_not_there_is_a_memory_error() -> None:
    """Within the bounds, but past what the process may map: MemoryError, not SIGABRT."""
    p = run_python(
        """
        import resource
        from rmp_gym import _rmp_gym
        _rmp_gym.BatchEnv(None, 8)  # everything loaded before the limit
        resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
        try:
            _rmp_gym.BatchEnv(None, _rmp_gym.MAX_ENVS)  # ≈ 10 GB
        except MemoryError as e:
            assert "num_envs" in str(e), e
            print("MemoryError:", e)
        else:
            raise SystemExit("allocated 10 GB under a 3 GB limit?")
        """
    )
    assert_clean_exit(p)


def test_thread_count_setter_is_bounded_and_changes_nothing_on_error() -> None:
    venv = RMPVecEnv(num_envs=4, seed=0, threads=2)
    for bad in (0, _rmp_gym.MAX_THREADS + 1):
        with pytest.raises(ValueError, match="threads"):
            venv.threads = bad
        assert venv.threads == 2


# -- 3. snapshots carry non-finite info exactly, and are validated -----------------------


def _env_with_infinite_energy() -> Any:
    """An absurd push (1e300 N·s): the episode ends ``non_finite`` and its last info
    reports the energy of the pushed, finite state, which overflows. (A start state with
    such rates is refused at reset since issue 21.)"""
    env = gym.make("RMPBalance-v0", pushes={"probability": 1.0, "impulse": [1e300, 1e300]})
    env.reset(seed=0)
    *_, terminated, _, info = env.step(np.zeros(7, np.float32))
    assert terminated and info["reason"] == "non_finite" and info["energy"] == np.inf
    return env


def test_pickle_of_an_env_whose_info_is_infinite_loads_back_exactly() -> None:
    env = _env_with_infinite_energy()
    for copied in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
        assert copied.unwrapped._core.snapshot() == env.unwrapped._core.snapshot()
        np.testing.assert_array_equal(copied.unwrapped.state, env.unwrapped.state)


def _edited_snapshot(edit: Any) -> str:
    env = gym.make("RMPBalance-v0", randomization={"mass_frac": 0.1})
    env.reset(seed=0)
    snap = json.loads(env.unwrapped._core.snapshot())
    edit(snap)
    return json.dumps(snap)


def _set(path: list[Any], value: Any) -> Any:
    def edit(snap: dict[str, Any]) -> None:
        node: Any = snap
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return edit


@pytest.mark.parametrize(
    "edit, field",
    [
        (_set(["slots", 0, "state", "rho"], 50.0), "state.rho"),
        (_set(["slots", 0, "scales", 0], -5.0), "scale"),
        (_set(["slots", 0, "scales", 2], 1.5), "scale"),  # inertia_frac is 0
        (_set(["slots", 0, "steps"], 2**40), "steps"),
        (_set(["threads"], 4096), "threads"),
        (_set(["threads"], 0), "threads"),
        (_set(["slots", 0, "state", "r_l"], [[2, 0, 0], [0, 1, 0], [0, 0, 1]]), "state.r_l"),
        (_set(["outputs", 0, "obs", 3], 7.5), "observation box"),
        (_set(["outputs", 0, "reward"], 2.0), "reward"),
        (_set(["config", "dt"], -1.0), "dt"),
        (_set(["slots"], []), "snapshot.slots"),
        (_set(["surprise"], 1), "snapshot"),
    ],
)
def test_edited_snapshots_are_refused(edit: Any, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        _rmp_gym.BatchEnv.from_snapshot(_edited_snapshot(edit))


def test_unedited_snapshot_of_every_mode_loads() -> None:
    for mode in ("next_step", "same_step", "disabled"):
        core = _rmp_gym.BatchEnv(None, 9, 3, mode, 1)
        for _ in range(60):
            core.step(np.full((9, 7), 0.9, np.float32))  # some envs end
        again = _rmp_gym.BatchEnv.from_snapshot(core.snapshot())
        assert again.snapshot() == core.snapshot()


# -- 4. the action array is read once, under the GIL -------------------------------------


def test_actions_written_by_another_thread_during_a_step_never_reach_the_core() -> None:
    n = 4096
    core = _rmp_gym.BatchEnv(None, n, 0, "next_step", 2)
    actions = np.zeros((n, 7), np.float32)
    nan, zero = np.full_like(actions, np.nan), np.zeros_like(actions)
    stop = threading.Event()

    def scribble() -> None:
        while not stop.is_set():
            np.copyto(actions, nan)
            np.copyto(actions, zero)

    writer = threading.Thread(target=scribble)
    writer.start()
    non_finite = _rmp_gym.BatchEnv.reason_names().index("non_finite")
    stepped = rejected = 0
    try:
        deadline = time.monotonic() + 3.0
        while time.monotonic() < deadline:
            try:
                *_, info = core.step(actions)
            except ValueError:
                rejected += 1  # NaN seen by the check: nothing stepped
                continue
            stepped += 1
            assert not (info["reason"] == non_finite).any(), "NaN went past the check"
    finally:
        stop.set()
        writer.join()
    assert stepped > 0


# -- 5, 6. values that pass validation work --------------------------------------------


@pytest.mark.parametrize("key", ["omega_l_max", "omega_pl_max", "rho_dot_max", "s_dot_max"])
def test_start_rates_past_the_observation_bounds_are_refused(key: str) -> None:
    with pytest.raises(ValueError, match=f"start.{key}"):
        gym.make("RMPBalance-v0", start={key: 1e308})
    with pytest.raises(ValueError, match=f"start.{key}"):
        gym.make("RMPBalance-v0", start={key: 50.01})
    env = gym.make("RMPBalance-v0", start={key: 5.0})  # at the bound: fine
    env.reset(seed=0)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"params": {"j_l0": [[0.49, 0, 1e155], [0, 0.5, 0], [0, 0, 0.315]]}}, "params.j_l0"),
        ({"params": {"j_p0": [[1e300, 1e300, 0], [1e300, 1e300, 0], [0, 0, 1]]}}, "params.j_p0"),
        ({"gains": {"l_omega": [[1, 0, 1e155], [0, 1, 0], [0, 0, 1]]}}, "gains.l_omega"),
        ({"gains": {"p": [[1e200, 0, 0], [0, -1e200, 0], [0, 0, 1]]}}, "gains.p"),
    ],
)
def test_huge_matrix_entries_cannot_bypass_the_positive_definite_check(
    kwargs: dict[str, Any], field: str
) -> None:
    with pytest.raises(ValueError, match=field):
        gym.make("RMPBalance-v0", **kwargs)


# -- 7, 10. Ctrl-C -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "call",
    [
        "physics.closed_loop(duration=2e4, h=1e-4, record_every=1.0)",  # 2e8 steps
        "physics.paper_scenario(duration=2e4, h=1e-4, record_every=1.0)",
    ],
)
def test_ctrl_c_interrupts_a_long_closed_loop(call: str) -> None:
    """SIGINT during the first array-returning call of a process: a KeyboardInterrupt
    within a second or so (not after the run, nor a PanicException from numpy's API)."""
    code = f"""
        import sys, time
        from rmp_gym import physics
        print("start", flush=True)
        t0 = time.monotonic()
        try:
            {call}
        except KeyboardInterrupt:
            print("interrupted after", time.monotonic() - t0, flush=True)
            sys.exit(3)
        sys.exit(0)
        """
    proc = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == "start"
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=20)
    finally:
        proc.kill()
    assert proc.returncode == 3, f"rc {proc.returncode}: {out} {err}"
    assert "PanicException" not in err and "panicked" not in err, err


# -- 11. counters ------------------------------------------------------------------------


def test_step_counters_are_64_bit() -> None:
    core = _rmp_gym.BatchEnv(None, 2, 0, "disabled", 1)
    assert core.episode_steps().dtype == np.uint64


# -- 12. the two-DOF ankle stays on its joint --------------------------------------------


def test_two_dof_ankle_stays_on_its_joint_over_a_long_pushed_episode() -> None:
    """3000 s (150 000 control steps) with pushes under Theorem 1: the state keeps the
    Cardan form and the allowed rates to round-off, so the env accepts its own state."""
    steps = 150_000
    env = gym.make(
        "RMPBalance-v0",
        model="two_dof_ankle",
        max_episode_steps=steps,
        pushes={"probability": 0.01, "impulse": [0.2, 0.6]},
    )
    expert = Theorem1Policy(env)
    obs, _ = env.reset(seed=0)
    worst_r12 = worst_n_omega = 0.0
    for k in range(steps):
        obs, _, terminated, _, _ = env.step(expert(obs))
        assert not terminated, f"fell at step {k}"
        if k % 1000 == 999:
            x = physics.State.from_array(env.unwrapped.state)
            beta = np.arctan2(x.r_l[0, 2], x.r_l[0, 0])
            n = np.array([-np.sin(beta), 0.0, np.cos(beta)])
            worst_r12 = max(worst_r12, float(abs(x.r_l[0, 1])))
            worst_n_omega = max(worst_n_omega, float(abs(n @ x.omega_l)))
    # Round-off of one projection (a few ulps of unit-size entries), not accumulated.
    assert worst_r12 < 1e-14 and worst_n_omega < 1e-14, (worst_r12, worst_n_omega)
    env.reset(options={"state": env.unwrapped.state})  # accepted


def test_project_onto_joint_is_the_identity_for_the_other_models() -> None:
    x = physics.paper_initial_state()
    for model in ("full", "fixed_masses"):
        y = physics.project_onto_joint(x, model=model)
        np.testing.assert_array_equal(y.to_array(), x.to_array())


# -- the processes' own environment ---------------------------------------------------------


def test_no_stray_threads_before_the_first_parallel_step() -> None:
    """The pool starts lazily, so a process may fork before any step."""
    if not os.path.isdir("/proc/self/task"):
        pytest.skip("needs /proc")
    p = run_python(
        """
        import os
        from rmp_gym import _rmp_gym
        before = len(os.listdir("/proc/self/task"))
        core = _rmp_gym.BatchEnv(None, 256, 0, "next_step", 4)
        assert len(os.listdir("/proc/self/task")) == before
        print("ok")
        """
    )
    assert_clean_exit(p)
