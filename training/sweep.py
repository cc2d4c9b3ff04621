"""Sweeps: seeds × methods × configurations as Ray Tune trials (issue 9, section 6).

A method is a config file (``training/configs/<method>.yml``: ppo, ppo_fast, ppo_robust,
ppo_residual, sac); a trial is one method, one configuration of it and one seed, trained by
``training.train``'s own ``train`` into ``<runs>/<method>_seed<k>``, the run directory that
``python -m training.train`` writes (config.yml, TensorBoard logs, evaluations, curve.json,
model.zip, vecnormalize.npz/.pkl, summary.json) and that ``python -m training.seeds
evaluate --runs <runs>`` reads. Each evaluation (its success rate, mean reward, env steps
and training time) is reported to Tune as it is made, and the run's summary at its end.

Locally (the default), Ray runs embedded on this machine's cores (``ray.init(num_cpus=
os.cpu_count())``), one CPU per trial and torch with one thread::

    python -m training.sweep --configs training/configs/ppo_robust.yml \\
        training/configs/sac.yml --seeds 0 1 2 3 4 --timesteps 2000000
    python -m training.seeds evaluate --runs runs/seeds    # then the statistics over seeds

A grid over hyperparameters (``--grid KEY=V1,V2``, a dotted path into the config as
``training.train --set``; several ``--grid`` make their product) gives each configuration
its own method, ``<method>+<key>=<value>``::

    python -m training.sweep --configs training/configs/ppo_fast.yml --seeds 0 1 2 \\
        --grid hyperparams.learning_rate=3e-4,5e-4 --grid n_envs=128,256

On an existing Ray cluster (``ray start --head`` on one node, ``ray start --address
HEAD:6379`` on the others, each with rmp-gym and its ``train`` and ``sweep`` extras
installed), from the repository root of a node::

    python -m training.sweep --address auto --runs /mnt/nfs/runs --configs ...

``--address`` ships this repository's ``training`` package to the workers (Ray's
``runtime_env`` ``working_dir``, without .venv, target, runs and .git); ``--runs`` (and
the Tune experiment under it, ``--storage``) must then be a path every node sees alike,
such as an NFS mount.

Resuming: Tune keeps the experiment's state in ``<storage>/<name>`` (by default
``<runs>/_tune/sweep``). The same command with ``--resume`` restores it
(``tune.Tuner.restore``): finished trials stay finished, unfinished and errored ones run
again from the start. Independently of Tune's state, a trial whose run directory already
holds a finished run (``summary.json``, written last, with model.zip, vecnormalize.npz and
config.yml) of the same config is not retrained: it reports the stored evaluations. A run
directory with a finished run of another config is an error, never overwritten; an
unfinished one (an interrupted trial) is trained again from the start. To add seeds or
methods to a finished sweep, run the larger sweep under a new ``--name``: the trials it
shares with the old one are skipped.

Not included: a search (Optuna through ``ray.tune.search``); the grid is exhaustive.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import shutil
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from training.common import ROOT as TRAINING
from training.common import load_config

REPO = TRAINING.parent
CONFIGS = TRAINING / "configs"
METHODS = ("ppo", "ppo_fast", "ppo_robust", "ppo_residual", "sac")
#: The files of a finished run directory (``summary.json`` is written last).
FINISHED = ("summary.json", "model.zip", "vecnormalize.npz", "config.yml")
#: What the sweep keeps of its trials in the experiment's folder, to check a --resume.
TRIALS_FILE = "sweep_trials.json"

Report = Callable[[dict[str, Any]], None]


def grid_points(grid: list[str]) -> list[list[str]]:
    """The ``--set`` lists of the product of ``--grid KEY=V1,V2,...`` entries (``[[]]``
    without a grid)."""
    axes = []
    for item in grid:
        key, sep, values = item.partition("=")
        if not sep or not key or not values:
            raise ValueError(f"--grid: expected KEY=V1,V2,..., got {item!r}")
        axes.append([f"{key}={v}" for v in values.split(",")])
    return [list(p) for p in itertools.product(*axes)]


def method_name(config: Path, sets: list[str]) -> str:
    """``<config stem>``, with ``+<last key part>=<value>`` for each grid setting."""
    tags = [f"{k.split('.')[-1]}={v}" for k, _, v in (s.partition("=") for s in sets)]
    return "+".join([config.stem, *tags])


def trials(args: argparse.Namespace) -> list[dict[str, Any]]:
    """One spec per (configuration, seed): the method, its run directory and the
    ``training.train`` arguments that train it (absolute paths: a Tune worker's working
    directory is not the driver's)."""
    runs = Path(args.runs).resolve()
    out = []
    for config, sets, seed in itertools.product(
        [Path(c).resolve() for c in args.configs], grid_points(args.grid), args.seeds
    ):
        load_config(config, args.env)  # fail here, not in a trial, on a missing env entry
        method = method_name(config, sets)
        run_dir = runs / f"{method}_seed{seed}"
        argv = ["--config", str(config), "--env", args.env, "--seed", str(seed)]
        argv += ["--run-dir", str(run_dir), "--torch-threads", str(args.torch_threads)]
        argv += ["--no-progress"]
        if args.timesteps is not None:
            argv += ["--timesteps", str(args.timesteps)]
        if args.n_envs is not None:
            argv += ["--n-envs", str(args.n_envs)]
        for s in [*args.set, *sets]:
            argv += ["--set", s]
        out.append({"method": method, "seed": seed, "run_dir": str(run_dir), "argv": argv})
    names = [t["run_dir"] for t in out]
    if len(set(names)) != len(names):
        raise ValueError("two trials would share a run directory: configs with one file name?")
    return out


def finished(run_dir: Path) -> bool:
    return all((run_dir / f).is_file() for f in FINISHED)


def execute(spec: dict[str, Any], report: Report) -> dict[str, Any]:
    """Run one trial: train it into its run directory, reporting each evaluation and the
    final summary, or, if that directory holds a finished run of the same config, report
    that run's evaluations and summary without training. Returns the final report."""
    from training.train import parser, resolve_config, train

    args = parser().parse_args(spec["argv"])
    args.argv = spec["argv"]
    run_dir = Path(spec["run_dir"])
    cfg = resolve_config(args)
    base = {"method": spec["method"], "seed": spec["seed"], "run_dir": str(run_dir)}

    def evaluation(entry: dict[str, Any]) -> None:
        report({**base, "env_steps": entry["timesteps"], "success": entry["success"],
                "mean_reward": entry["mean_reward"], "train_s": entry["train_s"],
                "finished": False, "skipped": False})  # fmt: skip

    if finished(run_dir):
        done = yaml.safe_load((run_dir / "config.yml").read_text())
        same = (done.get("config"), done.get("env_id"), done.get("seed"))
        if same != (cfg, args.env, args.seed):
            raise RuntimeError(
                f"{run_dir} holds a finished run of another config than this trial's; "
                "move it away or choose another --runs (it is not overwritten)"
            )
        curve = run_dir / "curve.json"
        for entry in json.loads(curve.read_text()) if curve.is_file() else []:
            evaluation(entry)
        skipped = True
    else:
        if (run_dir / "config.yml").is_file():
            shutil.rmtree(run_dir)  # an interrupted run of training.train: start it again
        train(args, on_eval=evaluation)
        skipped = False
    summary = json.loads((run_dir / "summary.json").read_text())
    final = {
        **base,
        "env_steps": summary["timesteps"],
        "success": summary["final_success"],
        "wall_s": summary["wall_s"],
        "train_fps": summary["train_fps"],
        "finished": True,
        "skipped": skipped,
    }
    report(final)
    return final


def trial_name(trial: Any) -> str:
    """A Tune trial's name and folder: its run directory's name (``<method>_seed<k>``)."""
    return Path(trial.config["trial"]["run_dir"]).name


def tune_trial(config: dict[str, Any]) -> None:
    """The Tune trainable: one trial of :func:`trials`, reporting through ``tune.report``."""
    from ray import tune

    execute(config["trial"], tune.report)


def sweep(args: argparse.Namespace) -> int:
    """Run (or resume) the sweep; the number of trials that failed."""
    import ray
    from ray import tune

    specs = trials(args)
    runs = Path(args.runs).resolve()
    storage = Path(args.storage).resolve() if args.storage else runs / "_tune"
    exp = storage / args.name
    ours = exp / TRIALS_FILE
    restore = args.resume and tune.Tuner.can_restore(str(exp))
    if restore:
        stored = json.loads(ours.read_text()) if ours.is_file() else None
        if stored is not None and stored != specs:
            raise SystemExit(
                f"--resume: the sweep at {exp} has other trials than this command's; resume "
                "it with its own arguments, or run this one with another --name (finished "
                "run directories are skipped)"
            )
    elif not args.resume and ((exp / "tuner.pkl").exists() or ours.exists()):
        raise SystemExit(f"{exp} exists: pass --resume to go on with it, or another --name")
    elif args.resume:
        print(f"--resume: no Tune experiment to restore at {exp}; starting it", flush=True)
    if args.address:
        exclude = [".venv", "target", "runs", ".git", "site"]
        env = {"working_dir": str(REPO), "excludes": exclude}
        ray.init(address=args.address, runtime_env=env, log_to_driver=args.verbose)
    else:
        # address="local": a new Ray of our own, even where a cluster's address is known
        # (RAY_ADDRESS, or a ``ray start`` on this machine, which ray.init() would join).
        ray.init(
            address="local",
            num_cpus=args.num_cpus or os.cpu_count(),
            include_dashboard=False,
            log_to_driver=args.verbose,
        )
    trainable = tune.with_resources(tune_trial, {"cpu": args.cpus_per_trial})
    if restore:
        print(f"resuming the Tune experiment at {exp}", flush=True)
        tuner = tune.Tuner.restore(str(exp), trainable, restart_errored=True)
    else:
        exp.mkdir(parents=True, exist_ok=True)
        ours.write_text(json.dumps(specs, indent=1))
        tuner = tune.Tuner(
            trainable,
            param_space={"trial": tune.grid_search(specs)},
            tune_config=tune.TuneConfig(
                max_concurrent_trials=args.max_concurrent,
                trial_name_creator=trial_name,
                trial_dirname_creator=trial_name,
            ),
            run_config=tune.RunConfig(
                name=args.name,
                storage_path=str(storage),
                verbose=1 if args.verbose else 0,
                failure_config=tune.FailureConfig(max_failures=args.max_failures),
            ),
        )
    results = tuner.fit()
    failed = 0
    print(f"\n{'method':<28} {'seed':>4} {'env steps':>10} {'success':>8} {'wall s':>7}  status")
    grid: list[Any] = [results[i] for i in range(len(results))]  # ResultGrid: no __iter__ type
    for r in sorted(grid, key=lambda r: (r.config["trial"]["method"], r.config["trial"]["seed"])):
        t, m = r.config["trial"], r.metrics or {}
        if r.error is not None or not m.get("finished"):
            failed += 1
            status = f"FAILED: {str(r.error).splitlines()[0] if r.error else 'unfinished'}"
        else:
            status = "skipped (finished before)" if m.get("skipped") else "trained"
        succ = m.get("success")
        cell = f"{100 * succ:.1f} %" if isinstance(succ, float) else "-"
        print(f"{t['method']:<28} {t['seed']:>4} {m.get('env_steps', '-'):>10} {cell:>8} "
              f"{m.get('wall_s', '-'):>7}  {status}")  # fmt: skip
    if args.resume:
        print("(a trial finished before this --resume shows how it ended; it did not run again)")
    print(f"\n{len(specs)} trials, {failed} failed; run directories in {runs}; "
          f"Tune experiment in {exp}", flush=True)  # fmt: skip
    ray.shutdown()
    return failed


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m training.sweep",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--configs",
        nargs="+",
        default=[str(CONFIGS / f"{m}.yml") for m in METHODS],
        help="config files, one method each (default: " + ", ".join(METHODS) + ")",
    )
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    p.add_argument("--env", default="RMPBalance-v0")
    p.add_argument("--timesteps", type=int, default=None, help="override n_timesteps")
    p.add_argument("--n-envs", type=int, default=None, help="override n_envs")
    p.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="as training.train's"
    )
    p.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="KEY=V1,V2",
        help="a grid axis over a config entry; several make their product",
    )
    p.add_argument("--runs", default="runs/seeds", help="where the run directories go")
    p.add_argument("--storage", default=None, help="Tune's storage (default: <runs>/_tune)")
    p.add_argument("--name", default="sweep", help="the Tune experiment's name")
    p.add_argument("--resume", action="store_true", help="restore the Tune experiment")
    p.add_argument("--address", default=None, help="an existing Ray cluster (auto, or HOST:PORT)")
    p.add_argument(
        "--num-cpus", type=int, default=None, help="local Ray's CPUs (default: all cores)"
    )
    p.add_argument("--cpus-per-trial", type=float, default=1)
    p.add_argument("--torch-threads", type=int, default=1)
    p.add_argument("--max-concurrent", type=int, default=None)
    p.add_argument("--max-failures", type=int, default=0, help="retries of a failed trial")
    p.add_argument(
        "--verbose",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="Tune's progress and the trials' output (default: on)",
    )
    return p


def main(argv: list[str] | None = None) -> None:
    # The functions Tune pickles (the trainable, the trial names) are taken from the
    # module ``training.sweep``, not from ``__main__`` (which ``python -m`` runs and which
    # Ray would ship by value): the workers import them by name.
    from training import sweep as module

    args = module.parser().parse_args(sys.argv[1:] if argv is None else argv)
    sys.exit(1 if module.sweep(args) else 0)


if __name__ == "__main__":
    main()
