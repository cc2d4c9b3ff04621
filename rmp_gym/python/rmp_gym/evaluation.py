"""Evaluation as a library: policies on the same seeded episodes under named conditions,
the benchmark's metrics with Wilson intervals, and the table.

:func:`evaluate` is what ``python -m training.benchmark`` runs for every row, and it takes
any policy with SB3's ``predict``::

    import rmp_gym
    from rmp_gym import evaluation, policies

    table = evaluation.evaluate(
        {"mine": policies.load("ppo_fast"), "theorem1": rmp_gym.Theorem1Policy},
        "RMPBalance-v0",
        conditions=["nominal", "noise"],
        episodes=200,
    )
    print(table.markdown())
    table.row("mine", "noise")["success"]  # 0.58

**The policy protocol.** A policy is an object with SB3's
``predict(observation, state=None, episode_start=None, deterministic=True)`` that maps a
batch of raw observations ``(N, 32)`` to actions ``(N, 7)`` in the action box (and returns
``(actions, state)``), or a factory ``env -> policy`` (a class such as
:class:`rmp_gym.Theorem1Policy` or :class:`rmp_gym.LQRPolicy`, or any callable without
``predict``), which is called with each condition's vector env, so that an expert maps into
that condition's action box. Deterministic actions are asked for. A policy that acts
through env options (:attr:`rmp_gym.policies.ShippedPolicy.env_options`: a residual policy
loaded with ``expert="env"``) has them merged into every condition's configuration.

**Episodes.** Under each condition, ``episodes`` envs run in one batch, env ``i`` seeded
``seed + i``: every policy meets the same starts, pushes, parameter draws and noise. An
episode ends at its first termination or truncation; nothing autoresets.

**Conditions** are the names of :mod:`rmp_gym.conditions`: ``CONDITIONS`` for
RMPBalance-v0 (``nominal``, ``saturation``, ``pushes``, ``mismatch``, ``noise``,
``paper_start``), ``SWINGUP_CONDITIONS`` for RMPSwingUp-v0 (``swingup_*``).

**Metrics** (:func:`summarize`, one row per policy and condition): ``success`` with its
Wilson 95 % interval (``success_lo``, ``success_hi``; success is ``info["is_success"]`` at an
episode's end), ``fall_rate`` (terminated by a fall), ``limit_rate`` (by any other limit),
``median_settle_s`` (the time after which the tilt stays below 5°, over the episodes that
settle), ``median_final_tilt_deg`` (at the end of the episodes that run to it),
``mean_return``, ``effort`` (``∫‖(f_L − m g, τ_L, u_s)‖² dt``), ``chatter`` (the mean squared
change of the clipped applied action per step) and ``peak_tau`` (the largest ‖τ_L‖, N·m).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from rmp_gym import _rmp_gym, physics
from rmp_gym.conditions import CONDITIONS, SWINGUP_CONDITIONS
from rmp_gym.config import EnvConfig
from rmp_gym.envs import RMPBalanceVectorEnv
from rmp_gym.experts import Theorem1Policy

__all__ = [
    "SETTLE_DEG",
    "Episodes",
    "Policy",
    "Table",
    "ZeroPolicy",
    "by_condition",
    "condition",
    "conditions_of",
    "evaluate",
    "markdown",
    "run_episodes",
    "summarize",
    "wilson",
]

#: Settled: the tilt stays below this (degrees) to the end of the episode.
SETTLE_DEG = 5.0

#: The columns of a row of :func:`summarize`, in the order of ``benchmark.csv``.
COLUMNS = (
    "policy",
    "condition",
    "episodes",
    "success",
    "success_lo",
    "success_hi",
    "fall_rate",
    "limit_rate",
    "median_settle_s",
    "median_final_tilt_deg",
    "mean_return",
    "effort",
    "chatter",
    "peak_tau",
)


class Policy(Protocol):
    """SB3's ``predict``: raw observations ``(N, 32)`` to ``(actions (N, 7), state)``."""

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[Any, Any]: ...


class ZeroPolicy:
    """The zero action: f_L at the middle of its range (≈ m g), no torques or forces."""

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], Any]:
        obs = np.asarray(observation)
        return np.zeros((*obs.shape[:-1], 7), dtype=np.float32), state


def conditions_of(env_id: str) -> dict[str, tuple[str, dict[str, Any], bool]]:
    """The named conditions of an env id: (description, overrides, paper start?) each."""
    if env_id == "RMPBalance-v0":
        return CONDITIONS
    if env_id == "RMPSwingUp-v0":
        return SWINGUP_CONDITIONS
    raise ValueError(f"env_id: {env_id!r} is not one of ['RMPBalance-v0', 'RMPSwingUp-v0']")


