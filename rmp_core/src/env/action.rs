//! The action box `[-1, 1]^7` and the physical inputs, both ways; and Theorem 1 as an
//! expert acting through the same box.

use crate::control::{Gains, theorem1};
use crate::env::observation::{ACT_DIM, decode};
use crate::env::{ActionLimits, EnvConfig};
use crate::model::Input;
use nalgebra::Vector3;

/// Physical inputs of a (clipped) action: `f_L = f_min + (a0 + 1)/2 (f_max − f_min)`,
/// `τ_L,i = a_i τ_max,i`, `u_s,i = a_{3+i} u_max,i`. Actions outside `[-1, 1]` are
/// clipped first; the clipped action is written back to `a`.
#[inline]
pub fn action_to_input(config: &EnvConfig, a: &mut [f32; ACT_DIM]) -> Input {
    action_to_input_within(&config.action, a)
}

/// [`action_to_input`] for the limits `lim` (an episode's, see [`episode_limits`]).
#[inline]
pub fn action_to_input_within(lim: &ActionLimits, a: &mut [f32; ACT_DIM]) -> Input {
    for v in a.iter_mut() {
        *v = v.clamp(-1.0, 1.0);
    }
    let [f0, f1] = lim.f_l;
    let c = |i: usize| a[i] as f64;
    Input {
        f_l: f0 + 0.5 * (c(0) + 1.0) * (f1 - f0),
        tau_l: Vector3::new(c(1), c(2), c(3)).component_mul(&lim.tau_l),
        u_s: Vector3::new(c(4), c(5), c(6)).component_mul(&lim.u_s),
    }
}

/// The action that requests `input`, clipped to the box (so saturated inputs saturate).
#[inline]
pub fn input_to_action(config: &EnvConfig, input: &Input, out: &mut [f32]) {
    input_to_action_within(&config.action, input, out)
}

/// [`input_to_action`] for the limits `lim`.
#[inline]
pub fn input_to_action_within(lim: &ActionLimits, input: &Input, out: &mut [f32]) {
    let [f0, f1] = lim.f_l;
    let mut a = [0f64; ACT_DIM];
    a[0] = 2.0 * (input.f_l - f0) / (f1 - f0) - 1.0;
    for i in 0..3 {
        a[1 + i] = input.tau_l[i] / lim.tau_l[i];
        a[4 + i] = input.u_s[i] / lim.u_s[i];
    }
    for (o, v) in out.iter_mut().zip(a) {
        *o = v.clamp(-1.0, 1.0) as f32;
    }
}

/// Theorem 1 evaluated on observations (so with whatever noise they carry), with the
/// nominal parameters of `config`, mapped into the action box. `obs` holds rows of 32,
/// `actions` rows of 7.
pub fn expert_actions(config: &EnvConfig, gains: &Gains, obs: &[f32], actions: &mut [f32]) {
    expert_actions_within(config, &config.action, gains, obs, actions)
}

/// [`expert_actions`] mapped into the box of the limits `lim`.
fn expert_actions_within(
    config: &EnvConfig,
    lim: &ActionLimits,
    gains: &Gains,
    obs: &[f32],
    actions: &mut [f32],
) {
    for (o, a) in obs.chunks_exact(crate::env::OBS_DIM).zip(actions.chunks_exact_mut(ACT_DIM)) {
        let x = decode(config, o);
        let u = theorem1(&config.params, gains, &config.targets, &x);
        input_to_action_within(lim, &u, a);
    }
}

/// The actuator limits of an episode whose limits are scaled by `scale`
/// ([`crate::env::DomainRandomization::actuator_frac`]): `τ_max` and `u_max` times
/// `scale`, the half-range of `f_L` about its midpoint times `scale`; the configured
/// limits themselves when `scale` is 1.
#[inline]
pub fn episode_limits(config: &EnvConfig, scale: f64) -> ActionLimits {
    let lim = config.action;
    if scale == 1.0 {
        return lim;
    }
    let [f0, f1] = lim.f_l;
    let (mid, half) = (0.5 * (f0 + f1), 0.5 * (f1 - f0) * scale);
    ActionLimits { f_l: [mid - half, mid + half], tau_l: lim.tau_l * scale, u_s: lim.u_s * scale }
}

/// The action an env applies for the agent's `action` on observation `obs`: the agent's
/// own, or with [`crate::env::ResidualExpert`] on, Theorem 1's on `obs` plus
/// `scale · action`, the sum computed in `f64` (so that a zero action gives the expert's
/// action exactly). Not yet clipped: [`action_to_input`] clips.
#[inline]
pub fn applied_action(
    config: &EnvConfig,
    obs: &[f32; crate::env::OBS_DIM],
    action: &[f32],
) -> [f32; ACT_DIM] {
    applied_action_within(config, &config.action, obs, action)
}

/// [`applied_action`] in an episode with the limits `lim`: the expert maps its input
/// into that episode's box (it saturates at the limits the env really has, as the
/// benchmark's expert does under its saturation condition).
#[inline]
pub fn applied_action_within(
    config: &EnvConfig,
    lim: &ActionLimits,
    obs: &[f32; crate::env::OBS_DIM],
    action: &[f32],
) -> [f32; ACT_DIM] {
    let mut a = [0f32; ACT_DIM];
    a.copy_from_slice(action);
    if config.residual.enabled {
        let mut expert = [0f32; ACT_DIM];
        expert_actions_within(config, lim, &config.gains, obs, &mut expert);
        let k = config.residual.scale;
        for (v, e) in a.iter_mut().zip(expert) {
            *v = (f64::from(e) + k * f64::from(*v)) as f32;
        }
    }
    a
}
