//! One env of a batch: its slot (state, generator, episode scales, counters) and the
//! episode logic around the integration: reset, the action and push that begin a
//! control step, the end checks, reward, observation and info that finish it, and the
//! same-step autoreset. The integration in between is the kernels' ([`crate::env::kernel`]):
//! `step_one` for one env in `f64`, or the lane kernels for four envs at once.

use crate::control::lyapunov_shaping;
use crate::env::action::{action_to_input_within, applied_action_within, episode_limits};
use crate::env::observation::{ACT_DIM, OBS_DIM, clip_to_bounds, encode};
use crate::env::output::{EnvOutput, StepInfo};
use crate::env::reward::{
    RewardTerms, Termination, action_rate_cost, limit_reason, reward_terms_at, success_at,
};
use crate::env::spec::EnvConfig;
use crate::env::start::{
    apply_push, episode_limit_scale, episode_noise_scale, episode_scales, sample_push, sample_start,
    scaled_inertial, scaled_params,
};
use crate::integrator::rkmk4_step_of;
use crate::lanes::{Lanes, Real};
use crate::model::{
    Inertial, Input, Model, Params, State, StateOf, kinetic_energy_of, potential_energy_of, tilt_of,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// What happens to an env whose episode ended (Gymnasium's `AutoresetMode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AutoresetMode {
    /// The step after the end resets the env (its action is ignored, reward 0).
    #[default]
    NextStep,
    /// The ending step resets at once; the final observation and info are kept apart.
    SameStep,
    /// No automatic reset: reset ended envs with a mask.
    Disabled,
}

/// The per-env state of the batch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Slot {
    pub(crate) state: State,
    pub(crate) rng: ChaCha8Rng,
    /// Scale factors of this episode's `(m_L, m_p, J_L0, J_P0)`.
    pub(crate) scales: [f64; 4],
    /// Scale of this episode's actuator limits (`randomization.actuator_frac`).
    #[serde(default = "one")]
    pub(crate) limit_scale: f64,
    /// Scale of this episode's observation noise (`randomization.noise_frac`).
    #[serde(default = "one")]
    pub(crate) noise_scale: f64,
    /// The clipped applied action of the episode's last step (`None` before its first):
    /// the reference of the action-rate term.
    #[serde(default)]
    pub(crate) prev_action: Option<[f32; ACT_DIM]>,
    /// Control steps of this episode (u64: never wraps).
    pub(crate) steps: u64,
    pub(crate) done: bool,
}

fn one() -> f64 {
    1.0
}

impl Slot {
    /// A slot before its first reset: generator seeded with `seed`, nominal scales, and
    /// the upright equilibrium of `config`'s targets (a neutral state, overwritten by the
    /// reset).
    pub(crate) fn new(config: &EnvConfig, seed: u64) -> Self {
        Self {
            state: config.targets.equilibrium(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            scales: [1.0; 4],
            limit_scale: 1.0,
            noise_scale: 1.0,
            prev_action: None,
            steps: 0,
            done: false,
        }
    }

    /// The physical parameters of this slot's episode.
    #[inline]
    pub(crate) fn params(&self, nominal: &Params) -> Params {
        scaled_params(nominal, &self.scales)
    }
}

/// What the info reports beyond the state, computed where the state is (in lanes, for a
/// group of envs): tilt (rad), kinetic and potential energy.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Measures<T> {
    pub(crate) tilt: T,
    pub(crate) kinetic: T,
    pub(crate) potential: T,
}

#[inline(always)]
pub(crate) fn measures_of<T: Real>(params: &Inertial<T>, x: &StateOf<T>) -> Measures<T> {
    Measures {
        tilt: tilt_of(x),
        kinetic: kinetic_energy_of(params, x),
        potential: potential_energy_of(params, x),
    }
}

impl<const L: usize> Measures<Lanes<L>> {
    /// The measures of lane `i`.
    #[inline(always)]
    pub(crate) fn lane(&self, i: usize) -> Measures<f64> {
        Measures { tilt: self.tilt.0[i], kinetic: self.kinetic.0[i], potential: self.potential.0[i] }
    }
}

