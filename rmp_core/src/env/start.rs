//! Random draws of an episode: its start state, its physical parameters (domain
//! randomisation), and the pushes during it. Every draw comes from the env's own
//! generator, in a fixed order, so that a seed fixes the episode.

use crate::env::spec::{EnvConfig, TiltSampling};
use crate::lanes::Real;
use crate::math::axis_angle;
use crate::model::{Inertial, Model, Params, State, cardan_attitude, cardan_rate_correction, solve_spd3};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};

#[inline]
fn sym(rng: &mut ChaCha8Rng, half_width: f64) -> f64 {
    if half_width == 0.0 { 0.0 } else { rng.random_range(-half_width..=half_width) }
}

fn sym3(rng: &mut ChaCha8Rng, half_width: f64) -> Vector3<f64> {
    Vector3::new(sym(rng, half_width), sym(rng, half_width), sym(rng, half_width))
}

/// A uniformly random rotation (Shoemake's method from three uniforms).
fn random_rotation(rng: &mut ChaCha8Rng) -> Matrix3<f64> {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let q = nalgebra::Quaternion::new(
        a * (TAU * u2).sin(),
        a * (TAU * u2).cos(),
        b * (TAU * u3).sin(),
        b * (TAU * u3).cos(),
    );
    *UnitQuaternion::from_quaternion(q).to_rotation_matrix().matrix()
}

/// The scale factors of one episode's `(m_L, m_p, J_L0, J_P0)`: all 1 (nominal), or
/// each `1 + U(−frac, frac)` per [`crate::env::DomainRandomization`].
pub fn episode_scales(config: &EnvConfig, rng: &mut ChaCha8Rng) -> [f64; 4] {
    let dr = &config.randomization;
    if dr.mass_frac > 0.0 || dr.inertia_frac > 0.0 {
        [
            1.0 + sym(rng, dr.mass_frac),
            1.0 + sym(rng, dr.mass_frac),
            1.0 + sym(rng, dr.inertia_frac),
            1.0 + sym(rng, dr.inertia_frac),
        ]
    } else {
        [1.0; 4]
    }
}

/// The actuator-limit scale of one episode: 1, or `1 − U(0, actuator_frac)` per
/// [`crate::env::DomainRandomization::actuator_frac`] (drawn after [`episode_scales`],
/// and only when the fraction is positive, so that other configurations draw as before).
pub fn episode_limit_scale(config: &EnvConfig, rng: &mut ChaCha8Rng) -> f64 {
    scale_down(config.randomization.actuator_frac, rng)
}

/// The observation-noise scale of one episode: 1, or `1 − U(0, noise_frac)` per
/// [`crate::env::DomainRandomization::noise_frac`] (drawn after [`episode_limit_scale`],
/// and only when the fraction is positive, so that other configurations draw as before).
pub fn episode_noise_scale(config: &EnvConfig, rng: &mut ChaCha8Rng) -> f64 {
    scale_down(config.randomization.noise_frac, rng)
}

/// `1 − U(0, frac)`, or 1 without a draw when `frac` is 0.
fn scale_down(frac: f64, rng: &mut ChaCha8Rng) -> f64 {
    if frac > 0.0 { 1.0 - rng.random_range(0.0..=frac) } else { 1.0 }
}

/// The parameters of an episode with [`episode_scales`] `scales`. The batch's hot path
/// applies the same rule to the inertial parameters alone (`scaled_inertial`, tested
/// equal), without building the whole `Params`.
#[inline]
pub fn scaled_params(nominal: &Params, scales: &[f64; 4]) -> Params {
    if *scales == [1.0; 4] {
        return *nominal;
    }
    let mut p = *nominal;
    p.m_l *= scales[0];
    p.m_p *= scales[1];
    p.j_l0 *= scales[2];
    p.j_p0 *= scales[3];
    p
}