def condition(name: str) -> tuple[str, dict[str, Any], bool]:
    """A condition of either task: (description, the complete overrides, paper start?);
    a swing-up condition's overrides are RMPSwingUp-v0's preset with its own merged in."""
    if name in SWINGUP_CONDITIONS:
        desc, overrides, paper = SWINGUP_CONDITIONS[name]
        return desc, EnvConfig.preset("swing_up", overrides).to_dict(), paper
    if name in CONDITIONS:
        return CONDITIONS[name]
    known = [*CONDITIONS, *SWINGUP_CONDITIONS]
    raise ValueError(f"conditions: {name!r} is not one of {known}")


def resolve(policy: Any, env: RMPBalanceVectorEnv) -> Any:
    """A policy, or a factory ``env -> policy``: experts are built per condition so that
    they map into that condition's action box."""
    is_factory = isinstance(policy, type) or not hasattr(policy, "predict")
    return policy(env) if is_factory else policy


def residual_sum(expert: np.ndarray, actions: np.ndarray, scale: float) -> np.ndarray:
    """The residual env's action before clipping, as the core computes it (in float64)."""
    return (expert.astype(np.float64) + scale * actions.astype(np.float64)).astype(np.float32)


@dataclass
class Episodes:
    """Per-episode results of one policy under one condition."""

    success: np.ndarray
    fell: np.ndarray  # terminated because the leg fell (tilt ≥ 90°)
    ended: np.ndarray  # terminated for any reason (fell, leg or mass limit, ...)
    settle_s: np.ndarray
    ret: np.ndarray
    effort: np.ndarray  # ∫‖u − u_hover‖² dt, u_hover = (m g, 0, 0)
    chatter: np.ndarray  # mean ‖a_k − a_{k−1}‖² per step, in action units
    peak_tau: np.ndarray
    reason: np.ndarray
    final_tilt_deg: np.ndarray  # tilt at the last step of an episode that ran to the end


def env_options(policy: Any) -> dict[str, Any]:
    """The env options a policy acts through (merged into each condition's overrides)."""
    return dict(getattr(policy, "env_options", None) or {})


