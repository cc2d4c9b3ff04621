"""Train PPO or SAC on RMPBalance-v0 (or RMPSwingUp-v0) from a config file keyed by env id.

    python -m training.train --config training/configs/ppo.yml --seed 0
    python -m training.train --env RMPSwingUp-v0 --seed 0 --torch-threads 2
    python -m training.train --seed 0 --ship   # also copy the result to rmp_gym/data/policies
    python -m training.train --config training/configs/ppo_robust.yml --seed 0 --ship ppo_robust

    python -m training.train --config training/configs/ppo_fast.yml --seed 0 --stop-at 0.95
    python -m training.train --config training/configs/sac.yml --seed 0
    python -m training.train --seed 0 --set hyperparams.learning_rate=1e-4 --set n_envs=64

The config's ``algo`` (``ppo``, the default, or ``sac``) names the stable-baselines3
algorithm; ``hyperparams`` are its keyword arguments. ``--set KEY=VALUE`` overrides one
entry of the config (a dotted path into it; the value read as YAML), as ``training.sweep``
does for its grids.

A run directory (``runs/<env>_<seed>_<time>``) records the config, the package version,
TensorBoard logs, evaluations (with success rate), checkpoints and the final model with its
``VecNormalize`` statistics. ``curve.json`` lists every evaluation with the wall-clock
time of training before it (evaluations excluded) and since the start (included), and
``summary.json`` the time to the first evaluation at or above ``--target`` (0.95) success;
``--stop-at X`` ends training at the first evaluation with success ≥ X.
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CallbackList,
    CheckpointCallback,
    EvalCallback,
)
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

import rmp_gym
from rmp_gym.artifacts import save_normalization, write_digests
from rmp_gym.sb3 import RMPVecEnv
from training.common import (
    DEFAULT_CONFIG,
    SHIPPED_MODEL,
    load_config,
    policy_kwargs,
)

#: The algorithms a config's ``algo`` may name (its ``hyperparams`` are their kwargs).
ALGOS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC}


def make_venv(
    cfg: dict, n_envs: int, seed: int, training: bool, env_id: str = rmp_gym.ENV_ID
) -> VecNormalize:
    # The env id's task (its core preset), with the config file's env_kwargs merged in.
    task = rmp_gym.EnvConfig.preset(rmp_gym.TASKS[env_id], cfg.get("env_kwargs", {}))
    venv = VecMonitor(RMPVecEnv(num_envs=n_envs, seed=seed, config=task))
    norm = cfg.get("normalize") or {}
    return VecNormalize(
        venv,
        training=training,
        norm_obs=norm.get("norm_obs", True),
        norm_reward=norm.get("norm_reward", True) if training else False,
        clip_obs=norm.get("clip_obs", 10.0),
        gamma=cfg["hyperparams"].get("gamma", 0.99),
    )


class TimedEval(EvalCallback):
    """``EvalCallback`` that records, per evaluation, the steps, the success rate, the
    training wall time before it (evaluations excluded) and the wall time since training
    started (included); stops training at ``stop_at`` success if given."""

    def __init__(
        self,
        *args,
        stop_at: float | None = None,
        on_eval: Callable[[dict[str, float]], None] | None = None,
        **kwargs,
    ) -> None:
        super().__init__(*args, **kwargs)
        self.stop_at = stop_at
        self.on_eval = on_eval
        self.curve: list[dict[str, float]] = []
        self.t_start = time.perf_counter()
        self.eval_s = 0.0

    def _on_step(self) -> bool:
        if not (self.eval_freq > 0 and self.n_calls % self.eval_freq == 0):
            return super()._on_step()
        t0 = time.perf_counter()
        go_on = super()._on_step()
        t1 = time.perf_counter()
        self.eval_s += t1 - t0
        last = self.evaluations_successes[-1] if self.evaluations_successes else [0.0]
        success = float(np.mean(last))
        self.curve.append(
            {
                "timesteps": int(self.num_timesteps),
                "success": success,
                "mean_reward": float(self.last_mean_reward),
                "train_s": round(t0 - self.t_start - (self.eval_s - (t1 - t0)), 2),
                "wall_s": round(t1 - self.t_start, 2),
            }
        )
        if self.on_eval is not None:
            self.on_eval(self.curve[-1])
        if self.stop_at is not None and success >= self.stop_at:
            return False
        return go_on


def time_to(curve: list[dict[str, float]], target: float) -> dict[str, float] | None:
    """The first evaluation at or above ``target`` success, or ``None``."""
    return next((c for c in curve if c["success"] >= target), None)


def default_name(env_id: str) -> str:
    """The shipped name of an env's default PPO policy: ``ppo_rmpbalance``, ``ppo_rmpswingup``."""
    return "ppo_" + env_id.split("-")[0].lower()


