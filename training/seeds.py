"""Statistics over seeds (issue 9, section 5), in the manner of rliable.

    python -m training.seeds evaluate --runs runs/seeds --episodes 200   # scores.json
    python -m training.seeds evaluate --runs runs/new --keep             # one method anew
    python -m training.seeds report                                      # from scores.json
    python -m training.seeds ship --runs runs/seeds                      # the median seeds

``evaluate`` runs every trained seed of every learned method (run directories
``<runs>/<method>_seed<k>`` written by ``training.train``) and the three Theorem 1 variants on
the benchmark's conditions, on the benchmark's seeded episodes (``training.benchmark``), and
keeps the per-seed scores in ``results/data/seeds/scores.json``: the success rate and the mean
return per 1000 steps of each (method, seed, condition). A controller has no training seed:
its "runs" are ``--blocks`` disjoint blocks of the same episodes, so that its spread is the
spread over episode samples. ``--keep`` keeps the learned methods of the existing
``scores.json`` that ``--runs`` does not hold (each with the command that evaluated it),
so that retraining one method does not need the others' run directories; it refuses a file
of other episodes (conditions, their overrides, the episode count or the seed).

``report`` reads that file alone (the main job runs it, it trains and evaluates nothing) and
writes ``results/seeds/seeds.md`` and ``performance_profile.png``:

- the interquartile mean (IQM) over runs × conditions of success and of normalised return,
  with stratified bootstrap 95 % intervals (``rliable.library.get_interval_estimates``);
- per condition, the probability of improvement of each learned method over tuned
  Theorem 1 and over robust Theorem 1 (``rliable.metrics.probability_of_improvement``:
  P(X > Y) + ½ P(X = Y) over the runs of each), with a bootstrap 95 % interval;
- a performance profile (the fraction of runs × conditions whose success exceeds τ).

``ship`` copies each method's median seed (by mean success over the conditions; the lower
middle one of an even count) to the package's ``rmp_gym/data/policies/<method>.*``: the
median, not the best.
"""

from __future__ import annotations

import argparse
import json
import re
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from training.common import ROOT as TRAINING

RESULTS = TRAINING.parent / "results" / "seeds"
#: The per-seed scores: an input of ``report`` (written by ``evaluate``), kept apart from
#: the outputs in ``results/data/``.
SCORES = TRAINING.parent / "results" / "data" / "seeds" / "scores.json"
BASELINE = "theorem1_tuned"
#: The controllers each learned method's probability of improvement is reported over:
#: tuned Theorem 1 (issue 9's baseline) and the robust gains, the best variant under noise.
BASELINES = (BASELINE, "theorem1_robust")
RUN_DIR = re.compile(r"^(?P<method>.+)_seed(?P<seed>\d+)$")


def seed_runs(root: Path) -> dict[str, dict[int, Path]]:
    """``{method: {seed: run_dir}}`` of the finished runs under ``root``."""
    out: dict[str, dict[int, Path]] = {}
    for d in sorted(root.iterdir()) if root.exists() else []:
        m = RUN_DIR.match(d.name)
        if m and (d / "model.zip").exists():
            out.setdefault(m["method"], {})[int(m["seed"])] = d
    return out


def env_overrides(run_dir: Path) -> dict[str, Any]:
    """The options a policy acts through (the residual expert and its gains), from the
    run's config; not its training distribution."""
    cfg = yaml.safe_load((run_dir / "config.yml").read_text())["config"]
    kw = cfg.get("env_kwargs") or {}
    return {k: kw[k] for k in ("residual", "gains") if k in kw}


def run_policy(run_dir: Path) -> Any:
    """A run's policy on raw observations: its data-only statistics (``vecnormalize.npz``),
    or, for a run older than them, its own ``vecnormalize.pkl`` (a file this machine made)."""
    from rmp_gym.policies import from_files

    npz = run_dir / "vecnormalize.npz"
    if npz.exists():
        return from_files(run_dir / "model.zip", npz)
    return from_files(run_dir / "model.zip", run_dir / "vecnormalize.pkl", allow_pickle=True)