/// The inertial parameters of a slot's episode.
#[inline(always)]
pub(crate) fn inertial_of(config: &EnvConfig, slot: &Slot) -> Inertial<f64> {
    scaled_inertial(&config.params, &[&slot.scales])
}

fn info_at(
    config: &EnvConfig,
    x: &State,
    m: &Measures<f64>,
    reason: Termination,
    reward_terms: RewardTerms,
) -> StepInfo {
    StepInfo {
        tilt_deg: m.tilt.to_degrees(),
        lyapunov: m.kinetic + lyapunov_shaping(&config.gains, &config.targets, x),
        energy: m.kinetic + m.potential,
        is_success: reason == Termination::None && success_at(config, x, m.tilt),
        reason,
        reward_terms,
    }
}

/// The observation of `x`, with the episode's noise (σ = `obs_noise_std · noise_scale`).
fn observe(config: &EnvConfig, x: &State, noise_scale: f64, rng: &mut ChaCha8Rng, obs: &mut [f32; OBS_DIM]) {
    encode(config, x, obs);
    if config.obs_noise_std > 0.0 {
        // At scale 1 (a fixed σ) the product is σ exactly: the noise is as before, bit for bit.
        let std = config.obs_noise_std * noise_scale;
        for o in obs.iter_mut() {
            let n: f64 = rng.sample(StandardNormal);
            *o += (std * n) as f32;
        }
    }
    // Keep observations inside the box: noise can push rotation entries past ±1.
    clip_to_bounds(config, obs);
}

/// Start a new episode in `slot` (reseeding first if `seed` is given).
pub(crate) fn reset_slot(config: &EnvConfig, slot: &mut Slot, seed: Option<u64>, out: &mut EnvOutput) {
    if let Some(s) = seed {
        slot.rng = ChaCha8Rng::seed_from_u64(s);
    }
    slot.scales = episode_scales(config, &mut slot.rng);
    slot.limit_scale = episode_limit_scale(config, &mut slot.rng);
    slot.noise_scale = episode_noise_scale(config, &mut slot.rng);
    slot.state = sample_start(config, &mut slot.rng);
    start_episode(config, slot, out);
}

pub(crate) fn start_episode(config: &EnvConfig, slot: &mut Slot, out: &mut EnvOutput) {
    slot.steps = 0;
    slot.done = false;
    slot.prev_action = None;
    observe(config, &slot.state, slot.noise_scale, &mut slot.rng, &mut out.obs);
    out.reward = 0.0;
    out.terminated = false;
    out.truncated = false;
    out.has_final = false;
    let m = measures_of(&inertial_of(config, slot), &slot.state);
    out.info = info_at(config, &slot.state, &m, Termination::None, RewardTerms::ZERO);
}

/// The first part of a control step of one env: the clipped action and its input.
pub(crate) struct Begun {
    action: [f32; ACT_DIM],
    pub(crate) input: Input,
    /// The step's push, if one came, left the state finite (it then is in `slot.state`).
    /// A push that overflows is not applied, and the step ends as non-finite.
    pub(crate) pushed_finite: bool,
}

/// Read the action (with the residual expert's on the observation `obs` the agent acted
/// on, if configured), and apply the step's push, if one comes, to `slot.state`.
#[inline(always)]
pub(crate) fn begin_advance(
    config: &EnvConfig,
    slot: &mut Slot,
    action: &[f32],
    obs: &[f32; OBS_DIM],
) -> Begun {
    let lim = episode_limits(config, slot.limit_scale);
    let mut a = applied_action_within(config, &lim, obs, action);
    let input: Input = action_to_input_within(&lim, &mut a);
    let mut pushed_finite = true;
    if let Some(j) = sample_push(config, &mut slot.rng) {
        let mut x = slot.state;
        apply_push(&slot.params(&config.params), config.model, &mut x, &j);
        pushed_finite = x.is_finite();
        if pushed_finite {
            slot.state = x;
        }
    }
    Begun { action: a, input, pushed_finite }
}