def ship(run_dir: Path, name: str, meta: dict, summary: dict) -> Path:
    """Copy a run to the package's policies (``rmp_gym/data/policies``): ``<name>.zip``,
    ``<name>_vecnormalize.npz`` (data, to act) and ``.pkl`` (SB3's, to resume training),
    ``<name>.yml`` (the algorithm, the recipe and the ``env_kwargs`` that rebuild its env,
    with the run's metadata) and ``<name>_summary.json``; then rewrite ``SHA256SUMS``."""
    dest = SHIPPED_MODEL.parent
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy(run_dir / "model.zip", dest / f"{name}.zip")
    shutil.copy(run_dir / "vecnormalize.pkl", dest / f"{name}_vecnormalize.pkl")
    shutil.copy(run_dir / "vecnormalize.npz", dest / f"{name}_vecnormalize.npz")
    cfg = meta["config"]
    card = {
        "name": name,
        "algo": meta.get("algo", "ppo"),
        "env_id": meta["env_id"],
        "seed": meta["seed"],
        "n_envs": cfg["n_envs"],
        "hyperparams": cfg["hyperparams"],
        "env_kwargs": cfg.get("env_kwargs", {}),
        **meta,
    }
    (dest / f"{name}.yml").write_text(yaml.safe_dump(card, sort_keys=False))
    (dest / f"{name}_summary.json").write_text(json.dumps(summary, indent=2))
    write_digests(dest)
    print(f"shipped to {dest / name}.zip")
    return dest / f"{name}.zip"