/// The inertial parameters of `T::LANES` episodes, lane `i` with the scales
/// `scales[i]`: lane by lane exactly `scaled_params(nominal, scales[i]).inertial()`,
/// without building the [`Params`].
#[inline(always)]
pub(crate) fn scaled_inertial<T: Real>(nominal: &Params, scales: &[&[f64; 4]]) -> Inertial<T> {
    debug_assert_eq!(scales.len(), T::LANES);
    let lanes = |value: f64, k: usize| {
        let mut x = T::zero();
        for (i, s) in scales.iter().enumerate() {
            x.set_lane(i, value * s[k]); // × 1.0 (nominal) is exact
        }
        x
    };
    Inertial {
        m_l: lanes(nominal.m_l, 0),
        j_l0: nominal.j_l0.map(|v| lanes(v, 2)),
        m_p: lanes(nominal.m_p, 1),
        j_p0: nominal.j_p0.map(|v| lanes(v, 3)),
        d: nominal.d.map(T::splat),
        g: T::splat(nominal.g),
    }
}

/// A start state from [`crate::env::StartDistribution`]: tilt in `[0, max_tilt_deg]`
/// (uniform, or uniform over the leg axis's spherical cap, per [`TiltSampling`]) about a
/// uniform horizontal axis, heading uniform, PMA attitude uniform on SO(3), and bounded
/// uniform offsets and rates.
pub fn sample_start(config: &EnvConfig, rng: &mut ChaCha8Rng) -> State {
    let st = &config.start;
    let t = &config.targets;
    let max_tilt = st.max_tilt_deg.to_radians();
    let tilt = match st.tilt_sampling {
        TiltSampling::Angle => rng.random_range(0.0..=max_tilt),
        // Archimedes: the area of the cap Φ ≤ θ is 2π (1 − cos θ), so a uniform leg axis
        // on the cap has 1 − cos Φ uniform in [0, 1 − cos max_tilt].
        TiltSampling::Sphere => {
            let u: f64 = rng.random_range(0.0..=1.0);
            (1.0 - u * (1.0 - max_tilt.cos())).clamp(-1.0, 1.0).acos()
        }
    };
    let azimuth = rng.random_range(0.0..TAU);
    let heading = if st.random_heading { rng.random_range(0.0..TAU) } else { 0.0 };
    let r_pl = if st.random_pma_attitude { random_rotation(rng) } else { Matrix3::identity() };
    let rho = t.rho_e + sym(rng, st.rho_spread);
    let s = t.s_e + sym3(rng, st.s_spread);
    let rho_dot = sym(rng, st.rho_dot_max);
    let omega = sym3(rng, st.omega_l_max);
    let omega_pl = sym3(rng, st.omega_pl_max);
    let s_dot = sym3(rng, st.s_dot_max);
    let (r_l, omega_l) = match config.model {
        Model::TwoDofAnkle => {
            // Leg axis a = R_L e3 = (sin β, −sin α cos β, cos α cos β) for the Cardan family.
            let a = Vector3::new(tilt.sin() * azimuth.cos(), tilt.sin() * azimuth.sin(), -tilt.cos());
            let beta = PI - a.x.clamp(-1.0, 1.0).asin();
            let alpha = a.y.atan2(-a.z);
            let (alpha_dot, beta_dot) = (omega.x, omega.y);
            let w = Vector3::new(alpha_dot * beta.cos(), beta_dot, alpha_dot * beta.sin());
            (cardan_attitude(alpha, beta), w)
        }
        _ => {
            let upright = t.e2;
            let heading_rot = axis_angle(&Vector3::z(), heading);
            let tilt_rot = axis_angle(&Vector3::new(azimuth.cos(), azimuth.sin(), 0.0), tilt);
            (tilt_rot * heading_rot * upright, omega)
        }
    };
    let s_dot = if config.model == Model::FixedMasses { Vector3::zeros() } else { s_dot };
    State { rho, rho_dot, r_l, omega_l, r_pl, omega_pl, s, s_dot }
}

/// Maybe draw a push for this control step: a horizontal impulse (N·s, inertial frame).
pub fn sample_push(config: &EnvConfig, rng: &mut ChaCha8Rng) -> Option<Vector3<f64>> {
    let p = &config.pushes;
    if p.probability <= 0.0 || rng.random::<f64>() >= p.probability {
        return None;
    }
    let mag = rng.random_range(p.impulse[0]..=p.impulse[1]);
    let dir = rng.random_range(0.0..TAU);
    Some(Vector3::new(dir.cos(), dir.sin(), 0.0) * mag)
}