def evaluate(args: argparse.Namespace) -> dict[str, Any]:
    from rmp_gym.conditions import CONDITIONS
    from rmp_gym.evaluation import run_episodes
    from training.benchmark import expert_variants

    conditions = list(CONDITIONS)
    runs = seed_runs(Path(args.runs))
    command = "python -m training.seeds evaluate " + " ".join(args.argv)
    scores: dict[str, Any] = {
        "conditions": conditions,
        "episodes": args.episodes,
        "seed": args.seed,
        "overrides": {c: CONDITIONS[c][1] for c in conditions},
        "command": command,
        "methods": {},
    }
    if args.keep and SCORES.exists():
        # Learned methods of an earlier evaluation that --runs does not hold, kept if it
        # ran the same episodes: the same conditions (names and overrides), episode count
        # and seed (a file from before those fields were kept was made with the default
        # seed, 0). The controllers are evaluated anew.
        old = json.loads(SCORES.read_text())
        same = (
            old["conditions"] == conditions
            and old["episodes"] == args.episodes
            and old.get("seed", 0) == args.seed
            and old.get("overrides", scores["overrides"]) == scores["overrides"]
        )
        if not same:
            raise ValueError(
                f"--keep: {SCORES} ran other episodes (conditions, overrides, count or seed)"
            )
        for m, v in old["methods"].items():
            if v["kind"] == "learned" and m not in runs:
                scores["methods"][m] = {"command": old["command"], **v}

    def score(policy: Any, overrides: dict[str, Any], cond: str) -> tuple[np.ndarray, np.ndarray]:
        _, over, paper = CONDITIONS[cond]
        n = 1 if paper else args.episodes
        ep, _ = run_episodes(policy, {**over, **overrides}, n, args.seed, paper, args.threads)
        return ep.success.astype(float), ep.ret / 1000.0

    for method, seeds in runs.items():
        # Run keys are strings, as in the file (JSON's keys are).
        rows: dict[str, dict[str, dict[str, float]]] = {}
        for seed, run_dir in sorted(seeds.items()):
            pol = run_policy(run_dir)
            over = env_overrides(run_dir)
            row = rows[str(seed)] = {}
            for cond in conditions:
                s, r = score(pol, over, cond)
                row[cond] = {"success": float(s.mean()), "return": float(r.mean())}
            print(method, seed, {c: row[c]["success"] for c in conditions}, flush=True)
        scores["methods"][method] = {"kind": "learned", "command": command, "runs": rows}
    for name, pol in expert_variants().items():
        rows = {str(b): {} for b in range(args.blocks)}
        for cond in conditions:
            s, r = score(pol, {}, cond)
            # Disjoint blocks of the episodes (the one paper_start episode in every block).
            parts = np.array_split(np.arange(len(s)), args.blocks) if len(s) > 1 else None
            for b in range(args.blocks):
                idx = parts[b] if parts is not None else np.arange(1)
                rows[str(b)][cond] = {
                    "success": float(s[idx].mean()),
                    "return": float(r[idx].mean()),
                }
        scores["methods"][name] = {"kind": "controller", "command": command, "runs": rows}
    RESULTS.mkdir(parents=True, exist_ok=True)
    SCORES.write_text(json.dumps(scores, indent=1))
    return scores


def matrices(scores: dict[str, Any], key: str) -> dict[str, np.ndarray]:
    """``{method: array (runs, conditions)}`` of ``key`` (``success`` or ``return``)."""
    conds = scores["conditions"]
    out = {}
    for method, m in scores["methods"].items():
        runs = [m["runs"][k] for k in sorted(m["runs"], key=int)]
        out[method] = np.array([[r[c][key] for c in conds] for r in runs])
    return out


