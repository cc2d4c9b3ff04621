"""A saved policy's deterministic action, computed the same way every time.

SB3 computes an action with torch in float32, and torch's CPU kernels (MKL, oneDNN) pick
their blocking and threading at run time: the same weights and observation can give
actions that differ in the last bits between two runs on a loaded machine, and an episode
of the chaotic closed loop then ends elsewhere. :class:`MLPActor` reads the actor's layers
into float64 arrays and evaluates them in the core (``rmp_core::control::mlp``), one row
at a time in one fixed order:

- each unit is ``b + w₀x₀ + w₁x₁ + …`` in float64, summed in the order of its inputs,
  without fused multiply-adds, so that neither the batch's size, nor the threads, nor the
  SIMD width changes a bit of it; then the activation;
- the result is rounded once to float32 and clipped to the action box ``[-1, 1]``, as
  SB3's ``predict`` clips it.

It equals SB3's ``predict(obs, deterministic=True)`` to float32 rounding (the float32
forward's own error is larger than float64's), and is bit-identical between processes
with any thread count. The actors it reads: PPO's ``ActorCriticPolicy`` (the policy
branch of ``mlp_extractor``, then ``action_net``: the Gaussian's mean), SAC's and TD3's
actors (``latent_pi`` and ``mu``, squashed by ``tanh``), with ``MlpPolicy``'s flatten
feature extractor and the activations that :mod:`rmp_gym.artifacts` reads.

Example::

    from rmp_gym.artifacts import load_policy
    from rmp_gym.mlp import MLPActor
    policy = load_policy("my.zip", env.observation_space, env.action_space)
    actor = MLPActor.from_sb3(policy)
    actions = actor(normalized_obs)           # (N, 7) float32, the same on every run
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rmp_gym import _rmp_gym

__all__ = ["MLPActor"]

Float64 = NDArray[np.float64]


# The activations by torch module name: rmp_gym.artifacts' list less GELU (its erf is not
# in Rust's std: a policy with it is refused by name).
_ACTIVATIONS = ("Tanh", "ReLU", "ELU", "LeakyReLU", "SiLU", "Softplus")


@dataclass(frozen=True)
class Layer:
    """One affine map ``x @ weight.T + bias``, then ``activation`` (``None``: none)."""

    weight: Float64
    bias: Float64
    activation: str | None


def _layers(modules: Sequence[Any], where: str) -> list[Layer]:
    """The affine layers and activations of a chain of torch modules, in order."""
    import torch.nn as nn

    out: list[Layer] = []
    for m in modules:
        if isinstance(m, nn.Sequential):
            out += _layers(list(m), where)
        elif isinstance(m, nn.Linear):
            w = m.weight.detach().cpu().double().numpy().copy()
            b = (
                m.bias.detach().cpu().double().numpy().copy()
                if m.bias is not None
                else np.zeros(w.shape[0])
            )
            out.append(Layer(w, b, None))
        elif type(m).__name__ in _ACTIVATIONS:
            if not out or out[-1].activation is not None:
                raise ValueError(f"{where}: an activation that follows no linear layer")
            if isinstance(m, nn.LeakyReLU) and m.negative_slope != 0.01:
                raise ValueError(f"{where}: LeakyReLU with slope {m.negative_slope} ≠ 0.01")
            if isinstance(m, nn.Softplus) and (m.beta != 1 or m.threshold != 20):
                raise ValueError(f"{where}: Softplus with other than beta 1, threshold 20")
            last = out[-1]
            out[-1] = Layer(last.weight, last.bias, type(m).__name__)
        elif isinstance(m, nn.Identity | nn.Flatten):
            continue
        else:
            raise ValueError(f"{where}: {type(m).__name__} is not a layer MLPActor evaluates")
    return out


class MLPActor:
    """The deterministic actor of a saved SB3 policy in float64 (see the module).

    ``layers`` run in order on the observation; ``squash``: ``tanh`` on the output (SAC's
    actor acts in ``[-1, 1]`` through it). Calling it gives the actions; it pickles as its
    arrays.
    """

    def __init__(self, layers: Sequence[Layer], squash: bool = False) -> None:
        self.layers = tuple(layers)
        self.squash = bool(squash)
        self._core = _rmp_gym.MlpActor(
            [(layer.weight, layer.bias, layer.activation) for layer in self.layers], self.squash
        )

    @property
    def obs_dim(self) -> int:
        return int(self._core.inputs)

    @property
    def action_dim(self) -> int:
        return int(self._core.outputs)

    @classmethod
    def from_sb3(cls, policy: Any) -> MLPActor:
        """The actor of an SB3 ``ActorCriticPolicy`` (PPO, A2C), ``SACPolicy`` or
        ``TD3Policy`` with a flatten feature extractor; ``ValueError`` for any other."""
        from stable_baselines3.common.torch_layers import FlattenExtractor

        name = type(policy).__name__
        actor = getattr(policy, "actor", None)
        if actor is not None:  # SAC, TD3: the actor network owns its extractor
            extractor = actor.features_extractor
            if hasattr(actor, "latent_pi"):  # SAC: latent_pi, then mu, squashed by tanh
                if getattr(actor, "use_sde", False):
                    raise ValueError(f"policy: {name} with gSDE is not evaluated by MLPActor")
                modules: list[Any] = [actor.latent_pi, actor.mu]
                squash = True
            else:  # TD3: mu ends in its own tanh
                modules, squash = [actor.mu], False
        elif hasattr(policy, "mlp_extractor") and hasattr(policy, "action_net"):
            # PPO, A2C: the Gaussian's mean (deterministic=True), clipped to the box
            extractor = policy.pi_features_extractor
            modules, squash = [policy.mlp_extractor.policy_net, policy.action_net], False
        else:
            raise ValueError(f"policy: {name} is not a policy MLPActor evaluates")
        if not isinstance(extractor, FlattenExtractor):
            raise ValueError(
                f"policy: {name}'s features extractor {type(extractor).__name__} is not "
                "FlattenExtractor"
            )
        return cls(_layers(modules, f"policy ({name})"), squash)

    def __call__(self, observation: Any) -> NDArray[np.float32]:
        """Actions for one observation ``(obs_dim,)`` or a batch ``(N, obs_dim)``, as float32
        in ``[-1, 1]``."""
        x = np.asarray(observation)
        if x.ndim not in (1, 2) or x.shape[-1] != self.obs_dim:
            raise ValueError(
                f"observation: expected shape ({self.obs_dim},) or (N, {self.obs_dim}), "
                f"got {x.shape}"
            )
        if x.dtype.kind != "f":
            raise ValueError(f"observation: expected a floating-point array, got {x.dtype}")
        single = x.ndim == 1
        with np.errstate(over="ignore"):
            batch = np.ascontiguousarray(x.reshape(1, -1) if single else x, dtype=np.float32)
        actions = self._core.actions(batch)
        return actions[0] if single else actions

    def __getstate__(self) -> dict[str, Any]:
        return {"layers": self.layers, "squash": self.squash}

    def __setstate__(self, d: dict[str, Any]) -> None:
        self.__init__(d["layers"], d["squash"])  # type: ignore[misc]
