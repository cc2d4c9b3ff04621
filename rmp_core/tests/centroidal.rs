//! The centroidal quantities against independent computations.
//!
//! * **Point masses.** `centroidal_inertia` equals the sum, about the CoM, of the leg's
//!   `J_L0` and the frame's `J_P0` turned into {I}, and of the six proof masses as point
//!   masses at `b ± R_P s_i e_i` (parallel-axis theorem, `m_p (|r|² I − r rᵀ)`), which
//!   never uses `K_P(s)`. `com` equals the mass-weighted mean of the bodies' centres.
//! * **Kinetic energy.** With the joints locked (`ρ̇ = 0`, `Ω_PL = 0`, `ṡ = 0`), the
//!   Lagrangian's kinetic energy (8) (`kinetic_energy`) equals König's
//!   `½ m |ḃ|² + ½ ωᵀ I_c ω`, `ω = R_L Ω_L`, `ḃ = ω × b`: the inertia that the energy
//!   sees is the one `centroidal_inertia` reports.
//! * **Frame change.** Rotating {I} about gravity by `Q` maps `I_c ↦ Q I_c Qᵀ`, `b ↦ Q b`.
//!
//! # Tolerances
//! Every quantity is a few products of O(1) matrices: relative round-off of a few ε.
//! The tests allow `64 ε` relative to the inertia's norm (the energy's scale). A wrong
//! frame (`R_PLᵀ` for `R_PL`, {P} for {I}) or a missing term is O(1e-2) relative.

mod common;

use common::*;
use nalgebra::{Matrix3, Vector3};
use rmp_core::math::axis_angle;
use rmp_core::model::{centroidal_inertia, com, kinetic_energy, proof_mass_positions};
use rmp_core::{Params, State};

fn states() -> Vec<State> {
    let mut out = vec![moving_state(), rmp_core::scenario::paper_initial_state()];
    for k in 0..8 {
        let t = k as f64;
        out.push(State {
            rho: 0.2 + 0.05 * t,
            r_l: axis_angle(&Vector3::new(0.3 * t - 1.0, 1.0, 0.2 * t), 0.4 * t - 1.3),
            r_pl: axis_angle(&Vector3::new(1.0, -0.7 * t, 0.5), 0.9 * t - 2.0),
            s: Vector3::new(0.01 * t, 0.15 - 0.015 * t, 0.05 + 0.005 * t),
            ..moving_state()
        });
    }
    out
}

/// `m (|r|² I − r rᵀ)`: a point mass `m` at `r` about the origin.
fn point(m: f64, r: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m
}

#[test]
fn centroidal_inertia_is_the_sum_over_bodies_and_point_masses() {
    let p = Params::default();
    for x in states() {
        let b = com(&x);
        let r_p = x.r_l * x.r_pl;
        let mut i = x.r_l * p.j_l0 * x.r_l.transpose() + r_p * p.j_p0 * r_p.transpose();
        let mut first_moment = b * p.m_l; // the leg sits at b; the frame is massless
        for r in proof_mass_positions(&x) {
            i += point(p.m_p, &(r - b));
            first_moment += r * p.m_p;
        }
        let got = centroidal_inertia(&p, &x);
        let tol = 64.0 * EPS * i.norm();
        assert!((got - i).norm() <= tol, "{}", (got - i).norm());
        let com_of_masses = first_moment / p.total_mass();
        assert!((com_of_masses - b).norm() <= 16.0 * EPS * x.rho, "{}", (com_of_masses - b).norm());
        // b = ρ R_L e3 sits at distance ρ along the leg axis
        assert!((b.norm() - x.rho).abs() <= 4.0 * EPS * x.rho);
    }
}

#[test]
fn locked_kinetic_energy_is_koenig_with_the_centroidal_inertia() {
    let p = Params::default();
    for x0 in states() {
        let x = State { rho_dot: 0.0, omega_pl: Vector3::zeros(), s_dot: Vector3::zeros(), ..x0 };
        let omega = x.r_l * x.omega_l; // in {I}
        let b_dot = omega.cross(&com(&x));
        let koenig = 0.5 * p.total_mass() * b_dot.norm_squared()
            + 0.5 * omega.dot(&(centroidal_inertia(&p, &x) * omega));
        let t = kinetic_energy(&p, &x);
        assert!((koenig - t).abs() <= 64.0 * EPS * t, "{koenig} vs {t}");
    }
    // Negative control: unlocking the hip changes T but not I_c, so the identity fails.
    let x = moving_state();
    let omega = x.r_l * x.omega_l;
    let koenig = 0.5 * p.total_mass() * omega.cross(&com(&x)).norm_squared()
        + 0.5 * omega.dot(&(centroidal_inertia(&p, &x) * omega));
    let t = kinetic_energy(&p, &State { rho_dot: 0.0, s_dot: Vector3::zeros(), ..x });
    assert!((koenig - t).abs() > 1e-3 * t);
}

#[test]
fn heading_change_rotates_com_and_inertia() {
    let p = Params::default();
    for x in states() {
        for angle in [-2.5, 0.3, std::f64::consts::PI] {
            let q = axis_angle(&Vector3::z(), angle);
            let y = x.rotated_about_gravity(angle);
            let want = q * centroidal_inertia(&p, &x) * q.transpose();
            assert!((centroidal_inertia(&p, &y) - want).norm() <= 64.0 * EPS * want.norm());
            assert!((com(&y) - q * com(&x)).norm() <= 16.0 * EPS * x.rho);
        }
    }
}
