"""Throughput of RMPBalance-v0 against its peers, in one run on one machine.

    python -m benchmarks.throughput                  # full table, ~10 minutes on 2 cores
    python -m benchmarks.throughput --quick          # smaller N and fewer repeats

Env-steps per second (median of interleaved repeats, with min and max) at N = 1, 16, 256, 4096,
65536 and 1 and 2 threads for: the Rust batch step called through the bindings
(``BatchEnv.step``, arrays in and out), ``RMPBalanceVectorEnv.step``,
``rmp_gym.sb3.RMPVecEnv.step``, the single ``gymnasium.make("RMPBalance-v0")`` env, the
numpy peer (``reference/numpy_rmp.py``), the same RMP as a MuJoCo model stepped
by ``mujoco.rollout`` with the same 0.01 s step, and Gymnasium's ``Pendulum-v1`` and
``CartPoleVectorEnv`` for scale. One env-step is one control step of 0.02 s (two
physics steps of 0.01 s) for the RMP implementations, one ``step`` for the Gymnasium
envs. Also PPO frames per second with ``RMPVecEnv`` against a ``DummyVecEnv`` of single
envs, and the share of PPO wall time spent in the environment.

Then three short sections: the Rust batch at N = 4096 on 1 thread for every batch
kernel this CPU runs (``BatchEnv.supported_kernels()``); how close that comes to the
core's peak f64 rate, from the exact flop count of an env-step's integration
(``cargo run --release --example flop_count``); and the issue's throughput targets,
each against its measured figure.

Writes ``results/throughput.md`` and ``results/throughput.png`` (log-log).
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import shutil
import statistics
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

SIZES = [1, 16, 256, 4096, 65536]
# The batch size and thread count of the kernels table, the machine-limit section and the
# per-core targets.
KERNEL_N = 4096
ROOT = Path(__file__).resolve().parents[1]
FLOP_KEY = "flops_per_env_step_integration"


def cpuinfo_text() -> str:
    try:
        return Path("/proc/cpuinfo").read_text()
    except OSError:
        return ""


def cpuinfo_field(text: str, field: str) -> str | None:
    """The first ``field : value`` of /proc/cpuinfo text."""
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key.strip() == field:
            return value.strip()
    return None


def cpu_name() -> str:
    return cpuinfo_field(cpuinfo_text(), "model name") or platform.processor() or "unknown CPU"


def nominal_ghz(text: str) -> tuple[float | None, str]:
    """The core clock in GHz and where it came from: the ``@ x.xxGHz`` of the model
    name if there is one, else ``cpu MHz`` (the clock the kernel reports, which under a
    hypervisor is usually the nominal one), else unknown."""
    m = re.search(r"@\s*([0-9.]+)\s*GHz", cpuinfo_field(text, "model name") or "")
    if m:
        return float(m.group(1)), "the model name's nominal clock"
    mhz = cpuinfo_field(text, "cpu MHz")
    if mhz:
        try:
            return float(mhz) / 1000.0, "/proc/cpuinfo `cpu MHz`"
        except ValueError:
            pass
    return None, "unknown"


def peak_rates(flags: set[str]) -> list[tuple[str, int]]:
    """f64 flops per cycle per core for the widest SIMD our batch kernels use that the
    CPU has (the ``lanes_avx2`` kernel needs AVX2 and FMA, ``lanes`` is the x86-64 SSE2
    baseline), assuming two vector FP ports: AVX2 + FMA 2 × 4 lanes × 2; AVX2 without FMA
    (what our code runs: Rust never contracts a·b + c) 2 × 4; SSE2 2 × 2."""
    if "avx2" in flags and "fma" in flags:
        return [("AVX2 + FMA: 2 FMA ports × 4 lanes × 2", 16), ("AVX2 without FMA: 2 × 4", 8)]
    if "sse2" in flags:
        return [("SSE2, no FMA: 2 ports × 2 lanes", 4)]
    return []


def flops_per_env_step() -> tuple[int | None, str]:
    """Flops of one env-step's integration from ``examples/flop_count.rs``, and how they
    were obtained (or why not): the built example if it is newer than the sources, else
    ``cargo run``, else the built example even if older; ``None`` if none of these works."""
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    exe = target / "release" / "examples" / ("flop_count.exe" if os.name == "nt" else "flop_count")
    sources = [ROOT / "rmp_core" / "examples" / "flop_count.rs"]
    sources += list((ROOT / "rmp_core" / "src").rglob("*.rs"))
    newest = max((p.stat().st_mtime for p in sources if p.exists()), default=0.0)
    tries: list[list[str]] = []
    if exe.exists() and exe.stat().st_mtime >= newest:
        tries.append([str(exe)])
    cargo = shutil.which("cargo")
    if cargo:
        tries.append([cargo, "run", "--release", "-q", "--example", "flop_count"])
    if exe.exists() and [str(exe)] not in tries:
        tries.append([str(exe)])  # older than the sources, but better than nothing
    if not tries:
        return None, (
            "cargo is not on PATH and there is no built example "
            f"({exe}); build it with `cargo build --release --example flop_count`"
        )
    errors = []
    for cmd in tries:
        try:
            run = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=1200)
        except (OSError, subprocess.SubprocessError) as e:
            errors.append(f"`{' '.join(cmd)}`: {e}")
            continue
        m = re.search(rf"^{FLOP_KEY}=(\d+)\s*$", run.stdout, re.MULTILINE)
        if run.returncode == 0 and m:
            shown = exe.relative_to(ROOT) if exe.is_relative_to(ROOT) else exe
            how = "`cargo run --release --example flop_count`" if cmd[0] == cargo else f"`{shown}`"
            if cmd[0] != cargo and exe.stat().st_mtime < newest:
                how += " (built before the latest source change)"
            return int(m.group(1)), how
        tail = (run.stderr or run.stdout).strip().splitlines()[-1:] or ["no output"]
        errors.append(f"`{' '.join(cmd)}` exited {run.returncode}: {tail[0]}")
    return None, "; ".join(errors)


def calls_for(step: Callable[[], None], min_time: float) -> int:
    """Warm ``step`` up (thread pools, caches) and return how many calls fill ``min_time``."""
    step()
    t0 = time.perf_counter()
    step()
    per_call = max(time.perf_counter() - t0, 1e-7)
    return max(1, int(min_time / per_call))


def rate_of(step: Callable[[], None], n: int, calls: int) -> float:
    """Env-steps/s of ``calls`` calls of ``step``, each advancing ``n`` envs."""
    t0 = time.perf_counter()
    for _ in range(calls):
        step()
    return calls * n / (time.perf_counter() - t0)


def stats(rates: list[float]) -> tuple[float, float, float]:
    return statistics.median(rates), min(rates), max(rates)


def measure(
    step: Callable[[], None], n: int, repeats: int, min_time: float
) -> tuple[float, float, float]:
    """Env-steps/s of ``step`` (which advances ``n`` envs once): each repeat runs as many
    calls as fill ``min_time``; returns (median, min, max) over the repeats."""
    calls = calls_for(step, min_time)
    return stats([rate_of(step, n, calls) for _ in range(repeats)])


def measure_together(
    steps: dict[str, tuple[Callable[[], None], int]], repeats: int, min_time: float
) -> dict[str, list[float]]:
    """The per-repeat env-steps/s of several implementations, interleaved: every repeat
    times each implementation in turn, so that load from other jobs on a shared machine
    falls on all of them alike, and repeat ``r`` of two implementations were measured
    side by side (see :func:`paired_ratio`)."""
    calls = {name: calls_for(step, min_time) for name, (step, _) in steps.items()}
    rates: dict[str, list[float]] = {name: [] for name in steps}
    for _ in range(repeats):
        for name, (step, n) in steps.items():
            rates[name].append(rate_of(step, n, calls[name]))
    return rates


def paired_ratio(a: list[float], b: list[float]) -> float:
    """The median over repeats of ``a[r] / b[r]``: repeats measured side by side, so the
    ratio cancels the load that changes between repeats."""
    return statistics.median(x / y for x, y in zip(a, b, strict=True))


def actions_for(n: int) -> np.ndarray:
    rng = np.random.default_rng(0)
    return (0.05 * rng.standard_normal((n, 7))).astype(np.float32)


def bench_core(n: int, threads: int):
    from rmp_gym import _rmp_gym

    core = _rmp_gym.BatchEnv(None, n, 0, "next_step", threads)
    a = actions_for(n)
    return lambda: core.step(a)


def bench_kernel(n: int, threads: int, kernel: str):
    """``bench_core`` with the batch kernel set to ``kernel``."""
    from rmp_gym import _rmp_gym

    core = _rmp_gym.BatchEnv(None, n, 0, "next_step", threads)
    core.kernel = kernel
    a = actions_for(n)
    return lambda: core.step(a)


def default_kernel() -> str:
    from rmp_gym import _rmp_gym

    return _rmp_gym.BatchEnv(None, 1, 0, "next_step", 1).kernel


def bench_vector(n: int, threads: int):
    from rmp_gym import RMPBalanceVectorEnv

    env = RMPBalanceVectorEnv(num_envs=n, threads=threads)
    env.reset(seed=0)
    a = actions_for(n)
    return lambda: env.step(a)


def bench_vector_same_step(n: int, threads: int):
    """The vector env with SB3's autoreset (``same_step``): the core work of ``RMPVecEnv``."""
    from rmp_gym import RMPBalanceVectorEnv

    env = RMPBalanceVectorEnv(num_envs=n, threads=threads, autoreset_mode="same_step")
    env.reset(seed=0)
    a = actions_for(n)
    return lambda: env.step(a)