/// The substeps under the held input, one env with inertial parameters `p`.
#[inline(always)]
fn integrate(config: &EnvConfig, slot: &Slot, p: &Inertial<f64>, input: &Input) -> State {
    let h = config.h();
    let mut x = slot.state;
    let mut hold = |_: f64, _: &State| *input;
    if config.integrator.is_generic() {
        // The lane kernels' code path (with T = f64), which needs no `Params`.
        for k in 0..config.substeps {
            x = rkmk4_step_of(p, config.model, &x, k as f64 * h, h, &mut hold);
        }
    } else {
        let params = slot.params(&config.params);
        for k in 0..config.substeps {
            x = config.integrator.step(&params, config.model, &x, k as f64 * h, h, &mut hold);
        }
    }
    x
}

/// The last part of a control step of one env. `slot.state` holds the integrated state
/// if it is `finite`, else still the state at the start of the step (after its push, if
/// that was finite), which the env keeps: NaN never reaches an observation. `m`
/// measures the integrated state. Check the end, reward, observe.
#[inline(always)]
pub(crate) fn finish_advance(
    config: &EnvConfig,
    slot: &mut Slot,
    b: &Begun,
    finite: bool,
    m: Measures<f64>,
    out: &mut EnvOutput,
) {
    // The limits are not randomised: the nominal ones serve.
    let (reason, m) = if finite {
        let m = if config.model == Model::TwoDofAnkle {
            // Back onto the joint, which the equations hold at the acceleration level only.
            config.model.project(&slot.params(&config.params), &mut slot.state);
            measures_of(&inertial_of(config, slot), &slot.state)
        } else {
            m
        };
        (limit_reason(config, &slot.state), m)
    } else {
        (Termination::NonFinite, measures_of(&inertial_of(config, slot), &slot.state))
    };
    let x = &slot.state;
    slot.steps += 1;
    let terms = if reason == Termination::NonFinite {
        RewardTerms::ZERO
    } else {
        let mut terms = reward_terms_at(config, x, m.tilt, &b.action);
        terms.action_rate =
            -slot.prev_action.map_or(0.0, |p| config.reward.action_rate * action_rate_cost(&p, &b.action));
        terms
    };
    slot.prev_action = Some(b.action);
    out.reward = terms.total() as f32;
    out.terminated = reason != Termination::None;
    // As Gymnasium's TimeLimit: the limit step is truncated even if it also terminates.
    out.truncated = slot.steps >= u64::from(config.max_episode_steps);
    slot.done = out.terminated || out.truncated;
    out.has_final = false;
    observe(config, x, slot.noise_scale, &mut slot.rng, &mut out.obs);
    out.info = info_at(config, x, &m, reason, terms);
}

/// After the step: a same-step reset keeps the ended episode's last outputs apart.
#[inline(always)]
pub(crate) fn end_step(config: &EnvConfig, mode: AutoresetMode, slot: &mut Slot, out: &mut EnvOutput) {
    if mode == AutoresetMode::SameStep && slot.done {
        out.final_obs = out.obs;
        out.final_info = out.info;
        let (reward, terminated, truncated) = (out.reward, out.terminated, out.truncated);
        reset_slot(config, slot, None, out);
        out.reward = reward;
        out.terminated = terminated;
        out.truncated = truncated;
        out.has_final = true;
    }
}

/// One control step of one env in `f64` (the scalar kernel, and the ragged tail of
/// the lane kernels).
#[inline(always)]
pub(crate) fn step_one(
    config: &EnvConfig,
    mode: AutoresetMode,
    slot: &mut Slot,
    action: &[f32],
    out: &mut EnvOutput,
) {
    if mode == AutoresetMode::NextStep && slot.done {
        reset_slot(config, slot, None, out);
        return;
    }
    let b = begin_advance(config, slot, action, &out.obs);
    let p = inertial_of(config, slot);
    let x = integrate(config, slot, &p, &b.input);
    let finite = b.pushed_finite && x.is_finite();
    let mut m = Measures { tilt: 0.0, kinetic: 0.0, potential: 0.0 };
    if finite {
        m = measures_of(&p, &x);
        slot.state = x;
    }
    finish_advance(config, slot, &b, finite, m, out);
    end_step(config, mode, slot, out);
}
