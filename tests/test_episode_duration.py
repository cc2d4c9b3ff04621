"""``dt`` and ``max_episode_steps``: an episode lasts ``max_episode_steps · dt`` seconds,
so every front end warns when ``dt`` changes alone, and the docs say so on both fields.
(``gymnasium.make_vec`` passes the registered ``max_episode_steps`` to the vector env
itself, which then cannot tell it from a chosen one: it does not warn.)"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import pytest

import rmp_gym
from rmp_gym.envs.common import EpisodeDurationWarning
from rmp_gym.sb3 import RMPVecEnv

MAKERS: dict[str, Callable[..., Any]] = {
    "make": lambda **kw: gym.make("RMPBalance-v0", **kw),
    "make_swingup": lambda **kw: gym.make("RMPSwingUp-v0", **kw),
    "single": lambda **kw: rmp_gym.RMPBalanceEnv(**kw),
    "vector": lambda **kw: rmp_gym.RMPBalanceVectorEnv(2, **kw),
    "swingup_vector": lambda **kw: rmp_gym.RMPSwingUpVectorEnv(2, **kw),
    "sb3": lambda **kw: RMPVecEnv(2, **kw),
}


@pytest.mark.parametrize("maker", MAKERS)
def test_dt_alone_warns_with_the_duration(maker: str) -> None:
    make = MAKERS[maker]
    steps = 2000 if "swingup" in maker else 1000
    with pytest.warns(EpisodeDurationWarning, match=rf"{steps} control steps: {steps // 100:g} s"):
        make(dt=0.01)
    with pytest.warns(EpisodeDurationWarning, match="max_episode_steps"):
        make(config={"dt": 0.01})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        make(dt=0.01, config={"max_episode_steps": 2 * steps})  # both: no warning
        make(config={"dt": 0.01, "max_episode_steps": 2 * steps})
        make(dt=0.02)  # the task's own dt
        make(config=rmp_gym.EnvConfig(dt=0.01))  # a whole task, built on purpose
        if maker not in ("make", "make_swingup"):
            make(dt=0.01, max_episode_steps=2 * steps)


def test_the_fields_say_the_duration_is_steps_times_dt() -> None:
    docs = {f["path"]: f["doc"] for f in rmp_gym.EnvConfig.fields()}
    assert "max_episode_steps · dt" in docs["dt"]
    assert "max_episode_steps · dt" in docs["max_episode_steps"]
    table = rmp_gym.RMPBalanceEnv.__doc__ or ""
    row = next(line for line in table.splitlines() if line.startswith("| ``dt`` |"))
    assert "max_episode_steps · dt" in row