def bench_sb3(n: int, threads: int):
    from rmp_gym.sb3 import RMPVecEnv

    env = RMPVecEnv(num_envs=n, seed=0, threads=threads)
    env.reset()
    a = actions_for(n)
    return lambda: env.step(a)


#: Episodes that run to the time limit, a balancing policy's regime: exact upright starts
#: (no tilt, spread or rate) held there by the hover action. ``actions_for``'s small
#: actions from the default starts end about 7 % of the episodes at every step (about 14
#: steps each), where SB3's same-step autoreset does the most work.
LONG_EPISODES: dict[str, Any] = {
    "start": dict.fromkeys(
        (
            "max_tilt_deg",
            "rho_spread",
            "s_spread",
            "rho_dot_max",
            "omega_l_max",
            "omega_pl_max",
            "s_dot_max",
        ),
        0.0,
    )
}


def hover_actions(n: int) -> np.ndarray:
    """The action of ``f_L = m g`` (``m = 6 m_p + m_L``, Section 3.2.2), no torque or mass
    force: the upright equilibrium's, in the action box."""
    import rmp_gym

    cfg = rmp_gym.EnvConfig().to_dict()
    p, (lo, hi) = cfg["params"], cfg["action"]["f_l"]
    a = np.zeros((n, 7), dtype=np.float32)
    a[:, 0] = 2 * ((6 * p["m_p"] + p["m_l"]) * p["g"] - lo) / (hi - lo) - 1
    return a


