"""The compiled core of `rmp_gym` (PyO3 bindings of `rmp_core`).

Arrays in, fresh arrays out. A state is 32 float64 values: ``ρ, ρ̇, R_L (9, row-major),
Ω_L (3), R_PL (9, row-major), Ω_PL (3), s (3), ṡ (3)`` (``STATE_SLICES``); an input is
``[f_L, τ_L1..3, u_s1..3]``. Parameters, gains, targets and configurations cross as the
typed objects :class:`Params`, :class:`Gains`, :class:`Targets`, :class:`EnvConfig`
(used as they are) or as dicts (read into the same Rust structs, once per call); ``None``:
the defaults. Bad input raises ``ValueError`` (``TypeError`` for a section that is not a
dict) naming the field.
"""

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar, final

import numpy as np
from numpy.typing import NDArray
from typing_extensions import Unpack

from rmp_gym._config_kwargs import EnvConfigKwargs

__all__ = [
    "ACT_DIM",
    "INFO_KEYS",
    "MAX_ENVS",
    "MAX_HORIZON",
    "MAX_PLAN_STEPS",
    "MAX_SAMPLES",
    "MAX_SUBSTEPS",
    "MAX_THREADS",
    "OBS_DIM",
    "SEGMENT_WORK",
    "STATE_LEN",
    "STATE_SHAPES",
    "STATE_SLICES",
    "BatchEnv",
    "EnvConfig",
    "Gains",
    "MlpActor",
    "Mppi",
    "Params",
    "Targets",
    "Theorem1Expert",
    "__version__",
    "actions_to_inputs",
    "centroidal_inertia",
    "classify_equilibrium",
    "closed_loop",
    "com",
    "derivative",
    "energy",
    "equilibrium_names",
    "jacobian",
    "lyapunov",
    "lyapunov_rate",
    "observation_bounds",
    "paper_initial_state",
    "power",
    "project_onto_joint",
    "proposition2_rates",
    "step",
    "theorem1",
    "tilt_deg",
    "validate_state",
]

OBS_DIM: int
"""Length of the observation vector (32)."""
ACT_DIM: int
"""Length of the action vector (7)."""
INFO_KEYS: tuple[str, ...]
"""The info keys of a step, in the core's order (``rmp_core::env::INFO_KEYS``): one array
each in a batch's info dict, which then holds ``reward_terms``, a dict of arrays."""
STATE_LEN: int
"""Length of the flat state vector (32)."""
STATE_SLICES: dict[str, slice]
"""Where each field of the state lies in the flat vector, in the core's order
(``rmp_core::State::FIELDS``): ``x[STATE_SLICES["r_l"]]`` is ``R_L`` row by row."""
STATE_SHAPES: dict[str, tuple[int, ...]]
"""The shape of each field: ``()`` for ``rho``, ``(3, 3)`` for ``r_l``, ``(3,)`` for ``s``."""
MAX_ENVS: int
"""Most envs in one batch (2**24; ``rmp_core::bounds``)."""
MAX_THREADS: int
"""Most worker threads of a batch step (256)."""
MAX_SUBSTEPS: int
MAX_HORIZON: int
MAX_SAMPLES: int
MAX_PLAN_STEPS: int
"""Most integrator steps per control step or per ``step`` call (10 000)."""
SEGMENT_WORK: int
"""Integrator steps (envs × ``substeps``) per worker thread between two looks for Ctrl-C
in a long ``BatchEnv.step`` (2**20, about 0.3 s of one core); a step with no more runs in
one piece."""
__version__: str
"""Version of the compiled crate."""

