//! `N` independent RMPs reset and stepped together: the one implementation of the task,
//! serving the single Gymnasium env (`N = 1`), the vector env and SB3's `VecEnv`.
//!
//! Every env owns a ChaCha8 generator (portable and documented, unlike `StdRng`) seeded
//! with `seed_from_u64(seed_i)`; Gymnasium's convention `seed_i = seed + i` makes env `i`
//! of a batch identical to a single env seeded with `seed + i`, whatever `N`, the split
//! into batches and the thread count. A step writes into buffers allocated at
//! construction: it allocates nothing on one thread.

use crate::bounds;
use crate::control::lyapunov_shaping;
use crate::env::EnvConfig;
use crate::env::action::{action_to_input_within, applied_action_within, episode_limits};
use crate::env::columns::OutputColumns;
use crate::env::kernel::Kernel;
use crate::env::observation::{ACT_DIM, OBS_DIM, encode};
use crate::env::reward::{
    RewardTerms, Termination, action_rate_cost, limit_reason, reward_terms_at, success_at,
};
use crate::env::start::{
    apply_push, episode_limit_scale, episode_scales, sample_push, sample_start, scaled_inertial,
    scaled_params,
};
use crate::error::{self, Result, RmpError};
use crate::integrator::{Integrator, rkmk4_step_of};
use crate::lanes::{Lanes, Real};
use crate::model::{
    Inertial, Input, InputOf, Model, Params, State, StateOf, kinetic_energy_of, potential_energy_of, tilt_of,
};
use nalgebra::{Matrix3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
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

/// What `info` reports about one env at one instant. The energies of a finite but
/// enormous state (after an absurd push) can be `inf`; snapshots carry them exactly.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepInfo {
    /// Tilt from upright (degrees).
    #[serde(with = "crate::serde_float")]
    pub tilt_deg: f64,
    /// Theorem 1's `V = V_L + V_P` with the configured gains.
    #[serde(with = "crate::serde_float")]
    pub lyapunov: f64,
    /// Total energy `E = T + V_grav` (J).
    #[serde(with = "crate::serde_float")]
    pub energy: f64,
    /// Balanced within the success criteria.
    pub is_success: bool,
    /// Why the episode terminated, if it did.
    pub reason: Termination,
    /// The terms of the step's reward, which sum to it (all zero after a reset).
    #[serde(default)]
    pub reward_terms: RewardTerms,
}

/// The outputs of one env for the last reset or step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnvOutput {
    /// Observation (after any same-step reset: the new episode's first).
    pub obs: [f32; OBS_DIM],
    /// Reward of the step.
    pub reward: f32,
    /// The episode terminated at this step.
    pub terminated: bool,
    /// The episode hit the time limit at this step.
    pub truncated: bool,
    /// Info about `obs`.
    pub info: StepInfo,
    /// [`AutoresetMode::SameStep`]: the env ended and was reset at this step.
    pub has_final: bool,
    /// The last observation of the ended episode (valid when `has_final`).
    pub final_obs: [f32; OBS_DIM],
    /// Info about `final_obs` (valid when `has_final`).
    pub final_info: StepInfo,
}

impl Default for EnvOutput {
    fn default() -> Self {
        Self {
            obs: [0.0; OBS_DIM],
            reward: 0.0,
            terminated: false,
            truncated: false,
            info: StepInfo::default(),
            has_final: false,
            final_obs: [0.0; OBS_DIM],
            final_info: StepInfo::default(),
        }
    }
}

/// The per-env state of the batch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Slot {
    state: State,
    rng: ChaCha8Rng,
    /// Scale factors of this episode's `(m_L, m_p, J_L0, J_P0)`.
    scales: [f64; 4],
    /// Scale of this episode's actuator limits (`randomization.actuator_frac`).
    #[serde(default = "one")]
    limit_scale: f64,
    /// The clipped applied action of the episode's last step (`None` before its first):
    /// the reference of the action-rate term.
    #[serde(default)]
    prev_action: Option<[f32; ACT_DIM]>,
    /// Control steps of this episode (u64: never wraps).
    steps: u64,
    done: bool,
}

fn one() -> f64 {
    1.0
}

impl Slot {
    #[inline]
    fn params(&self, nominal: &Params) -> Params {
        scaled_params(nominal, &self.scales)
    }
}