def run_episodes(
    policy: Any,
    overrides: dict[str, Any],
    n: int,
    seed: int,
    paper_start: bool,
    threads: int = 2,
    bar: Any = None,
    record: bool = False,
) -> tuple[Episodes, dict[str, np.ndarray] | None]:
    """Run ``n`` episodes (batched) of ``policy`` under ``overrides`` from seeds
    ``seed + i``; stop each at its first termination or truncation. ``bar`` (a progress
    bar, anything with ``update(k)``) counts ended episodes; ``record`` also returns the
    states and inputs of every step."""
    # A policy that acts through env options (the residual expert) brings them along.
    overrides = {**overrides, **env_options(policy)}
    env = RMPBalanceVectorEnv(num_envs=n, autoreset_mode="disabled", threads=threads, **overrides)
    cfg = env.config
    pol = resolve(policy, env)
    # From the paper's start the generators are only reseeded, as from a seeded reset.
    starts = np.tile(physics.paper_initial_state().to_array(), (n, 1)) if paper_start else None
    obs, _ = env.reset(seed=seed, options=None if starts is None else {"state": starts})
    # Hover: f_L = m g with m = 6 m_p + m_L (Section 3.2.2), no torque or mass force.
    m_g = (6 * cfg["params"]["m_p"] + cfg["params"]["m_l"]) * cfg["params"]["g"]
    dt, steps = cfg["dt"], cfg["max_episode_steps"]
    # With the residual expert on, the env applies Theorem 1's action plus the policy's
    # (scaled): the same sum, computed here for the effort and chatter columns.
    expert = Theorem1Policy(env) if cfg["residual"]["enabled"] else None
    scale = cfg["residual"]["scale"]
    alive = np.ones(n, dtype=bool)
    ret, effort, peak = np.zeros(n), np.zeros(n), np.zeros(n)
    chatter, steps_alive = np.zeros(n), np.zeros(n)
    prev_actions: np.ndarray | None = None
    success, ended_early = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    last_unsettled = np.zeros(n)
    final_tilt = np.full(n, np.nan)
    reason = np.full(n, "", dtype=object)
    trace: dict[str, list[Any]] = {"states": [], "inputs": []} if record else {}
    for k in range(steps):
        actions, _ = pol.predict(obs, deterministic=True)
        actions = np.asarray(actions, dtype=np.float32).reshape(n, 7)
        applied = actions if expert is None else residual_sum(expert(obs), actions, scale)
        u = physics.actions_to_inputs(applied, cfg)
        if record:
            trace["states"].append(env.states().copy())
            trace["inputs"].append(u.copy())
        obs, r, term, trunc, info = env.step(actions)
        actions = applied  # what the env applied: effort and chatter are of it
        ret[alive] += r[alive]
        du = u.copy()
        du[:, 0] -= m_g
        effort[alive] += (du[alive] ** 2).sum(axis=1) * dt
        peak[alive] = np.maximum(peak[alive], np.linalg.norm(u[alive, 1:4], axis=1))
        clipped = np.clip(actions, -1.0, 1.0)
        if prev_actions is not None:
            chatter[alive] += ((clipped - prev_actions)[alive] ** 2).sum(axis=1)
            steps_alive[alive] += 1
        prev_actions = clipped
        t = (k + 1) * dt
        unsettled = info["tilt_deg"] >= SETTLE_DEG
        last_unsettled[alive & unsettled] = t
        ended = alive & (term | trunc)
        success[ended] = info["is_success"][ended]
        to_end = ended & ~term
        final_tilt[to_end] = info["tilt_deg"][to_end]
        ended_early[ended & term] = True
        reason[ended & term] = info["reason"][ended & term]
        alive &= ~ended
        if bar is not None and ended.any():
            bar.update(int(ended.sum()))
        if not alive.any():
            break
    settle = np.where(~ended_early & (last_unsettled < steps * dt), last_unsettled, np.nan)
    rec = None
    if record:
        rec = {key: np.stack(v) for key, v in trace.items()}
        rec["t"] = np.arange(len(rec["states"])) * dt
    fell = reason == "fell"
    chatter = chatter / np.maximum(steps_alive, 1)
    episodes = Episodes(
        success, fell, ended_early, settle, ret, effort, chatter, peak, reason, final_tilt
    )
    return episodes, rec


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score 95 % interval of a binomial proportion ``k / n``."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def summarize(name: str, cond: str, ep: Episodes) -> dict[str, Any]:
    """One row of the table: the metrics (see the module) of ``ep``."""
    n = len(ep.success)
    k = int(ep.success.sum())
    lo, hi = wilson(k, n)
    settle = ep.settle_s[~np.isnan(ep.settle_s)]
    final_tilt = ep.final_tilt_deg[~np.isnan(ep.final_tilt_deg)]
    return {
        "policy": name,
        "condition": cond,
        "episodes": n,
        "success": k / n,
        "success_lo": lo,
        "success_hi": hi,
        "fall_rate": float(ep.fell.mean()),
        "limit_rate": float((ep.ended & ~ep.fell).mean()),
        "median_settle_s": float(np.median(settle)) if len(settle) else math.nan,
        "median_final_tilt_deg": float(np.median(final_tilt)) if len(final_tilt) else math.nan,
        "mean_return": float(ep.ret.mean()),
        "effort": float(ep.effort.mean()),
        "chatter": float(ep.chatter.mean()),
        "peak_tau": float(ep.peak_tau.max()),
    }


