"""Learned vs Lyapunov: evaluate policies on the same seeded episodes under conditions.

    python -m training.benchmark                       # shipped PPO vs Theorem 1, all conditions
    python -m training.benchmark --episodes 20 --out results/quick
    python -m training.benchmark --model my_ppo.zip --vecnormalize my_vecnorm.npz
    python -m training.benchmark --conditions swingup_nominal swingup_pushes  # RMPSwingUp-v0
    python -m training.benchmark --policies lqr theorem1_paper --out /tmp/quick  # some only

The ``swingup_*`` conditions run RMPSwingUp-v0 (its preset, with the condition's
overrides) with its own policies: its PPO policy (``--swingup-model``; by default the
shipped ``rmp_gym/data/policies/ppo_rmpswingup.zip``), ``theorem1_swingup`` (Theorem 1 with the
task's default gains), ``lqr_swingup`` (``rmp_gym.LQRPolicy`` on its box) and ``zero``.

Every policy meets the same start states, pushes, parameter draws and noise (env ``i`` of a
condition is seeded ``seed + i`` for all of them). Writes ``benchmark.md`` (table),
``benchmark.csv`` (summary), ``controllers.md`` (policies against conditions: success
and effort), ``episodes.csv`` (per episode), ``time_plots.png`` (the
paper's quantities from the paper's start, for the policies of ``TIME_PLOT_POLICIES``)
and ``envelope.png`` (success rate against push magnitude).
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from tqdm import tqdm

from rmp_gym import EnvConfig, LQRPolicy, MPPIPolicy, Theorem1Policy
from rmp_gym import policies as policies_data
from rmp_gym.conditions import CONDITIONS, SWINGUP_CONDITIONS, push_envelope_condition
from rmp_gym.evaluation import (
    SETTLE_DEG,
    ZeroPolicy,
    by_condition,
    condition,
    markdown,
    run_episodes,
    summarize,
)
from rmp_gym.policies import ShippedPolicy
from training.common import (
    SHIPPED_MODEL,
    SHIPPED_SWINGUP_MODEL,
    SHIPPED_SWINGUP_VECNORM,
    SHIPPED_VECNORM,
    method_colors,
)

TUNED_GAINS = policies_data.TUNED_GAINS  # package data: rmp_gym.policies.theorem1_tuned_gains()
ROBUST_GAINS = policies_data.ROBUST_GAINS  # package data: rmp_gym.policies.theorem1_robust_gains()


def tuned_gains(path: Path = TUNED_GAINS) -> dict[str, Any] | None:
    """The gains of a tuning record (by default ``theorem1_tuned``); ``None`` if absent."""
    if not path.exists():
        return None
    return yaml.safe_load(path.read_text())["gains"]


def expert_variants() -> dict[str, Any]:
    """Theorem 1's variants, as factories ``env -> policy`` (each maps into its
    condition's action box): the paper's gains, and the tuned and robust gains where
    their records exist."""
    variants: dict[str, Any] = {"theorem1_paper": Theorem1Policy}
    for name, path in (("theorem1_tuned", TUNED_GAINS), ("theorem1_robust", ROBUST_GAINS)):
        gains = tuned_gains(path)
        if gains is not None:
            variants[name] = lambda env, g=gains: Theorem1Policy(env, gains=g)
    return variants


def learned_policy(
    given: str | None,
    given_vn: str | None,
    shipped: Path,
    shipped_vn: Path,
    allow_pickle: bool,
    env_id: str = "RMPBalance-v0",
) -> ShippedPolicy | None:
    """A user's model (``given``, with its statistics ``given_vn``), or else the shipped
    one, whose files are checked against their SHA-256 digests; ``None`` if absent."""
    model = Path(given) if given else shipped
    if not model.exists():
        print(f"note: no PPO model at {model}; benchmarking the controllers only")
        return None
    if given:
        return policies_data.from_files(model, given_vn, env_id=env_id, allow_pickle=allow_pickle)
    return policies_data.from_files(model, shipped_vn, env_id=env_id, check_digest=True)


#: Learned methods shipped beside ``ppo_rmpbalance`` (issue 9), each with its own row
#: where ``rmp_gym/data/policies/<name>.zip`` exists (``training.train --ship <name>``).
SHIPPED_METHODS = ("ppo_fast", "ppo_robust", "ppo_residual", "sac")
#: The policies of ``time_plots.png``: the paper's controller, the two tuned ones, and
#: the learned policies that balance from the paper's start (SAC does not).
TIME_PLOT_POLICIES = (
    "theorem1_paper",
    "theorem1_tuned",
    "theorem1_robust",
    "ppo_robust",
    "ppo_residual",
)


def shipped_method(name: str) -> ShippedPolicy:
    """The shipped policy ``name`` (its files checked against their digests), acting
    through the env options its card records (``expert="env"``: the residual expert and
    its gains, :attr:`~rmp_gym.policies.ShippedPolicy.env_options`), not through its
    training distribution."""
    base = SHIPPED_MODEL.parent
    own = policies_data.from_files(
        base / f"{name}.zip", base / f"{name}_vecnormalize.npz", check_digest=True
    )
    card = yaml.safe_load((base / f"{name}.yml").read_text())
    return ShippedPolicy(name, own.model, own.normalizer, card, expert="env")


def make_policies(args: argparse.Namespace) -> dict[str, Any]:
    policies: dict[str, Any] = {}
    ppo = learned_policy(
        args.model, args.vecnormalize, SHIPPED_MODEL, SHIPPED_VECNORM, args.allow_pickle
    )
    if ppo is not None:
        policies["ppo"] = ppo
    if not args.model:
        for name in SHIPPED_METHODS:
            if (SHIPPED_MODEL.parent / f"{name}.zip").exists():
                policies[name] = shipped_method(name)
    policies |= expert_variants()  # built per condition, see resolve()
    # LQR about the upright with the reward's weights (issue 24), built per condition too.
    policies["lqr"] = LQRPolicy
    # MPPI on the nominal model (issue 24), its rollouts on the benchmark's threads.
    policies["mppi"] = lambda env: MPPIPolicy(env, threads=args.threads)
    policies["zero"] = ZeroPolicy()
    return policies


#: Policies that plan at every control step: a few hundred control steps per second
#: where the others take thousands of envs at once (`results/mppi_speed.md`). Each runs
#: the first ``--planner-episodes`` seeds of a condition, and not the push envelope.
PLANNERS = ("mppi",)


def episodes_of(name: str, n: int, args: argparse.Namespace) -> int:
    """The episodes ``name`` runs where the others run ``n``."""
    return min(n, args.planner_episodes) if name in PLANNERS else n


def make_swingup_policies(args: argparse.Namespace) -> dict[str, Any]:
    """RMPSwingUp-v0's policies: its PPO policy (if there is one), Theorem 1 with the
    task's gains, LQR, and the zero action."""
    policies: dict[str, Any] = {}
    ppo = learned_policy(
        args.swingup_model,
        args.swingup_vecnormalize,
        SHIPPED_SWINGUP_MODEL,
        SHIPPED_SWINGUP_VECNORM,
        args.allow_pickle,
        env_id="RMPSwingUp-v0",
    )
    if ppo is not None:
        policies["ppo_swingup"] = ppo
    policies["theorem1_swingup"] = Theorem1Policy
    # LQR about the upright with the reward's weights (issue 24), on the swing-up's box.
    policies["lqr_swingup"] = LQRPolicy
    policies["zero"] = ZeroPolicy()
    return policies