def median_seed(scores: dict[str, Any], method: str) -> int:
    """The seed whose mean success over the conditions is the median (lower middle)."""
    runs = scores["methods"][method]["runs"]
    means = sorted((np.mean([v["success"] for v in r.values()]), int(k)) for k, r in runs.items())
    return means[(len(means) - 1) // 2][1]


def report(reps: int = 2000) -> str:
    # rliable hands arch's bootstrap a RandomState, which arch 7 deprecates (a FutureWarning
    # per call): the draws are still seeded and repeatable.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        return _report(reps)


def _report(reps: int) -> str:
    from rliable import library as rly
    from rliable import metrics

    if not SCORES.exists():
        return f"no {SCORES}: run `python -m training.seeds evaluate` after training seeds"
    scores = json.loads(SCORES.read_text())
    conds = scores["conditions"]
    success, ret = matrices(scores, "success"), matrices(scores, "return")
    rng = np.random.RandomState(0)
    # rliable's StratifiedBootstrap.update_indices draws from NumPy's global generator,
    # not from random_state (rliable 1.2): seed it too, so that the main job rebuilds the
    # same intervals from the same scores.
    np.random.seed(0)  # noqa: NPY002

    def iqm(x: np.ndarray) -> np.ndarray:
        return np.array([metrics.aggregate_iqm(x)])

    # Methods kept from an earlier evaluation (``evaluate --keep``), by their command.
    earlier: dict[str, list[str]] = {}
    for m, v in scores["methods"].items():
        if v.get("command", scores["command"]) != scores["command"]:
            earlier.setdefault(v["command"], []).append(m)
    kept = "".join(f", {', '.join(ms)} kept from `{c}`" for c, ms in earlier.items())
    lines = [
        "# Statistics over seeds",
        "",
        f"From `results/data/seeds/scores.json` (`{scores['command']}`{kept}; {scores['episodes']} "
        "seeded episodes per condition, the benchmark's). Runs: a learned method's training "
        "seeds; a controller's disjoint blocks of the same episodes. IQM over runs × conditions "
        f"with stratified bootstrap 95 % intervals ({reps} resamples), as rliable computes them.",
        "",
        "| method | runs | IQM success [95 % CI] | IQM return / 1000 [95 % CI] |",
        "|---|---|---|---|",
    ]
    est_s, ci_s = rly.get_interval_estimates(success, iqm, reps=reps, random_state=rng)
    est_r, ci_r = rly.get_interval_estimates(ret, iqm, reps=reps, random_state=rng)
    for m in success:
        lo, hi = ci_s[m][:, 0]
        rlo, rhi = ci_r[m][:, 0]
        cell = f"{100 * est_s[m][0]:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}]"
        lines.append(
            f"| {m} | {len(success[m])} | {cell} | {est_r[m][0]:.3f} [{rlo:.3f}, {rhi:.3f}] |"
        )
    learned = [m for m, v in scores["methods"].items() if v["kind"] == "learned"]
    for baseline in (b for b in BASELINES if b in success and learned):
        lines += [
            "",
            f"Probability of improvement over {baseline} in success, per condition "
            "(P(X > Y) + ½ P(X = Y) over runs; bootstrap 95 % interval):",
            "",
            "| method | " + " | ".join(conds) + " |",
            "|---|" + "---|" * len(conds),
        ]
        for m in learned:
            cells = []
            for j in range(len(conds)):
                x, y = success[m][:, j : j + 1], success[baseline][:, j : j + 1]
                pair = {"p": [x, y]}
                est, ci = rly.get_interval_estimates(
                    pair,
                    lambda a, b: np.array([metrics.probability_of_improvement(a, b)]),
                    reps=reps,
                    random_state=rng,
                )
                cells.append(f"{est['p'][0]:.2f} [{ci['p'][0, 0]:.2f}, {ci['p'][1, 0]:.2f}]")
            lines.append(f"| {m} | " + " | ".join(cells) + " |")
    lines += ["", "Success per run (rows) and condition (columns):", ""]
    lines += ["| method | run | " + " | ".join(conds) + " |", "|---|---|" + "---|" * len(conds)]
    for m, mat in success.items():
        keys = sorted(scores["methods"][m]["runs"], key=int)
        median = median_seed(scores, m) if m in learned else None
        for k, row in zip(keys, mat, strict=True):
            tag = f"seed {k}" + (" (median, shipped)" if int(k) == median else "")
            tag = tag if m in learned else f"block {k}"
            lines.append(f"| {m} | {tag} | " + " | ".join(f"{100 * v:.1f}" for v in row) + " |")
    text = "\n".join(lines) + "\n"
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / "seeds.md").write_text(text)
    profile_plot(success, RESULTS / "performance_profile.png", reps)
    return text