/// Below this many envs a step runs on the calling thread.
const PARALLEL_MIN_ENVS: usize = 64;

/// The worker threads of a batch, and the process that started them. A child of
/// `fork` inherits the pool but not its threads: it must start its own, or its first
/// parallel step would wait forever for workers that do not exist.
#[derive(Debug)]
struct Pool {
    pid: u32,
    pool: rayon::ThreadPool,
}

/// `N` RMPs stepped together.
#[derive(Debug)]
pub struct BatchEnv {
    config: EnvConfig,
    autoreset: AutoresetMode,
    threads: usize,
    pool: Option<Pool>,
    kernel: Kernel,
    slots: Vec<Slot>,
    outputs: Vec<EnvOutput>,
}

/// A serialisable copy of a batch (for pickling and `deepcopy`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Snapshot {
    config: EnvConfig,
    autoreset: AutoresetMode,
    threads: usize,
    slots: Vec<Slot>,
    outputs: Vec<EnvOutput>,
}

fn check_threads(threads: usize) -> Result<()> {
    error::count_in("threads", threads as u64, 1, bounds::MAX_THREADS as u64)
}

impl Snapshot {
    /// What a batch could have reached by itself: a valid configuration and thread count,
    /// 1 to [`bounds::MAX_ENVS`] envs with an output each, and in every slot
    /// - scales that the configuration's randomisation can draw;
    /// - at most `max_episode_steps` steps;
    /// - a finite state whose rotations are rotations; while the episode runs, also within
    ///   the limits and the model's joints ([`State::validate_for`]; an ended episode's
    ///   state is past a limit by definition);
    /// - outputs whose observations lie in the observation box, with a reward in `[0, 1]`
    ///   and finite reward terms.
    fn validate(&self) -> Result<()> {
        let bad = |i: usize, why: String| RmpError::Invalid { field: format!("snapshot.slots[{i}]"), why };
        self.config.validate()?;
        check_threads(self.threads)?;
        error::count_in("snapshot.slots", self.slots.len() as u64, 1, bounds::MAX_ENVS as u64)?;
        if self.outputs.len() != self.slots.len() {
            return Err(RmpError::Invalid {
                field: "snapshot.outputs".into(),
                why: "one per env needed".into(),
            });
        }
        let dr = &self.config.randomization;
        let (lo, hi) = crate::env::observation::observation_bounds(&self.config);
        for (i, (slot, out)) in self.slots.iter().zip(&self.outputs).enumerate() {
            for (k, frac) in
                [dr.mass_frac, dr.mass_frac, dr.inertia_frac, dr.inertia_frac].into_iter().enumerate()
            {
                if !(slot.scales[k] >= 1.0 - frac && slot.scales[k] <= 1.0 + frac) {
                    return Err(bad(i, format!("scale {} outside 1 ± {frac}", slot.scales[k])));
                }
            }
            let lf = dr.actuator_frac;
            if !(slot.limit_scale >= 1.0 - lf && slot.limit_scale <= 1.0) {
                return Err(bad(
                    i,
                    format!("actuator limit scale {} outside [1 − {lf}, 1]", slot.limit_scale),
                ));
            }
            if slot.prev_action.is_some_and(|a| a.iter().any(|v| !(-1.0..=1.0).contains(v))) {
                return Err(bad(i, "previous action outside [-1, 1]".into()));
            }
            if slot.steps > u64::from(self.config.max_episode_steps) {
                return Err(bad(i, format!("{} steps exceed max_episode_steps", slot.steps)));
            }
            let x = &slot.state;
            if slot.done {
                error::finite("state", [x.rho, x.rho_dot])?;
                error::finite(
                    "state",
                    x.omega_l.iter().chain(&x.omega_pl).chain(&x.s).chain(&x.s_dot).copied(),
                )?;
                error::rotation("state.r_l", &x.r_l, crate::math::ROTATION_TOL)?;
                error::rotation("state.r_pl", &x.r_pl, crate::math::ROTATION_TOL)?;
            } else {
                x.validate_for(self.config.model, &self.config.params).map_err(|e| bad(i, e.to_string()))?;
            }
            let in_box =
                |o: &[f32; OBS_DIM]| o.iter().zip(lo.iter().zip(&hi)).all(|(v, (l, h))| v >= l && v <= h);
            if !in_box(&out.obs) || !in_box(&out.final_obs) || !(0.0..=1.0).contains(&out.reward) {
                return Err(bad(i, "outputs outside the observation box or reward outside [0, 1]".into()));
            }
            let terms =
                out.info.reward_terms.values().into_iter().chain(out.final_info.reward_terms.values());
            error::finite("snapshot.outputs.reward_terms", terms)?;
        }
        Ok(())
    }
}

