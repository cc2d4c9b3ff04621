"""One env's state and a batched start: ``BatchEnv.state(i)`` is row ``i`` of
``states()``, and ``reset_to_states`` is the sequence of ``reset_to_state`` calls it
replaces, bit for bit; what the envs build on them (frames, ``get_attr("state")``,
reset options) is unchanged."""

from __future__ import annotations

import numpy as np
import pytest

from rmp_gym import RMPBalanceVectorEnv, _rmp_gym, physics
from rmp_gym.render import RMPRenderer
from rmp_gym.sb3 import RMPVecEnv


def _stepped_core(n: int = 5, steps: int = 7) -> _rmp_gym.BatchEnv:
    core = _rmp_gym.BatchEnv(None, n, 3, "next_step", 1)
    rng = np.random.default_rng(0)
    for _ in range(steps):
        core.step(rng.uniform(-1, 1, (n, 7)).astype(np.float32))
    return core


def test_state_is_a_row_of_states() -> None:
    core = _stepped_core()
    states = core.states()
    for i in range(core.num_envs):
        x = core.state(i)
        assert x.shape == (32,) and x.dtype == np.float64
        np.testing.assert_array_equal(x, states[i])
    assert not np.array_equal(states[0], states[1])  # the rows differ, so the index matters


@pytest.mark.parametrize("index", [5, 6, 2**40])
def test_state_index_out_of_range(index: int) -> None:
    with pytest.raises(ValueError, match=r"index: .* is outside \[0, 4\]"):
        _stepped_core().state(index)


def _bits(result: tuple[np.ndarray, dict]) -> list[bytes]:
    obs, info = result
    out = [obs.tobytes()]
    for key in sorted(info):
        value = info[key]
        if isinstance(value, dict):
            out += [value[k].tobytes() for k in sorted(value)]
        else:
            out.append(np.asarray(value).tobytes())
    return out


def test_reset_to_states_equals_reset_to_state_calls() -> None:
    starts = np.stack([physics.paper_initial_state().to_array()] * 3)
    starts[1, 0] = 0.4  # another leg length
    starts[2, 11] = 0.3  # and a rate
    indices = [3, 0, 2]
    one, batch = _stepped_core(), _stepped_core()
    for k, i in enumerate(indices):
        last = one.reset_to_state(i, starts[k])
    assert _bits(batch.reset_to_states(indices, starts)) == _bits(last)
    np.testing.assert_array_equal(batch.states(), one.states())
    # The generators continue alike (the observation noise, the next episodes).
    actions = np.zeros((5, 7), np.float32)
    for _ in range(3):
        assert _bits(batch.step(actions)[::4]) == _bits(one.step(actions)[::4])


def test_reset_to_states_checks_everything_first() -> None:
    core = _stepped_core()
    before = core.states()
    good = physics.paper_initial_state().to_array()
    bad = good.copy()
    bad[0] = 10.0  # beyond rho_max
    with pytest.raises(ValueError, match=r"states\[1\]: .*rho"):
        core.reset_to_states([0, 1], np.stack([good, bad]))
    with pytest.raises(ValueError, match=r"indices\[1\]: 5 is outside \[0, 4\]"):
        core.reset_to_states([0, 5], np.stack([good, good]))
    with pytest.raises(ValueError, match=r"states: expected shape \(2, 32\)"):
        core.reset_to_states([0, 1], np.stack([good] * 3))
    np.testing.assert_array_equal(core.states(), before)  # nothing changed


@pytest.mark.parametrize("overlay", [False, True])
def test_vector_frames_are_each_envs_state(overlay: bool) -> None:
    """Frame ``i`` of a vector ``render()`` is the renderer's picture of env ``i``'s state
    (with the overlay: at its episode's time and Theorem 1's V of that state)."""
    options = {"width": 64, "height": 64, "overlay": overlay}
    env = RMPBalanceVectorEnv(num_envs=3, render_mode="rgb_array", render_options=options)
    env.reset(seed=1)
    for _ in range(4):
        env.step(np.full((3, 7), 0.1, np.float32))
    frames = env.render()
    assert frames is not None and len(frames) == 3
    states = env.states()
    renderer = RMPRenderer(**options)
    for i, frame in enumerate(frames):
        extra = {}
        if overlay:
            extra = {"time_s": 4 * env.config["dt"], "lyapunov": physics.lyapunov(states[i])}
        np.testing.assert_array_equal(frame, renderer.render(states[i], **extra))
    assert not np.array_equal(frames[0], frames[1])


def test_per_env_state_attributes() -> None:
    venv = RMPVecEnv(num_envs=3, seed=2)
    venv.reset()
    venv.step(np.full((3, 7), -0.2, np.float32))
    states = venv.states()
    for i in range(3):
        np.testing.assert_array_equal(venv.get_attr("state", indices=[i])[0], states[i])
        np.testing.assert_array_equal(venv.env_method("states", indices=[i])[0], states[i : i + 1])
