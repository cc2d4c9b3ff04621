"""The compiled core of `rmp_gym` (PyO3 bindings of `rmp_core`).

Arrays in, fresh arrays out. A state is 32 float64 values: ``ρ, ρ̇, R_L (9, row-major),
Ω_L (3), R_PL (9, row-major), Ω_PL (3), s (3), ṡ (3)``; an input is
``[f_L, τ_L1..3, u_s1..3]``. Parameters, gains, targets and configurations cross as JSON
strings (``None``: the defaults). Bad input raises ``ValueError`` naming the field.
"""

from collections.abc import Sequence
from typing import Any, final

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "ACT_DIM",
    "MAX_ENVS",
    "MAX_SUBSTEPS",
    "MAX_THREADS",
    "OBS_DIM",
    "STATE_LEN",
    "BatchEnv",
    "Theorem1Expert",
    "__version__",
    "actions_to_inputs",
    "batch_quantity",
    "centroidal_inertia",
    "closed_loop",
    "com",
    "defaults_json",
    "derivative",
    "energy",
    "equilibrium_names",
    "jacobian",
    "lyapunov",
    "lyapunov_rate",
    "observation_bounds",
    "paper_initial_state",
    "power",
    "preset_json",
    "project_onto_joint",
    "proposition2_rates",
    "step",
    "theorem1",
    "tilt_deg",
    "validate_config",
    "validate_gains",
    "validate_params",
    "validate_state",
    "validate_targets",
]

OBS_DIM: int
"""Length of the observation vector (32)."""
ACT_DIM: int
"""Length of the action vector (7)."""
STATE_LEN: int
"""Length of the flat state vector (32)."""
MAX_ENVS: int
"""Most envs in one batch (2**24; ``rmp_core::bounds``)."""
MAX_THREADS: int
"""Most worker threads of a batch step (256)."""
MAX_SUBSTEPS: int
"""Most integrator steps per control step or per ``step`` call (10 000)."""
__version__: str
"""Version of the compiled crate."""