def bench_vector_long(n: int, threads: int):
    """:func:`bench_vector` on :data:`LONG_EPISODES`."""
    from rmp_gym import RMPBalanceVectorEnv

    env = RMPBalanceVectorEnv(num_envs=n, threads=threads, **LONG_EPISODES)
    env.reset(seed=0)
    a = hover_actions(n)
    return lambda: env.step(a)


def bench_sb3_long(n: int, threads: int):
    """:func:`bench_sb3` on :data:`LONG_EPISODES`."""
    from rmp_gym.sb3 import RMPVecEnv

    env = RMPVecEnv(num_envs=n, seed=0, threads=threads, **LONG_EPISODES)
    env.reset()
    a = hover_actions(n)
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
    from reference.numpy_rmp import NumpyRMPBatch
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

    from reference import mujoco_rmp
    from rmp_gym import Params, RMPBalanceVectorEnv

    model = mujoco_rmp.make_model(timestep=0.01)
    start = RMPBalanceVectorEnv(num_envs=n)
    start.reset(seed=0)
    x0 = np.stack([mujoco_rmp.full_state_from_state(model, s) for s in start.states()])
    # Hover controls (f_L = m g, as the Rust benches' mid-range action): the same work.
    u = np.zeros((n, horizon, model.nu))
    params = Params().to_dict()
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


