"""``physics.com`` and ``physics.centroidal_inertia`` against MuJoCo's own composite
rigid body of the RMP (``reference/mujoco_rmp.py``: the same mechanism built from
bodies, joints and inertias, never from the core's formulas).

MuJoCo's ``data.crb[leg]`` is the composite inertia of the whole tree about its centre of
mass ``data.subtree_com[leg]``, in world axes (the first six entries, ``cinert`` layout).
The MuJoCo model carries one modelling artefact that the Lagrangian (8) does not: a mass
``ε = ARTEFACT`` at the ankle (its other artefacts are compensated exactly, and the
isotropic ``ε I`` inertias cancel in any frame). So MuJoCo's CoM is ``m b / (m + ε)``
and its inertia exceeds the RMP's by exactly ``μ (|b|² I − b bᵀ)``, ``μ = ε m / (m + ε)``
(two bodies, the reduced mass). With that share removed the two agree to round-off:
measured 1.9e-15 (inertia, absolute, entries ~0.6 kg·m²) and 1.7e-16 m (CoM) at the
paper's start; the tolerances are 64 ε relative. A transposed ``R_PL`` differs by 1e-2.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

mujoco = pytest.importorskip(
    "mujoco", reason="the MuJoCo cross-check needs the `mujoco` package (pip install mujoco)"
)

from reference import mujoco_rmp as mr  # noqa: E402
from rmp_gym import Params, physics  # noqa: E402

EPS = np.finfo(np.float64).eps


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def _states(rng: np.random.Generator, n: int) -> list[physics.State]:
    out = [physics.paper_initial_state()]
    for _ in range(n):
        out.append(
            physics.State(
                rho=float(rng.uniform(0.2, 0.6)),
                r_l=_rotation(rng),
                r_pl=_rotation(rng),
                s=rng.uniform(0.0, 0.15, 3),
            )
        )
    return out


def _mujoco_com_inertia(model: Any, state: physics.State) -> tuple[np.ndarray, np.ndarray, float]:
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = mr.qpos_qvel_from_state(model, state.to_array())
    mujoco.mj_forward(model, data)
    leg = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "leg")
    c = data.crb[leg]
    inertia = np.array([[c[0], c[3], c[4]], [c[3], c[1], c[5]], [c[4], c[5], c[2]]])
    return data.subtree_com[leg].copy(), inertia, float(model.body_subtreemass[leg])


@pytest.mark.parametrize(
    "params",
    [
        {},
        # a humanoid-sized RMP with isotropic frames, as rmp_gym.humanoid fits
        {"m_l": 13.3, "m_p": 4.8, "j_l0": 0.03 * np.eye(3), "j_p0": 0.02 * np.eye(3)},
    ],
    ids=["paper", "humanoid_sized"],
)
def test_com_and_centroidal_inertia_equal_mujocos_composite_body(params: dict) -> None:
    p = Params(params, s_max=1.0).to_dict()
    model = mr.make_model(p)
    m, eps = 6 * p["m_p"] + p["m_l"], mr.ARTEFACT
    mu = eps * m / (m + eps)
    for x in _states(np.random.default_rng(7), 12):
        com_mj, i_mj, mass_mj = _mujoco_com_inertia(model, x)
        b = physics.com(x, params=p)
        i_c = physics.centroidal_inertia(x, params=p)
        assert mass_mj == pytest.approx(m + eps, rel=4 * EPS)
        assert np.allclose(b, x.rho * x.r_l[:, 2], rtol=0, atol=4 * EPS * x.rho)
        assert np.max(np.abs(com_mj * (m + eps) / m - b)) <= 64 * EPS * x.rho
        artefact = mu * (b @ b * np.eye(3) - np.outer(b, b))
        scale = np.abs(i_c).max()
        assert np.max(np.abs(i_mj - artefact - i_c)) <= 64 * EPS * scale
        assert np.array_equal(i_c, i_c.T)


def test_a_wrong_pma_frame_is_caught() -> None:
    """Negative control: the same comparison with ``R_PLᵀ`` for ``R_PL`` fails by far."""
    p = Params().to_dict()
    model = mr.make_model(p)
    x = physics.paper_initial_state()
    _, i_mj, _ = _mujoco_com_inertia(model, x)
    wrong = physics.State(rho=x.rho, r_l=x.r_l, r_pl=x.r_pl.T, s=x.s)
    assert np.max(np.abs(i_mj - physics.centroidal_inertia(wrong, params=p))) > 1e-3


def test_bad_state_raises_naming_the_field() -> None:
    x = physics.paper_initial_state().to_array()
    x[0] = -1.0
    with pytest.raises(ValueError, match=r"state\.rho"):
        physics.centroidal_inertia(x)
    with pytest.raises(ValueError, match="state"):
        physics.com(np.zeros(5))