@final
class BatchEnv:
    """``N`` RMPs reset and stepped together (``rmp_core::env::BatchEnv``)."""

    def __new__(
        cls,
        config_json: str | None = None,
        num_envs: int = 1,
        seed: int = 0,
        autoreset_mode: str = "next_step",
        threads: int = 1,
    ) -> BatchEnv:
        """Create ``num_envs`` envs from a JSON configuration; env ``i`` is seeded with
        ``seed + i`` and reset. ``autoreset_mode``: ``"next_step"``, ``"same_step"`` or
        ``"disabled"``."""

    @property
    def num_envs(self) -> int:
        """Number of envs."""

    @property
    def config_json(self) -> str:
        """The validated configuration, as JSON."""

    def set_config(self, config_json: str) -> None:
        """Replace the configuration (validated first: an error changes nothing);
        running episodes continue under it, so callers reset next."""
    @property
    def threads(self) -> int:
        """Worker threads a step may use (results do not depend on it)."""

    @threads.setter
    def threads(self, value: int) -> None: ...
    @property
    def kernel(self) -> str:
        """The kernel that integrates a step: ``"scalar"``, ``"lanes"`` or
        ``"lanes_avx2"`` (results do not depend on it; the default is the fastest this
        CPU runs)."""

    @kernel.setter
    def kernel(self, value: str) -> None: ...
    @staticmethod
    def supported_kernels() -> list[str]:
        """The kernels this CPU runs, from the slowest."""
    def reset(
        self, seeds: Sequence[int | None] | None = None, mask: NDArray[np.bool_] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset the envs selected by ``mask`` (all when ``None``), reseeding env ``i``
        with ``seeds[i]`` where given; returns ``(obs, info)`` for all envs."""

    def reset_to_state(
        self, index: int, state: NDArray[np.float64]
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Start env ``index`` from a flat 32-value state (validated)."""

    def reset_to_states(
        self, indices: Sequence[int], states: NDArray[np.float64]
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Start env ``indices[k]`` from row ``k`` of ``states`` (``len(indices) × 32``), as
        that many :meth:`reset_to_state` calls would, gathering the outputs once; every
        index and row is checked before any env changes."""

    def step(
        self, actions: NDArray[np.float32]
    ) -> tuple[
        NDArray[np.float32],
        NDArray[np.float32],
        NDArray[np.bool_],
        NDArray[np.bool_],
        dict[str, Any],
    ]:
        """Step every env with its row of ``actions`` (``N × 7`` float32): returns
        ``(obs, reward, terminated, truncated, info)``; same-step mode adds
        ``has_final``, ``final_obs`` and ``final_info`` to ``info``."""

    def states(self) -> NDArray[np.float64]:
        """The current states, ``N × 32`` float64."""

    def state(self, index: int) -> NDArray[np.float64]:
        """The current state of env ``index`` (32 float64 values): row ``index`` of
        :meth:`states`, without copying the other envs' states."""

    def episode_steps(self) -> NDArray[np.uint64]:
        """Control steps taken in each env's current episode."""

    def episode_params_json(self, index: int) -> str:
        """The physical parameters of env ``index``'s current episode, as JSON."""

    def snapshot(self) -> str:
        """The whole batch (configuration, states, generators, counters) as JSON."""

    @staticmethod
    def from_snapshot(json: str) -> BatchEnv:
        """Rebuild a batch from :meth:`snapshot`."""

    @staticmethod
    def reason_names() -> list[str]:
        """Names of the termination reasons, indexed by the codes in ``info["reason"]``."""

def defaults_json() -> tuple[str, str, str, str]:
    """The paper's parameters, gains, targets and the default task, as JSON."""

def preset_json(name: str) -> str:
    """The configuration of a named task (``"balance"``, ``"swing_up"``) as JSON."""

def validate_params(params_json: str | None = None) -> str:
    """Validate parameters (missing keys: the paper's); the complete set as JSON."""

def validate_gains(gains_json: str | None = None) -> str:
    """Validate Theorem 1 gains; the complete set as JSON."""

def validate_targets(targets_json: str | None = None, params_json: str | None = None) -> str:
    """Validate targets against ``params_json``; the complete set as JSON."""

def validate_config(config_json: str | None = None) -> str:
    """Validate an env configuration; the complete one as JSON."""

def validate_state(
    state: NDArray[np.float64], params_json: str | None = None, model: str | None = None
) -> None:
    """Validate a flat state against the limits of ``params_json``."""

def observation_bounds(
    config_json: str | None = None,
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Lower and upper bounds of the observation box of a configuration."""

def paper_initial_state() -> NDArray[np.float64]:
    """The paper's initial state (Section 5), flat."""

def derivative(
    state: NDArray[np.float64],
    input: NDArray[np.float64],
    params_json: str | None = None,
    model: str | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The state derivative (eqs. 1–12), flat (``Ṙ = R Ω^×``), and the two-DOF ankle's
    constraint torque."""

def step(
    state: NDArray[np.float64],
    input: NDArray[np.float64],
    dt: float,
    params_json: str | None = None,
    model: str | None = None,
    integrator: str | None = None,
    substeps: int = 1,
) -> NDArray[np.float64]:
    """Advance by ``dt`` in ``substeps`` integrator steps under the held ``input``."""

def project_onto_joint(
    state: NDArray[np.float64],
    params_json: str | None = None,
    model: str | None = None,
) -> NDArray[np.float64]:
    """The state put back onto the model's joints (the two-DOF ankle's Cardan family and
    allowed rates), as the envs do after every control step."""

def energy(state: NDArray[np.float64], params_json: str | None = None) -> float:
    """Total energy ``E = T + V_grav``."""

def power(
    state: NDArray[np.float64],
    input: NDArray[np.float64],
    params_json: str | None = None,
    model: str | None = None,
) -> float:
    """``f_L ρ̇ + τ_Lᵀ Ω_L + u_sᵀ ṡ − Ω_PLᵀ D Ω_PL`` (equals ``dE/dt``)."""

def lyapunov(
    state: NDArray[np.float64],
    params_json: str | None = None,
    gains_json: str | None = None,
    targets_json: str | None = None,
) -> float:
    """Theorem 1's ``V = V_L + V_P`` (eqs. 32, 34)."""

def lyapunov_rate(
    state: NDArray[np.float64], params_json: str | None = None, gains_json: str | None = None
) -> float:
    """Eq. (39): the closed-loop rate of ``V``."""

def theorem1(
    state: NDArray[np.float64],
    params_json: str | None = None,
    gains_json: str | None = None,
    targets_json: str | None = None,
) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Theorem 1's law (eqs. 28–30): ``(f_L, τ_L, u_s)``."""

def tilt_deg(state: NDArray[np.float64]) -> float:
    """Tilt of the leg from upright, in degrees (not validated)."""

def jacobian(
    state: NDArray[np.float64],
    input: NDArray[np.float64],
    params_json: str | None = None,
    model: str | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The linearisation ``(A, B)`` in local coordinates (20 × 20, 20 × 7)."""

def closed_loop(
    state: NDArray[np.float64] | None = None,
    params_json: str | None = None,
    gains_json: str | None = None,
    targets_json: str | None = None,
    duration: float = 120.0,
    h: float = 1e-3,
    record_every: float = 0.01,
    model: str | None = None,
    integrator: str | None = None,
) -> dict[str, NDArray[np.float64]]:
    """Theorem 1's closed loop, recorded: ``t``, ``states``, ``inputs``, ``lyapunov``,
    ``energy``."""

def actions_to_inputs(
    actions: NDArray[np.float32], config_json: str | None = None
) -> NDArray[np.float64]:
    """The physical inputs ``[f_L, τ_L, u_s]`` (``N × 7``) that clipped actions command."""

@final
class Theorem1Expert:
    """Theorem 1 on observations, with its configuration and gains parsed once."""

    def __new__(
        cls, config_json: str | None = None, gains_json: str | None = None
    ) -> Theorem1Expert: ...
    def actions(self, obs: NDArray[np.float32]) -> NDArray[np.float32]:
        """Actions (``N × 7``) for observations (``N × 32``), mapped into the action box."""

def com(state: NDArray[np.float64], params_json: str | None = None) -> NDArray[np.float64]:
    """The centre of mass ``b = ρ R_L e3`` in {I}, relative to the CoP (3 values)."""

def centroidal_inertia(
    state: NDArray[np.float64], params_json: str | None = None
) -> NDArray[np.float64]:
    """The RMP's centroidal inertia about its CoM in {I} (3 × 3)."""

def batch_quantity(
    quantity: str,
    states: NDArray[np.float64],
    params_json: str | None = None,
    gains_json: str | None = None,
    targets_json: str | None = None,
    tol: float = 1e-9,
) -> NDArray[np.float64]:
    """A per-state quantity of ``N × 32`` states, ``N × k``."""

def equilibrium_names() -> list[str]:
    """The equilibrium classes, indexed by ``batch_quantity("equilibrium", ...)``'s codes."""

def proposition2_rates(rho_e: float, params_json: str | None = None) -> tuple[float, float]:
    """Proposition 2's ``m g ρ_e / J_L,ii(ρ_e)``, i = 1, 2."""