def parse_value(text: str) -> Any:
    """A ``--set`` value: YAML (``64``, ``true``, ``[64, 64]``, ``auto``), with numbers
    such as ``1e-4`` (YAML 1.1 reads them as strings) as floats."""
    value = yaml.safe_load(text)
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def apply_overrides(cfg: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """``cfg`` with each ``KEY=VALUE`` set (``KEY`` a dotted path: ``hyperparams.gamma``);
    ``ValueError`` for an entry without ``=`` or a path through a non-mapping."""
    for item in overrides:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise ValueError(f"--set: expected KEY=VALUE, got {item!r}")
        *parents, last = key.split(".")
        node = cfg
        for part in parents:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ValueError(f"--set {key}: {part!r} is not a mapping in the config")
        node[last] = parse_value(text)
    return cfg


def algo_kwargs(algo: str, hyperparams: dict[str, Any]) -> dict[str, Any]:
    """The config's ``hyperparams`` as the algorithm's kwargs: names in ``policy_kwargs``
    resolved, an off-policy ``train_freq`` given as a list (``[1, episode]``) a tuple."""
    hp = dict(hyperparams)
    hp["policy_kwargs"] = policy_kwargs(hp.get("policy_kwargs", {}))
    if algo != "ppo" and isinstance(hp.get("train_freq"), list):
        hp["train_freq"] = tuple(hp["train_freq"])
    return hp


def resolve_config(args: argparse.Namespace) -> dict[str, Any]:
    """The config a run of ``args`` trains: the file's entry for ``args.env`` with the
    command line's overrides (``--timesteps``, ``--n-envs``, ``--set``), as its
    ``config.yml`` records it."""
    cfg = load_config(args.config, args.env)
    if args.timesteps is not None:
        cfg["n_timesteps"] = args.timesteps
    if args.n_envs is not None:
        cfg["n_envs"] = args.n_envs
    apply_overrides(cfg, getattr(args, "set", None) or [])
    algo = cfg.get("algo", "ppo")
    if algo not in ALGOS:
        raise ValueError(f"algo: {algo!r} in {args.config} is not one of {sorted(ALGOS)}")
    return cfg


def train(
    args: argparse.Namespace, on_eval: Callable[[dict[str, float]], None] | None = None
) -> Path:
    """One training run into ``args.run_dir`` (see the module); ``on_eval`` is called with
    each evaluation's entry of ``curve.json`` as it is made (``training.sweep`` reports
    them to Ray Tune)."""
    cfg = resolve_config(args)
    algo = cfg.get("algo", "ppo")
    torch.set_num_threads(args.torch_threads)
    run_dir = Path(args.run_dir or f"runs/{args.env}_{args.seed}_{time.strftime('%Y%m%d-%H%M%S')}")
    run_dir.mkdir(parents=True, exist_ok=True)
    meta = {
        "algo": algo,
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
    # One env per evaluation episode: an evaluation is one batch of episodes.
    eval_env = make_venv(
        cfg, cfg["n_eval_episodes"], args.seed + 10_000, training=False, env_id=args.env
    )
    hp = algo_kwargs(algo, cfg["hyperparams"])
    model = ALGOS[algo](
        cfg.get("policy", "MlpPolicy"),
        venv,
        seed=args.seed,
        device="cpu",
        tensorboard_log=str(run_dir / "tb"),
        verbose=0,
        **hp,
    )
    per_env = max(1, cfg["eval_freq"] // cfg["n_envs"])
    timed = TimedEval(
        eval_env,
        n_eval_episodes=cfg["n_eval_episodes"],
        eval_freq=per_env,
        best_model_save_path=str(run_dir / "best"),
        log_path=str(run_dir / "eval"),
        deterministic=True,
        verbose=1,
        stop_at=args.stop_at,
        on_eval=on_eval,
    )
    callbacks: list[BaseCallback] = [timed]
    if cfg.get("checkpoint_freq"):
        callbacks.append(
            CheckpointCallback(
                save_freq=max(1, cfg["checkpoint_freq"] // cfg["n_envs"]),
                save_path=str(run_dir / "checkpoints"),
                save_vecnormalize=True,
            )
        )
    t0 = time.perf_counter()
    timed.t_start = t0
    model.learn(
        total_timesteps=cfg["n_timesteps"],
        callback=CallbackList(callbacks),
        progress_bar=args.progress,
    )
    wall = time.perf_counter() - t0
    model.save(run_dir / "model.zip")
    venv.save(str(run_dir / "vecnormalize.pkl"))  # SB3's own (a pickle), to resume training
    save_normalization(venv, run_dir / "vecnormalize.npz")  # data only, to act
    train_s = wall - timed.eval_s
    summary: dict = {"timesteps": model.num_timesteps, "wall_s": round(wall, 1)}
    summary["fps"] = round(model.num_timesteps / wall, 1)
    summary["train_fps"] = round(model.num_timesteps / max(train_s, 1e-9), 1)
    summary["eval_s"] = round(timed.eval_s, 1)
    hit = time_to(timed.curve, args.target)
    summary[f"to_{args.target:g}"] = hit
    summary["final_success"] = timed.curve[-1]["success"] if timed.curve else None
    (run_dir / "curve.json").write_text(json.dumps(timed.curve, indent=1))
    (run_dir / "summary.json").write_text(json.dumps(summary, indent=2))
    print(f"trained {model.num_timesteps} steps in {wall:.0f} s -> {run_dir}")
    if args.ship:
        ship(run_dir, args.ship or default_name(args.env), meta, summary)
    return run_dir


def parser() -> argparse.ArgumentParser:
    """The command line of ``python -m training.train`` (``training.sweep`` builds its
    trials' arguments with it too)."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--config", default=str(DEFAULT_CONFIG))
    p.add_argument("--env", default="RMPBalance-v0")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timesteps", type=int, default=None, help="override n_timesteps")
    p.add_argument("--n-envs", type=int, default=None, help="override n_envs")
    p.add_argument("--run-dir", default=None)
    p.add_argument("--torch-threads", type=int, default=1)
    p.add_argument("--target", type=float, default=0.95, help="success rate of time-to-target")
    p.add_argument("--stop-at", type=float, default=None, help="stop at this eval success")
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="show a progress bar (default: on)",
    )
    p.add_argument(
        "--ship",
        nargs="?",
        const="",
        default=None,
        metavar="NAME",
        help="copy the result to rmp_gym/data/policies/NAME.* (package data; default NAME: "
        "ppo_rmpbalance or ppo_rmpswingup, by --env)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a config entry, a dotted path (hyperparams.learning_rate=1e-4); repeatable",
    )
    return p


def main(argv: list[str] | None = None) -> None:
    import sys

    argv = sys.argv[1:] if argv is None else argv
    args = parser().parse_args(argv)
    args.argv = argv
    train(args)


if __name__ == "__main__":
    main()
