//! Helpers shared by the property tests: test inputs, central differences, the
//! integrator's own local-error estimate, and a metric on the state space.
#![allow(dead_code)]

use nalgebra::{Matrix3, Vector3};
use rmp_core::math::{axis_angle, vee};
use rmp_core::{Input, Integrator, Model, Params, State};

/// Unit round-off of `f64` (`2⁻⁵²`).
pub const EPS: f64 = f64::EPSILON;

/// Smooth open-loop inputs: in each of the seven inputs `[f_L, τ_L, u_s]` a sine of
/// its own amplitude, frequency (1.3 to 7.1 rad/s) and phase.
pub fn sines(t: f64) -> Input {
    const W: [f64; 7] = [1.3, 2.1, 2.9, 3.7, 4.6, 5.8, 7.1];
    const A: [f64; 7] = [0.5, 0.4, -0.3, 0.2, 0.05, -0.06, 0.04];
    Input::from_array(&std::array::from_fn(|i| A[i] * (W[i] * t + 0.7 * i as f64).sin()))
}

/// Leg length about which the test springs act (m): the paper's `ρ(0)`.
pub const RHO_0: f64 = 0.41;
/// Proof-mass positions about which the test springs act (m): the paper's `s(0)`.
pub const S_0: Vector3<f64> = Vector3::new(0.05145, 0.03675, 0.04116);

/// Conservative inputs: linear springs on the leg length and the proof masses and a
/// constant leg force, `f_L = f_bias − k_ρ (ρ − ρ₀)`, `u_s = −k_s (s − s₀)`, `τ_L = 0`.
#[derive(Debug, Clone, Copy)]
pub struct Springs {
    /// Leg-length stiffness `k_ρ` (N/m).
    pub k_rho: f64,
    /// Proof-mass stiffness `k_s` (N/m).
    pub k_s: f64,
    /// Constant leg force `f_bias` (N).
    pub f_bias: f64,
}

impl Springs {
    /// Springs that hold a leg swinging about the hanging position: `f_bias = −m g`
    /// carries the weight, `k_ρ = 200 N/m` (`√(k_ρ/m) ≈ 8.5 rad/s`) and `k_s = 20 N/m`
    /// (`√(k_s/2m_p) ≈ 5.6 rad/s`) the rest.
    pub fn hanging(p: &Params) -> Self {
        Self { k_rho: 200.0, k_s: 20.0, f_bias: -p.total_mass() * p.g }
    }

    /// The inputs at `x`.
    pub fn input(&self, x: &State) -> Input {
        Input {
            f_l: self.f_bias - self.k_rho * (x.rho - RHO_0),
            tau_l: Vector3::zeros(),
            u_s: -(x.s - S_0) * self.k_s,
        }
    }

    /// Their potential, `½ k_ρ (ρ − ρ₀)² + ½ k_s |s − s₀|² − f_bias ρ`.
    pub fn energy(&self, x: &State) -> f64 {
        0.5 * self.k_rho * (x.rho - RHO_0).powi(2) + 0.5 * self.k_s * (x.s - S_0).norm_squared()
            - self.f_bias * x.rho
    }
}

/// The sum of two inputs.
pub fn add(a: &Input, b: &Input) -> Input {
    Input { f_l: a.f_l + b.f_l, tau_l: a.tau_l + b.tau_l, u_s: a.u_s + b.u_s }
}

/// 4th-order central difference `f′(t_i) ≈ (f_{i−2} − 8f_{i−1} + 8f_{i+1} − f_{i+2})/(12h)`,
/// truncation `h⁴ f⁽⁵⁾/30`, round-off gain `Σ|c| = 3/2` (over `h`).
pub fn d1_central4(f: &[f64], i: usize, h: f64) -> f64 {
    (f[i - 2] - 8.0 * f[i - 1] + 8.0 * f[i + 1] - f[i + 2]) / (12.0 * h)
}

/// 6th-order central difference, truncation `h⁶ f⁽⁷⁾/140`, round-off gain
/// `Σ|c| = 110/60` (over `h`).
pub fn d1_central6(f: &[f64], i: usize, h: f64) -> f64 {
    (-f[i - 3] + 9.0 * f[i - 2] - 45.0 * f[i - 1] + 45.0 * f[i + 1] - 9.0 * f[i + 2] + f[i + 3]) / (60.0 * h)
}

/// Round-off gain `Σ|c|` of [`d1_central6`].
pub const CENTRAL6_GAIN: f64 = 110.0 / 60.0;

/// The local error of `q` per unit time that one step of `h` from `(t, x)` makes,
/// estimated by step doubling (Richardson, order 4):
/// `(16/15) (q(Ψ_h x) − q(Ψ_{h/2} Ψ_{h/2} x)) / h`.
///
/// A method of order 4 follows, to leading order, the exact flow of a modified
/// vector field `f + h⁴ g`; along the numerical trajectory `dq/dt` then differs from
/// its exact value by `h⁴ ∇q·g`, which is what this returns (to `O(h⁵)`).
#[allow(clippy::too_many_arguments)]
pub fn local_rate_error<F, Q>(
    integrator: Integrator,
    params: &Params,
    model: Model,
    x: &State,
    t: f64,
    h: f64,
    input: &mut F,
    q: Q,
) -> f64
where
    F: FnMut(f64, &State) -> Input,
    Q: Fn(&State) -> f64,
{
    let one = integrator.step(params, model, x, t, h, input);
    let half = integrator.step(params, model, x, t, 0.5 * h, input);
    let two = integrator.step(params, model, &half, t + 0.5 * h, 0.5 * h, input);
    (q(&one) - q(&two)) * (16.0 / 15.0) / h
}

/// Geodesic angle `|log(aᵀ b)|` between two rotations, accurate near zero.
pub fn rotation_angle(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    let q = a.tr_mul(b);
    vee(&q).norm().atan2(0.5 * (q.trace() - 1.0))
}

/// The distance on `SO(3) × SO(3) × ℝ¹⁴`: the geodesic angles of the two rotations
/// (rad) and the Euclidean distances of the other components (m, m/s, rad/s), in
/// quadrature.
pub fn state_distance(a: &State, b: &State) -> f64 {
    (rotation_angle(&a.r_l, &b.r_l).powi(2)
        + rotation_angle(&a.r_pl, &b.r_pl).powi(2)
        + (a.rho - b.rho).powi(2)
        + (a.rho_dot - b.rho_dot).powi(2)
        + (a.omega_l - b.omega_l).norm_squared()
        + (a.omega_pl - b.omega_pl).norm_squared()
        + (a.s - b.s).norm_squared()
        + (a.s_dot - b.s_dot).norm_squared())
    .sqrt()
}

/// A state with every rate nonzero, the leg 0.5 rad from hanging, the PMA and the
/// proof masses where the paper starts them.
pub fn moving_state() -> State {
    State {
        rho_dot: 0.05,
        r_l: axis_angle(&Vector3::new(1.0, 0.5, 0.2), 0.5),
        omega_l: Vector3::new(0.4, -0.3, 0.2),
        omega_pl: Vector3::new(-0.5, 0.8, 0.6),
        s_dot: Vector3::new(0.02, -0.03, 0.01),
        ..rmp_core::scenario::paper_initial_state()
    }
}

/// The paper's parameters with the hip damping removed (`D = 0`).
pub fn undamped() -> Params {
    Params { d: Matrix3::zeros(), ..Params::default() }
}
