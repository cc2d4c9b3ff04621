"""rmp-gym: the Reaction Mass Pendulum as a Gymnasium and stable-baselines3 environment.

Importing the package registers ``RMPBalance-v0``::

    import gymnasium as gym
    env = gym.make("rmp_gym:RMPBalance-v0")
    venv = gym.make_vec("rmp_gym:RMPBalance-v0", num_envs=64)
"""

from gymnasium.envs.registration import register, registry

from rmp_gym import physics
from rmp_gym._rmp_gym import __version__
from rmp_gym.config import default_config, make_config, make_gains, make_params, make_targets
from rmp_gym.envs import RMPBalanceEnv, RMPBalanceVectorEnv
from rmp_gym.experts import Theorem1Policy

from rmp_gym import conditions, policies  # isort: skip  (they use the names above)

__all__ = [
    "RMPBalanceEnv",
    "RMPBalanceVectorEnv",
    "Theorem1Policy",
    "__version__",
    "conditions",
    "default_config",
    "make_config",
    "make_gains",
    "make_params",
    "make_targets",
    "physics",
    "policies",
]

ENV_ID = "RMPBalance-v0"

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="rmp_gym.envs:RMPBalanceEnv",
        vector_entry_point="rmp_gym.envs:RMPBalanceVectorEnv",
        max_episode_steps=1000,
    )
