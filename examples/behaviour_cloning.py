"""Behaviour cloning and DAgger from the Theorem 1 expert on the native vector env.

Shows: ``rmp_gym.Theorem1Policy`` as a labeller of raw observations, batched over
``gym.make_vec("RMPBalance-v0", num_envs=N)``; behaviour cloning (BC: the expert acts, a
small MLP regresses its actions); then DAgger (Ross et al., 2011): the *learner* acts,
the expert labels every state the learner visits, the data set grows, the learner is
retrained. Each policy is evaluated by its success rate (``info["is_success"]`` at the
end of an episode: upright, still, at the target leg length) over fresh seeds.

The NEXT_STEP reset steps (the step after an episode ends, which returns the reset
observation) are no states of the learner's episodes; they are skipped when collecting
and when counting outcomes (see ``examples/cleanrl_ppo.py``).

Run ``python examples/behaviour_cloning.py`` or ``--smoke`` (tiny sizes, for CI). The
last line is ``DAgger success rate: ...``.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np
import torch
from torch import nn

from rmp_gym import Theorem1Policy


def rollout(
    envs: gym.vector.VectorEnv,
    actor: object,
    expert: Theorem1Policy,
    steps: int,
    seed: int,
) -> tuple[np.ndarray, np.ndarray, list[bool]]:
    """Run ``actor`` (a function of a batch of observations) for ``steps`` steps of every
    env; return the observations it saw, the expert's labels for them, and the success
    flag of every episode that ended."""
    obs, _ = envs.reset(seed=seed)
    autoreset = np.zeros(envs.num_envs, dtype=bool)
    seen, labels, outcomes = [], [], []
    for _ in range(steps):
        valid = ~autoreset
        seen.append(obs[valid])
        labels.append(expert.predict(obs[valid])[0])
        obs, _, terminated, truncated, info = envs.step(actor(obs))  # type: ignore[operator]
        done = (terminated | truncated) & valid
        outcomes += [bool(s) for s in info["is_success"][done]]
        autoreset = done
    return np.concatenate(seen), np.concatenate(labels), outcomes


def fit(net: nn.Module, x: np.ndarray, y: np.ndarray, epochs: int, seed: int) -> float:
    """Mean-squared regression of the expert's actions; returns the final loss."""
    torch.manual_seed(seed)
    xt, yt = torch.as_tensor(x), torch.as_tensor(y)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    loss = torch.tensor(0.0)
    for _ in range(epochs):
        perm = torch.randperm(len(xt))
        for i in range(0, len(xt), 256):
            idx = perm[i : i + 256]
            loss = ((net(xt[idx]) - yt[idx]) ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    return float(loss.detach())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="tiny sizes (CI)")
    ap.add_argument("--num-envs", type=int, default=32)
    ap.add_argument("--episode-steps", type=int, default=1000)
    ap.add_argument("--dagger-iters", type=int, default=4)
    ap.add_argument("--epochs", type=int, default=20)
    args = ap.parse_args()
    if args.smoke:
        args.num_envs, args.episode_steps, args.dagger_iters, args.epochs = 4, 400, 1, 3

    torch.set_num_threads(1)
    # Shorter episodes in smoke mode: max_episode_steps is part of the task's config.
    envs = gym.make_vec(
        "RMPBalance-v0", num_envs=args.num_envs, max_episode_steps=args.episode_steps
    )
    expert = Theorem1Policy(envs)
    obs_dim = envs.single_observation_space.shape[0]
    act_dim = envs.single_action_space.shape[0]
    net = nn.Sequential(
        nn.Linear(obs_dim, 256), nn.Tanh(), nn.Linear(256, 256), nn.Tanh(), nn.Linear(256, act_dim)
    )

    def learner(obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return net(torch.as_tensor(obs)).clamp(-1.0, 1.0).numpy()

    def expert_act(obs: np.ndarray) -> np.ndarray:
        return expert.predict(obs)[0]

    def success_rate(actor: object, seed: int) -> tuple[float, int]:
        _, _, outcomes = rollout(envs, actor, expert, args.episode_steps + 1, seed)
        return (float(np.mean(outcomes)) if outcomes else float("nan")), len(outcomes)

    steps = args.episode_steps + 1  # one whole episode of every env
    rate, n = success_rate(expert_act, seed=10_000)
    print(f"expert success rate: {rate:.2f} over {n} episodes")

    # Behaviour cloning: the expert's own state distribution.
    x, y, _ = rollout(envs, expert_act, expert, steps, seed=0)
    loss = fit(net, x, y, args.epochs, seed=0)
    rate, n = success_rate(learner, seed=10_000)
    print(f"BC: {len(x)} samples, loss {loss:.2e}, success rate {rate:.2f} over {n} episodes")

    # DAgger: the learner acts, the expert labels what the learner sees.
    for k in range(1, args.dagger_iters + 1):
        xk, yk, _ = rollout(envs, learner, expert, steps, seed=k)
        x, y = np.concatenate([x, xk]), np.concatenate([y, yk])
        loss = fit(net, x, y, args.epochs, seed=k)
        rate, n = success_rate(learner, seed=10_000)
        print(
            f"DAgger {k}: {len(x)} samples, loss {loss:.2e}, "
            f"success rate {rate:.2f} over {n} episodes"
        )
    envs.close()
    print(f"DAgger success rate: {rate:.2f}")


if __name__ == "__main__":
    main()