class _Typed:
    """What the four configuration classes share (not a runtime class)."""

    __hash__: ClassVar[None]  # type: ignore[assignment]

    def to_dict(self) -> dict[str, Any]:
        """Every field as plain Python values (a fresh dict; matrices as lists of rows);
        ``type(self)(d)`` rebuilds an equal object."""

    @staticmethod
    def fields() -> list[dict[str, Any]]:
        """The core's spec of every field (``rmp_core::fields``), in its order, a
        section's fields after it: one dict each with ``path`` (``"start.max_tilt_deg"``),
        ``kind`` (``"float"``, ``"int"``, ``"bool"``, ``"vector"``, ``"matrix"``,
        ``"choice"``, ``"section"``), ``shape``, ``unit``, ``bound`` (``{"kind": "range",
        "min": ..., "max": ...}``, ``"positive"``, ``"count"``, ``"finite"``, ``"spd"``,
        ``"spd_or_zero"``, ``"rotation"``, ``"any"``), ``choices`` (``[{"name", "doc"}]``),
        ``doc`` and ``default``."""

    def __eq__(self, other: object, /) -> bool: ...
    def __getattr__(self, name: str, /) -> Any:
        """A field, as a fresh plain value (``EnvConfig``'s ``params``, ``gains`` and
        ``targets`` as typed objects)."""

    def __setattr__(self, name: str, value: Any, /) -> None: ...
    def __delattr__(self, name: str, /) -> None: ...
    def __dir__(self) -> list[str]: ...
    def __reduce__(self) -> tuple[type, tuple[dict[str, Any]]]: ...
    def __copy__(self) -> Any: ...
    def __deepcopy__(self, memo: Any, /) -> Any: ...

@final
class Params(_Typed):
    """Physical parameters (``rmp_core::Params``), validated when made: the paper's with
    ``values`` (a dict or a ``Params``) and the keyword ``changes`` merged in."""

    def __new__(cls, values: _ParamsLike = None, /, **changes: Any) -> Params: ...
    def replace(self, values: _ParamsLike = None, /, **changes: Any) -> Params:
        """A new, validated ``Params`` with ``values`` and ``changes`` merged in."""

@final
class Gains(_Typed):
    """Theorem 1 gains (``rmp_core::Gains``), validated when made."""

    def __new__(cls, values: _GainsLike = None, /, **changes: Any) -> Gains: ...
    def replace(self, values: _GainsLike = None, /, **changes: Any) -> Gains:
        """A new, validated ``Gains`` with ``values`` and ``changes`` merged in."""

@final
class Targets(_Typed):
    """Theorem 1 targets (``rmp_core::Targets``), validated alone when made (finite, an
    upright ``e2``) and against the parameters' limits where they meet them."""

    def __new__(cls, values: _TargetsLike = None, /, **changes: Any) -> Targets: ...
    def replace(self, values: _TargetsLike = None, /, **changes: Any) -> Targets:
        """A new, validated ``Targets`` with ``values`` and ``changes`` merged in."""

    def validate(self, params: _ParamsLike = None) -> None:
        """Check against the limits of ``params`` (the paper's when ``None``)."""

@final
class EnvConfig(_Typed):
    """An env configuration (``rmp_core::env::EnvConfig``), validated when made: the
    default task with ``values`` and the keyword ``changes`` merged in, nested sections
    key by key (``EnvConfig(action={"tau_l": [5, 5, 5]})``)."""

    def __new__(
        cls, values: _ConfigLike = None, /, **changes: Unpack[EnvConfigKwargs]
    ) -> EnvConfig: ...
    def replace(
        self, values: _ConfigLike = None, /, **changes: Unpack[EnvConfigKwargs]
    ) -> EnvConfig:
        """A new, validated ``EnvConfig`` with ``values`` and ``changes`` merged in."""

    @staticmethod
    def preset(
        name: str, values: _ConfigLike = None, /, **changes: Unpack[EnvConfigKwargs]
    ) -> EnvConfig:
        """A named task of the core (``"balance"``, ``"swing_up"``) with ``values`` and
        ``changes`` merged in."""

_ParamsLike = Params | Mapping[str, Any] | None
_GainsLike = Gains | Mapping[str, Any] | None
_TargetsLike = Targets | Mapping[str, Any] | None
_ConfigLike = EnvConfig | Mapping[str, Any] | None

