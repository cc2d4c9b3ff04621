"""CleanRL-style single-file PPO (PyTorch) on ``gym.make_vec("RMPBalance-v0")``.

Shows: the native vector env (one Rust batch, NEXT_STEP autoreset), a PPO loop written
out in one file as CleanRL writes it (GAE, clipped surrogate, value loss, entropy bonus),
and how to mask the NEXT_STEP reset transitions.

NEXT_STEP autoreset (Gymnasium >= 1.0): when an env's episode ends at step ``t``
(``terminated | truncated``), the *next* ``step`` ignores that env's action, resets it,
and returns the reset observation with reward 0 and ``terminated = truncated = False``.
That step is not a transition of the MDP: its "previous observation" belongs to the old
episode and its observation to the new one. Keep the previous step's
``terminated | truncated`` as a mask (``autoreset`` below) and

* drop those steps from the loss (their advantage and return must not be learned);
* do not bootstrap or trace across them: a terminated step has no future value; a
  truncated step bootstraps from ``V`` of the observation it returned (NEXT_STEP returns
  the final observation at the ending step itself, the reset one only at the next); no
  GAE trace runs from a new episode back into the old one.

Run ``python examples/cleanrl_ppo.py`` (about 200k steps) or ``--smoke`` (a few
thousand steps, for CI). Prints ``mean episode return`` per update and, at the end,
``PPO done``.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from torch import nn
from torch.distributions import Normal

import rmp_gym  # noqa: F401  (registers RMPBalance-v0)


def layer(n_in: int, n_out: int, std: float = np.sqrt(2)) -> nn.Linear:
    lin = nn.Linear(n_in, n_out)
    nn.init.orthogonal_(lin.weight, std)
    nn.init.constant_(lin.bias, 0.0)
    return lin


class Agent(nn.Module):
    """Separate actor and critic MLPs, a state-independent log std (CleanRL's
    ``ppo_continuous_action``)."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: int = 64) -> None:
        super().__init__()
        self.critic = nn.Sequential(
            layer(obs_dim, hidden),
            nn.Tanh(),
            layer(hidden, hidden),
            nn.Tanh(),
            layer(hidden, 1, 1.0),
        )
        self.actor_mean = nn.Sequential(
            layer(obs_dim, hidden),
            nn.Tanh(),
            layer(hidden, hidden),
            nn.Tanh(),
            layer(hidden, act_dim, 0.01),
        )
        self.actor_logstd = nn.Parameter(torch.full((1, act_dim), -0.5))

    def value(self, x: torch.Tensor) -> torch.Tensor:
        return self.critic(x).squeeze(-1)

    def act(
        self, x: torch.Tensor, action: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        mean = self.actor_mean(x)
        dist = Normal(mean, self.actor_logstd.expand_as(mean).exp())
        if action is None:
            action = dist.sample()
        return action, dist.log_prob(action).sum(-1), dist.entropy().sum(-1), self.value(x)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="tiny sizes (CI)")
    ap.add_argument("--num-envs", type=int, default=16)
    ap.add_argument("--num-steps", type=int, default=128, help="rollout length per env")
    ap.add_argument("--total-steps", type=int, default=200_000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if args.smoke:
        args.num_envs, args.num_steps, args.total_steps = 8, 64, 8 * 64 * 3

    torch.manual_seed(args.seed)
    torch.set_num_threads(1)
    n, t_len = args.num_envs, args.num_steps
    envs = gym.make_vec("RMPBalance-v0", num_envs=n)  # native batch, NEXT_STEP autoreset
    assert envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    obs_dim = envs.single_observation_space.shape[0]
    act_dim = envs.single_action_space.shape[0]
    agent = Agent(obs_dim, act_dim)
    optim = torch.optim.Adam(agent.parameters(), lr=3e-4, eps=1e-5)
    gamma, lam, clip, epochs, minibatches, ent_coef = 0.99, 0.95, 0.2, 4, 4, 0.0

    obs_buf = torch.zeros((t_len, n, obs_dim))
    act_buf = torch.zeros((t_len, n, act_dim))
    logp_buf = torch.zeros((t_len, n))
    rew_buf = torch.zeros((t_len, n))
    term_buf = torch.zeros((t_len, n))  # terminated at this step (a real end)
    valid_buf = torch.zeros((t_len, n))  # 0 for the NEXT_STEP reset steps
    val_buf = torch.zeros((t_len, n))

    next_obs_np, _ = envs.reset(seed=args.seed)
    next_obs = torch.as_tensor(next_obs_np)
    # The mask: did the *previous* step end an episode? Then this step is a reset step.
    autoreset = np.zeros(n, dtype=bool)
    ep_return = np.zeros(n)
    finished: list[float] = []
    updates = args.total_steps // (n * t_len)
    start = time.perf_counter()
    for update in range(1, updates + 1):
        for t in range(t_len):
            obs_buf[t] = next_obs
            with torch.no_grad():
                action, logp, _, value = agent.act(next_obs)
            act_buf[t], logp_buf[t], val_buf[t] = action, logp, value
            a = action.clamp(-1.0, 1.0).numpy()
            next_obs_np, reward, terminated, truncated, _ = envs.step(a)
            # This step's transition is valid unless the previous step ended the episode:
            # then the env ignored `a`, reset, and returned reward 0 and the new start.
            valid = ~autoreset
            valid_buf[t] = torch.as_tensor(valid, dtype=torch.float32)
            rew_buf[t] = torch.as_tensor(np.where(valid, reward, 0.0), dtype=torch.float32)
            term_buf[t] = torch.as_tensor(terminated & valid, dtype=torch.float32)
            ep_return += np.where(valid, reward, 0.0)
            done = (terminated | truncated) & valid
            finished += ep_return[done].tolist()
            ep_return[done] = 0.0
            autoreset = done  # keep the mask for the next step
            next_obs = torch.as_tensor(next_obs_np)

        # GAE over the valid transitions. A step t followed by a reset step t+1 (t ended
        # the episode): bootstrap nothing if it terminated; if it was truncated, its
        # next observation V(obs[t+1]) is the *final* observation, so bootstrap from it.
        with torch.no_grad():
            next_value = agent.value(next_obs)
            adv = torch.zeros((t_len, n))
            last = torch.zeros(n)
            for t in reversed(range(t_len)):
                v_next = next_value if t == t_len - 1 else val_buf[t + 1]
                # Does step t+1 start a new episode (so no GAE trace crosses it)?
                cut = (
                    torch.as_tensor(autoreset, dtype=torch.float32)
                    if t == t_len - 1
                    else (1.0 - valid_buf[t + 1])
                )
                nonterminal = 1.0 - term_buf[t]
                delta = rew_buf[t] + gamma * v_next * nonterminal - val_buf[t]
                last = delta + gamma * lam * nonterminal * (1.0 - cut) * last
                adv[t] = last * valid_buf[t]
            ret = adv + val_buf

        mask = valid_buf.reshape(-1).bool()
        b_obs = obs_buf.reshape(-1, obs_dim)[mask]
        b_act = act_buf.reshape(-1, act_dim)[mask]
        b_logp, b_adv, b_ret = (x.reshape(-1)[mask] for x in (logp_buf, adv, ret))
        size = len(b_obs)
        mb = max(size // minibatches, 1)
        for _ in range(epochs):
            perm = torch.randperm(size)
            for i in range(0, size, mb):
                idx = perm[i : i + mb]
                _, logp, ent, v = agent.act(b_obs[idx], b_act[idx])
                ratio = (logp - b_logp[idx]).exp()
                a_n = b_adv[idx]
                a_n = (a_n - a_n.mean()) / (a_n.std() + 1e-8)
                pg = torch.max(-a_n * ratio, -a_n * ratio.clamp(1 - clip, 1 + clip)).mean()
                v_loss = 0.5 * ((v - b_ret[idx]) ** 2).mean()
                loss = pg + 0.5 * v_loss - ent_coef * ent.mean()
                optim.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), 0.5)
                optim.step()
        recent = finished[-20:]
        mean_ret = float(np.mean(recent)) if recent else float("nan")
        steps = update * n * t_len
        sps = steps / (time.perf_counter() - start)
        print(
            f"update {update}/{updates}  steps {steps}  valid {int(mask.sum())}/{n * t_len}  "
            f"mean episode return {mean_ret:.1f}  ({len(finished)} episodes, {sps:.0f} steps/s)"
        )
    envs.close()
    print(f"PPO done: {updates} updates, {updates * n * t_len} steps")


if __name__ == "__main__":
    main()
