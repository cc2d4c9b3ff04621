"""PPO recipes side by side: frames per second, and wall-clock time to a success rate.

    python -m benchmarks.ppo_recipes fps                  # ppo.yml against ppo_fast.yml
    python -m benchmarks.ppo_recipes time-to --seeds 0 1 2 3 4   # trains ppo_fast.yml
    python -m benchmarks.ppo_recipes report               # the tables from the JSON kept

``fps`` builds each recipe's PPO exactly as ``training.train`` does (``RMPVecEnv`` under
``VecMonitor`` and ``VecNormalize``, the recipe's hyperparameters), warms each up by one
rollout and update, then times ``learn`` in interleaved repeats: every repeat runs each
recipe in turn for whole rollouts (``--seconds`` of work at least), so load from other
jobs on a shared machine falls on both alike, and the speed-up is the median of the
per-repeat ratios. Evaluations are not part of it.

``time-to`` trains the recipe on each seed with ``--stop-at`` (the run ends at its first
evaluation at or above the target) and records each run's time to the target: training
time alone (evaluations excluded) and wall-clock time since the start (included).

Both write JSON into ``results/data/`` (``ppo_recipes_fps.json``, ``ppo_time_to_95.json``;
``time-to --out`` another file, as the earlier recipes' ``ppo_time_to_95_v1.json`` and
``_v2_256envs.json`` were kept),
and ``results/ppo_recipes.md`` is rebuilt from whichever JSON exists, so that ``report``
reproduces the tables without training.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RECIPES = {
    "ppo.yml (shipped recipe)": ROOT / "training" / "configs" / "ppo.yml",
    "ppo_fast.yml": ROOT / "training" / "configs" / "ppo_fast.yml",
}
RESULTS = ROOT / "results"
#: The measurements ``report`` rebuilds ``results/ppo_recipes.md`` from: its inputs, kept
#: apart from the outputs in ``results/data/``.
FPS_JSON = RESULTS / "data" / "ppo_recipes_fps.json"
TIME_JSON = RESULTS / "data" / "ppo_time_to_95.json"


def load_avg() -> str:
    try:
        return " / ".join(f"{x:.1f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def build(config_path: Path, env_id: str, seed: int) -> Any:
    """The recipe's PPO, built as ``training.train`` builds it."""
    from stable_baselines3 import PPO

    from training.common import load_config, policy_kwargs
    from training.train import make_venv

    cfg = load_config(config_path, env_id)
    hp = dict(cfg["hyperparams"])
    hp["policy_kwargs"] = policy_kwargs(hp.get("policy_kwargs", {}))
    venv = make_venv(cfg, cfg["n_envs"], seed, training=True)
    model = PPO(cfg.get("policy", "MlpPolicy"), venv, seed=seed, device="cpu", verbose=0, **hp)
    return model, cfg["n_envs"] * hp["n_steps"]


def fps(args: argparse.Namespace) -> dict[str, Any]:
    import torch

    models = {
        f"{name}, {t} torch thread{'s' if t > 1 else ''}": (t, *build(path, args.env, 0))
        for t in args.torch_threads
        for name, path in RECIPES.items()
    }
    chunks = {}
    for name, (threads, model, rollout) in models.items():
        torch.set_num_threads(threads)
        t0 = time.perf_counter()
        model.learn(rollout, reset_num_timesteps=False)  # warm-up: one rollout and update
        per = time.perf_counter() - t0
        chunks[name] = rollout * max(1, round(args.seconds / per))
    rates: dict[str, list[float]] = {name: [] for name in models}
    for r in range(args.repeats):
        for name, (threads, model, _) in models.items():
            torch.set_num_threads(threads)
            t0 = time.perf_counter()
            model.learn(chunks[name], reset_num_timesteps=False)
            rates[name].append(chunks[name] / (time.perf_counter() - t0))
            print(f"repeat {r}: {name}: {rates[name][-1]:,.0f} frames/s", flush=True)
    names = list(rates)
    speedups = {}
    for i in range(0, len(names), len(RECIPES)):
        base, fast = names[i], names[i + 1]
        speedups[f"{fast} / {base}"] = statistics.median(
            f / b for f, b in zip(rates[fast], rates[base], strict=True)
        )
    out = {
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} logical cores",
        "load_average_after": load_avg(),
        "torch_threads": args.torch_threads,
        "env_threads": 1,
        "repeats": args.repeats,
        "frames_per_repeat": chunks,
        "frames_per_s": rates,
        "median": {k: statistics.median(v) for k, v in rates.items()},
        "speedup_paired_median": speedups,
        "command": "python -m benchmarks.ppo_recipes fps " + " ".join(args.argv),
    }
    FPS_JSON.write_text(json.dumps(out, indent=1))
    return out