Rates = tuple[float, float, float]
Results = list[tuple[str, int, int, Rates]]
CORE = "Rust batch (bindings)"
VECTOR = "RMPBalanceVectorEnv"
SB3 = "RMPVecEnv (SB3)"
VECTOR_SAME = "RMPBalanceVectorEnv (same_step)"
VECTOR_LONG = "RMPBalanceVectorEnv, long episodes"
SB3_LONG = "RMPVecEnv (SB3), long episodes"


def lookup(results: Results, name: str, threads: int, n: int) -> float | None:
    """The median env-steps/s of ``name`` at ``threads`` and ``n``, if it was measured."""
    for nm, t, size, (med, _, _) in results:
        if (nm, t, size) == (name, threads, n):
            return med
    return None


def kernel_lines(kernels: list[tuple[str, Rates]], default: str) -> list[str]:
    """The kernels table: one row per kernel, speed-up against ``scalar``."""
    scalar = dict(kernels).get("scalar")
    lines = [
        f"Batch kernels: the Rust batch through the bindings, N = {KERNEL_N}, 1 thread "
        f"(`BatchEnv.kernel`; the default here is `{default}`, the best this CPU runs):",
        "",
        "| kernel | env-steps/s (median) | min | max | speed-up vs scalar |",
        "|---|---|---|---|---|",
    ]
    for name, (med, lo, hi) in kernels:
        up = f"{med / scalar[0]:.2f}×" if scalar else "n/a"
        lines.append(f"| {name} | {med:,.0f} | {lo:,.0f} | {hi:,.0f} | {up} |")
    return lines


def limit_lines(
    flops: int | None,
    how: str,
    rate: float | None,
    default: str,
    kernels: list[tuple[str, Rates]],
    cpuinfo: str,
) -> list[str]:
    """Achieved GFLOP/s per core (integration flops × env-steps/s) against the peak."""
    head = [f"How close to the machine's limit (1 core, N = {KERNEL_N}):", ""]
    if flops is None:
        return [*head, f"Not computed: no flop count ({how})."]
    ghz, ghz_from = nominal_ghz(cpuinfo)
    flags = set((cpuinfo_field(cpuinfo, "flags") or "").split())
    peaks = peak_rates(flags)
    lines = [
        *head,
        "| quantity | value | of peak ("
        + (", ".join(f"{c} flops/cycle" for _, c in peaks) or "unknown: not x86-64")
        + ") |",
        "|---|---|---|",
        f"| flops per env-step, integration only ({how}) | {flops:,} | |",
    ]
    achieved = [(f"Rust batch, kernel `{default}` (the main table)", rate)]
    achieved += [(f"kernel `{name}`", med) for name, (med, _, _) in kernels]
    for label, steps in achieved:
        if steps is None:
            continue
        gflops = flops * steps / 1e9
        share = " / ".join(f"{100 * gflops / (c * ghz):.0f} %" for _, c in peaks) if ghz else ""
        lines.append(f"| {label}: {steps:,.0f} env-steps/s | {gflops:.2f} GFLOP/s | {share} |")
    if ghz:
        for label, c in peaks:
            lines.append(
                f"| peak, {label} = {c} flops/cycle × {ghz:.2f} GHz | {c * ghz:.1f} GFLOP/s | |"
            )
    wider = " The CPU also has AVX-512, which no kernel of ours uses." if "avx512f" in flags else ""
    lines += [
        "",
        f"Assumptions: the clock is {ghz_from} ({f'{ghz:.2f} GHz' if ghz else 'unknown'}), "
        "no turbo (a core that runs faster has a higher peak and a lower share); two "
        "vector floating-point ports per core, each issuing one f64 add, "
        "multiply or FMA per cycle on every lane (4 lanes for AVX2, 2 for SSE2); every "
        "counted add, subtract, multiply and divide is one flop (a divide costs far more), "
        "multiplications by nalgebra's constant one are not counted (the compiler folds "
        "them), negations neither. The count is of the source's operations: the compiler "
        "may merge repeated subexpressions (e.g. `b·x·y` twice in the SO(3) exponential), "
        "so a few per cent fewer may run. Our code never emits FMA (Rust does not contract "
        "a·b + c), so the no-FMA rate is its real ceiling. The env-step's time also covers "
        "the action and observation conversion, the reward, resets and the bindings' "
        "copies, whose flops are not counted: the share is a lower bound for the "
        f"integrator alone.{wider}",
    ]
    return lines


