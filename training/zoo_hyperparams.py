"""rl-baselines3-zoo's hyperparameter files, generated from the training configs.

    python -m training.zoo_hyperparams           # writes training/hyperparams/<config>.yml
    python -m training.zoo_hyperparams --check   # exits 1 if a file is not what it writes

The recipes have one source, ``training/configs/<name>.yml`` (what ``python -m
training.train --config`` runs and what each shipped policy's card records). For each of
them this writes ``training/hyperparams/<name>.yml`` in zoo's format: the same entries per
env id, the algorithm's keywords at the top level (``hyperparams`` flattened), the
activation named as zoo's ``policy_kwargs`` string reads it (``nn.Tanh``), the training
env's ``env_kwargs`` and ``normalize``, and ``vec_env_wrapper: rmp_gym.zoo.native_vec_env``
(zoo's ``DummyVecEnv`` of single envs replaced by the native batch). ``training.train``'s
own keys (``algo``, evaluations, checkpoints) are zoo's command-line options instead.
``td3.yml`` is zoo's alone: ``training.train`` trains PPO and SAC only.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import yaml

from training.common import ROOT

CONFIGS = ROOT / "configs"
HYPERPARAMS = ROOT / "hyperparams"
#: ``training.train``'s keys that zoo takes on its command line instead.
TRAIN_ONLY = ("algo", "eval_freq", "n_eval_episodes", "checkpoint_freq", "hyperparams")
ACTIVATIONS = {"tanh": "nn.Tanh", "relu": "nn.ReLU", "elu": "nn.ELU"}


class _Name(str):
    """A name zoo's ``eval`` resolves (``nn.Tanh``), written as it is."""

    def __repr__(self) -> str:
        return str(self)


def _python(value: Any) -> str:
    """A value as zoo's ``eval`` of ``policy_kwargs`` reads it."""
    if isinstance(value, dict):
        return "dict(" + ", ".join(f"{k}={_python(v)}" for k, v in value.items()) + ")"
    if isinstance(value, list):
        return "[" + ", ".join(_python(v) for v in value) + "]"
    return repr(value)


def zoo_entry(entry: dict[str, Any]) -> dict[str, Any]:
    """One env id's entry of a training config, in zoo's format."""
    out: dict[str, Any] = {k: v for k, v in entry.items() if k not in TRAIN_ONLY}
    if not out.get("env_kwargs"):
        out.pop("env_kwargs", None)
    out["vec_env_wrapper"] = "rmp_gym.zoo.native_vec_env"
    for key, value in (entry.get("hyperparams") or {}).items():
        if key == "policy_kwargs":
            kw = dict(value)
            if isinstance(kw.get("activation_fn"), str):
                kw["activation_fn"] = _Name(ACTIVATIONS[kw["activation_fn"].lower()])
            out["policy_kwargs"] = _python(kw)
        else:
            out[key] = value
    return out


def render(config: Path) -> str:
    """The zoo file of one training config."""
    raw = yaml.safe_load(config.read_text())
    algo = next(iter(raw.values())).get("algo", "ppo")
    body = {env_id: zoo_entry(entry) for env_id, entry in raw.items()}
    name = config.stem
    head = (
        f"# rl-baselines3-zoo hyperparameters, generated from training/configs/{name}.yml by\n"
        "# `python -m training.zoo_hyperparams` (do not edit: edit the config, then rerun it).\n"
        f"#   python -m rl_zoo3.train --algo {algo} --env RMPBalance-v0 --gym-packages rmp_gym "
        f"\\\n#       --conf-file training/hyperparams/{name}.yml\n"
    )
    return head + yaml.safe_dump(body, sort_keys=False, width=200)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--check", action="store_true", help="exit 1 if a file differs")
    args = p.parse_args(argv)
    stale = []
    for config in sorted(CONFIGS.glob("*.yml")):
        path = HYPERPARAMS / config.name
        text = render(config)
        if args.check:
            if not path.exists() or path.read_text() != text:
                stale.append(str(path.relative_to(ROOT.parent)))
        else:
            path.write_text(text)
            print(f"wrote {path.relative_to(ROOT.parent)}")
    if stale:
        print(f"stale, run python -m training.zoo_hyperparams: {', '.join(stale)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