/// What the info reports beyond the state, computed where the state is (in lanes, for a
/// group of envs): tilt (rad), kinetic and potential energy.
#[derive(Debug, Clone, Copy)]
struct Measures<T> {
    tilt: T,
    kinetic: T,
    potential: T,
}

#[inline(always)]
fn measures_of<T: Real>(params: &Inertial<T>, x: &StateOf<T>) -> Measures<T> {
    Measures {
        tilt: tilt_of(x),
        kinetic: kinetic_energy_of(params, x),
        potential: potential_energy_of(params, x),
    }
}

impl Measures<Lanes<LANES>> {
    #[inline(always)]
    fn lane(&self, i: usize) -> Measures<f64> {
        Measures { tilt: self.tilt.0[i], kinetic: self.kinetic.0[i], potential: self.potential.0[i] }
    }
}

/// The inertial parameters of a slot's episode.
#[inline(always)]
fn inertial_of(config: &EnvConfig, slot: &Slot) -> Inertial<f64> {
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

fn observe(config: &EnvConfig, x: &State, rng: &mut ChaCha8Rng, obs: &mut [f32; OBS_DIM]) {
    encode(config, x, obs);
    if config.obs_noise_std > 0.0 {
        for o in obs.iter_mut() {
            let n: f64 = rng.sample(StandardNormal);
            *o += (config.obs_noise_std * n) as f32;
        }
    }
    // Keep observations inside the box: noise can push rotation entries past ±1.
    crate::env::observation::clip_to_bounds(config, obs);
}

/// Start a new episode in `slot` (reseeding first if `seed` is given).
fn reset_slot(config: &EnvConfig, slot: &mut Slot, seed: Option<u64>, out: &mut EnvOutput) {
    if let Some(s) = seed {
        slot.rng = ChaCha8Rng::seed_from_u64(s);
    }
    slot.scales = episode_scales(config, &mut slot.rng);
    slot.limit_scale = episode_limit_scale(config, &mut slot.rng);
    slot.state = sample_start(config, &mut slot.rng);
    start_episode(config, slot, out);
}

fn start_episode(config: &EnvConfig, slot: &mut Slot, out: &mut EnvOutput) {
    slot.steps = 0;
    slot.done = false;
    slot.prev_action = None;
    observe(config, &slot.state, &mut slot.rng, &mut out.obs);
    out.reward = 0.0;
    out.terminated = false;
    out.truncated = false;
    out.has_final = false;
    let m = measures_of(&inertial_of(config, slot), &slot.state);
    out.info = info_at(config, &slot.state, &m, Termination::None, RewardTerms::ZERO);
}

/// The first part of a control step of one env: the clipped action and its input.
struct Begun {
    action: [f32; ACT_DIM],
    input: Input,
    /// The step's push, if one came, left the state finite (it then is in `slot.state`).
    /// A push that overflows is not applied, and the step ends as non-finite.
    pushed_finite: bool,
}

/// Read the action (with the residual expert's on the observation `obs` the agent acted
/// on, if configured), and apply the step's push, if one comes, to `slot.state`.
#[inline(always)]
fn begin_advance(config: &EnvConfig, slot: &mut Slot, action: &[f32], obs: &[f32; OBS_DIM]) -> Begun {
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
    if lanes_apply(config) {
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
fn finish_advance(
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
    observe(config, x, &mut slot.rng, &mut out.obs);
    out.info = info_at(config, x, &m, reason, terms);
}

/// After the step: a same-step reset keeps the ended episode's last outputs apart.
#[inline(always)]
fn end_step(config: &EnvConfig, mode: AutoresetMode, slot: &mut Slot, out: &mut EnvOutput) {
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

#[inline(always)]
fn step_one(config: &EnvConfig, mode: AutoresetMode, slot: &mut Slot, action: &[f32], out: &mut EnvOutput) {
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

/// Envs integrated together by [`step_lanes`]: four `f64` lanes (two SSE2 or one
/// AVX2 register per operation).
const LANES: usize = 4;

/// Whether [`step_lanes`] applies: the RKMK4 step is generic over the scalar (the
/// classical RK4 comparison is not).
fn lanes_apply(config: &EnvConfig) -> bool {
    config.integrator == Integrator::Rkmk4
}

/// [`step_one`] for `LANES` consecutive envs, their substeps and measures computed
/// together in [`Lanes`]: each lane reproduces the scalar code bit for bit (see
/// [`crate::lanes`]), so the outputs are those of [`step_one`] on each env.
#[inline(always)]
fn step_lanes(
    config: &EnvConfig,
    mode: AutoresetMode,
    slots: &mut [Slot],
    actions: &[f32],
    outs: &mut [EnvOutput],
) {
    debug_assert!(slots.len() == LANES && outs.len() == LANES && actions.len() == LANES * ACT_DIM);
    let mut begun: [Option<Begun>; LANES] = [None, None, None, None];
    for (i, (slot, out)) in slots.iter_mut().zip(outs.iter_mut()).enumerate() {
        if mode == AutoresetMode::NextStep && slot.done {
            reset_slot(config, slot, None, out);
        } else {
            begun[i] = Some(begin_advance(config, slot, &actions[i * ACT_DIM..(i + 1) * ACT_DIM], &out.obs));
        }
    }
    // Envs that reset this step fill their lanes with a copy of an active env (discarded).
    let Some(any) = begun.iter().position(Option::is_some) else { return };
    let lane = |i: usize| if begun[i].is_some() { i } else { any };
    let p = scaled_inertial::<Lanes<LANES>>(
        &config.params,
        &std::array::from_fn::<_, LANES, _>(|i| &slots[lane(i)].scales),
    );
    let mut x = gather_state(&std::array::from_fn(|i| &slots[lane(i)].state));
    let u = gather_input(&std::array::from_fn(|i| &begun[lane(i)].as_ref().expect("active lane").input));
    let h = config.h();
    let mut hold = |_: f64, _: &StateOf<Lanes<LANES>>| u;
    for k in 0..config.substeps {
        x = rkmk4_step_of(&p, config.model, &x, k as f64 * h, h, &mut hold);
    }
    let m = measures_of(&p, &x);
    for (i, (slot, out)) in slots.iter_mut().zip(outs.iter_mut()).enumerate() {
        if let Some(b) = &begun[i] {
            let finite = b.pushed_finite && lane_is_finite(&x, i);
            if finite {
                scatter_state_into(&x, i, &mut slot.state);
            }
            finish_advance(config, slot, b, finite, m.lane(i), out);
            end_step(config, mode, slot, out);
        }
    }
}

#[inline(always)]
fn gather_state<const L: usize>(x: &[&State; L]) -> StateOf<Lanes<L>> {
    let f = |get: &dyn Fn(&State) -> f64| Lanes::from_fn(|i| get(x[i]));
    StateOf {
        rho: f(&|s| s.rho),
        rho_dot: f(&|s| s.rho_dot),
        r_l: Matrix3::from_fn(|r, c| f(&|s| s.r_l[(r, c)])),
        omega_l: Vector3::from_fn(|r, _| f(&|s| s.omega_l[r])),
        r_pl: Matrix3::from_fn(|r, c| f(&|s| s.r_pl[(r, c)])),
        omega_pl: Vector3::from_fn(|r, _| f(&|s| s.omega_pl[r])),
        s: Vector3::from_fn(|r, _| f(&|s| s.s[r])),
        s_dot: Vector3::from_fn(|r, _| f(&|s| s.s_dot[r])),
    }
}

#[inline(always)]
fn gather_input<const L: usize>(u: &[&Input; L]) -> InputOf<Lanes<L>> {
    InputOf {
        f_l: Lanes::from_fn(|i| u[i].f_l),
        tau_l: Vector3::from_fn(|r, _| Lanes::from_fn(|i| u[i].tau_l[r])),
        u_s: Vector3::from_fn(|r, _| Lanes::from_fn(|i| u[i].u_s[r])),
    }
}

/// Whether every component of lane `i` is finite.
#[inline(always)]
fn lane_is_finite<const L: usize>(x: &StateOf<Lanes<L>>, i: usize) -> bool {
    let v = |v: &Vector3<Lanes<L>>| v.iter().all(|a| a.0[i].is_finite());
    x.rho.0[i].is_finite()
        && x.rho_dot.0[i].is_finite()
        && x.r_l.iter().all(|a| a.0[i].is_finite())
        && v(&x.omega_l)
        && x.r_pl.iter().all(|a| a.0[i].is_finite())
        && v(&x.omega_pl)
        && v(&x.s)
        && v(&x.s_dot)
}

/// Write lane `i` of a lane state into `out`.
#[inline(always)]
fn scatter_state_into<const L: usize>(x: &StateOf<Lanes<L>>, i: usize, out: &mut State) {
    let v = |out: &mut Vector3<f64>, v: &Vector3<Lanes<L>>| {
        for r in 0..3 {
            out[r] = v[r].0[i];
        }
    };
    out.rho = x.rho.0[i];
    out.rho_dot = x.rho_dot.0[i];
    for k in 0..9 {
        out.r_l[k] = x.r_l[k].0[i];
        out.r_pl[k] = x.r_pl[k].0[i];
    }
    v(&mut out.omega_l, &x.omega_l);
    v(&mut out.omega_pl, &x.omega_pl);
    v(&mut out.s, &x.s);
    v(&mut out.s_dot, &x.s_dot);
}

/// Lane `i` of a lane state, as a scalar state.
#[cfg(test)]
pub(crate) fn scatter_state<const L: usize>(x: &StateOf<Lanes<L>>, i: usize) -> State {
    let mut out = State::at_rest(0.0, Matrix3::zeros(), Matrix3::zeros(), Vector3::zeros());
    scatter_state_into(x, i, &mut out);
    out
}

/// Step a run of consecutive envs: by [`step_lanes`] in groups of `LANES` if `lanes`
/// (and the integrator allows), the rest one by one. Inlined, with its whole call tree,
/// into each kernel below.
#[inline(always)]
fn step_run_with(
    config: &EnvConfig,
    mode: AutoresetMode,
    slots: &mut [Slot],
    actions: &[f32],
    outs: &mut [EnvOutput],
    lanes: bool,
) {
    let whole = if lanes && lanes_apply(config) { slots.len() / LANES * LANES } else { 0 };
    let (ls, rs) = slots.split_at_mut(whole);
    let (la, ra) = actions.split_at(whole * ACT_DIM);
    let (lo, ro) = outs.split_at_mut(whole);
    for ((s, a), o) in
        ls.chunks_exact_mut(LANES).zip(la.chunks_exact(LANES * ACT_DIM)).zip(lo.chunks_exact_mut(LANES))
    {
        step_lanes(config, mode, s, a, o);
    }
    for ((s, a), o) in rs.iter_mut().zip(ra.chunks_exact(ACT_DIM)).zip(ro.iter_mut()) {
        step_one(config, mode, s, a, o);
    }
}

/// [`Kernel::LanesAvx2`]: the code of [`Kernel::Lanes`], compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn step_run_avx2(
    config: &EnvConfig,
    mode: AutoresetMode,
    slots: &mut [Slot],
    actions: &[f32],
    outs: &mut [EnvOutput],
) {
    step_run_with(config, mode, slots, actions, outs, true)
}

/// Step a run of consecutive envs with `kernel`.
fn step_run(
    kernel: Kernel,
    config: &EnvConfig,
    mode: AutoresetMode,
    slots: &mut [Slot],
    actions: &[f32],
    outs: &mut [EnvOutput],
) {
    match kernel {
        Kernel::Scalar => step_run_with(config, mode, slots, actions, outs, false),
        #[cfg(target_arch = "x86_64")]
        Kernel::LanesAvx2 if Kernel::LanesAvx2.is_supported() => {
            // The one unsafe call of the crate: a function compiled for AVX2 may only run
            // on a CPU that has it.
            #[allow(unsafe_code)]
            // SAFETY: `is_supported` has just checked that this CPU has AVX2 and FMA.
            unsafe {
                step_run_avx2(config, mode, slots, actions, outs)
            }
        }
        // `set_kernel` refuses an unsupported kernel, so this arm serves `Lanes` alone.
        Kernel::Lanes | Kernel::LanesAvx2 => step_run_with(config, mode, slots, actions, outs, true),
    }
}

impl BatchEnv {
    /// A batch of `num_envs` envs (1 to [`bounds::MAX_ENVS`]); env `i` is seeded with
    /// `seed + i` and reset. `threads` (1 to [`bounds::MAX_THREADS`]) is the number of
    /// worker threads a step may use (1: the caller's only); the pool starts at the first
    /// step that uses it, and again in a child of `fork`, so a process can fork at any time
    /// between steps. Memory is allocated fallibly ([`RmpError::OutOfMemory`]).
    ///
    /// # Example
    /// ```
    /// use rmp_core::env::{AutoresetMode, BatchEnv, EnvConfig};
    /// let mut env = BatchEnv::new(EnvConfig::default(), 4, 7, AutoresetMode::NextStep, 1).unwrap();
    /// env.step(&[0.0; 28]).unwrap();
    /// assert!(env.outputs().iter().all(|o| o.obs.iter().all(|v| v.is_finite())));
    /// ```
    pub fn new(
        config: EnvConfig,
        num_envs: usize,
        seed: u64,
        autoreset: AutoresetMode,
        threads: usize,
    ) -> Result<Self> {
        config.validate()?;
        error::count_in("num_envs", num_envs as u64, 1, bounds::MAX_ENVS as u64)?;
        check_threads(threads)?;
        let slot = Slot {
            state: crate::scenario::paper_initial_state(),
            rng: ChaCha8Rng::seed_from_u64(seed),
            scales: [1.0; 4],
            limit_scale: 1.0,
            prev_action: None,
            steps: 0,
            done: false,
        };
        let mut env = Self {
            config,
            autoreset,
            threads,
            pool: None,
            kernel: Kernel::best(),
            slots: error::try_vec("num_envs", num_envs, slot)?,
            outputs: error::try_vec("num_envs", num_envs, EnvOutput::default())?,
        };
        let seeds: Vec<Option<u64>> = (0..num_envs as u64).map(|i| Some(seed.wrapping_add(i))).collect();
        env.reset(Some(&seeds), None)?;
        Ok(env)
    }

    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// Number of envs `N`.
    pub fn num_envs(&self) -> usize {
        self.slots.len()
    }

    /// The autoreset mode.
    pub fn autoreset(&self) -> AutoresetMode {
        self.autoreset
    }

    /// Worker threads a step may use.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Change the number of worker threads, 1 to [`bounds::MAX_THREADS`] (results do not
    /// depend on it); an error, changing nothing, outside that range.
    pub fn set_threads(&mut self, threads: usize) -> Result<()> {
        check_threads(threads)?;
        if threads != self.threads {
            self.threads = threads;
            self.pool = None;
        }
        Ok(())
    }

    /// The worker pool of this process, started if there is none yet, or if the one
    /// there was started by the parent of a `fork` (its threads are not in this process).
    fn pool(&mut self) -> Result<&rayon::ThreadPool> {
        let pid = std::process::id();
        if let Some(inherited) = self.pool.take_if(|p| p.pid != pid) {
            // Dropping it would wake workers that are not there: keep the parent's copy
            // of its memory instead (once per fork).
            std::mem::forget(inherited);
        }
        if self.pool.is_none() {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(self.threads)
                .thread_name(|i| format!("rmp-step-{i}"))
                .build()
                .map_err(|e| RmpError::Invalid {
                    field: "threads".into(),
                    why: format!("cannot start {} worker threads: {e}", self.threads),
                })?;
            self.pool = Some(Pool { pid, pool });
        }
        Ok(&self.pool.as_ref().expect("just set").pool)
    }

    /// The kernel that integrates a step ([`Kernel::best`] unless set).
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Integrate with `kernel` from the next step on (results do not depend on it);
    /// an error, changing nothing, if this CPU cannot run it.
    pub fn set_kernel(&mut self, kernel: Kernel) -> Result<()> {
        if !kernel.is_supported() {
            return Err(RmpError::Invalid {
                field: "kernel".into(),
                why: format!("{} needs a CPU with AVX2 and FMA", kernel.name()),
            });
        }
        self.kernel = kernel;
        Ok(())
    }

    /// Outputs of the last reset or step, one per env.
    pub fn outputs(&self) -> &[EnvOutput] {
        &self.outputs
    }

    /// The current state of env `i`.
    pub fn state(&self, i: usize) -> &State {
        &self.slots[i].state
    }

    /// Control steps taken in env `i`'s current episode.
    pub fn episode_steps(&self, i: usize) -> u64 {
        self.slots[i].steps
    }

    /// The actuator limits of env `i`'s current episode (`randomization.actuator_frac`).
    pub fn episode_limits(&self, i: usize) -> crate::env::ActionLimits {
        episode_limits(&self.config, self.slots[i].limit_scale)
    }

    /// The physical parameters of env `i`'s current episode.
    pub fn episode_params(&self, i: usize) -> Params {
        self.slots[i].params(&self.config.params)
    }

    /// Reset the envs selected by `mask` (all if `None`); `seeds[i]`, if given and `Some`,
    /// reseeds env `i` first. Outputs of unselected envs are left as they were, except
    /// that their step flags are cleared.
    pub fn reset(&mut self, seeds: Option<&[Option<u64>]>, mask: Option<&[bool]>) -> Result<()> {
        let n = self.num_envs();
        if seeds.is_some_and(|s| s.len() != n) {
            return Err(RmpError::Invalid { field: "seed".into(), why: format!("expected {n} seeds") });
        }
        if mask.is_some_and(|m| m.len() != n) {
            return Err(RmpError::Invalid {
                field: "reset_mask".into(),
                why: format!("expected {n} entries"),
            });
        }
        for i in 0..n {
            let out = &mut self.outputs[i];
            if mask.is_none_or(|m| m[i]) {
                reset_slot(&self.config, &mut self.slots[i], seeds.and_then(|s| s[i]), out);
            } else {
                out.reward = 0.0;
                out.info.reward_terms = RewardTerms::ZERO;
                out.terminated = false;
                out.truncated = false;
                out.has_final = false;
            }
        }
        Ok(())
    }

    /// Start env `i` from a given state (validated against the nominal limits), keeping
    /// its generator; the episode's parameters are nominal.
    pub fn reset_to_state(&mut self, i: usize, state: &State) -> Result<()> {
        if i >= self.num_envs() {
            return Err(RmpError::Invalid {
                field: "index".into(),
                why: format!("{i} ≥ {}", self.num_envs()),
            });
        }
        state.validate_for(self.config.model, &self.config.params)?;
        let slot = &mut self.slots[i];
        slot.state = *state;
        slot.scales = [1.0; 4];
        slot.limit_scale = 1.0;
        start_episode(&self.config, slot, &mut self.outputs[i]);
        Ok(())
    }

    /// Check a batch of actions (`N × 7`, finite) without changing anything.
    pub fn check_actions(&self, actions: &[f32]) -> Result<()> {
        let want = self.num_envs() * ACT_DIM;
        if actions.len() != want {
            return Err(RmpError::Invalid {
                field: "actions".into(),
                why: format!(
                    "expected {} × {ACT_DIM} = {want} values, got {}",
                    self.num_envs(),
                    actions.len()
                ),
            });
        }
        if let Some(k) = actions.iter().position(|a| !a.is_finite()) {
            return Err(RmpError::Invalid {
                field: "actions".into(),
                why: format!("non-finite value at env {}, component {}", k / ACT_DIM, k % ACT_DIM),
            });
        }
        Ok(())
    }

    /// Step every env with its row of `actions` (`N × 7`, row-major), after checking them.
    pub fn step(&mut self, actions: &[f32]) -> Result<()> {
        self.step_with(actions, None)
    }

    /// [`BatchEnv::step`], and the new outputs as columns (with the final observations
    /// and infos if `finals`), each run of envs written by the thread that stepped it
    /// while its records are still in cache.
    ///
    /// # Example
    /// ```
    /// use rmp_core::env::{AutoresetMode, BatchEnv, EnvConfig, OutputColumns};
    /// let mut env = BatchEnv::new(EnvConfig::default(), 100, 0, AutoresetMode::NextStep, 2).unwrap();
    /// let c = env.step_columns(&[0.1; 700], false).unwrap();
    /// assert_eq!(c, OutputColumns::gather(env.outputs(), false).unwrap());
    /// ```
    pub fn step_columns(&mut self, actions: &[f32], finals: bool) -> Result<OutputColumns> {
        let mut columns = OutputColumns::zeroed(self.num_envs(), finals)?;
        self.step_with(actions, Some(&mut columns))?;
        Ok(columns)
    }

    fn step_with(&mut self, actions: &[f32], columns: Option<&mut OutputColumns>) -> Result<()> {
        self.check_actions(actions)?;
        if self.threads > 1 && self.slots.len() >= PARALLEL_MIN_ENVS {
            self.pool()?;
            let (config, mode, kernel) = (&self.config, self.autoreset, self.kernel);
            let pool = &self.pool.as_ref().expect("started above").pool;
            let (slots, outputs) = (&mut self.slots, &mut self.outputs);
            // Runs of PARALLEL_MIN_ENVS / 2 envs (a multiple of LANES); which thread steps
            // an env changes nothing in its result.
            let run = PARALLEL_MIN_ENVS / 2;
            let runs = slots
                .par_chunks_mut(run)
                .zip(outputs.par_chunks_mut(run))
                .zip(actions.par_chunks(run * ACT_DIM));
            match columns {
                None => pool.install(|| runs.for_each(|((s, o), a)| step_run(kernel, config, mode, s, a, o))),
                Some(c) => {
                    let chunks = c.chunks_mut(run);
                    pool.install(|| {
                        runs.zip(chunks).for_each(|(((s, o), a), mut c)| {
                            step_run(kernel, config, mode, s, a, o);
                            c.write(o);
                        })
                    })
                }
            }
        } else {
            let (config, mode, kernel) = (&self.config, self.autoreset, self.kernel);
            step_run(kernel, config, mode, &mut self.slots, actions, &mut self.outputs);
            if let Some(c) = columns {
                c.as_mut().write(&self.outputs);
            }
        }
        Ok(())
    }

    /// The whole batch as JSON: configuration, states, generators and counters.
    pub fn snapshot(&self) -> String {
        serde_json::to_string(&Snapshot {
            config: self.config,
            autoreset: self.autoreset,
            threads: self.threads,
            slots: self.slots.clone(),
            outputs: self.outputs.clone(),
        })
        .expect("snapshot serialises")
    }

    /// Rebuild a batch from [`BatchEnv::snapshot`]: states, generators, counters and the
    /// last outputs, so that the copy continues exactly as the original would. Whatever
    /// the text, what it holds is checked as a new batch's would be: a valid configuration
    /// and thread count, scales that the randomisation can draw, step counts within the
    /// episode length, finite states with true rotations (within the limits while an
    /// episode runs), outputs in the observation box. An edited snapshot is refused, not run.
    pub fn from_snapshot(json: &str) -> Result<Self> {
        let s: Snapshot = error::from_json("snapshot", json)?;
        s.validate()?;
        Ok(Self {
            config: s.config,
            autoreset: s.autoreset,
            threads: s.threads,
            pool: None,
            kernel: Kernel::best(),
            slots: s.slots,
            outputs: s.outputs,
        })
    }

    /// Replace the configuration, validated first (an error changes nothing). States,
    /// generators and counters are kept: episodes under way continue with the new
    /// configuration, so a front end that promises "from the next reset" resets next.
    ///
    /// # Example
    /// ```
    /// use rmp_core::env::{AutoresetMode, BatchEnv, EnvConfig};
    /// let mut env = BatchEnv::new(EnvConfig::default(), 2, 0, AutoresetMode::NextStep, 1).unwrap();
    /// let mut c = *env.config();
    /// c.start.max_tilt_deg = 5.0;
    /// env.set_config(c).unwrap();
    /// assert_eq!(env.config().start.max_tilt_deg, 5.0);
    /// c.dt = -1.0;
    /// assert!(env.set_config(c).is_err());
    /// assert_eq!(env.config().dt, 0.02);
    /// ```
    pub fn set_config(&mut self, config: EnvConfig) -> Result<()> {
        config.validate()?;
        self.config = config;
        Ok(())
    }
}

impl Clone for BatchEnv {
    fn clone(&self) -> Self {
        Self {
            config: self.config,
            autoreset: self.autoreset,
            threads: self.threads,
            pool: None,
            kernel: self.kernel,
            slots: self.slots.clone(),
            outputs: self.outputs.clone(),
        }
    }
}
