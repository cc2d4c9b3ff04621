"""Stable-baselines3 with its defaults, as a new user runs it (issue 20 §1, "out of the box").

Each run is ``PPO("MlpPolicy", env, seed=s)``: every hyperparameter SB3's default, on
the env the README's quick start builds (``VecNormalize(VecMonitor(RMPVecEnv(16)))``),
for a fixed number of steps. Then the policy, deterministic, with the normalisation
frozen, plays ``--episodes`` nominal episodes from held-out seeds, and the table gives the
success rate (the env's ``is_success``: tilt ≤ 2°, ‖Ω_L‖ ≤ 0.1 rad/s, |ρ − ρ_e| ≤ 2 cm)
with its Wilson 95 % interval, the median final tilt, and the wall time.

``--reward`` picks the env's reward weights: ``default`` (``RMPBalance-v0``'s) or
``success`` (the fast recipe's, ``training/configs/ppo_fast.yml``: a cost of 0.3 at every
step that fails the success test). Nothing else differs between the two.

Usage::

    python -m benchmarks.sb3_defaults --reward default success --seeds 0 1 2 \\
        --control-seeds 0 --timesteps 2000000 --jobs 2
        # writes results/sb3_defaults.md and results/data/sb3_defaults.json
"""

from __future__ import annotations

import argparse
import json
import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
REWARDS: dict[str, dict[str, float]] = {
    "default": {},
    "success": {
        "tilt": 0.3,
        "rho": 0.1,
        "s": 0.05,
        "velocity": 0.15,
        "effort": 0.1,
        "success": 0.3,
    },
}
"""The reward weights of each variant (``{}``: the env's defaults)."""
EVAL_SEED = 1_000_000
"""Env ``i`` of the evaluation starts from seed ``EVAL_SEED + i``, apart from training's."""


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of ``k`` successes in ``n`` trials."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def run(reward: str, seed: int, timesteps: int, n_envs: int, episodes: int) -> dict[str, Any]:
    """Train one seed with SB3's defaults and evaluate it on nominal episodes."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from rmp_gym.sb3 import RMPVecEnv

    torch.set_num_threads(1)
    kwargs: dict[str, Any] = {"reward": REWARDS[reward]} if REWARDS[reward] else {}
    venv = VecNormalize(VecMonitor(RMPVecEnv(num_envs=n_envs, seed=seed * 10_000, **kwargs)))
    model = PPO("MlpPolicy", venv, seed=seed, verbose=0)
    t0 = time.perf_counter()
    model.learn(timesteps)
    train_s = time.perf_counter() - t0

    # Evaluation: the nominal task, the training normalisation frozen, one episode per env.
    raw = RMPVecEnv(num_envs=episodes, seed=EVAL_SEED, **kwargs)
    ev = VecNormalize(raw, training=False, norm_reward=False)
    ev.obs_rms = venv.obs_rms
    obs: Any = ev.reset()
    done = np.zeros(episodes, dtype=bool)
    success = np.zeros(episodes, dtype=bool)
    tilt = np.full(episodes, np.nan)
    while not done.all():
        action, _ = model.predict(obs, deterministic=True)
        obs, _, dones, infos = ev.step(action)
        for i in np.flatnonzero(dones & ~done):
            success[i] = bool(infos[i]["is_success"])
            tilt[i] = float(infos[i]["tilt_deg"])
        done |= dones
    return {
        "reward": reward,
        "seed": seed,
        "timesteps": timesteps,
        "success": int(success.sum()),
        "episodes": episodes,
        "median_final_tilt_deg": float(np.median(tilt)),
        "train_s": train_s,
    }


def markdown(rows: list[dict[str, Any]], args: argparse.Namespace) -> str:
    out = [
        "# SB3 with its defaults on RMPBalance-v0",
        "",
        "<!-- Written by python -m benchmarks.sb3_defaults; edit the script, not this file. -->",
        "",
        f'`PPO("MlpPolicy", VecNormalize(VecMonitor(RMPVecEnv({args.n_envs}))), seed=s)`, '
        f"every hyperparameter SB3's default, {args.timesteps:,} steps per seed; evaluated "
        f"deterministically on {args.episodes} nominal episodes (held-out seeds). Each row "
        "is one seeded run of `python -m benchmarks.sb3_defaults --reward R --seeds S "
        f"--timesteps {args.timesteps}` (runs are independent; `--append` adds rows to the "
        "table).",
        "",
        "| reward | seed | success % [Wilson 95 %] | median final tilt (°) | training s |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        lo, hi = wilson(r["success"], r["episodes"])
        pct = 100 * r["success"] / r["episodes"]
        out.append(
            f"| {r['reward']} | {r['seed']} | {pct:.1f} [{100 * lo:.1f}, {100 * hi:.1f}] "
            f"| {r['median_final_tilt_deg']:.2f} | {r['train_s']:.0f} |"
        )
    out += ["", "Reward weights: " + json.dumps(REWARDS), ""]
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reward", nargs="+", choices=sorted(REWARDS), default=["default"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument(
        "--control-seeds",
        nargs="+",
        type=int,
        default=None,
        help="seeds of the default-reward control (default: --seeds)",
    )
    ap.add_argument("--timesteps", type=int, default=2_000_000)
    ap.add_argument("--n-envs", type=int, default=16)
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--jobs", type=int, default=1, help="training processes at once")
    ap.add_argument(
        "--append", action="store_true", help="keep the rows of --json that these runs do not redo"
    )
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "sb3_defaults.md")
    ap.add_argument(
        "--json",
        type=Path,
        default=ROOT / "results" / "data" / "sb3_defaults.json",
        help="the runs' rows, machine-readable",
    )
    args = ap.parse_args()
    control = args.seeds if args.control_seeds is None else args.control_seeds
    jobs = [(r, s) for r in args.reward for s in (control if r == "default" else args.seeds)]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        futures = [
            pool.submit(run, r, s, args.timesteps, args.n_envs, args.episodes) for r, s in jobs
        ]
        rows = []
        for f in futures:
            rows.append(f.result())
            r = rows[-1]
            print(
                f"{r['reward']} seed {r['seed']}: {r['success']}/{r['episodes']} "
                f"in {r['train_s']:.0f} s",
                flush=True,
            )
    if args.append and args.json.exists():
        done = {(r["reward"], r["seed"]) for r in rows}
        kept = [r for r in json.loads(args.json.read_text(encoding="utf-8"))]
        kept = [r for r in kept if (r["reward"], r["seed"]) not in done]
        rows = sorted(kept + rows, key=lambda r: (r["reward"] != "success", r["seed"]))
    args.out.write_text(markdown(rows, args), encoding="utf-8")
    args.json.write_text(json.dumps(rows, indent=2) + "\n", encoding="utf-8")
    print(args.out)


if __name__ == "__main__":
    main()