def target_rows(
    results: Results,
    pairs: dict[tuple[int, int], float] | None = None,
    sb3_pairs: dict[tuple[int, int, str], float] | None = None,
) -> list[tuple[str, str, str]]:
    """The issue's throughput targets: (target, measured, met), ``n/a`` where a figure is
    missing (an implementation skipped for want of its package). ``pairs``: the vector
    env's paired rate ratio to the Rust batch (:func:`paired_ratio`) by (threads, N),
    used for the 10 % target instead of the ratio of the medians; ``sb3_pairs`` the same
    for SB3's ``RMPVecEnv`` against the vector env by (threads, N, vector env): the
    default ``next_step`` one, and the ``same_step`` one that does the core work SB3's
    autoreset needs (an env that ends is integrated and reset in one step, where
    ``next_step`` only resets it at the next)."""
    n = KERNEL_N
    rows: list[tuple[str, str, str]] = []

    def add(target: str, measured: str | None, met: bool) -> None:
        rows.append((target, measured or "n/a", ("yes" if met else "no") if measured else "n/a"))

    for threads, goal in ((1, 2_000_000), (2, 3_500_000)):
        v = lookup(results, CORE, threads, n)
        per = "per core, 1 thread" if threads == 1 else "2 threads"
        target = f"Rust batch ≥ {goal:,} env-steps/s ({per}, N = {n})"
        add(target, f"{v:,.0f}" if v else None, bool(v and v >= goal))
    for threads in (1, 2):
        v, c = lookup(results, VECTOR, threads, n), lookup(results, CORE, threads, n)
        target = f"{VECTOR} step within 10 % of the Rust batch step ({threads} thr, N = {n})"
        ratio = (pairs or {}).get((threads, n)) or (v and c and v / c)
        if ratio:
            gap = 100 * (1 - ratio)
            # Faster than the batch it wraps can only be noise between repeats.
            how = f"{gap:.1f} % slower" if gap >= 0 else f"{-gap:.1f} % faster (noise)"
            paired = " (median of paired repeats)" if pairs and (threads, n) in pairs else ""
            add(target, how + paired, ratio >= 0.9)
        else:
            add(target, None, False)
    sb3_vs = [(t, SB3, o) for o in (VECTOR, VECTOR_SAME) for t in (1, 2)]
    sb3_vs += [(t, SB3_LONG, VECTOR_LONG) for t in (1, 2)]
    for threads, sb3, other in sb3_vs:
        target = f"{sb3} step within 10 % of the {other} step ({threads} thr, N = {n})"
        ratio = (sb3_pairs or {}).get((threads, n, other))
        if ratio is None:
            v, c = lookup(results, sb3, threads, n), lookup(results, other, threads, n)
            ratio = v and c and v / c
        if ratio:
            gap = 100 * (1 - ratio)
            how = f"{gap:.1f} % slower" if gap >= 0 else f"{-gap:.1f} % faster (noise)"
            is_paired = (threads, n, other) in (sb3_pairs or {})
            paired = " (median of paired repeats)" if is_paired else ""
            add(target, how + paired, ratio >= 0.9)
        else:
            add(target, None, False)
    c = lookup(results, CORE, 1, n)
    for peer, factor in (("numpy peer", 15), ("MuJoCo rollout", 40)):
        v = lookup(results, peer, 1, n)
        target = f"Rust batch ≥ {factor}× the {peer} per core (1 thread, N = {n})"
        add(target, f"{c / v:.1f}×" if v and c else None, bool(v and c and c >= factor * v))
    v = lookup(results, "gymnasium.make RMPBalance-v0", 1, 1)
    add(
        "single gymnasium.make env ≥ 80,000 steps/s",
        f"{v:,.0f}" if v else None,
        bool(v and v >= 80_000),
    )
    for target in ("zero allocations per step and reset", "≤ 512 B of state per env"):
        rows.append((target, "checked by test no_alloc (rmp_core/tests/no_alloc.rs)", "by test"))
    return rows