def profile_figure(success: dict[str, np.ndarray], reps: int) -> Any:
    """The performance profile of each method (``rliable``), with its 95 % band, in the
    method's colour (:func:`training.common.method_colors`); every line is labelled with
    its method, and the legend is built from the lines (not from the list of names, which
    matplotlib would hand to the artists in the order drawn: line, band, line, band…)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from rliable import library as rly
    from rliable import plot_utils

    from training.common import method_colors

    taus = np.linspace(0.0, 1.0, 41)
    profiles, cis = rly.create_performance_profile(success, taus, reps=reps)
    fig, ax = plt.subplots(figsize=(7, 4.8))
    plot_utils.plot_performance_profiles(
        profiles,
        taus,
        performance_profile_cis=cis,
        colors=method_colors(profiles),
        xlabel=r"success rate $\tau$",
        ylabel=r"fraction of runs × conditions" + "\n" + r"with success $> \tau$",
        labelsize="medium",
        ticklabelsize="small",
        ax=ax,
    )
    ax.legend(handles=list(ax.lines), fontsize=8, loc="lower left")
    ax.set_title("Performance profiles over seeds and conditions (95 % CIs)", fontsize=10)
    fig.tight_layout()
    return fig


def profile_plot(success: dict[str, np.ndarray], path: Path, reps: int) -> None:
    import matplotlib.pyplot as plt

    fig = profile_figure(success, reps)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def ship(args: argparse.Namespace) -> None:
    from training.train import ship as ship_run

    scores = json.loads(SCORES.read_text())
    runs = seed_runs(Path(args.runs))
    for method, seeds in runs.items():
        if method not in scores["methods"]:
            continue
        seed = median_seed(scores, method)
        run_dir = seeds[seed]
        meta = yaml.safe_load((run_dir / "config.yml").read_text())
        summary = json.loads((run_dir / "summary.json").read_text())
        summary["median_of_seeds"] = sorted(int(k) for k in scores["methods"][method]["runs"])
        ship_run(run_dir, method, meta, summary)


def main(argv: list[str] | None = None) -> None:
    import sys

    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = p.add_subparsers(dest="what", required=True)
    e = sub.add_parser("evaluate")
    e.add_argument("--runs", default="runs/seeds")
    e.add_argument("--episodes", type=int, default=200)
    e.add_argument("--seed", type=int, default=0)
    e.add_argument("--blocks", type=int, default=5)
    e.add_argument("--threads", type=int, default=1)
    e.add_argument(
        "--keep",
        action="store_true",
        help="keep the learned methods of results/data/seeds/scores.json that --runs does not hold",
    )
    r = sub.add_parser("report")
    r.add_argument("--reps", type=int, default=2000)
    s = sub.add_parser("ship")
    s.add_argument("--runs", default="runs/seeds")
    args = p.parse_args(argv)
    args.argv = argv[1:]
    if args.what == "evaluate":
        evaluate(args)
        print(report())
    elif args.what == "report":
        print(report(args.reps))
    else:
        ship(args)


if __name__ == "__main__":
    main()