@final
class BatchEnv:
    """``N`` RMPs reset and stepped together (``rmp_core::env::BatchEnv``)."""

    def __new__(
        cls,
        config: _ConfigLike = None,
        num_envs: int = 1,
        seed: int = 0,
        autoreset_mode: str = "next_step",
        threads: int = 1,
    ) -> BatchEnv:
        """Create ``num_envs`` envs from a configuration; env ``i`` is seeded with
        ``seed + i`` and reset. ``autoreset_mode``: ``"next_step"``, ``"same_step"`` or
        ``"disabled"``."""

    @property
    def num_envs(self) -> int:
        """Number of envs."""

    @property
    def config(self) -> EnvConfig:
        """The validated configuration."""

    def set_config(self, config: EnvConfig | Mapping[str, Any]) -> None:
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
        ``has_final``, ``final_obs`` and ``final_info`` to ``info``.

        A step of more than ``SEGMENT_WORK`` integrator steps (``N × substeps``) per
        worker thread runs in segments of envs and looks for Ctrl-C between them: it
        raises ``KeyboardInterrupt`` within one segment and leaves every env (states,
        generators, counters, last outputs) as it was before the step."""

    def states(self) -> NDArray[np.float64]:
        """The current states, ``N × 32`` float64."""

    def state(self, index: int) -> NDArray[np.float64]:
        """The current state of env ``index`` (32 float64 values): row ``index`` of
        :meth:`states`, without copying the other envs' states."""

    def episode_steps(self) -> NDArray[np.uint64]:
        """Control steps taken in each env's current episode."""

    def episode_params(self, index: int) -> Params:
        """The physical parameters of env ``index``'s current episode."""

    def snapshot(self) -> str:
        """The whole batch (configuration, states, generators, counters) as JSON (what
        pickling an env keeps)."""

    @staticmethod
    def from_snapshot(json: str) -> BatchEnv:
        """Rebuild a batch from :meth:`snapshot`."""

    @staticmethod
    def reason_names() -> list[str]:
        """Names of the termination reasons, indexed by the codes in ``info["reason"]``."""

def validate_state(
    state: NDArray[np.float64], params: _ParamsLike = None, model: str | None = None
) -> None:
    """Validate a flat state against the limits of ``params``."""

