//! The observation vector (32 × f32) and its bounds.
//!
//! | index  | quantity            | frame | bounds                         |
//! |--------|---------------------|-------|--------------------------------|
//! | 0      | `ρ − ρ_e`           |       | `[ρ_min − ρ_e, ρ_max − ρ_e]`   |
//! | 1      | `ρ̇`                 |       | `±RHO_DOT_LIMIT`               |
//! | 2–10   | `R_L` (row-major)   | L→I   | `±1`                           |
//! | 11–13  | `Ω_L`               | {L}   | `±OMEGA_LIMIT`                 |
//! | 14–22  | `R_PL` (row-major)  | P→L   | `±1`                           |
//! | 23–25  | `Ω_PL`              | {P}   | `±OMEGA_LIMIT`                 |
//! | 26–28  | `s − s_e`           | {P}   | `[s_min − s_e,i, s_max − s_e,i]` |
//! | 29–31  | `ṡ`                 | {P}   | `±S_DOT_LIMIT`                 |

use crate::env::spec::EnvConfig;
use crate::model::{State, StateOf};
use nalgebra::{Matrix3, Vector3};

/// Length of the observation vector.
pub const OBS_DIM: usize = 32;
/// Length of the action vector `[f_L, τ_L1..3, u_s1..3]`.
pub const ACT_DIM: usize = 7;
pub use crate::env::spec::{OMEGA_LIMIT, RHO_DOT_LIMIT, S_DOT_LIMIT};

/// The observation is the state's flat layout ([`State::to_array`]) in `f32`, with
/// `ρ` and `s` taken relative to their targets.
const _: () = assert!(OBS_DIM == State::LEN);

/// Lower and upper bounds of the observation box for `config`.
pub fn observation_bounds(config: &EnvConfig) -> ([f32; OBS_DIM], [f32; OBS_DIM]) {
    let (p, t) = (&config.params, &config.targets);
    let bound = |sign: f64, rho: f64, s: f64| StateOf {
        rho: rho - t.rho_e,
        rho_dot: sign * RHO_DOT_LIMIT,
        r_l: Matrix3::repeat(sign),
        omega_l: Vector3::repeat(sign * OMEGA_LIMIT),
        r_pl: Matrix3::repeat(sign),
        omega_pl: Vector3::repeat(sign * OMEGA_LIMIT),
        s: Vector3::repeat(s) - t.s_e,
        s_dot: Vector3::repeat(sign * S_DOT_LIMIT),
    };
    let f32s = |x: State| x.to_array().map(|v| v as f32);
    (f32s(bound(-1.0, p.rho_min, p.s_min)), f32s(bound(1.0, p.rho_max, p.s_max)))
}

/// Whether the rates are within the observation bounds.
pub fn rates_within_limits(x: &State) -> bool {
    x.rho_dot.abs() <= RHO_DOT_LIMIT
        && x.omega_l.amax() <= OMEGA_LIMIT
        && x.omega_pl.amax() <= OMEGA_LIMIT
        && x.s_dot.amax() <= S_DOT_LIMIT
}

/// [`rates_within_limits`], or an error naming the first rate past its limit
/// (`state.omega_l[0] = 1e300 is outside [-50, 50]`): a state an episode cannot start
/// from, since its first step would end it (`velocity_limit`).
pub fn check_rates(x: &State) -> crate::Result<()> {
    let check = |field: String, v: f64, limit: f64| {
        if v.abs() <= limit {
            Ok(())
        } else {
            Err(crate::RmpError::OutOfRange { field, value: v, min: -limit, max: limit })
        }
    };
    check("state.rho_dot".into(), x.rho_dot, RHO_DOT_LIMIT)?;
    for i in 0..3 {
        check(format!("state.omega_l[{i}]"), x.omega_l[i], OMEGA_LIMIT)?;
        check(format!("state.omega_pl[{i}]"), x.omega_pl[i], OMEGA_LIMIT)?;
        check(format!("state.s_dot[{i}]"), x.s_dot[i], S_DOT_LIMIT)?;
    }
    Ok(())
}

/// Write the noiseless observation of `x` into `out`.
#[inline]
pub fn encode(config: &EnvConfig, x: &State, out: &mut [f32]) {
    let t = &config.targets;
    let mut d = *x;
    d.rho -= t.rho_e;
    d.s -= t.s_e;
    for (o, v) in out[..OBS_DIM].iter_mut().zip(d.to_array()) {
        *o = v as f32;
    }
}

/// The state an observation describes (rotations as observed, not re-projected).
#[inline]
pub fn decode(config: &EnvConfig, obs: &[f32]) -> State {
    let t = &config.targets;
    let mut a = [0.0; OBS_DIM];
    for (a, o) in a.iter_mut().zip(&obs[..OBS_DIM]) {
        *a = f64::from(*o);
    }
    let mut x = State::from_array(&a);
    x.rho += t.rho_e;
    x.s += t.s_e;
    x
}

/// Clip an observation into the box of [`observation_bounds`] (noise, or a terminal
/// state past a rate limit, can leave it). The bounds are written out by index here, as
/// in the table above, instead of built with [`observation_bounds`]: building the two
/// arrays at every observation cost 350 instructions per env-step (callgrind), a tenth
/// of the AVX2 step. A unit test holds the two to the same box.
#[inline]
pub fn clip_to_bounds(config: &EnvConfig, obs: &mut [f32]) {
    let (p, t) = (&config.params, &config.targets);
    let c = |v: &mut f32, lo: f64, hi: f64| *v = v.clamp(lo as f32, hi as f32);
    c(&mut obs[0], p.rho_min - t.rho_e, p.rho_max - t.rho_e);
    c(&mut obs[1], -RHO_DOT_LIMIT, RHO_DOT_LIMIT);
    for i in 0..9 {
        c(&mut obs[2 + i], -1.0, 1.0);
        c(&mut obs[14 + i], -1.0, 1.0);
    }
    for i in 0..3 {
        c(&mut obs[11 + i], -OMEGA_LIMIT, OMEGA_LIMIT);
        c(&mut obs[23 + i], -OMEGA_LIMIT, OMEGA_LIMIT);
        c(&mut obs[26 + i], p.s_min - t.s_e[i], p.s_max - t.s_e[i]);
        c(&mut obs[29 + i], -S_DOT_LIMIT, S_DOT_LIMIT);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The clip's box is [`observation_bounds`]'s.
    #[test]
    fn the_clip_is_the_bounds_box() {
        let mut config = EnvConfig::default();
        config.targets.s_e.y += 0.01;
        let (lo, hi) = observation_bounds(&config);
        let mut below = [-1e9f32; OBS_DIM];
        let mut above = [1e9f32; OBS_DIM];
        clip_to_bounds(&config, &mut below);
        clip_to_bounds(&config, &mut above);
        assert_eq!((below, above), (lo, hi));
    }
}
