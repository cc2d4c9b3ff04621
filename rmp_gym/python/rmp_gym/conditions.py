"""The benchmark's conditions: named overrides of the default task's configuration."""

from __future__ import annotations

from typing import Any

from rmp_gym.config import EnvConfig


def _halved_limits(preset: str | None = None) -> dict[str, Any]:
    """The actuator limits of the default task (or of ``preset``) halved about the
    midpoint of ``f_L``."""
    a = (EnvConfig.preset(preset) if preset else EnvConfig()).action
    f0, f1 = a["f_l"]
    mid, half = 0.5 * (f0 + f1), 0.25 * (f1 - f0)
    return {
        "f_l": [mid - half, mid + half],
        "tau_l": [0.5 * t for t in a["tau_l"]],
        "u_s": [0.5 * u for u in a["u_s"]],
    }


#: Each condition is (description, config overrides, start from the paper's state?).
CONDITIONS: dict[str, tuple[str, dict[str, Any], bool]] = {
    "nominal": ("the default task", {}, False),
    "saturation": (
        "actuator limits halved (|τ_L,i| ≤ 7.5 N·m, |u_s,i| ≤ 1 N, f_L ∈ [13.75, 41.25] N)",
        {"action": _halved_limits()},
        False,
    ),
    "pushes": (
        "random horizontal impulses at the CoM: 1 % chance per step, 0.5–1.5 N·s",
        {"pushes": {"probability": 0.01, "impulse": [0.5, 1.5]}},
        False,
    ),
    "mismatch": (
        "masses and inertias randomised ±20 % per episode (controllers keep nominal ones)",
        {"randomization": {"mass_frac": 0.2, "inertia_frac": 0.2}},
        False,
    ),
    "noise": (
        "Gaussian observation noise, σ = 0.02 on every component",
        {"obs_noise_std": 0.02},
        False,
    ),
    "paper_start": ("the Section 5 initial state (Φ(0) = 48.6°)", {}, True),
}


def push_envelope_condition(magnitude: float) -> dict[str, Any]:
    """Pushes of one fixed magnitude (N·s), 0.5 % chance per step (≈ 5 per episode)."""
    return {"pushes": {"probability": 0.005, "impulse": [magnitude, magnitude]}}


#: RMPSwingUp-v0's conditions: (description, overrides of its preset ``swing_up``, start
#: from the paper's state?). The same disturbances as RMPBalance-v0's, on its task; the
#: paper's start (48.6°) is RMPBalance-v0's question, not this task's.
SWINGUP_CONDITIONS: dict[str, tuple[str, dict[str, Any], bool]] = {
    "swingup_nominal": ("RMPSwingUp-v0: starts over the whole sphere, no fall", {}, False),
    "swingup_saturation": (
        "RMPSwingUp-v0 with its actuator limits halved (|τ_L,i| ≤ 7.5 N·m, below "
        "m g ρ_e = 9.6 N·m; |u_s,i| ≤ 1 N; f_L ∈ [−27.5, 27.5] N)",
        {"action": _halved_limits("swing_up")},
        False,
    ),
    "swingup_pushes": (
        "RMPSwingUp-v0 with random pushes: 1 % chance per step, 0.5–1.5 N·s",
        {"pushes": {"probability": 0.01, "impulse": [0.5, 1.5]}},
        False,
    ),
    "swingup_mismatch": (
        "RMPSwingUp-v0, masses and inertias randomised ±20 % per episode",
        {"randomization": {"mass_frac": 0.2, "inertia_frac": 0.2}},
        False,
    ),
    "swingup_noise": (
        "RMPSwingUp-v0 with Gaussian observation noise, σ = 0.02 on every component",
        {"obs_noise_std": 0.02},
        False,
    ),
}
