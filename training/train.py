"""Train PPO on RMPBalance-v0 (or RMPSwingUp-v0) from a config file keyed by env id.

    python -m training.train --config training/configs/ppo.yml --seed 0
    python -m training.train --env RMPSwingUp-v0 --seed 0 --torch-threads 2
    python -m training.train --seed 0 --ship   # also copy the result to rmp_gym/data/policies

A run directory (``runs/<env>_<seed>_<time>``) records the config, the package version,
TensorBoard logs, evaluations (with success rate), checkpoints and the final model with its
``VecNormalize`` statistics.
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import time
from pathlib import Path

import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

import rmp_gym
from rmp_gym.artifacts import save_normalization, write_digests
from rmp_gym.sb3 import RMPVecEnv
from training.common import (
    DEFAULT_CONFIG,
    SHIPPED_MODEL,
    SHIPPED_VECNORM,
    SHIPPED_VECNORM_PICKLE,
    load_config,
    policy_kwargs,
)


def make_venv(
    cfg: dict, n_envs: int, seed: int, training: bool, env_id: str = rmp_gym.ENV_ID
) -> VecNormalize:
    # The env id's task (its core preset), with the config file's env_kwargs merged in.
    task = rmp_gym.preset_config(rmp_gym.TASKS[env_id], cfg.get("env_kwargs", {}))
    venv = VecMonitor(RMPVecEnv(num_envs=n_envs, seed=seed, **task))
    norm = cfg.get("normalize") or {}
    return VecNormalize(
        venv,
        training=training,
        norm_obs=norm.get("norm_obs", True),
        norm_reward=norm.get("norm_reward", True) if training else False,
        clip_obs=norm.get("clip_obs", 10.0),
        gamma=cfg["hyperparams"].get("gamma", 0.99),
    )


def train(args: argparse.Namespace) -> Path:
    if args.ship and args.env != rmp_gym.ENV_ID:
        raise SystemExit(f"--ship: the shipped policy is {rmp_gym.ENV_ID}'s; copy {args.env}'s")
    cfg = load_config(args.config, args.env)
    if args.timesteps is not None:
        cfg["n_timesteps"] = args.timesteps
    if args.n_envs is not None:
        cfg["n_envs"] = args.n_envs
    torch.set_num_threads(args.torch_threads)
    run_dir = Path(args.run_dir or f"runs/{args.env}_{args.seed}_{time.strftime('%Y%m%d-%H%M%S')}")
    run_dir.mkdir(parents=True, exist_ok=True)
    meta = {
        "env_id": args.env,
        "seed": args.seed,
        "config": cfg,
        "rmp_gym_version": rmp_gym.__version__,
        "python": platform.python_version(),
        "torch": str(torch.__version__),
        "command": "python -m training.train " + " ".join(args.argv),
    }
    (run_dir / "config.yml").write_text(yaml.safe_dump(meta, sort_keys=False))

    venv = make_venv(cfg, cfg["n_envs"], args.seed, training=True, env_id=args.env)
    eval_env = make_venv(cfg, 8, args.seed + 10_000, training=False, env_id=args.env)
    hp = dict(cfg["hyperparams"])
    hp["policy_kwargs"] = policy_kwargs(hp.get("policy_kwargs", {}))
    model = PPO(
        cfg.get("policy", "MlpPolicy"),
        venv,
        seed=args.seed,
        device="cpu",
        tensorboard_log=str(run_dir / "tb"),
        verbose=0,
        **hp,
    )
    per_env = max(1, cfg["eval_freq"] // cfg["n_envs"])
    callbacks = CallbackList(
        [
            EvalCallback(
                eval_env,
                n_eval_episodes=cfg["n_eval_episodes"],
                eval_freq=per_env,
                best_model_save_path=str(run_dir / "best"),
                log_path=str(run_dir / "eval"),
                deterministic=True,
                verbose=1,
            ),
            CheckpointCallback(
                save_freq=max(1, cfg["checkpoint_freq"] // cfg["n_envs"]),
                save_path=str(run_dir / "checkpoints"),
                save_vecnormalize=True,
            ),
        ]
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=cfg["n_timesteps"], callback=callbacks, progress_bar=True)
    wall = time.perf_counter() - t0
    model.save(run_dir / "model.zip")
    venv.save(str(run_dir / "vecnormalize.pkl"))  # SB3's own (a pickle), to resume training
    save_normalization(venv, run_dir / "vecnormalize.npz")  # data only, to act
    summary = {"timesteps": model.num_timesteps, "wall_s": round(wall, 1)}
    summary["fps"] = round(model.num_timesteps / wall, 1)
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=2))
    print(f"trained {model.num_timesteps} steps in {wall:.0f} s -> {run_dir}")
    if args.ship:
        SHIPPED_MODEL.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(run_dir / "model.zip", SHIPPED_MODEL)
        shutil.copy(run_dir / "vecnormalize.pkl", SHIPPED_VECNORM_PICKLE)
        shutil.copy(run_dir / "vecnormalize.npz", SHIPPED_VECNORM)
        shutil.copy(run_dir / "config.yml", SHIPPED_MODEL.with_suffix(".yml"))
        (SHIPPED_MODEL.parent / "ppo_rmpbalance_summary.json").write_text(
            json.dumps(summary, indent=2)
        )
        write_digests(SHIPPED_MODEL.parent)
        print(f"shipped to {SHIPPED_MODEL}")
    return run_dir


def main(argv: list[str] | None = None) -> None:
    import sys

    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--config", default=str(DEFAULT_CONFIG))
    p.add_argument("--env", default="RMPBalance-v0")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timesteps", type=int, default=None, help="override n_timesteps")
    p.add_argument("--n-envs", type=int, default=None, help="override n_envs")
    p.add_argument("--run-dir", default=None)
    p.add_argument("--torch-threads", type=int, default=1)
    p.add_argument(
        "--ship",
        action="store_true",
        help="copy the result to rmp_gym/data/policies (package data)",
    )
    args = p.parse_args(argv)
    args.argv = argv
    train(args)


if __name__ == "__main__":
    main()