/// Apply an impulse `j` (inertial frame, N·s) at the CoM. With `j_L = R_Lᵀ j`, the
/// impulse changes the momenta conjugate to `ρ̇` and `Ω_L` only:
/// `m Δρ̇ = e3ᵀ j_L`, `J_L(ρ) ΔΩ_L = ρ e3 × j_L` (the moment about the ankle), and the
/// PMA's inertial rate `Ω_P` is unchanged, so `ΔΩ_PL = −R_PLᵀ ΔΩ_L`. The two-DOF ankle
/// adds the constraint impulse along `n(β)` that keeps `nᵀ Ω_L = 0`.
pub fn apply_push(params: &Params, model: Model, x: &mut State, impulse: &Vector3<f64>) {
    let j = x.r_l.tr_mul(impulse);
    let j_l = params.j_l(x.rho);
    let moment = Vector3::new(-x.rho * j.y, x.rho * j.x, 0.0); // ρ e3 × j
    let mut d_omega = solve_spd3(&j_l, &moment);
    if model == Model::TwoDofAnkle {
        d_omega = cardan_rate_correction(params, x, &d_omega);
    }
    x.rho_dot += j.z / params.total_mass();
    x.omega_l += d_omega;
    x.omega_pl -= x.r_pl.tr_mul(&d_omega);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::Lanes;

    #[test]
    fn sphere_starts_are_uniform_over_the_leg_axis() {
        // Archimedes: on the unit sphere, cos Φ of a uniform axis is uniform in [−1, 1],
        // so its mean is 0 and its mean square 1/3 (each within 4 standard errors).
        let config = EnvConfig::swing_up();
        let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(3);
        let n = 40_000;
        let (mut m1, mut m2, mut past_150) = (0.0, 0.0, 0);
        for _ in 0..n {
            let x = sample_start(&config, &mut rng);
            let c = -x.r_l[(2, 2)]; // cos Φ = −e3ᵀ R_L e3
            m1 += c / n as f64;
            m2 += c * c / n as f64;
            past_150 += usize::from(x.tilt().to_degrees() > 150.0);
        }
        let se = |var: f64| 4.0 * (var / n as f64).sqrt();
        assert!(m1.abs() < se(1.0 / 3.0), "mean cos Φ {m1}");
        assert!((m2 - 1.0 / 3.0).abs() < se(4.0 / 45.0), "mean cos² Φ {m2}");
        // The cap past 150° holds (1 − cos 30°)/2 = 6.7 % of the sphere.
        let frac = past_150 as f64 / n as f64;
        assert!((frac - 0.0670).abs() < 0.005, "{frac}");
    }

    #[test]
    fn the_fall_ends_an_episode_only_when_asked() {
        let mut config = EnvConfig::default();
        let t = config.targets;
        let hanging = State::at_rest(t.rho_e, Matrix3::identity(), Matrix3::identity(), t.s_e);
        assert_eq!(crate::env::termination(&config, &hanging), crate::env::Termination::Fell);
        config.terminate_on_fall = false;
        assert_eq!(crate::env::termination(&config, &hanging), crate::env::Termination::None);
        let mut long = hanging;
        long.rho = config.params.rho_max + 0.01;
        assert_eq!(crate::env::termination(&config, &long), crate::env::Termination::LegLimit);
    }

    #[test]
    fn scaled_inertial_is_the_scaled_params_lane_by_lane() {
        let nominal = Params::default();
        let scales = [[1.0; 4], [1.1, 0.9, 1.2, 0.85], [0.8, 1.2, 0.95, 1.05], [1.0, 1.0, 1.0, 1.13]];
        let lanes: Inertial<Lanes<4>> =
            scaled_inertial(&nominal, &[&scales[0], &scales[1], &scales[2], &scales[3]]);
        for (i, s) in scales.iter().enumerate() {
            let want = scaled_params(&nominal, s).inertial();
            let got: Inertial<f64> = scaled_inertial(&nominal, &[s]);
            assert_eq!(got, want);
            assert_eq!(lanes.m_l.0[i], want.m_l);
            assert_eq!(lanes.m_p.0[i], want.m_p);
            assert_eq!(lanes.g.0[i], want.g);
            for k in 0..9 {
                assert_eq!(lanes.j_l0[k].0[i], want.j_l0[k]);
                assert_eq!(lanes.j_p0[k].0[i], want.j_p0[k]);
                assert_eq!(lanes.d[k].0[i], want.d[k]);
            }
        }
    }
}
