"""The claims and numbers of docs/physics.md, recomputed (scripts/physics_facts.py).

Each test checks a claim (rank 17 of 20, which directions are uncontrollable, the
two-DOF ankle's second rest state and its stability, the env's starts) and that the page
states the number as computed, so that a change in the physics shows up here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import rmp_gym
from scripts import physics_facts as pf

PAGE = (Path(__file__).resolve().parents[1] / "docs" / "physics.md").read_text(encoding="utf-8")
# Round-off bounds: the facts below are exact identities evaluated in float64.
ROUND_OFF = 1e-14


def on_page(text: str) -> None:
    assert text in PAGE, f"docs/physics.md should state {text!r}"


@pytest.fixture(scope="module")
def lin() -> dict:
    return pf.linearisation_facts()


def test_linearisation_at_upright_has_rank_17(lin: dict) -> None:
    for case in lin.values():
        assert case["rank"] == 17
        kept, dropped = case["gap"]
        assert kept > 0.1 and dropped < 1e-15  # a clean gap, far from the threshold
    on_page("**17 of 20**")
    on_page(f"at least {min(c['gap'][0] for c in lin.values()):.2f}")
    assert pf.linearisation_facts("fixed_masses")["identity"]["rank"] == 11
    on_page("11 of 20")


def test_uncontrollable_directions_are_the_pma_momentum(lin: dict) -> None:
    for case in lin.values():
        assert case["w_a"] < 1e-15 and case["w_b"] < 1e-15
        assert case["w_basis"] < 1e-13
    on_page("w = J_P(s_e) δΩ_P + D Θ_PL")


def test_unstable_rates_are_proposition_2s() -> None:
    ur = pf.unstable_rates()
    assert len(ur["positive"]) == 2
    for predicted, actual in zip(ur["predicted"], ur["positive"], strict=True):
        assert 0.98 * predicted < actual < predicted  # the hip damping lowers them slightly
        on_page(f"{predicted:.3f}")
        on_page(f"{actual:.3f}")


def test_two_dof_second_rest_state() -> None:
    sr = pf.second_rest_state()
    a1, a2, a3 = rmp_gym.Gains().to_dict()["a"]
    assert sr["V"] == pytest.approx(2 * (a1 + a2), abs=ROUND_OFF)
    on_page(f"V = 2 (a1 + a2) = {sr['V']:.1f}")
    assert sr["tilt_deg"] == pytest.approx(0.0, abs=1e-6)
    assert np.linalg.norm(sr["tau_l"]) < ROUND_OFF and np.linalg.norm(sr["u_s"]) < ROUND_OFF
    assert sr["rate_norm"] < ROUND_OFF
    on_page(f"{sr['f_l']:.4f} N")
    np.testing.assert_allclose(sr["hessian_cardan"], [a2 - a1, a3 - a1], atol=1e-6)
    np.testing.assert_allclose(sr["hessian_so3"], [-(a1 + a2), a2 - a1, a3 - a1], atol=1e-6)
    for v in (a2 - a1, a3 - a1):
        on_page(f"{v:.1f}")
    on_page(f"−{a1 + a2:.1f}")
    # attracting for the two-DOF ankle, left by the full model
    assert sr["two_dof_V60"] == pytest.approx(sr["V"], abs=1e-4)
    np.testing.assert_allclose(sr["two_dof_R60"], np.diag([1.0, -1.0, -1.0]), atol=1e-3)
    on_page(f"V = {sr['two_dof_V0']:.4f} back to V = {sr['two_dof_V60']:.4f}")
    assert sr["full_V60"] < 1e-7
    on_page(f"brings V from {sr['full_V0']:.4f} to below 10⁻⁷")
    on_page(f"≤ a1 + a2 + a3` = {sr['trace_a']:.1f}")


def test_env_starts_stay_on_the_targets_branch_below_the_rest_level() -> None:
    starts = pf.env_starts()
    a1, a2, _ = rmp_gym.Gains().to_dict()["a"]
    for d in starts.values():
        assert d["min_cos_alpha"] > 0 and d["max_cos_beta"] < 0
        assert d["max_V"] < 2 * (a1 + a2)
    d50, d89 = starts[50.0], starts[89.0]
    on_page(f"at least {d50['min_cos_alpha']:.4f}")
    on_page(f"at most {d50['max_cos_beta']:.4f}".replace("-", "−"))
    on_page(f"{d89['min_cos_alpha']:.4f} and {d89['max_cos_beta']:.4f}".replace("-", "−"))
    on_page(f"{d50['max_V']:.3f}")
    on_page(f"{d89['max_V']:.3f} at 89")