def target_lines(
    results: Results,
    pairs: dict[tuple[int, int], float] | None = None,
    sb3_pairs: dict[tuple[int, int, str], float] | None = None,
) -> list[str]:
    lines = ["Targets (medians from the tables above):", "", "| target | measured | met |"]
    lines.append("|---|---|---|")
    lines += [f"| {t} | {m} | {ok} |" for t, m, ok in target_rows(results, pairs, sb3_pairs)]
    return lines


def sb3_only(args: argparse.Namespace) -> None:
    """The SB3 path against the vector envs and the Rust batch, interleaved and paired."""
    impls = {
        CORE: bench_core,
        VECTOR: bench_vector,
        VECTOR_SAME: bench_vector_same_step,
        SB3: bench_sb3,
        VECTOR_LONG: bench_vector_long,
        SB3_LONG: bench_sb3_long,
    }
    results: Results = []
    pairs: dict[tuple[int, int], float] = {}
    sb3_pairs: dict[tuple[int, int, str], float] = {}
    for threads in (1, 2):
        for n in (256, KERNEL_N):
            steps = {name: (fn(n, threads), n) for name, fn in impls.items()}
            raw = measure_together(steps, args.repeats, args.min_time)
            for name, rates in raw.items():
                results.append((name, threads, n, stats(rates)))
            pairs[(threads, n)] = paired_ratio(raw[VECTOR], raw[CORE])
            for sb3, other in ((SB3, VECTOR), (SB3, VECTOR_SAME), (SB3_LONG, VECTOR_LONG)):
                sb3_pairs[(threads, n, other)] = paired_ratio(raw[sb3], raw[other])
            line = ", ".join(
                f"{other}: {sb3_pairs[(threads, n, other)]:.3f}"
                for other in (VECTOR, VECTOR_SAME, VECTOR_LONG)
            )
            print(f"threads={threads} N={n}: SB3 / {line}", flush=True)
    lines = [
        f"Machine: {cpu_name()}, {os.cpu_count()} logical cores, shared with other jobs; "
        f"`python -m benchmarks.throughput --sb3-only`, median of {args.repeats} interleaved "
        "repeats (min–max); ratios are medians of per-repeat ratios (paired).\n",
        "| implementation | threads | N | env-steps/s (median) | min | max |",
        "|---|---|---|---|---|---|",
    ]
    for name, threads, n, (med, lo, hi) in results:
        lines.append(f"| {name} | {threads} | {n} | {med:,.0f} | {lo:,.0f} | {hi:,.0f} |")
    lines += ["", "| SB3 / other (paired) | threads | N | ratio |", "|---|---|---|---|"]
    for (threads, n, other), r in sorted(sb3_pairs.items()):
        sb3 = SB3_LONG if other == VECTOR_LONG else SB3
        lines.append(f"| {sb3} / {other} | {threads} | {n} | {r:.3f} |")
    lines += ["", *target_lines(results, pairs, sb3_pairs)]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "sb3_path.md").write_text("\n".join(lines) + "\n")
    print((out / "sb3_path.md").read_text())


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--quick", action="store_true", help="N up to 4096, fewer repeats")
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--min-time", type=float, default=0.2, help="seconds per repeat")
    p.add_argument("--out", default="results")
    p.add_argument("--ppo-steps", type=int, default=65536)
    p.add_argument(
        "--sb3-only",
        action="store_true",
        help="only the Rust batch, the vector envs and RMPVecEnv at N = 256 and 4096, "
        "paired, into sb3_path.md (the SB3 path's 10 %% target)",
    )
    args = p.parse_args(argv)
    if args.sb3_only:
        sb3_only(args)
        return
    sizes = SIZES[:-1] if args.quick else SIZES
    repeats = 3 if args.quick else args.repeats
    impls: dict[str, Callable] = {
        "Rust batch (bindings)": bench_core,
        "RMPBalanceVectorEnv": bench_vector,
        VECTOR_SAME: bench_vector_same_step,
        SB3: bench_sb3,
        "numpy peer": bench_numpy,
        "MuJoCo rollout": None,  # type: ignore[dict-item]
        "CartPoleVectorEnv": bench_cartpole,
    }
    singles = {"gymnasium.make RMPBalance-v0": bench_single, "Pendulum-v1": bench_pendulum}
    # The flop count first: it may build the example, which must not overlap the timings.
    flops, flops_how = flops_per_env_step()
    print(f"{FLOP_KEY}: {flops if flops is not None else 'unavailable'} ({flops_how})")
    results: Results = []
    pairs: dict[tuple[int, int], float] = {}  # RMPBalanceVectorEnv / Rust batch, per repeat
    sb3_pairs: dict[tuple[int, int, str], float] = {}  # RMPVecEnv / a vector env
    skipped: set[str] = set()
    single_threaded = ("numpy peer", "CartPoleVectorEnv")
    for threads in (1, 2):
        for n in sizes:
            steps: dict[str, tuple[Callable[[], None], int]] = {}
            for name, fn in impls.items():
                if name in skipped or (threads == 2 and name in single_threaded):
                    continue
                try:
                    if name == "MuJoCo rollout":
                        horizon = 2 if n >= 65536 else 20 if n >= 4096 else 100
                        steps[name] = (bench_mujoco(n, threads, horizon), n * horizon // 2)
                    else:
                        steps[name] = (fn(n, threads), n)
                except ImportError as e:
                    print(f"skip {name}: {e}")
                    skipped.add(name)
            raw = measure_together(steps, repeats, args.min_time)
            for name, rates in raw.items():
                results.append((name, threads, n, stats(rates)))
                print(
                    f"{name:28s} threads={threads} N={n:6d}: {stats(rates)[0]:12,.0f} env-steps/s"
                )
            if CORE in raw and VECTOR in raw:
                pairs[(threads, n)] = paired_ratio(raw[VECTOR], raw[CORE])
            for other in (VECTOR, VECTOR_SAME):
                if SB3 in raw and other in raw:
                    sb3_pairs[(threads, n, other)] = paired_ratio(raw[SB3], raw[other])
            if threads > 1 and "MuJoCo rollout" in steps:
                import mujoco.rollout

                mujoco.rollout.shutdown_persistent_pool()
            del steps
    order = list(impls)
    results.sort(key=lambda r: (order.index(r[0]), r[1], r[2]))
    for name, fn in singles.items():
        med, lo, hi = measure(fn(1, 1), 1, repeats, args.min_time)
        results.append((name, 1, 1, (med, lo, hi)))
        print(f"{name:28s} threads=1 N=     1: {med:12,.0f} env-steps/s")
    from rmp_gym import _rmp_gym

    kernel_steps = {
        k: (bench_kernel(KERNEL_N, 1, k), KERNEL_N) for k in _rmp_gym.BatchEnv.supported_kernels()
    }
    kernels: list[tuple[str, Rates]] = []
    for kernel, raw_rates in measure_together(kernel_steps, repeats, args.min_time).items():
        kernel_rates = stats(raw_rates)
        kernels.append((kernel, kernel_rates))
        print(
            f"kernel {kernel:21s} threads=1 N={KERNEL_N:6d}: {kernel_rates[0]:12,.0f} env-steps/s"
        )
    ppo = ppo_fps(args.ppo_steps // (4 if args.quick else 1), 16)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        f"Machine: {cpu_name()}, {os.cpu_count()} logical cores; "
        f"`python -m benchmarks.throughput{' --quick' if args.quick else ''}`, "
        f"median of {repeats} repeats (min–max), interleaved: each repeat times every "
        "implementation at the same N and thread count in turn.\n",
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
    default = default_kernel()
    core_rate = lookup(results, CORE, 1, KERNEL_N)
    lines += ["", *kernel_lines(kernels, default), ""]
    lines += [*limit_lines(flops, flops_how, core_rate, default, kernels, cpuinfo_text()), ""]
    lines += target_lines(results, pairs, sb3_pairs)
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
