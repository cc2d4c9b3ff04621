"""Throughput of RMPBalance-v0 against its peers, in one run on one machine.

    python -m benchmarks.throughput                  # full table, ~10 minutes on 2 cores
    python -m benchmarks.throughput --quick          # smaller N and fewer repeats

Env-steps per second (median of repeats, with min and max) at N = 1, 16, 256, 4096,
65536 and 1 and 2 threads for: the Rust batch step called through the bindings
(``BatchEnv.step``, arrays in and out), ``RMPBalanceVectorEnv.step``,
``rmp_gym.sb3.RMPVecEnv.step``, the single ``gymnasium.make("RMPBalance-v0")`` env, the
numpy peer (``benchmarks/peers/numpy_rmp.py``), the same RMP as a MuJoCo model stepped
by ``mujoco.rollout`` with the same 0.01 s step, and Gymnasium's ``Pendulum-v1`` and
``CartPoleVectorEnv`` for scale. One env-step is one control step of 0.02 s (two
physics steps of 0.01 s) for the RMP implementations, one ``step`` for the Gymnasium
envs. Also PPO frames per second with ``RMPVecEnv`` against a ``DummyVecEnv`` of single
envs, and the share of PPO wall time spent in the environment.

Writes ``results/throughput.md`` and ``results/throughput.png`` (log-log).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

SIZES = [1, 16, 256, 4096, 65536]


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def measure(
    step: Callable[[], None], n: int, repeats: int, min_time: float
) -> tuple[float, float, float]:
    """Env-steps/s of ``step`` (which advances ``n`` envs once): each repeat runs as many
    calls as fill ``min_time``; returns (median, min, max) over the repeats."""
    step()  # warm up (thread pools, caches)
    t0 = time.perf_counter()
    step()
    per_call = max(time.perf_counter() - t0, 1e-7)
    calls = max(1, int(min_time / per_call))
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            step()
        rates.append(calls * n / (time.perf_counter() - t0))
    return statistics.median(rates), min(rates), max(rates)


def actions_for(n: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    return (0.05 * rng.standard_normal((n, 7))).astype(np.float32)


def bench_core(n: int, threads: int):
    from rmp_gym import _rmp_gym

    core = _rmp_gym.BatchEnv(None, n, 0, "next_step", threads)
    a = actions_for(n)
    return lambda: core.step(a)


def bench_vector(n: int, threads: int):
    from rmp_gym import RMPBalanceVectorEnv

    env = RMPBalanceVectorEnv(num_envs=n, threads=threads)
    env.reset(seed=0)
    a = actions_for(n)
    return lambda: env.step(a)


def bench_sb3(n: int, threads: int):
    from rmp_gym.sb3 import RMPVecEnv

    env = RMPVecEnv(num_envs=n, seed=0, threads=threads)
    env.reset()
    a = actions_for(n)
    return lambda: env.step(a)


def single_env_stepper(env, action) -> Callable[[], None]:
    """One ``step`` of a single Gymnasium env, resetting it when an episode ends."""

    def step() -> None:
        _, _, term, trunc, _ = env.step(action)
        if term or trunc:
            env.reset()

    return step


def bench_single(n: int, threads: int):
    import gymnasium as gym

    env = gym.make("rmp_gym:RMPBalance-v0")
    env.reset(seed=0)
    a = actions_for(1)[0]
    return single_env_stepper(env, a)


def bench_numpy(n: int, threads: int):
    from benchmarks.peers.numpy_rmp import NumpyRMPBatch
    from rmp_gym import RMPBalanceVectorEnv

    start = RMPBalanceVectorEnv(num_envs=n)
    start.reset(seed=0)
    batch = NumpyRMPBatch()
    batch.reset(start.states())
    a = actions_for(n)
    return lambda: batch.step(a)


def bench_mujoco(n: int, threads: int, horizon: int):
    """``mujoco.rollout`` of ``horizon`` physics steps of 0.01 s; counted as
    ``horizon / 2`` env-steps per env (two physics steps per control step)."""
    import mujoco

    from benchmarks.peers import mujoco_rmp
    from rmp_gym import RMPBalanceVectorEnv, make_params

    model = mujoco_rmp.make_model(timestep=0.01)
    start = RMPBalanceVectorEnv(num_envs=n)
    start.reset(seed=0)
    x0 = np.stack([mujoco_rmp.full_state_from_state(model, s) for s in start.states()])
    # Hover controls (f_L = m g, as the Rust benches' mid-range action): the same work.
    u = np.zeros((n, horizon, model.nu))
    params = make_params()
    u[:, :, 0] = (6 * params["m_p"] + params["m_l"]) * params["g"]
    datas = [mujoco.MjData(model) for _ in range(threads)]
    data_arg = datas if threads > 1 else datas[0]
    out = np.empty((n, horizon, x0.shape[1]))
    kw = {"state": out, "persistent_pool": threads > 1}
    return lambda: mujoco.rollout.rollout(model, data_arg, x0, u, **kw)


def bench_pendulum(n: int, threads: int):
    import gymnasium as gym

    env = gym.make("Pendulum-v1")
    env.reset(seed=0)
    a = np.zeros(1, dtype=np.float32)
    return single_env_stepper(env, a)


def bench_cartpole(n: int, threads: int):
    from gymnasium.envs.classic_control.cartpole import CartPoleVectorEnv

    env = CartPoleVectorEnv(num_envs=n)
    env.reset(seed=0)
    a = np.zeros(n, dtype=np.int64)
    return lambda: env.step(a)


def ppo_fps(total: int, n_envs: int) -> list[tuple[str, float, float]]:
    """PPO frames/s on RMPVecEnv and on a DummyVecEnv of single envs, and the share of
    wall time spent inside the env's step (measured by a timing VecEnvWrapper)."""
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecEnvWrapper

    from rmp_gym.sb3 import RMPVecEnv

    class Timed(VecEnvWrapper):
        def __init__(self, venv):
            super().__init__(venv)
            self.seconds = 0.0

        def reset(self):
            return self.venv.reset()

        def step_wait(self):
            t0 = time.perf_counter()
            out = self.venv.step_wait()
            self.seconds += time.perf_counter() - t0
            return out

        def step_async(self, actions):
            t0 = time.perf_counter()
            self.venv.step_async(actions)
            self.seconds += time.perf_counter() - t0

    torch.set_num_threads(1)
    rows = []
    makers = {
        "RMPVecEnv": lambda: RMPVecEnv(num_envs=n_envs, seed=0),
        "DummyVecEnv(gymnasium.make)": lambda: DummyVecEnv(
            [lambda: gym.make("rmp_gym:RMPBalance-v0")] * n_envs
        ),
    }
    for name, make in makers.items():
        venv = Timed(make())
        model = PPO("MlpPolicy", venv, n_steps=256, batch_size=1024, device="cpu", seed=0)
        t0 = time.perf_counter()
        model.learn(total)
        wall = time.perf_counter() - t0
        rows.append((name, model.num_timesteps / wall, venv.seconds / wall))
    return rows


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--quick", action="store_true", help="N up to 4096, fewer repeats")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--min-time", type=float, default=0.3, help="seconds per repeat")
    p.add_argument("--out", default="results")
    p.add_argument("--ppo-steps", type=int, default=65536)
    args = p.parse_args(argv)
    sizes = SIZES[:-1] if args.quick else SIZES
    repeats = 3 if args.quick else args.repeats
    impls: dict[str, Callable] = {
        "Rust batch (bindings)": bench_core,
        "RMPBalanceVectorEnv": bench_vector,
        "RMPVecEnv (SB3)": bench_sb3,
        "numpy peer": bench_numpy,
        "MuJoCo rollout": None,  # type: ignore[dict-item]
        "CartPoleVectorEnv": bench_cartpole,
    }
    singles = {"gymnasium.make RMPBalance-v0": bench_single, "Pendulum-v1": bench_pendulum}
    results: list[tuple[str, int, int, tuple[float, float, float]]] = []
    for name, fn in impls.items():
        for threads in (1, 2):
            if threads == 2 and name in ("numpy peer", "CartPoleVectorEnv"):
                continue  # single-threaded by construction
            for n in sizes:
                if name == "numpy peer" and n > 4096 and args.quick:
                    continue
                try:
                    if name == "MuJoCo rollout":
                        horizon = 2 if n >= 65536 else 20 if n >= 4096 else 100
                        step = bench_mujoco(n, threads, horizon)
                        med, lo, hi = measure(step, n * horizon // 2, repeats, args.min_time)
                        if threads > 1:
                            import mujoco.rollout

                            mujoco.rollout.shutdown_persistent_pool()
                    else:
                        med, lo, hi = measure(fn(n, threads), n, repeats, args.min_time)
                except ImportError as e:
                    print(f"skip {name}: {e}")
                    break
                results.append((name, threads, n, (med, lo, hi)))
                print(f"{name:28s} threads={threads} N={n:6d}: {med:12,.0f} env-steps/s")
    for name, fn in singles.items():
        med, lo, hi = measure(fn(1, 1), 1, repeats, args.min_time)
        results.append((name, 1, 1, (med, lo, hi)))
        print(f"{name:28s} threads=1 N=     1: {med:12,.0f} env-steps/s")
    ppo = ppo_fps(args.ppo_steps // (4 if args.quick else 1), 16)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        f"Machine: {cpu_name()}, {os.cpu_count()} logical cores; "
        f"`python -m benchmarks.throughput{' --quick' if args.quick else ''}`, "
        f"median of {repeats} repeats (min–max).\n",
        "| implementation | threads | N | env-steps/s (median) | min | max |",
        "|---|---|---|---|---|---|",
    ]
    for name, threads, n, (med, lo, hi) in results:
        lines.append(f"| {name} | {threads} | {n} | {med:,.0f} | {lo:,.0f} | {hi:,.0f} |")
    lines += [
        "",
        "PPO (MlpPolicy, 16 envs, n_steps 256, 1 torch thread):",
        "",
        "| VecEnv | PPO frames/s | share of wall time in the env |",
        "|---|---|---|",
    ]
    lines += [f"| {name} | {fps:,.0f} | {100 * share:.1f} % |" for name, fps, share in ppo]
    (out / "throughput.md").write_text("\n".join(lines) + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5.5))
    for i, name in enumerate(dict.fromkeys(r[0] for r in results if r[2] > 1 or r[0] in impls)):
        for threads, style in ((1, "-"), (2, "--")):
            pts = [(n, v[0]) for nm, t, n, v in results if nm == name and t == threads]
            if len(pts) > 1:
                ns, vs = zip(*pts, strict=True)
                ax.loglog(ns, vs, style, marker="o", color=f"C{i}", label=f"{name}, {threads} thr")
    for name, _, _, (med, _, _) in results:
        if name in singles:
            ax.scatter([1], [med], marker="*", s=120, label=name)
    ax.set_xlabel("N (envs per batch)")
    ax.set_ylabel("env-steps per second")
    ax.set_title(f"Throughput on {cpu_name()}")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "throughput.png", dpi=110)
    print((out / "throughput.md").read_text())


if __name__ == "__main__":
    main()
