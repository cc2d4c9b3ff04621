"""Collect an offline-RL data set of the Theorem 1 expert with Minari.

Shows: ``minari.DataCollector`` around ``gym.make("RMPBalance-v0")``, episodes acted by
``rmp_gym.Theorem1Policy`` (optionally with Gaussian action noise, for coverage), the
data set written with ``create_dataset``, loaded back with ``minari.load_dataset``, its
episodes checked (lengths, observation and action shapes), and its environment
recovered by ``dataset.recover_environment()`` (Minari stores the env's spec, so the
``rmp_gym`` package must be importable when loading).

Needs ``pip install "minari[create]" h5py`` (Minari's collector needs JAX, its default
storage HDF5). Without them the script stops with a message saying so (exit status 2).
The data set goes to a temporary directory unless ``--out DIR`` is given (Minari's
``MINARI_DATASETS_PATH``).

Run ``python examples/minari_dataset.py`` or ``--smoke`` (a few short episodes, for CI).
The last line is ``Minari dataset ...: N episodes, M steps``.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import tempfile

import gymnasium as gym
import numpy as np

from rmp_gym import Theorem1Policy


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="tiny sizes (CI)")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--episode-steps", type=int, default=1000)
    ap.add_argument("--noise", type=float, default=0.1, help="std of the action noise")
    ap.add_argument("--out", default=None, help="Minari data set root (default: a temp dir)")
    args = ap.parse_args()
    if args.smoke:
        args.episodes, args.episode_steps = 4, 50
    missing = [m for m in ("minari", "h5py", "jax") if importlib.util.find_spec(m) is None]
    if missing:
        print(
            f"this example needs {', '.join(missing)}: pip install 'minari[create]' h5py",
            file=sys.stderr,
        )
        sys.exit(2)
    import minari
    from minari import DataCollector

    root = args.out or tempfile.mkdtemp(prefix="rmp_minari_")
    os.environ["MINARI_DATASETS_PATH"] = root
    env = DataCollector(
        gym.make("RMPBalance-v0", max_episode_steps=args.episode_steps), record_infos=False
    )
    expert = Theorem1Policy(env)
    rng = np.random.default_rng(0)
    for k in range(args.episodes):
        obs, _ = env.reset(seed=k)
        done = False
        while not done:
            action = expert.predict(obs)[0]
            action = np.clip(action + args.noise * rng.standard_normal(action.shape), -1, 1)
            obs, _, terminated, truncated, _ = env.step(action.astype(np.float32))
            done = terminated or truncated

    dataset_id = "rmp/balance/theorem1-v0"
    dataset = env.create_dataset(
        dataset_id=dataset_id,
        algorithm_name="rmp_gym.Theorem1Policy (+ Gaussian action noise)",
        author="rmp-gym examples",
        code_permalink="https://github.com/rmp-gym/rmp-gym/blob/main/examples/minari_dataset.py",
        description=f"Theorem 1 expert on RMPBalance-v0, action noise std {args.noise}",
        eval_env=gym.make("RMPBalance-v0", max_episode_steps=args.episode_steps).spec,
    )
    env.close()

    loaded = minari.load_dataset(dataset_id)
    steps = 0
    for ep in loaded.iterate_episodes():
        n = len(ep.actions)
        assert ep.observations.shape == (n + 1, 32), ep.observations.shape
        assert ep.actions.shape == (n, 7)
        steps += n
    assert loaded.total_episodes == args.episodes == dataset.total_episodes
    assert steps == loaded.total_steps
    recovered = loaded.recover_environment()
    recovered.reset(seed=0)
    recovered.close()
    print(f"stored under {root}")
    print(f"Minari dataset {dataset_id}: {loaded.total_episodes} episodes, {steps} steps")


if __name__ == "__main__":
    main()
