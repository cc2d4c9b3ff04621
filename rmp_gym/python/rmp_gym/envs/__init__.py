"""Gymnasium environments of the Reaction Mass Pendulum."""

from rmp_gym.envs.rmp_balance import RMPBalanceEnv, RMPBalanceVectorEnv

__all__ = ["RMPBalanceEnv", "RMPBalanceVectorEnv"]