def time_to(args: argparse.Namespace) -> dict[str, Any]:
    from training.train import main as train_main

    runs = []
    for seed in args.seeds:
        run_dir = Path(args.run_root) / f"{Path(args.config).stem}_seed{seed}"
        argv = [
            "--config",
            str(args.config),
            "--env",
            args.env,
            "--seed",
            str(seed),
            "--run-dir",
            str(run_dir),
            "--torch-threads",
            str(args.torch_threads),
            "--stop-at",
            str(args.target),
            "--target",
            str(args.target),
        ]
        if args.timesteps:
            argv += ["--timesteps", str(args.timesteps)]
        train_main(argv)
        summary = json.loads((run_dir / "summary.json").read_text())
        curve = json.loads((run_dir / "curve.json").read_text())
        hit = summary.get(f"to_{args.target:g}")
        runs.append({"seed": seed, "hit": hit, "summary": summary, "curve": curve})
        print(f"seed {seed}: {hit}", flush=True)
    out = {
        "config": str(Path(args.config).relative_to(ROOT)),
        "target": args.target,
        "torch_threads": args.torch_threads,
        "env_threads": 1,
        "load_average_after": load_avg(),
        "runs": runs,
        "command": "python -m benchmarks.ppo_recipes time-to " + " ".join(args.argv),
    }
    out_path = Path(args.out)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text(json.dumps(out, indent=1))
    return out


def _range(values: list[float], fmt: str) -> str:
    if not values:
        return "—"
    return (
        f"{format(statistics.median(values), fmt)} "
        f"({format(min(values), fmt)}–{format(max(values), fmt)})"
    )


def report() -> str:
    lines = ["# PPO recipes", ""]
    if FPS_JSON.exists():
        f = json.loads(FPS_JSON.read_text())
        lines += [
            f"Frames per second of PPO learning (rollouts and updates, no evaluations), "
            f"`{f['command']}`: {f['machine']}, {f['env_threads']} env thread, "
            f"{f['repeats']} interleaved repeats (each runs every row in turn). The machine "
            f"was shared with other jobs (load average {f['load_average_after']} after the "
            "run): absolute rates are this run's, the paired ratio is the comparison.",
            "",
            "| recipe | frames per repeat | frames/s, median (min–max) |",
            "|---|---|---|",
        ]
        for name, rates in f["frames_per_s"].items():
            lines.append(f"| {name} | {f['frames_per_repeat'][name]:,} | {_range(rates, ',.0f')} |")
        lines += ["", "Speed-up, median of per-repeat ratios:", ""]
        lines += [f"- {k}: {v:.2f}×" for k, v in f["speedup_paired_median"].items()]
        lines += [""]
    if TIME_JSON.exists():
        t = json.loads(TIME_JSON.read_text())
        target = t["target"]
        hits = [r["hit"] for r in t["runs"] if r["hit"]]
        lines += [
            f"Time to {100 * target:g} % nominal evaluation success (32 seeded episodes per "
            f"evaluation), `{t['config']}`, {len(t['runs'])} seeds, `{t['command']}`, "
            f"{t['torch_threads']} torch threads, {t['env_threads']} env thread, machine shared "
            f"(load average {t['load_average_after']} after): median (range).",
            "",
            "| seed | reached | frames | training s (evals excluded) | wall s (evals included) "
            "| first ≥ 80 %: frames, training s | best success |",
            "|---|---|---|---|---|---|---|",
        ]
        for r in t["runs"]:
            h = r["hit"]
            c80 = next((c for c in r["curve"] if c["success"] >= 0.8), None)
            at80 = f"{c80['timesteps']:,}, {c80['train_s']:.0f}" if c80 else "—"
            best = max((c["success"] for c in r["curve"]), default=0.0)
            last = r["curve"][-1]["timesteps"] if r["curve"] else 0
            if h:
                lines.append(
                    f"| {r['seed']} | yes | {h['timesteps']:,} | {h['train_s']:.0f} | "
                    f"{h['wall_s']:.0f} | {at80} | {100 * best:.0f} % |"
                )
            else:
                lines.append(
                    f"| {r['seed']} | no, in {last:,} frames | — | — | — | {at80} | "
                    f"{100 * best:.0f} % |"
                )
        lines += [
            f"| all | {len(hits)}/{len(t['runs'])} | "
            f"{_range([h['timesteps'] for h in hits], ',.0f')} | "
            f"{_range([h['train_s'] for h in hits], '.0f')} | "
            f"{_range([h['wall_s'] for h in hits], '.0f')} | | |",
            "",
        ]
    text = "\n".join(lines)
    (RESULTS / "ppo_recipes.md").write_text(text)
    return text


def main(argv: list[str] | None = None) -> None:
    import sys

    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = p.add_subparsers(dest="what", required=True)
    f = sub.add_parser("fps", help="frames/s of both recipes, interleaved")
    f.add_argument("--repeats", type=int, default=3)
    f.add_argument("--seconds", type=float, default=20.0, help="work per recipe and repeat")
    t = sub.add_parser("time-to", help="train a recipe on seeds until a success rate")
    t.add_argument("--config", default=str(RECIPES["ppo_fast.yml"]))
    t.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    t.add_argument("--target", type=float, default=0.95)
    t.add_argument("--timesteps", type=int, default=None, help="cap per run")
    t.add_argument("--run-root", default="runs/time_to")
    t.add_argument(
        "--out",
        default=str(TIME_JSON),
        help="the JSON to write (the report reads the default one)",
    )
    f.add_argument("--torch-threads", type=int, nargs="+", default=[1, 2])
    t.add_argument("--torch-threads", type=int, default=1)
    for q in (f, t):
        q.add_argument("--env", default="RMPBalance-v0")
    sub.add_parser("report", help="rebuild results/ppo_recipes.md from the JSON")
    args = p.parse_args(argv)
    args.argv = argv[1:]
    (RESULTS / "data").mkdir(parents=True, exist_ok=True)
    if args.what == "fps":
        fps(args)
    elif args.what == "time-to":
        time_to(args)
    print(report())


if __name__ == "__main__":
    main()
