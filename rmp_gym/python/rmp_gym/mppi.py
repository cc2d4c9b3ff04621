"""Sampling model-predictive control (MPPI) on the batched core: the planning baseline.

:class:`MPPIPolicy` plans every control step by rolling ``samples`` action sequences of
``horizon`` steps out on the task's nominal model, in Rust, with the GIL released, and
applies the first action of their cost-weighted mean (``rmp_core::mpc``). It has the
interface of :class:`rmp_gym.Theorem1Policy`::

    from rmp_gym import MPPIPolicy, RMPBalanceVectorEnv
    env = RMPBalanceVectorEnv(num_envs=4)
    policy = MPPIPolicy(env, seed=0)
    obs, _ = env.reset(seed=0)
    obs, *_ = env.step(policy(obs))

Unlike Theorem 1 and LQR it has memory: the mean sequence of each env, warm-started from
the last step's. SB3's ``predict(obs, episode_start=...)`` (as ``evaluate_policy`` calls
it) starts a row's plan afresh where a new episode begins; :meth:`MPPIPolicy.reset` does
it by hand. The default terminal cost is the LQR's cost-to-go (``terminal="lqr"``), which
needs scipy (``pip install "rmp-gym[control]"``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rmp_gym import _rmp_gym
from rmp_gym.experts import _config_of, observation_batch

__all__ = ["MPPIPolicy"]

Terminal = Literal["lqr"] | None


class MPPIPolicy:
    """MPPI over the nominal model of the env's task, acting through the action box.

    **Each control step** (``rmp_core::mpc``), for every row of the batch: sample
    ``samples`` sequences ``V_k = clip(U + σ ε_k)`` about the mean sequence ``U``
    (``V_0 = U``), roll each out for ``horizon`` steps from the state the observation
    describes (its rotations projected onto SO(3)) with the task's nominal parameters,
    action limits and integrator and no disturbance, and score it in the reward's units:
    ``S_k = Σ_t (1 − r_t)`` with the env's reward, 1 more per step left and
    ``termination_cost`` once where a rollout ends (a fall, a limit), and the terminal
    cost ``δxᵀ M δx`` at the horizon. With ``feedback``, the action at step ``t`` of a
    rollout is ``clip(a_LQR(x_t) + v_t)``. The action applied is the first of
    ``U ← Σ w_k V_k / Σ w_k`` (with the feedback, added to the law at the observed state),
    ``w_k = exp(−(S_k − min S)/temperature)``; ``U`` then moves on by a step.

    **Reproducible.** Row ``i``'s generator is seeded with ``seed + i``; rollouts, sums
    and the weights run in one fixed order in ``f64``, so the actions are the same bit for
    bit on every run, whatever the ``threads``, and row ``i`` of a batch acts as a policy
    for that row alone with ``seed + i``.

    **Mismatch.** The plan uses the task's nominal masses and inertias: in an env that
    randomises them (the benchmark's ``mismatch`` condition) it plans with the wrong
    model, as Theorem 1 and LQR do.

    :param env: as for :class:`rmp_gym.Theorem1Policy` (wrappers that change the
        observations or the actions are refused); ``None``: the default task. An env with
        the residual expert on is refused: its actions are not the ones planned.
    :param horizon: control steps ``H`` of a rollout (1 to ``MAX_HORIZON``).
    :param samples: sequences ``K`` per control step (1 to ``MAX_SAMPLES``;
        ``K·H ≤ MAX_PLAN_STEPS``).
    :param temperature: ``λ > 0``, in the reward's units.
    :param noise_std: ``σ`` of the sampling noise, in action units (0 to 2).
    :param termination_cost: what an ended rollout forfeits beyond the horizon's steps
        (≥ 0).
    :param terminal: ``"lqr"`` (the default): the cost-to-go of :class:`rmp_gym.LQRPolicy`
        with the reward's weights, ``value_matrix``; ``None``: none; or a ``20 × 20``
        symmetric matrix in ``rmp_gym.lqr.COORDINATES``.
    :param feedback: ``"lqr"`` (the default): the sampled sequences are offsets from
        :class:`rmp_gym.LQRPolicy`'s law, evaluated along each rollout (``U = 0`` is the
        LQR); ``None``: the sequences are the actions (plain MPPI, which does not balance
        at the default size: docs/controllers.md).
    :param seed: row ``i``'s generator is seeded with ``seed + i``.
    :param threads: worker threads that share one row's samples, or the rows (1 to
        ``MAX_THREADS``).

    Any setting left ``None`` takes the core's default (``settings`` reports them all).
    The planners are made for the batch size of the first ``predict``, and made afresh
    (seeded as at construction) if a later batch has another size.

    Example:
        >>> import gymnasium as gym
        >>> from rmp_gym import MPPIPolicy
        >>> env = gym.make("RMPBalance-v0")
        >>> policy = MPPIPolicy(env, samples=64, seed=0)
        >>> obs, _ = env.reset(seed=0)
        >>> action, _ = policy.predict(obs, episode_start=[True])
        >>> action.shape, policy.settings["samples"]
        ((7,), 64)
    """

    def __init__(
        self,
        env: Any = None,
        horizon: int | None = None,
        samples: int | None = None,
        temperature: float | None = None,
        noise_std: float | None = None,
        termination_cost: float | None = None,
        terminal: Terminal | ArrayLike = "lqr",
        feedback: Literal["lqr"] | None = "lqr",
        seed: int = 0,
        threads: int = 1,
    ) -> None:
        self.config = _config_of(env, "MPPI")
        if self.config["residual"]["enabled"]:
            raise ValueError(
                "env: its residual expert adds Theorem 1's action to the policy's, so the "
                "env would not apply the actions MPPI plans; use an env without it"
            )
        given = {
            "horizon": horizon,
            "samples": samples,
            "temperature": temperature,
            "noise_std": noise_std,
            "termination_cost": termination_cost,
        }
        self._given = {k: v for k, v in given.items() if v is not None}
        self.seed, self.threads = seed, threads
        if feedback not in ("lqr", None):
            raise ValueError(f"feedback: expected 'lqr' or None, got {feedback!r}")
        self.feedback = feedback
        self._lqr_policy: Any = None  # built once, if the terminal cost or the law needs it
        self.terminal = self._terminal_matrix(terminal)
        self._feedback = self._feedback_law() if feedback == "lqr" else None
        self._terminal_spec = (
            terminal if isinstance(terminal, str) or terminal is None else "matrix"
        )
        # Built once here for N = 1: every argument is checked before the first predict.
        self._planner = self._make(1)
        self.settings: dict[str, Any] = self._planner.settings

    def _terminal_matrix(self, terminal: Terminal | ArrayLike) -> NDArray[np.float64] | None:
        if terminal is None:
            return None
        if isinstance(terminal, str):
            if terminal != "lqr":
                raise ValueError(
                    f"terminal: expected 'lqr', None or a 20 × 20 matrix, got {terminal!r}"
                )
            matrix: NDArray[np.float64] = self._lqr().value_matrix
            return np.ascontiguousarray(matrix)
        m = np.asarray(terminal)
        if m.dtype.kind not in "fiu":
            raise ValueError(f"terminal: expected real numbers, got {m.dtype}")
        return np.ascontiguousarray(m, dtype=np.float64)

    def _lqr(self) -> Any:
        if self._lqr_policy is None:
            from rmp_gym.lqr import LQRPolicy

            self._lqr_policy = LQRPolicy(self.config)
        return self._lqr_policy

    def _feedback_law(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The LQR's law in action units, ``a(x) = b − G δx``: ``G = K / h`` (rows by the
        half-widths ``h`` of the inputs' ranges), ``b = (u_e − centre) / h``."""
        lqr = self._lqr()
        gain = np.ascontiguousarray(lqr.gain / lqr._half[:, None])
        bias = np.ascontiguousarray((lqr.u_e - lqr._offset) / lqr._half)
        return gain, bias

    def _make(self, n: int) -> Any:
        return _rmp_gym.Mppi(
            self.config,
            settings=self._given,
            num_envs=n,
            seed=self.seed,
            threads=self.threads,
            terminal=self.terminal,
            feedback=self._feedback,
        )

    @property
    def num_envs(self) -> int:
        """The batch size the planners are made for."""
        n: int = self._planner.num_envs
        return n

    def reset(self, seed: int | None = None, mask: ArrayLike | None = None) -> None:
        """Start the plans of new episodes: all rows, or those where ``mask`` holds; with
        ``seed``, row ``i``'s generator is reseeded with ``seed + i`` (all rows only)."""
        n = self.num_envs
        rows = None if mask is None else np.asarray(mask, dtype=bool).reshape(-1)
        if rows is not None and rows.shape != (n,):
            raise ValueError(f"mask: expected {n} booleans, got shape {np.asarray(mask).shape}")
        if seed is not None and rows is not None:
            raise ValueError("seed: reseed all rows (mask=None), as env.reset(seed=...) does")
        seeds = None if seed is None else [seed + i for i in range(n)]
        self._planner.reset(seeds, rows)

    def mean_sequence(self, index: int = 0) -> NDArray[np.float32]:
        """Row ``index``'s mean sequence ``U`` (``horizon × 7``), where its next step starts."""
        mean: NDArray[np.float32] = self._planner.mean(index)
        return mean

    def predict(
        self,
        observation: NDArray[np.floating] | dict[str, Any],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: ArrayLike | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], tuple[np.ndarray, ...] | None]:
        """Actions for one observation ``(32,)`` or a batch ``(N, 32)``; rows where
        ``episode_start`` holds begin a new plan first. ``state`` is passed through (the
        plans are kept here)."""
        batch, single = observation_batch(observation)
        if len(batch) != self.num_envs:
            self._planner = self._make(len(batch))
        if episode_start is not None:
            starts = np.asarray(episode_start, dtype=bool).reshape(-1)
            if starts.shape != (len(batch),):
                raise ValueError(
                    f"episode_start: expected {len(batch)} booleans, "
                    f"got shape {np.shape(episode_start)}"
                )
            if starts.any():
                self._planner.reset(None, starts)
        actions: NDArray[np.float32] = self._planner.plan(batch)
        return (actions[0] if single else actions), state

    def __call__(self, observation: NDArray[np.floating]) -> NDArray[np.float32]:
        return self.predict(observation)[0]

    def __repr__(self) -> str:
        s = self.settings
        return (
            f"MPPIPolicy(horizon={s['horizon']}, samples={s['samples']}, "
            f"temperature={s['temperature']}, noise_std={s['noise_std']}, "
            f"terminal={self._terminal_spec!r}, seed={self.seed})"
        )

    def __getstate__(self) -> dict[str, Any]:
        # The plans are rebuilt, seeded as at construction: a copy starts afresh.
        return {
            "config": self.config,
            "given": self._given,
            "seed": self.seed,
            "threads": self.threads,
            "terminal": self.terminal,
            "terminal_spec": self._terminal_spec,
            "feedback": self.feedback,
            "feedback_law": self._feedback,
        }

    def __setstate__(self, d: Mapping[str, Any]) -> None:
        self.config, self._given = d["config"], d["given"]
        self.seed, self.threads = d["seed"], d["threads"]
        self.terminal, self._terminal_spec = d["terminal"], d["terminal_spec"]
        self.feedback, self._feedback = d["feedback"], d["feedback_law"]
        self._lqr_policy = None
        self._planner = self._make(1)
        self.settings = self._planner.settings