def time_plots(records: dict[str, dict[str, np.ndarray]], cfg: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rho_e, s_e = cfg["targets"]["rho_e"], np.asarray(cfg["targets"]["s_e"])
    fig, axes = plt.subplots(4, 2, figsize=(12, 12), sharex=True)
    panels: list[tuple[str, Any]] = [
        ("ρ − ρ_e (m)  [Fig. 5]", lambda x, u: x[:, 0] - rho_e),
        ("tilt Φ (deg, log scale)  [Fig. 6]", None),
        ("ρ̇ (m/s)  [Fig. 7]", lambda x, u: x[:, 1]),
        ("Ω_L (rad/s)  [Fig. 8]", lambda x, u: x[:, 11:14]),
        ("Ω_P (rad/s)  [Fig. 9]", None),
        ("s − s_e (m)  [Fig. 10]", lambda x, u: x[:, 26:29] - s_e),
        ("τ_L (N·m)  [Fig. 11]", lambda x, u: u[:, 1:4]),
        ("f_L (N)", lambda x, u: u[:, 0]),
    ]
    # One colour per policy (the same as in every other plot), one line style per
    # component (1, 2, 3).
    dashes = ["-", "--", ":"]
    colors = method_colors(records)
    for ax, (title, f) in zip(axes.flat, panels, strict=True):
        for name, rec in records.items():
            x, u, t = rec["states"][:, 0, :], rec["inputs"][:, 0, :], rec["t"]
            if title.startswith("tilt"):
                # On a log scale, floored at 1e-4°: the settled tilts differ by decades.
                y = np.degrees(np.arctan2(np.hypot(x[:, 8], x[:, 9]), -x[:, 10]))
                y = np.maximum(y, 1e-4)
                ax.set_yscale("log")
            elif title.startswith("Ω_P"):
                r_pl = x[:, 14:23].reshape(-1, 3, 3)
                y = x[:, 23:26] + np.einsum("nji,nj->ni", r_pl, x[:, 11:14])
            else:
                y = f(x, u)
            y = np.atleast_2d(y.T).T if y.ndim == 1 else y
            for j in range(y.shape[1]):
                ax.plot(
                    t,
                    y[:, j],
                    dashes[j],
                    color=colors[name],
                    lw=1.2,
                    label=f"{name}" if j == 0 else None,
                )
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
    axes[0, 1].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle(
        "From the paper's start: colours = policies; components 1, 2, 3 solid, dashed, dotted"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def envelope_plot(env_rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    colors = method_colors(r["policy"] for r in env_rows)
    for name, color in colors.items():
        rows = [r for r in env_rows if r["policy"] == name]
        m = [r["magnitude"] for r in rows]
        s = np.array([r["success"] for r in rows])
        lo = np.array([r["success_lo"] for r in rows])
        hi = np.array([r["success_hi"] for r in rows])
        ax.plot(m, 100 * s, "o-", color=color, label=name)
        ax.fill_between(m, 100 * lo, 100 * hi, color=color, alpha=0.15)
    ax.set_xlabel("push impulse (N·s), 0.5 % chance per step")
    ax.set_ylabel("success rate (%)")
    ax.set_title("Balance envelope")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> list[dict[str, Any]]:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--episodes", type=int, default=200, help="episodes per policy and condition")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--conditions",
        nargs="*",
        default=[*CONDITIONS, *SWINGUP_CONDITIONS],
        choices=[*CONDITIONS, *SWINGUP_CONDITIONS],
    )
    p.add_argument(
        "--model", default=None, help="an SB3 PPO or SAC .zip (default: the shipped PPO)"
    )
    p.add_argument(
        "--vecnormalize",
        default=None,
        help="its VecNormalize statistics, if any: a data-only .npz, or a .pkl with --allow-pickle",
    )
    p.add_argument(
        "--allow-pickle",
        action="store_true",
        help="read a VecNormalize .pkl: a pickle runs any code it carries; only for your own files",
    )
    p.add_argument("--swingup-model", default=None, help="an RMPSwingUp-v0 PPO .zip")
    p.add_argument(
        "--swingup-vecnormalize", default=None, help="its VecNormalize statistics (.npz)"
    )
    p.add_argument(
        "--policies",
        nargs="*",
        default=None,
        help="benchmark only these policies (names as in the table; default: all)",
    )
    p.add_argument(
        "--planner-episodes",
        type=int,
        default=40,
        help=f"episodes per condition of the planners {list(PLANNERS)} (the first seeds)",
    )
    p.add_argument("--envelope", nargs="*", type=float, default=[0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    p.add_argument("--envelope-episodes", type=int, default=None)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument(
        "--torch-threads",
        type=int,
        default=1,
        help="PyTorch threads of the policies (1: more only slow small batches down on a "
        "shared machine: 35 s against ~14 min for this benchmark under load)",
    )
    p.add_argument("--out", default="results")
    p.add_argument("--no-plots", action="store_true")
    args = p.parse_args(argv)
    import torch

    torch.set_num_threads(args.torch_threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    policies = make_policies(args)
    swingup_policies = (
        make_swingup_policies(args) if set(args.conditions) & set(SWINGUP_CONDITIONS) else {}
    )

    if args.policies is not None:
        policies = {k: v for k, v in policies.items() if k in args.policies}
        swingup_policies = {k: v for k, v in swingup_policies.items() if k in args.policies}

    def policies_for(cond: str) -> dict[str, Any]:
        return swingup_policies if cond in SWINGUP_CONDITIONS else policies

    env_eps = args.envelope_episodes or max(1, args.episodes // 2)
    enveloped = {k: v for k, v in policies.items() if k not in PLANNERS}
    total = sum(
        episodes_of(name, 1 if condition(c)[2] else args.episodes, args)
        for c in args.conditions
        for name in policies_for(c)
    ) + len(args.envelope) * env_eps * len(enveloped)
    rows, ep_rows, env_rows = [], [], []
    t0 = time.perf_counter()
    with tqdm(total=total, unit="ep", desc="benchmark") as bar:
        for cond in args.conditions:
            _, overrides, paper = condition(cond)
            for name, pol in policies_for(cond).items():
                n = episodes_of(name, 1 if paper else args.episodes, args)
                ep, _ = run_episodes(pol, overrides, n, args.seed, paper, args.threads, bar)
                rows.append(summarize(name, cond, ep))
                for i in range(n):
                    ep_rows.append(
                        {
                            "condition": cond,
                            "policy": name,
                            "episode": i,
                            "seed": args.seed + i,
                            "success": bool(ep.success[i]),
                            "terminated": bool(ep.ended[i]),
                            "reason": ep.reason[i],
                            "settle_s": ep.settle_s[i],
                            "final_tilt_deg": ep.final_tilt_deg[i],
                            "return": ep.ret[i],
                            "effort": ep.effort[i],
                            "chatter": ep.chatter[i],
                            "peak_tau": ep.peak_tau[i],
                        }
                    )
        for mag in args.envelope:
            for name, pol in enveloped.items():
                ep, _ = run_episodes(
                    pol,
                    push_envelope_condition(mag),
                    env_eps,
                    args.seed + 50_000,
                    False,
                    args.threads,
                    bar,
                )
                r = summarize(name, f"push {mag:g} N·s", ep)
                r["magnitude"] = mag
                env_rows.append(r)
    wall = time.perf_counter() - t0
    table = markdown(rows)
    notes = "".join(f"- **{c}**: {condition(c)[0]}\n" for c in args.conditions)
    planners = [k for k in policies if k in PLANNERS]
    if planners:
        first = episodes_of(planners[0], args.episodes, args)
        notes += (
            f"- **{', '.join(planners)}**: the first {first}"
            " seeds of each condition (a plan per control step: `results/mppi_speed.md`), "
            "not the envelope\n"
        )
    succ = EnvConfig().success
    (out / "benchmark.md").write_text(
        f"{table}\nConditions ({args.episodes} seeded episodes each, seeds {args.seed}+i; "
        f"paper_start is one deterministic episode):\n{notes}\nSuccess: at the end of the "
        f"episode, tilt ≤ {succ['tilt_deg']}°, ‖Ω_L‖ ≤ {succ['omega_l']} rad/s and "
        f"|ρ − ρ_e| ≤ {succ['rho_error']} m; "
        f"falls: terminated by tilt ≥ 90° (never in RMPSwingUp-v0, which has no fall; "
        f"its episodes are {EnvConfig.preset('swing_up').max_episode_steps} steps); "
        f"limits: terminated by the leg-length, proof-mass or rate limits; settle: tilt "
        f"below {SETTLE_DEG}° for good (episodes that did not terminate); "
        f"effort: ∫‖(f_L − m g, τ_L, u_s)‖² dt (N², N²m², N²: distance from hovering); "
        f"chatter: mean ‖a_k − a_{{k−1}}‖² per step of the clipped action.\n"
        f"\nBalance envelope ({env_eps} episodes per point):\n\n{markdown(env_rows)}"
    )
    tasks = [
        ("RMPBalance-v0", [r for r in rows if r["condition"] in CONDITIONS]),
        ("RMPSwingUp-v0", [r for r in rows if r["condition"] in SWINGUP_CONDITIONS]),
    ]
    (out / "controllers.md").write_text(
        "# Every controller and learned policy, per condition\n\n"
        "Success in % [Wilson 95 %] · mean effort ∫‖(f_L − m g, τ_L, u_s)‖² dt, on the same "
        f"{args.episodes} seeded episodes per condition and policy"
        + (
            f" ({', '.join(planners)}: the first {episodes_of(planners[0], args.episodes, args)})"
            if planners
            else ""
        )
        + " (`python -m training.benchmark`; every metric: `benchmark.md`; the cost of "
        "each per control step: `controller_cost.md`, and MPPI's: `mppi_speed.md`).\n"
        + "".join(f"\n## {task}\n\n{by_condition(r)}" for task, r in tasks if r)
    )
    with open(out / "benchmark.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
        w.writerows({k: r[k] for k in rows[0]} for r in env_rows)
    with open(out / "episodes.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(ep_rows[0]))
        w.writeheader()
        w.writerows(ep_rows)
    if not args.no_plots:
        records = {}
        for name in TIME_PLOT_POLICIES:
            if name in policies:
                _, rec = run_episodes(policies[name], {}, 1, args.seed, True, 1, record=True)
                assert rec is not None  # record=True
                records[name] = rec
        time_plots(records, EnvConfig().to_dict(), out / "time_plots.png")
        envelope_plot(env_rows, out / "envelope.png")
    print(table)
    print(f"{len(ep_rows) + len(env_rows) * env_eps} episodes in {wall:.0f} s -> {out}/")
    return rows


if __name__ == "__main__":
    main()
