"""rmp-gym: the Reaction Mass Pendulum as a Gymnasium and stable-baselines3 environment.

Importing the package registers ``RMPBalance-v0`` and ``RMPSwingUp-v0``::

    import gymnasium as gym
    env = gym.make("rmp_gym:RMPBalance-v0")
    venv = gym.make_vec("rmp_gym:RMPBalance-v0", num_envs=64)
    swing = gym.make("rmp_gym:RMPSwingUp-v0")  # from any attitude, no ground plane

Configurations are typed objects (``Params``, ``Gains``, ``Targets``, ``EnvConfig``,
validated once) or dicts, wherever one is taken::

    from rmp_gym import EnvConfig, Params, physics
    physics.energy(physics.paper_initial_state(), params=Params(m_l=0.9))
    env = gym.make("rmp_gym:RMPBalance-v0", config=EnvConfig(dt=0.01), params={"m_l": 0.9})
"""

from gymnasium.envs.registration import register, registry

from rmp_gym import conditions, physics, policies
from rmp_gym._rmp_gym import __version__
from rmp_gym.config import (
    EnvConfig,
    EnvConfigKwargs,
    Gains,
    Params,
    Targets,
    default_config,
    make_config,
    make_gains,
    make_params,
    make_targets,
    preset_config,
)
from rmp_gym.envs import RMPBalanceEnv, RMPBalanceVectorEnv, RMPSwingUpEnv, RMPSwingUpVectorEnv
from rmp_gym.experts import Theorem1Policy
from rmp_gym.lqr import LQRPolicy
from rmp_gym.mppi import MPPIPolicy
from rmp_gym.physics import actions_to_inputs

__all__ = [
    "TASKS",
    "EnvConfig",
    "EnvConfigKwargs",
    "Gains",
    "LQRPolicy",
    "MPPIPolicy",
    "Params",
    "RMPBalanceEnv",
    "RMPBalanceVectorEnv",
    "RMPSwingUpEnv",
    "RMPSwingUpVectorEnv",
    "Targets",
    "Theorem1Policy",
    "__version__",
    "actions_to_inputs",
    "conditions",
    "default_config",
    "make_config",
    "make_gains",
    "make_params",
    "make_targets",
    "physics",
    "policies",
    "preset_config",
]

ENV_ID = "RMPBalance-v0"
SWINGUP_ID = "RMPSwingUp-v0"

#: Each registered env id and the core's preset of its configuration
#: (``rmp_gym.EnvConfig.preset(TASKS[env_id])``).
TASKS = {ENV_ID: "balance", SWINGUP_ID: "swing_up"}

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="rmp_gym.envs:RMPBalanceEnv",
        vector_entry_point="rmp_gym.envs:RMPBalanceVectorEnv",
        max_episode_steps=EnvConfig.preset(TASKS[ENV_ID]).max_episode_steps,
    )

if SWINGUP_ID not in registry:
    register(
        id=SWINGUP_ID,
        entry_point="rmp_gym.envs:RMPSwingUpEnv",
        vector_entry_point="rmp_gym.envs:RMPSwingUpVectorEnv",
        max_episode_steps=EnvConfig.preset(TASKS[SWINGUP_ID]).max_episode_steps,
    )
