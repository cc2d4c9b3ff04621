"""RMPSwingUp-v0: bring the Reaction Mass Pendulum upright from any attitude.

## Description

The almost-global task. The RMP here is the paper's 3D multibody pendulum (Sanyal &
Goswami): a telescopic leg of length ρ and attitude R_L on a spherical ankle, carrying at
its tip (the CoM) a damped ball joint with a proof-mass assembly (PMA) whose three pairs of
masses slide on orthogonal tracks. **The ground plane is not modelled**: the leg may tilt
past 90° and hang below the ankle, and nothing ends the episode when it does. Starting
from a leg axis drawn uniformly over the whole sphere, hanging included, the task is to
bring the leg upright (``R_L e3 = −e3``) at ``ρ_e`` with the masses at ``s_e``, and hold it
there. Theorem 1 of the paper is almost-globally asymptotically stable: its closed loop
brings almost every start to the upright set (all but the stable manifolds of three
saddles), and :class:`rmp_gym.Theorem1Policy` solves this task with the default gains.

This is ``RMPBalance-v0`` with other defaults: the core's named preset
``EnvConfig::swing_up()`` (``rmp_gym.EnvConfig.preset("swing_up")``); every keyword is
merged into it, and ``env.unwrapped.config`` reports it.

## Action Space

``Box(-1, 1, (7,), float32)``, clipped, mapped onto the actuator limits as in
RMPBalance-v0, with a leg that pulls as well as pushes:

| Num | Input | Map | Default range |
|-----|-------|-----|---------------|
| 0 | leg force ``f_L`` (N) | ``f_min + (a+1)/2 (f_max − f_min)`` | [−55, 55] (``a = 0``: 0 N) |
| 1–3 | ankle torque ``τ_L`` in {L} (N·m) | ``a τ_max`` | ±15 |
| 4–6 | proof-mass forces ``u_s`` in {P} (N) | ``a u_max`` | ±2 |

Hanging, Theorem 1's leg force (28) is ``f_L ≈ −m g``: the leg holds the CoM in tension.

## Observation Space

``Box((32,), float32)``, the layout and bounds of RMPBalance-v0:

| Num | Observation | Bounds |
|-----|-------------|--------|
| 0 | ``ρ − ρ_e`` (m) | [ρ_min − ρ_e, ρ_max − ρ_e] |
| 1 | ``ρ̇`` (m/s) | ±5 |
| 2–10 | ``R_L`` row-major | ±1 |
| 11–13 | ``Ω_L`` in {L} (rad/s) | ±50 |
| 14–22 | ``R_PL`` row-major | ±1 |
| 23–25 | ``Ω_PL`` in {P} (rad/s) | ±50 |
| 26–28 | ``s − s_e`` (m) | [s_min − s_e, s_max − s_e] |
| 29–31 | ``ṡ`` (m/s) | ±5 |

## Rewards

RMPBalance-v0's terms and weights, ``r = 1 − 0.5 c_tilt − 0.1 c_ρ − 0.1 c_s − 0.15 c_motion
− 0.15 c_effort ∈ [0, 1]``, except that the tilt cost is ``c_tilt = Φ/180°``
(``reward.tilt_scale_deg = 180``): it falls all the way from hanging to upright, where
RMPBalance-v0's ``min(1, Φ/90°)`` is flat past the fall.

## Starting State

The leg axis uniform on the sphere (``start.max_tilt_deg = 180``,
``start.tilt_sampling = "sphere"``: ``cos Φ`` uniform in [−1, 1]) about a uniform
horizontal axis, hanging included; as in RMPBalance-v0, uniform heading and PMA attitude,
``ρ − ρ_e ∈ ±0.05``, ``s_i − s_e,i ∈ ±0.02``, ``ρ̇ ∈ ±0.05``, ``Ω_L,i ∈ ±0.1``,
``Ω_PL,i ∈ ±0.2``, ``ṡ_i ∈ ±0.01``. ``reset(options={"state": s})`` starts from a given
state, any attitude allowed.

## Episode End

No fall termination (``terminate_on_fall = false``). Terminated when ρ or s leave their
limits, a rate leaves the observation bounds, or the state goes non-finite
(``info["reason"]``: ``"leg_limit"``, ``"mass_limit"``, ``"velocity_limit"``,
``"non_finite"``). Truncated after ``max_episode_steps`` = 2000 steps (40 s at 50 Hz),
as RMPBalance-v0 (``gymnasium.make``'s ``TimeLimit``, or the env itself when made
directly). ``info["is_success"]``: RMPBalance-v0's criterion (tilt ≤ 2°,
‖Ω_L‖ ≤ 0.1 rad/s, |ρ − ρ_e| ≤ 0.02 m), judged at the end of the episode.

## Why these defaults

Measured with ``python -m training.swingup`` (docs/tasks.md, "RMPSwingUp-v0"): Theorem 1
balances 100 % of 4500 held-out starts (Wilson 95 % [99.9, 100]), 1459 of 9000 basin
starts past 150° included, and never saturates.

* The paper's leg stiffness ``k = 0.91 N/m`` lets the swing's centrifugal load stretch
  the leg past ``ρ_max`` (42 % success); the preset's ``k = 400 N/m``, ``γ = 67 N·s/m``
  (critically damped) keep it. Since Theorem 1's ``V`` never increases (39),
  ``½ k (ρ − ρ_e)² ≤ V(0)``, and ``V(0) < 7.2`` for every start here, so
  ``|ρ − ρ_e| < 0.19 m`` unsaturated.
* ``f_L ∈ [−55, 55] N``: the law needs about ``−m g`` (−27.5 N) hanging, plus the
  stiffer leg loop's share; RMPBalance-v0's push-only [0, 55] N loses most starts past
  90°. ``τ_max = 15 N·m`` (RMPBalance-v0's) clears the ``m g ρ_e = 9.6 N·m`` the ankle
  carries at 90°; at 7.5 N·m the basin shrinks to the starts below about 50°.
* 2000 steps: the slowest starts are those near the closed loop's saddles; from rest
  10⁻⁶ ° off a hanging one the leg is balanced within 31.6 s.

## Models

``model="fixed_masses"`` works as in RMPBalance-v0. ``model="two_dof_ankle"`` is
supported, with a caveat: its closed loop can end at the second upright rest state
``R_L = diag(1, −1, −1)`` (docs, "The two-DOF ankle's second rest state"), a strict local
minimum of V under the Cardan joint that starts past 90° can now reach. The leg is then
upright and at rest, so the success criterion (which reads the tilt, not the heading)
counts it as a success; ``info["lyapunov"]`` tells the two apart (5.4 there, 0 at the
target).

## Arguments

Every keyword of RMPBalance-v0 (any field of the Rust ``EnvConfig``, nested dicts merged
into this task's defaults) and ``render_mode="rgb_array"``. The picture is RMPBalance-v0's:
its ground plane stays as a backdrop, the RMP is drawn over it when it hangs below the
ankle, and the tilt bar stops at 90°.

## Vectorized environment

``gymnasium.make_vec("RMPSwingUp-v0", num_envs=N)`` returns the native
:class:`RMPSwingUpVectorEnv` (one Rust batch). For stable-baselines3:
``rmp_gym.sb3.RMPVecEnv(num_envs=N, config=rmp_gym.EnvConfig.preset("swing_up"))``.

## Version History

* v0: initial release.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from gymnasium.vector import AutoresetMode

from rmp_gym._config_kwargs import EnvConfigKwargs
from rmp_gym.config import EnvConfig
from rmp_gym.envs.common import config_from, with_keyword_table
from rmp_gym.envs.rmp_balance import RMPBalanceEnv, RMPBalanceVectorEnv

if TYPE_CHECKING:
    from typing_extensions import Unpack

__all__ = ["PRESET", "RMPSwingUpEnv", "RMPSwingUpVectorEnv"]

#: The core's name of this task's configuration (``EnvConfig::preset``).
PRESET = "swing_up"

_DEFAULTS = EnvConfig.preset(PRESET)
"""This task's defaults: those the constructors' keyword table shows."""


class RMPSwingUpEnv(RMPBalanceEnv):
    __doc__ = with_keyword_table(__doc__, _DEFAULTS)

    def __init__(
        self,
        render_mode: str | None = None,
        render_options: Mapping[str, Any] | None = None,
        *,
        config: EnvConfig | Mapping[str, Any] | None = None,
        **overrides: Unpack[EnvConfigKwargs],
    ) -> None:
        super().__init__(
            render_mode=render_mode,
            render_options=render_options,
            config=config_from(config, overrides, PRESET),
        )


class RMPSwingUpVectorEnv(RMPBalanceVectorEnv):
    """``num_envs`` RMPSwingUp-v0 envs as one Rust batch (see :class:`RMPSwingUpEnv`;
    everything else as :class:`RMPBalanceVectorEnv`)."""

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: str | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        render_options: Mapping[str, Any] | None = None,
        threads: int = 1,
        *,
        config: EnvConfig | Mapping[str, Any] | None = None,
        **overrides: Unpack[EnvConfigKwargs],
    ) -> None:
        super().__init__(
            num_envs=num_envs,
            render_mode=render_mode,
            autoreset_mode=autoreset_mode,
            render_options=render_options,
            threads=threads,
            config=config_from(config, overrides, PRESET),
        )
