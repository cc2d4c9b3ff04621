"""Exercise an installed rmp_gym wheel from outside the source tree (CI runs this).

    cd /some/tmp && /path/to/clean-venv/bin/python /path/to/wheel_smoke.py SRC_ROOT

Fails if rmp_gym is imported from SRC_ROOT instead of the venv's site-packages.
"""

from __future__ import annotations

import sys
from pathlib import Path

# This file sits in SRC_ROOT/scripts; never import from there.
sys.path = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import rmp_gym  # noqa: E402

src_root = Path(sys.argv[1]).resolve()
where = Path(rmp_gym.__file__).resolve()
assert src_root not in where.parents, f"rmp_gym imported from the source tree: {where}"
assert (where.parent / "py.typed").exists() and (where.parent / "_rmp_gym.pyi").exists()

env = gym.make("RMPBalance-v0")
obs, info = env.reset(seed=0)
assert obs.shape == (32,) and obs.dtype == np.float32
expert = rmp_gym.Theorem1Policy(env)
total = 0.0
for _ in range(50):
    obs, reward, terminated, truncated, info = env.step(expert(obs))
    total += float(reward)
    assert not (terminated or truncated)
assert info["tilt_deg"] < 50.0 and 0 < total <= 50
env.close()

venv = gym.make_vec("RMPBalance-v0", num_envs=8)
obs, infos = venv.reset(seed=0)
for _ in range(20):
    obs, rewards, terms, truncs, infos = venv.step(venv.action_space.sample())
assert obs.shape == (8, 32) and rewards.shape == (8,)
venv.close()

x = rmp_gym.physics.paper_initial_state()
assert abs(rmp_gym.physics.tilt_deg(x) - 48.6) < 0.1
# Package data (issue 12 item 11): shipped policies, tuned gains, benchmark conditions.
from rmp_gym import conditions, policies  # noqa: E402

assert "ppo_rmpbalance" in policies.available(), policies.available()
assert where.parent in policies.POLICY_DIR.resolve().parents
assert policies.metadata("ppo_rmpbalance")["env_id"] == "RMPBalance-v0"
env = gym.make("RMPBalance-v0")
obs, _ = env.reset(seed=0)
tuned = rmp_gym.Theorem1Policy(env, gains=policies.theorem1_tuned_gains())
assert env.action_space.contains(tuned(obs))
assert "nominal" in conditions.CONDITIONS
try:
    import stable_baselines3  # noqa: F401
except ImportError:
    print("stable-baselines3 not installed: policies.load not exercised")
else:
    policy = policies.load("ppo_rmpbalance")
    for _ in range(100):
        obs, _, terminated, truncated, _ = env.step(policy.predict(obs)[0])
        assert not (terminated or truncated)
    print("shipped policy loaded and run from the wheel")
print(f"rmp_gym {rmp_gym.__version__} from {where.parent}: env, vector env, expert, physics ok")
