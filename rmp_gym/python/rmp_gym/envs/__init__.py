"""Gymnasium environments of the Reaction Mass Pendulum."""

from rmp_gym.envs.rmp_balance import RMPBalanceEnv, RMPBalanceVectorEnv
from rmp_gym.envs.rmp_swingup import RMPSwingUpEnv, RMPSwingUpVectorEnv

__all__ = ["RMPBalanceEnv", "RMPBalanceVectorEnv", "RMPSwingUpEnv", "RMPSwingUpVectorEnv"]