def markdown(rows: Iterable[Mapping[str, Any]]) -> str:
    """The rows as the benchmark's markdown table."""
    head = (
        "| condition | policy | success (95 % CI) | falls | limits | median settle (s) "
        "| median final tilt (°) | mean return | effort | chatter | peak ‖τ_L‖ (N·m) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = []
    for r in rows:
        settle = "—" if math.isnan(r["median_settle_s"]) else f"{r['median_settle_s']:.2f}"
        tilt = r["median_final_tilt_deg"]
        final = "—" if math.isnan(tilt) else f"{tilt:.3f}"
        lines.append(
            f"| {r['condition']} | {r['policy']} | {100 * r['success']:.1f} % "
            f"[{100 * r['success_lo']:.1f}, {100 * r['success_hi']:.1f}] | "
            f"{100 * r['fall_rate']:.1f} % | {100 * r['limit_rate']:.1f} % | {settle} | "
            f"{final} | {r['mean_return']:.1f} | "
            f"{r['effort']:.1f} | {r['chatter']:.4f} | {r['peak_tau']:.2f} |"
        )
    return head + "\n".join(lines) + "\n"


def by_condition(rows: Iterable[Mapping[str, Any]]) -> str:
    """The rows as one markdown table of policies against conditions, each cell the
    success in % with its Wilson 95 % interval and the mean effort: the comparison at a
    glance (in the order the rows come)."""
    rows = list(rows)
    conds = list(dict.fromkeys(r["condition"] for r in rows))
    names = list(dict.fromkeys(r["policy"] for r in rows))
    cell = {(r["policy"], r["condition"]): r for r in rows}
    lines = [
        "| policy | " + " | ".join(conds) + " |",
        "|---|" + "---|" * len(conds),
    ]
    for name in names:
        cells = []
        for c in conds:
            r = cell.get((name, c))
            cells.append(
                "—"
                if r is None
                else f"{100 * r['success']:.1f} [{100 * r['success_lo']:.1f}, "
                f"{100 * r['success_hi']:.1f}] · {r['effort']:.1f}"
            )
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


class Table(list[dict[str, Any]]):
    """The rows of an evaluation (:func:`summarize`'s dicts), one per condition and
    policy, conditions outermost."""

    def row(self, policy: str, condition: str) -> dict[str, Any]:
        """The row of ``policy`` under ``condition`` (``KeyError`` if there is none)."""
        for r in self:
            if r["policy"] == policy and r["condition"] == condition:
                return r
        raise KeyError((policy, condition))

    def markdown(self) -> str:
        """The table in markdown, as ``results/benchmark.md`` prints it."""
        return markdown(self)

    def by_condition(self) -> str:
        """Policies against conditions in one markdown table (:func:`by_condition`)."""
        return by_condition(self)

    def to_csv(self, path: str | Path) -> None:
        """The rows as CSV, the columns of ``results/benchmark.csv``."""
        with open(path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=COLUMNS)
            w.writeheader()
            w.writerows(self)


def _name_of(policy: Any) -> str:
    name = getattr(policy, "name", None)
    if isinstance(name, str) and name:
        return name
    return policy.__name__ if isinstance(policy, type) else type(policy).__name__


def evaluate(
    policy: Any,
    env_id: str = "RMPBalance-v0",
    *,
    conditions: Sequence[str] | None = None,
    episodes: int = 200,
    seed: int = 0,
    threads: int = 2,
    progress: bool | Callable[[int], Any] = False,
) -> Table:
    """Evaluate a policy, or a ``{name: policy}`` mapping of several, on ``env_id``'s
    ``conditions`` (by default all of them, see :func:`conditions_of`), ``episodes``
    seeded episodes each, env ``i`` seeded ``seed + i`` for every policy alike.

    :param policy: a policy or a factory ``env -> policy`` (see the module), or a mapping
        of names to them; a single one is named by its ``name`` attribute or its type.
    :param env_id: ``"RMPBalance-v0"`` or ``"RMPSwingUp-v0"``.
    :param conditions: names of the env id's conditions.
    :param episodes: per policy and condition, at most ``rmp_gym.MAX_ENVS`` (one batch).
    :param seed: the first episode's seed.
    :param threads: the batch's threads (the results do not depend on it).
    :param progress: a progress bar over the episodes (``True``: tqdm's, which the
        ``train`` extra installs), or a callable given each count of ended episodes.
    :returns: a :class:`Table`, one row per condition and policy.
    :raises ValueError: an unknown env id or condition, or a bad count, naming it.
    """
    known = conditions_of(env_id)
    names = list(known) if conditions is None else list(conditions)
    for c in names:
        if not isinstance(c, str) or c not in known:
            raise ValueError(f"conditions: {c!r} is not a condition of {env_id}: {list(known)}")
    for field, value, top in (
        ("episodes", episodes, _rmp_gym.MAX_ENVS),
        ("threads", threads, _rmp_gym.MAX_THREADS),
    ):
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= top:
            raise ValueError(f"{field}: expected an int in [1, {top}], got {value!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= 2**64 - episodes:
        raise ValueError(f"seed: expected an int in [0, 2⁶⁴ − episodes], got {seed!r}")
    pols = dict(policy) if isinstance(policy, Mapping) else {_name_of(policy): policy}
    bar: Any = None
    if progress is True:
        from tqdm import tqdm

        bar = tqdm(total=len(names) * len(pols) * episodes, unit="episode")
    elif callable(progress):
        bar = SimpleNamespace(update=progress)
    rows = Table()
    try:
        for c in names:
            _, overrides, paper = condition(c)
            for name, pol in pols.items():
                ep, _ = run_episodes(pol, overrides, episodes, seed, paper, threads, bar)
                rows.append(summarize(name, c, ep))
    finally:
        if progress is True:
            bar.close()
    return rows
