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

use crate::env::EnvConfig;
use crate::model::State;
use nalgebra::{Matrix3, Vector3};

/// Length of the observation vector.
pub const OBS_DIM: usize = 32;
/// Length of the action vector `[f_L, τ_L1..3, u_s1..3]`.
pub const ACT_DIM: usize = 7;
/// Bound on `|ρ̇|` (m/s): beyond it the episode ends (`velocity_limit`).
pub const RHO_DOT_LIMIT: f64 = 5.0;
/// Bound on each component of `Ω_L` and `Ω_PL` (rad/s): beyond it the episode ends.
pub const OMEGA_LIMIT: f64 = 50.0;
/// Bound on each `|ṡ_i|` (m/s): beyond it the episode ends.
pub const S_DOT_LIMIT: f64 = 5.0;

/// Lower and upper bounds of the observation box for `config`.
pub fn observation_bounds(config: &EnvConfig) -> ([f32; OBS_DIM], [f32; OBS_DIM]) {
    let (p, t) = (&config.params, &config.targets);
    let mut lo = [0f32; OBS_DIM];
    let mut hi = [0f32; OBS_DIM];
    let mut set = |i: usize, l: f64, h: f64| {
        lo[i] = l as f32;
        hi[i] = h as f32;
    };
    set(0, p.rho_min - t.rho_e, p.rho_max - t.rho_e);
    set(1, -RHO_DOT_LIMIT, RHO_DOT_LIMIT);
    for i in 0..9 {
        set(2 + i, -1.0, 1.0);
        set(14 + i, -1.0, 1.0);
    }
    for i in 0..3 {
        set(11 + i, -OMEGA_LIMIT, OMEGA_LIMIT);
        set(23 + i, -OMEGA_LIMIT, OMEGA_LIMIT);
        set(26 + i, p.s_min - t.s_e[i], p.s_max - t.s_e[i]);
        set(29 + i, -S_DOT_LIMIT, S_DOT_LIMIT);
    }
    (lo, hi)
}

/// Whether the rates are within the observation bounds.
pub fn rates_within_limits(x: &State) -> bool {
    x.rho_dot.abs() <= RHO_DOT_LIMIT
        && x.omega_l.amax() <= OMEGA_LIMIT
        && x.omega_pl.amax() <= OMEGA_LIMIT
        && x.s_dot.amax() <= S_DOT_LIMIT
}

/// Write the noiseless observation of `x` into `out`.
#[inline]
pub fn encode(config: &EnvConfig, x: &State, out: &mut [f32]) {
    let t = &config.targets;
    out[0] = (x.rho - t.rho_e) as f32;
    out[1] = x.rho_dot as f32;
    for i in 0..3 {
        for j in 0..3 {
            out[2 + 3 * i + j] = x.r_l[(i, j)] as f32;
            out[14 + 3 * i + j] = x.r_pl[(i, j)] as f32;
        }
        out[11 + i] = x.omega_l[i] as f32;
        out[23 + i] = x.omega_pl[i] as f32;
        out[26 + i] = (x.s[i] - t.s_e[i]) as f32;
        out[29 + i] = x.s_dot[i] as f32;
    }
}

/// The state an observation describes (rotations as observed, not re-projected).
#[inline]
pub fn decode(config: &EnvConfig, obs: &[f32]) -> State {
    let t = &config.targets;
    let o = |i: usize| obs[i] as f64;
    let v = |i: usize| Vector3::new(o(i), o(i + 1), o(i + 2));
    State {
        rho: o(0) + t.rho_e,
        rho_dot: o(1),
        r_l: Matrix3::from_fn(|i, j| o(2 + 3 * i + j)),
        omega_l: v(11),
        r_pl: Matrix3::from_fn(|i, j| o(14 + 3 * i + j)),
        omega_pl: v(23),
        s: v(26) + t.s_e,
        s_dot: v(29),
    }
}

/// Clip an observation into the box of [`observation_bounds`] (noise, or a terminal
/// state past a rate limit, can leave it).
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