def observation_bounds(
    config: _ConfigLike = None,
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Lower and upper bounds of the observation box of a configuration."""

def paper_initial_state() -> NDArray[np.float64]:
    """The paper's initial state (Section 5), flat."""

# Each function of a state takes one state (32,) or a batch (N, 32) (and an input (7,),
# held for every state, or (N, 7)) and answers per state, or with a first axis N: a
# scalar is a float for one state and an (N,) array for a batch (hence `Any`).

def derivative(
    state: NDArray[np.float64],
    input: NDArray[np.float64],
    params: _ParamsLike = None,
    model: str | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The state derivative (eqs. 1–12), flat (``Ṙ = R Ω^×``), and the two-DOF ankle's
    constraint torque; ``(N, 32)`` and ``(N, 3)`` for a batch."""

def step(
    state: NDArray[np.float64],
    input: NDArray[np.float64],
    dt: float,
    params: _ParamsLike = None,
    model: str | None = None,
    integrator: str | None = None,
    substeps: int = 1,
) -> NDArray[np.float64]:
    """Advance by ``dt`` in ``substeps`` integrator steps under the held ``input``."""

def project_onto_joint(
    state: NDArray[np.float64],
    params: _ParamsLike = None,
    model: str | None = None,
) -> NDArray[np.float64]:
    """The state put back onto the model's joints (the two-DOF ankle's Cardan family and
    allowed rates), as the envs do after every control step."""

def energy(state: NDArray[np.float64], params: _ParamsLike = None) -> Any:
    """Total energy ``E = T + V_grav`` (a float; ``(N,)`` for a batch)."""

def power(
    state: NDArray[np.float64],
    input: NDArray[np.float64],
    params: _ParamsLike = None,
    model: str | None = None,
) -> Any:
    """``f_L ρ̇ + τ_Lᵀ Ω_L + u_sᵀ ṡ − Ω_PLᵀ D Ω_PL`` (equals ``dE/dt``)."""

def lyapunov(
    state: NDArray[np.float64],
    params: _ParamsLike = None,
    gains: _GainsLike = None,
    targets: _TargetsLike = None,
) -> Any:
    """Theorem 1's ``V = V_L + V_P`` (eqs. 32, 34)."""

def lyapunov_rate(
    state: NDArray[np.float64], params: _ParamsLike = None, gains: _GainsLike = None
) -> Any:
    """Eq. (39): the closed-loop rate of ``V``."""

def theorem1(
    state: NDArray[np.float64],
    params: _ParamsLike = None,
    gains: _GainsLike = None,
    targets: _TargetsLike = None,
) -> tuple[Any, NDArray[np.float64], NDArray[np.float64]]:
    """Theorem 1's law (eqs. 28–30): ``(f_L, τ_L, u_s)``."""

def tilt_deg(state: NDArray[np.float64]) -> Any:
    """Tilt of the leg from upright, in degrees (``R_L`` must be a rotation)."""

def jacobian(
    state: NDArray[np.float64],
    input: NDArray[np.float64],
    params: _ParamsLike = None,
    model: str | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The linearisation ``(A, B)`` in local coordinates (20 × 20, 20 × 7)."""

def closed_loop(
    state: NDArray[np.float64] | None = None,
    params: _ParamsLike = None,
    gains: _GainsLike = None,
    targets: _TargetsLike = None,
    duration: float = 120.0,
    h: float = 1e-3,
    record_every: float = 0.01,
    model: str | None = None,
    integrator: str | None = None,
) -> dict[str, NDArray[np.float64]]:
    """Theorem 1's closed loop, recorded: ``t``, ``states``, ``inputs``, ``lyapunov``,
    ``energy``."""

def actions_to_inputs(
    actions: NDArray[np.float32], config: _ConfigLike = None
) -> NDArray[np.float64]:
    """The physical inputs ``[f_L, τ_L, u_s]`` (``N × 7``) that clipped actions command."""

@final
class Theorem1Expert:
    """Theorem 1 on observations, with its configuration and gains validated once."""

    def __new__(cls, config: _ConfigLike = None, gains: _GainsLike = None) -> Theorem1Expert: ...
    def actions(self, obs: NDArray[np.float32]) -> NDArray[np.float32]:
        """Actions (``N × 7``) for observations (``N × 32``), mapped into the action box."""

@final
class MlpActor:
    """A learned actor's dense layers, evaluated in float64 in one fixed order."""

    def __new__(
        cls,
        layers: Sequence[tuple[NDArray[np.float64], NDArray[np.float64], str | None]],
        squash: bool = False,
    ) -> MlpActor: ...
    @property
    def inputs(self) -> int: ...
    @property
    def outputs(self) -> int: ...
    def actions(self, obs: NDArray[np.float32]) -> NDArray[np.float32]:
        """Actions (``N × outputs``, clipped to ``[-1, 1]``) for observations
        (``N × inputs``)."""

@final
class Mppi:
    """MPPI planners for ``num_envs`` envs of one task (``rmp_core::mpc``)."""

    def __new__(
        cls,
        config: _ConfigLike = None,
        settings: Mapping[str, Any] | None = None,
        num_envs: int = 1,
        seed: int = 0,
        threads: int = 1,
        terminal: NDArray[np.float64] | None = None,
        feedback: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
    ) -> Mppi: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def threads(self) -> int: ...
    @property
    def settings(self) -> dict[str, Any]: ...
    @property
    def kernel(self) -> str: ...
    @kernel.setter
    def kernel(self, name: str) -> None: ...
    def mean(self, index: int) -> NDArray[np.float32]:
        """Env ``index``'s mean sequence (``horizon × 7``)."""
    def reset(
        self, seeds: Sequence[int | None] | None = None, mask: NDArray[np.bool_] | None = None
    ) -> None:
        """Begin new episodes where ``mask`` holds (all if ``None``)."""
    def plan(self, obs: NDArray[np.float32]) -> NDArray[np.float32]:
        """One control step: actions (``N × 7``) for observations (``N × 32``)."""

def com(state: NDArray[np.float64], params: _ParamsLike = None) -> NDArray[np.float64]:
    """The centre of mass ``b = ρ R_L e3`` in {I}, relative to the CoP (3 values)."""

def centroidal_inertia(
    state: NDArray[np.float64], params: _ParamsLike = None
) -> NDArray[np.float64]:
    """The RMP's centroidal inertia about its CoM in {I} (3 × 3)."""

def classify_equilibrium(state: NDArray[np.float64], tol: float = 1e-9) -> Any:
    """The index in ``equilibrium_names()`` of each state's equilibrium class (a float;
    ``(N,)`` for a batch)."""

def equilibrium_names() -> list[str]:
    """The equilibrium classes, indexed by ``classify_equilibrium``'s codes."""

def proposition2_rates(rho_e: float, params: _ParamsLike = None) -> tuple[float, float]:
    """Proposition 2's ``m g ρ_e / J_L,ii(ρ_e)``, i = 1, 2."""
