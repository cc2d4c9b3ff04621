//! Sampling model-predictive control on the task's nominal model: MPPI, model-predictive
//! path-integral control (Williams, Aldrich & Theodorou, "Information-theoretic model
//! predictive control", IEEE T-RO 2018).
//!
//! At each control step the planner of an env keeps a mean action sequence
//! `U = (u_0, …, u_{H−1})` over a horizon of `H` control steps, and
//!
//! 1. samples `K` sequences `V_k = clip(U + σ ε_k)`, `ε_k` standard normal (`V_0 = U`, no
//!    noise), from its own ChaCha8 generator;
//! 2. rolls each out from the env's current state with the task's *nominal* model: its
//!    parameters, action limits, `dt`, substeps and integrator, the env's action map and
//!    its reward, with no push, no noise and no randomisation ([`rollout_costs`]);
//! 3. scores it in the reward's units, `S_k = Σ_t (1 − r_t)`, the reward `r_t` the env
//!    would pay for step `t` (its action-rate term included, from the action the env
//!    applied last); a rollout that ends (a fall, a limit, a non-finite state) is charged 1
//!    for each step of the horizon left, as the env pays nothing after the end, and
//!    [`MppiSettings::termination_cost`] once; one that reaches the horizon, the
//!    [`TerminalCost`] if there is one;
//! 4. averages the samples with the weights `w_k = exp(−(S_k − min S)/λ)` (`λ` the
//!    temperature), `U ← Σ w_k V_k / Σ w_k`, applies `u_0` and shifts `U` by one step (its
//!    last action repeated).
//!
//! With a [`Feedback`] law the sequences are offsets from it: the action at step `t` of a
//! rollout is `clip(a(x_t) + v_t)`, the law evaluated along the rollout, and `U = 0` is the
//! law itself (`rmp_gym.MPPIPolicy` uses the LQR's law and cost-to-go by default).
//!
//! The result is the same bit for bit on every run: the generator of env `i` is seeded
//! with `seed + i` (so a planner for `N` envs plans env `i` as one for env `i` alone), the
//! rollouts are those of the batch's kernels (the same bits in every kernel), and the sums
//! run in one fixed order. Threads split one env's samples, or several envs between them,
//! which changes nothing.

use crate::bounds;
use crate::env::kernel::{Compiled, Kernel, LANES, run_compiled};
use crate::env::reward::{limit_reason, reward_terms_at};
use crate::env::start::scaled_inertial;
use crate::env::{ACT_DIM, EnvConfig, OBS_DIM, action_rate_cost, action_to_input_within, decode};
use crate::error::{self, Result, RmpError};
use crate::integrator::rkmk4_step_of;
use crate::lanes::{Lanes, Real};
use crate::math::project_to_so3;
use crate::model::{Inertial, InputOf, Model, State, StateOf};
use crate::pool::WorkerPool;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// An action of the box `[-1, 1]^7`.
pub type Action = [f32; ACT_DIM];

/// The planner's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MppiSettings {
    /// Control steps `H` of a rollout (1 to [`bounds::MAX_HORIZON`]).
    pub horizon: u32,
    /// Sampled sequences `K` per control step (1 to [`bounds::MAX_SAMPLES`]; `K·H` at most
    /// [`bounds::MAX_PLAN_STEPS`]).
    pub samples: u32,
    /// Temperature `λ > 0` of the weights, in the reward's units (a sequence that costs
    /// `λ` more than the best weighs `1/e` as much).
    pub temperature: f64,
    /// Standard deviation `σ` of the sampling noise, in action units (0 to 2, the box's
    /// width).
    pub noise_std: f64,
    /// What a rollout that ends (a fall, a limit, a non-finite state) is charged beyond 1
    /// for each step of the horizon left: the rewards the episode forfeits after it, at
    /// most one per step of the episode (0 to 10⁹; by default 1000, the default episode).
    pub termination_cost: f64,
}

impl Default for MppiSettings {
    /// `H = 25` (0.5 s at `dt = 0.02`), `K = 256`, `λ = 0.05`, `σ = 0.1`, and an end costing
    /// the default episode's 1000 steps: chosen on tuning seeds apart from the
    /// benchmark's (docs/controllers.md, "MPPI").
    fn default() -> Self {
        Self { horizon: 25, samples: 256, temperature: 0.05, noise_std: 0.1, termination_cost: 1000.0 }
    }
}

impl MppiSettings {
    /// Check every field against its bounds; the error names the first offending one.
    ///
    /// # Example
    /// ```
    /// use rmp_core::mpc::MppiSettings;
    /// assert!(MppiSettings::default().validate().is_ok());
    /// let bad = MppiSettings { temperature: 0.0, ..MppiSettings::default() };
    /// assert!(bad.validate().unwrap_err().to_string().starts_with("temperature"));
    /// ```
    pub fn validate(&self) -> Result<()> {
        error::count_in("horizon", self.horizon.into(), 1, bounds::MAX_HORIZON.into())?;
        error::count_in("samples", self.samples.into(), 1, bounds::MAX_SAMPLES.into())?;
        let steps = u64::from(self.horizon) * u64::from(self.samples);
        if steps > bounds::MAX_PLAN_STEPS {
            return Err(RmpError::Invalid {
                field: "samples".into(),
                why: format!(
                    "samples × horizon = {steps} exceeds {} rollout steps per control step",
                    bounds::MAX_PLAN_STEPS
                ),
            });
        }
        error::positive("temperature", self.temperature)?;
        error::in_range("temperature", self.temperature, 0.0, bounds::MAX_GAIN)?;
        error::in_range("noise_std", self.noise_std, 0.0, 2.0)?;
        error::in_range("termination_cost", self.termination_cost, 0.0, bounds::MAX_GAIN)
    }

    fn h(&self) -> usize {
        self.horizon as usize
    }

    fn k(&self) -> usize {
        self.samples as usize
    }
}

/// What the planner of one env remembers between control steps.
#[derive(Debug, Clone, PartialEq)]
struct Plan {
    /// The mean sequence `U`, `H` actions.
    mean: Vec<Action>,
    /// The action applied last (`None` at an episode's start): the reference of the
    /// action-rate term.
    prev: Option<Action>,
    rng: ChaCha8Rng,
}

impl Plan {
    /// A new episode's plan: `U = 0` (the middle of the box: `f_L ≈ m g`, no torque).
    fn new(horizon: usize, seed: u64) -> Result<Self> {
        Ok(Self { mean: error::try_vec("horizon", horizon, [0.0; ACT_DIM])?, prev: None, rng: rng(seed) })
    }
}

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// MPPI planners for `N` envs of one task (see the module).
#[derive(Debug, Clone)]
pub struct Mppi {
    config: EnvConfig,
    settings: MppiSettings,
    kernel: Kernel,
    pool: WorkerPool,
    plans: Vec<Plan>,
    terminal: Option<TerminalCost>,
    feedback: Option<Feedback>,
    /// Integrator steps per thread between two calls of `keep_going`.
    segment_work: u64,
}

impl Mppi {
    /// Planners for `num_envs` envs (1 to [`bounds::MAX_ENVS`]) of the task `config` (its
    /// nominal model is the one planned with), env `i`'s generator seeded with `seed + i`;
    /// `threads` (1 to [`bounds::MAX_THREADS`]) share one env's samples, or the envs.
    ///
    /// # Example
    /// ```
    /// use rmp_core::env::EnvConfig;
    /// use rmp_core::mpc::{Mppi, MppiSettings};
    /// let settings = MppiSettings { samples: 16, horizon: 5, ..MppiSettings::default() };
    /// let mut mppi = Mppi::new(EnvConfig::default(), settings, 1, 0, 1).unwrap();
    /// let x = rmp_core::scenario::paper_initial_state();
    /// let mut a = [0f32; 7];
    /// mppi.plan(&[x], &mut a, &mut || true).unwrap();
    /// assert!(a.iter().all(|v| (-1.0..=1.0).contains(v)));
    /// ```
    pub fn new(
        config: EnvConfig,
        settings: MppiSettings,
        num_envs: usize,
        seed: u64,
        threads: usize,
    ) -> Result<Self> {
        config.validate()?;
        settings.validate()?;
        error::count_in("num_envs", num_envs as u64, 1, bounds::MAX_ENVS as u64)?;
        let pool = WorkerPool::new(threads)?;
        let mut plans = Vec::new();
        error::try_reserve("num_envs", &mut plans, num_envs)?;
        for i in 0..num_envs as u64 {
            plans.push(Plan::new(settings.h(), seed.wrapping_add(i))?);
        }
        Ok(Self {
            config,
            settings,
            kernel: Kernel::best(),
            pool,
            plans,
            terminal: None,
            feedback: None,
            segment_work: crate::env::SEGMENT_WORK,
        })
    }

    /// The task planned with.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The settings.
    pub fn settings(&self) -> &MppiSettings {
        &self.settings
    }

    /// Number of envs planned for.
    pub fn num_envs(&self) -> usize {
        self.plans.len()
    }

    /// Worker threads that share the samples (of one env) or the envs.
    pub fn threads(&self) -> usize {
        self.pool.threads()
    }

    /// The kernel of the rollouts ([`Kernel::best`] unless set).
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Roll out with `kernel` from the next control step on (results do not depend on it);
    /// an error, changing nothing, if this CPU cannot run it.
    pub fn set_kernel(&mut self, kernel: Kernel) -> Result<()> {
        self.kernel = kernel.checked()?;
        Ok(())
    }

    /// The cost-to-go charged at the horizon (none by default).
    pub fn terminal(&self) -> Option<&TerminalCost> {
        self.terminal.as_ref()
    }

    /// Charge `terminal` at the horizon from the next control step on (`None`: nothing).
    pub fn set_terminal(&mut self, terminal: Option<TerminalCost>) {
        self.terminal = terminal;
    }

    /// The feedback law the sequences are offsets from (none by default).
    pub fn feedback(&self) -> Option<&Feedback> {
        self.feedback.as_ref()
    }

    /// Add the sequences to `feedback` from the next control step on (`None`: the
    /// sequences are the actions).
    pub fn set_feedback(&mut self, feedback: Option<Feedback>) {
        self.feedback = feedback;
    }

    /// The mean sequence of env `i` (`H` actions), the plan its next step starts from.
    pub fn mean(&self, i: usize) -> &[Action] {
        &self.plans[i].mean
    }

    /// Begin new episodes: for the envs where `mask` holds (all if `None`) the mean
    /// sequence is zero again and there is no previous action; where `seeds` gives a
    /// seed, the generator is reseeded with it. One entry per env in each; an error changes
    /// nothing.
    pub fn reset(&mut self, seeds: Option<&[Option<u64>]>, mask: Option<&[bool]>) -> Result<()> {
        let n = self.num_envs();
        for (field, len) in [("seeds", seeds.map(<[_]>::len)), ("mask", mask.map(<[_]>::len))] {
            if len.is_some_and(|l| l != n) {
                return Err(RmpError::Invalid {
                    field: field.into(),
                    why: format!("one per env ({n}) needed"),
                });
            }
        }
        for (i, plan) in self.plans.iter_mut().enumerate() {
            if mask.is_none_or(|m| m[i]) {
                plan.mean.fill([0.0; ACT_DIM]);
                plan.prev = None;
                if let Some(s) = seeds.and_then(|s| s[i]) {
                    plan.rng = rng(s);
                }
            }
        }
        Ok(())
    }

    /// One control step of every env: the action (`N × 7`, into `actions`) that MPPI
    /// plans from each env's state (`states`, one per env), and the plans moved on by a
    /// step. `keep_going` is called between pieces of about [`crate::env::SEGMENT_WORK`]
    /// integrator steps per thread; if it returns `false` the call stops with
    /// [`RmpError::Interrupted`] and the planners are as they were (as on any error).
    pub fn plan(
        &mut self,
        states: &[State],
        actions: &mut [f32],
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Result<()> {
        let n = self.num_envs();
        if states.len() != n || actions.len() != n * ACT_DIM {
            return Err(RmpError::Invalid {
                field: "states".into(),
                why: format!("{} states and {} actions for {n} envs", states.len(), actions.len() / ACT_DIM),
            });
        }
        for (i, x) in states.iter().enumerate() {
            x.validate_structure()
                .map_err(|e| RmpError::Invalid { field: format!("states[{i}]"), why: e.to_string() })?;
        }
        let (h, k) = (self.settings.h(), self.settings.k());
        let mut next = self.plans.clone();
        let threads = self.pool.threads();
        let pool = if threads > 1 { Some(self.pool.get()?) } else { None };
        let (settings, kernel) = (&self.settings, self.kernel);
        let config = &self.config;
        let obj = Objective {
            config,
            termination_cost: settings.termination_cost,
            terminal: self.terminal.as_ref(),
            feedback: self.feedback.as_ref(),
        };
        let per_sample = (h as u64) * u64::from(config.substeps);
        let segment = self.segment_work * threads as u64;
        let row_work = per_sample * k as u64;
        if let Some(pool) = pool.filter(|_| n > 1 && row_work <= segment) {
            // Whole envs on the worker threads, in segments of about `segment` work.
            let rows = (segment / row_work).max(threads as u64) as usize;
            let parts =
                next.chunks_mut(rows).zip(states.chunks(rows)).zip(actions.chunks_mut(rows * ACT_DIM));
            for (j, ((plans, xs), acts)) in parts.enumerate() {
                if j > 0 && !keep_going() {
                    return Err(RmpError::Interrupted);
                }
                pool.install(|| {
                    plans.par_iter_mut().zip(xs).zip(acts.par_chunks_mut(ACT_DIM)).try_for_each(
                        |((plan, x), a)| {
                            let mut buffers = Buffers::new(k, h)?;
                            let v = plan_row(&obj, settings, kernel, plan, x, &mut buffers);
                            a.copy_from_slice(&v);
                            Ok::<(), RmpError>(())
                        },
                    )
                })?;
            }
        } else {
            // One env at a time, its samples on the worker threads, in pieces of about
            // `segment` work (whole groups of lanes) between two calls of `keep_going`.
            let piece = (segment.div_ceil(per_sample) as usize).div_ceil(LANES).max(1) * LANES;
            let mut buffers = Buffers::new(k, h)?;
            let mut work = 0u64;
            for (i, (plan, x)) in next.iter_mut().zip(states).enumerate() {
                sample_sequences(settings, plan, &mut buffers.seqs);
                for start in (0..k).step_by(piece) {
                    if work >= segment {
                        if !keep_going() {
                            return Err(RmpError::Interrupted);
                        }
                        work = 0;
                    }
                    let end = (start + piece).min(k);
                    let s = &buffers.seqs[start * h * ACT_DIM..end * h * ACT_DIM];
                    rollout_costs_on(pool, kernel, &obj, x, plan.prev, h, s, &mut buffers.costs[start..end]);
                    work += (end - start) as u64 * per_sample;
                }
                let a = finish_row(&obj, settings, plan, x, &buffers);
                actions[i * ACT_DIM..(i + 1) * ACT_DIM].copy_from_slice(&a);
            }
        }
        self.plans = next;
        Ok(())
    }

    /// [`Mppi::plan`] from observations (`N × 32`, as the env makes them: with whatever
    /// noise they carry): each is decoded into the state it describes ([`state_of_observation`]).
    pub fn plan_observations(
        &mut self,
        obs: &[f32],
        actions: &mut [f32],
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Result<()> {
        if obs.len() != self.num_envs() * OBS_DIM {
            return Err(RmpError::Invalid {
                field: "obs".into(),
                why: format!("{} values for {} envs of {OBS_DIM}", obs.len(), self.num_envs()),
            });
        }
        error::finite("obs", obs.iter().map(|v| f64::from(*v)))?;
        let states: Vec<State> =
            obs.chunks_exact(OBS_DIM).map(|o| state_of_observation(&self.config, o)).collect();
        self.plan(&states, actions, keep_going)
    }
}

/// The sampled sequences and their costs of one env's control step.
struct Buffers {
    seqs: Vec<f32>,
    costs: Vec<f64>,
}

impl Buffers {
    fn new(k: usize, h: usize) -> Result<Self> {
        let mut seqs = Vec::new();
        error::try_reserve("samples", &mut seqs, k * h * ACT_DIM)?;
        seqs.resize(k * h * ACT_DIM, 0.0);
        Ok(Self { seqs, costs: error::try_vec("samples", k, 0.0)? })
    }
}

/// One env's control step in one piece on this thread: sample, roll out, average, and
/// the action to apply.
fn plan_row(
    obj: &Objective<'_>,
    settings: &MppiSettings,
    kernel: Kernel,
    plan: &mut Plan,
    x: &State,
    buffers: &mut Buffers,
) -> Action {
    sample_sequences(settings, plan, &mut buffers.seqs);
    rollout_costs(kernel, obj, x, plan.prev, settings.h(), &buffers.seqs, &mut buffers.costs);
    finish_row(obj, settings, plan, x, buffers)
}

/// The weighted mean of a row's samples, and the action it applies from `x`.
fn finish_row(
    obj: &Objective<'_>,
    settings: &MppiSettings,
    plan: &mut Plan,
    x: &State,
    buffers: &Buffers,
) -> Action {
    let v = update(settings, plan, &buffers.seqs, &buffers.costs);
    let a = applied_at(obj, x, &v);
    plan.prev = Some(a);
    a
}

/// The state an observation describes, as the planner starts from it: [`decode`]d, its
/// two attitudes projected onto SO(3) (an observation holds them rounded to `f32`, and
/// with noise), and put onto the model's joints ([`Model::project`]).
pub fn state_of_observation(config: &EnvConfig, obs: &[f32]) -> State {
    let mut x = decode(config, obs);
    x.r_l = project_to_so3(&x.r_l);
    x.r_pl = project_to_so3(&x.r_pl);
    config.model.project(&config.params, &mut x);
    x
}

/// Draw the `K` sequences of a control step into `seqs` (`K × H × 7`): `V_0 = U`, then
/// `V_k = clip(U + σ ε_k)` for `k ≥ 1`, the normals drawn in the order `k`, `t`, component.
fn sample_sequences(settings: &MppiSettings, plan: &mut Plan, seqs: &mut [f32]) {
    let h = settings.h();
    let (first, rest) = seqs.split_at_mut(h * ACT_DIM);
    for (o, v) in first.chunks_exact_mut(ACT_DIM).zip(&plan.mean) {
        o.copy_from_slice(v);
    }
    for seq in rest.chunks_exact_mut(h * ACT_DIM) {
        for (o, u) in seq.chunks_exact_mut(ACT_DIM).zip(&plan.mean) {
            for (o, u) in o.iter_mut().zip(u) {
                let e: f64 = plan.rng.sample(StandardNormal);
                *o = (f64::from(*u) + settings.noise_std * e).clamp(-1.0, 1.0) as f32;
            }
        }
    }
}

/// The weighted mean of the samples: its first value (the action to apply, or its offset
/// from the feedback), and the plan's mean moved on by one step (sums over `k` in order,
/// in `f64`).
fn update(settings: &MppiSettings, plan: &mut Plan, seqs: &[f32], costs: &[f64]) -> Action {
    let h = settings.h();
    let best = costs.iter().copied().fold(f64::INFINITY, f64::min);
    let mut acc = vec![0.0f64; h * ACT_DIM];
    let mut total = 0.0;
    for (seq, c) in seqs.chunks_exact(h * ACT_DIM).zip(costs) {
        let w = (-(c - best) / settings.temperature).exp();
        total += w;
        for (a, v) in acc.iter_mut().zip(seq) {
            *a += w * f64::from(*v);
        }
    }
    let mean: Vec<Action> = acc
        .chunks_exact(ACT_DIM)
        .map(|a| std::array::from_fn(|j| (a[j] / total).clamp(-1.0, 1.0) as f32))
        .collect();
    let action = mean[0];
    plan.mean[..h - 1].copy_from_slice(&mean[1..]);
    plan.mean[h - 1] = mean[h - 1];
    action
}

/// The cost `S = Σ_t (1 − r_t)` of each sequence of `seqs` (`K × H × 7`, actions in the
/// box) rolled out for `H = horizon` control steps from `x0` with the nominal model of
/// `config`, `prev` the action applied before the first (see the module). Into `costs`
/// (`K`).
///
/// # Example
/// ```
/// use rmp_core::env::{EnvConfig, Kernel};
/// use rmp_core::mpc::{Objective, rollout_costs};
/// let (config, x) = (EnvConfig::default(), rmp_core::scenario::paper_initial_state());
/// let obj = Objective { config: &config, termination_cost: 0.0, terminal: None, feedback: None };
/// let seqs = vec![0.0f32; 3 * 10 * 7]; // three sequences of ten zero actions
/// let mut costs = [0.0; 3];
/// rollout_costs(Kernel::best(), &obj, &x, None, 10, &seqs, &mut costs);
/// assert!(costs[0] > 0.0 && costs.iter().all(|c| *c == costs[0]));
/// ```
pub fn rollout_costs(
    kernel: Kernel,
    obj: &Objective<'_>,
    x0: &State,
    prev: Option<Action>,
    horizon: usize,
    seqs: &[f32],
    costs: &mut [f64],
) {
    assert_eq!(seqs.len(), costs.len() * horizon * ACT_DIM, "one sequence of `horizon` actions per cost");
    run_compiled(kernel, Rollouts { obj, x0, prev, horizon, seqs, costs })
}

/// [`rollout_costs`] on the worker threads of `pool` (if any), in runs of whole lane
/// groups: which thread rolls a sequence out changes nothing in its cost.
#[allow(clippy::too_many_arguments)] // the arguments of `rollout_costs`, and a pool
fn rollout_costs_on(
    pool: Option<&rayon::ThreadPool>,
    kernel: Kernel,
    obj: &Objective<'_>,
    x0: &State,
    prev: Option<Action>,
    horizon: usize,
    seqs: &[f32],
    costs: &mut [f64],
) {
    let Some(pool) = pool.filter(|p| p.current_num_threads() > 1 && costs.len() > LANES) else {
        return rollout_costs(kernel, obj, x0, prev, horizon, seqs, costs);
    };
    let run = costs.len().div_ceil(pool.current_num_threads()).div_ceil(LANES) * LANES;
    pool.install(|| {
        costs.par_chunks_mut(run).zip(seqs.par_chunks(run * horizon * ACT_DIM)).for_each(|(c, s)| {
            rollout_costs(kernel, obj, x0, prev, horizon, s, c);
        })
    });
}

/// The rollouts of [`rollout_costs`], as a kernel compiles them.
struct Rollouts<'a> {
    obj: &'a Objective<'a>,
    x0: &'a State,
    prev: Option<Action>,
    horizon: usize,
    seqs: &'a [f32],
    costs: &'a mut [f64],
}

impl Compiled for Rollouts<'_> {
    type Output = ();

    #[inline(always)]
    fn run(self, lanes: bool) {
        let Rollouts { obj, x0, prev, horizon: h, seqs, costs } = self;
        let config = obj.config;
        let stride = h * ACT_DIM;
        // The lanes integrate RKMK4 without `Params`; the other integrators, and the
        // two-DOF ankle's projection after each step, go one sequence at a time.
        let generic = config.integrator.is_generic() && config.model != Model::TwoDofAnkle;
        let whole = if lanes && generic { costs.len() / LANES * LANES } else { 0 };
        let p4 = scaled_inertial::<Lanes<LANES>>(&config.params, &[&[1.0; 4]; LANES]);
        for (c, s) in costs[..whole].chunks_exact_mut(LANES).zip(seqs.chunks_exact(LANES * stride)) {
            let seq: [&[f32]; LANES] = std::array::from_fn(|i| &s[i * stride..(i + 1) * stride]);
            let out = rollout_lanes::<Lanes<LANES>, LANES>(obj, &p4, x0, prev, h, seq);
            c.copy_from_slice(&out);
        }
        let rest = costs[whole..].iter_mut().zip(seqs[whole * stride..].chunks_exact(stride));
        if generic {
            let p1 = scaled_inertial::<f64>(&config.params, &[&[1.0; 4]]);
            for (c, s) in rest {
                *c = rollout_lanes::<f64, 1>(obj, &p1, x0, prev, h, [s])[0];
            }
        } else {
            for (c, s) in rest {
                *c = rollout_one(obj, x0, prev, h, s);
            }
        }
    }
}

/// The costs of `L` sequences rolled out together in the lanes of `T` (`T::LANES = L`),
/// lane `i` bit for bit the `f64` rollout of sequence `i`.
#[inline(always)]
fn rollout_lanes<T: Real, const L: usize>(
    obj: &Objective<'_>,
    p: &Inertial<T>,
    x0: &State,
    prev: Option<Action>,
    h: usize,
    seqs: [&[f32]; L],
) -> [f64; L] {
    debug_assert_eq!(T::LANES, L);
    let config = obj.config;
    let mut x: StateOf<T> = x0.map(|v| T::splat(*v));
    let mut score: [Score; L] = [Score::new(prev); L];
    let mut states = [*x0; L];
    let dt = config.h();
    for t in 0..h {
        let mut applied = [[0f32; ACT_DIM]; L];
        let mut u =
            InputOf { f_l: T::zero(), tau_l: Vector3::repeat(T::zero()), u_s: Vector3::repeat(T::zero()) };
        for (i, a) in applied.iter_mut().enumerate() {
            *a = applied_at(obj, &states[i], &seqs[i][t * ACT_DIM..(t + 1) * ACT_DIM]);
            let v = action_to_input_within(&config.action, a);
            u.f_l.set_lane(i, v.f_l);
            for r in 0..3 {
                u.tau_l[r].set_lane(i, v.tau_l[r]);
                u.u_s[r].set_lane(i, v.u_s[r]);
            }
        }
        let mut hold = |_: f64, _: &StateOf<T>| u;
        for k in 0..config.substeps {
            x = rkmk4_step_of(p, config.model, &x, k as f64 * dt, dt, &mut hold);
        }
        for (i, (s, xi)) in score.iter_mut().zip(states.iter_mut()).enumerate() {
            if s.alive {
                xi.zip_apply(&x, |o, v| *o = v.lane(i));
                s.add(obj, xi, &applied[i], h - t);
            }
        }
        if score.iter().all(|s| !s.alive) {
            break;
        }
    }
    score.map(|s| s.cost)
}

/// [`rollout_lanes`] for one sequence with any integrator and model, in `f64`.
fn rollout_one(obj: &Objective<'_>, x0: &State, prev: Option<Action>, h: usize, seq: &[f32]) -> f64 {
    let config = obj.config;
    let mut x = *x0;
    let mut score = Score::new(prev);
    let dt = config.h();
    for t in 0..h {
        let mut a = applied_at(obj, &x, &seq[t * ACT_DIM..(t + 1) * ACT_DIM]);
        let u = action_to_input_within(&config.action, &mut a);
        let mut hold = |_: f64, _: &State| u;
        for k in 0..config.substeps {
            x = config.integrator.step(&config.params, config.model, &x, k as f64 * dt, dt, &mut hold);
        }
        if x.is_finite() {
            config.model.project(&config.params, &mut x);
        }
        score.add(obj, &x, &a, h - t);
        if !score.alive {
            break;
        }
    }
    score.cost
}

/// The running cost of one rollout.
#[derive(Debug, Clone, Copy)]
struct Score {
    cost: f64,
    prev: Option<Action>,
    alive: bool,
}

impl Score {
    fn new(prev: Option<Action>) -> Self {
        Self { cost: 0.0, prev, alive: true }
    }

    /// Charge the step that reached `x` under the applied action `a`, with `left` steps of
    /// the horizon left, this one included: `1 − r` as the env would pay it; if the
    /// rollout ended there, 1 per step left after it and the termination cost; at the
    /// horizon, the terminal cost.
    #[inline(always)]
    fn add(&mut self, obj: &Objective<'_>, x: &State, a: &Action, left: usize) {
        let config = obj.config;
        if !x.is_finite() {
            self.cost += left as f64 + obj.termination_cost;
            self.alive = false;
            return;
        }
        let mut terms = reward_terms_at(config, x, x.tilt(), a);
        terms.action_rate = -self.prev.map_or(0.0, |p| config.reward.action_rate * action_rate_cost(&p, a));
        self.cost += 1.0 - terms.total();
        self.prev = Some(*a);
        if limit_reason(config, x) != crate::env::Termination::None {
            self.cost += (left - 1) as f64 + obj.termination_cost;
            self.alive = false;
        } else if let (1, Some(v)) = (left, obj.terminal) {
            self.cost += v.value(config, x);
        }
    }
}

/// What a rollout is scored by (see the module): the task's reward, what an end costs,
/// and an optional cost-to-go at the horizon.
#[derive(Debug, Clone, Copy)]
pub struct Objective<'a> {
    /// The task: its nominal model, action limits and reward.
    pub config: &'a EnvConfig,
    /// [`MppiSettings::termination_cost`].
    pub termination_cost: f64,
    /// The cost-to-go charged at the horizon, if any.
    pub terminal: Option<&'a TerminalCost>,
    /// The feedback law the sequences are added to, if any.
    pub feedback: Option<&'a Feedback>,
}

/// An affine feedback law in action units, `a(x) = b − G δx` ([`tangent_deviation`]),
/// that the sampled sequences are offsets from: the applied action is
/// `clip(a(x_t) + v_t, −1, 1)`. With the LQR's gain (`rmp_gym.LQRPolicy`, `G = K` scaled
/// to the action box), `U = 0` is the LQR, and MPPI plans the corrections.
#[derive(Debug, Clone, PartialEq)]
pub struct Feedback {
    gain: Vec<f64>,
    bias: [f64; ACT_DIM],
}

impl Feedback {
    /// `G` from its `7 × 20` entries, row by row, and `b`: all finite, within
    /// [`bounds::MAX_MATRIX_ENTRY`].
    pub fn new(gain: &[f64], bias: &[f64; ACT_DIM]) -> Result<Self> {
        if gain.len() != ACT_DIM * TANGENT_DIM {
            return Err(RmpError::Invalid {
                field: "feedback.gain".into(),
                why: format!("{} entries, not {}", gain.len(), ACT_DIM * TANGENT_DIM),
            });
        }
        for (field, v) in [("feedback.gain", gain), ("feedback.bias", &bias[..])] {
            error::finite(field, v.iter().copied())?;
            let largest = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            error::in_range(field, largest, 0.0, bounds::MAX_MATRIX_ENTRY)?;
        }
        Ok(Self { gain: gain.to_vec(), bias: *bias })
    }

    /// `clip(a(x) + v, −1, 1)`, rounded to `f32` (sums in order, in `f64`).
    #[inline]
    pub fn applied(&self, config: &EnvConfig, x: &State, v: &[f32]) -> Action {
        let d = tangent_deviation(config, x);
        std::array::from_fn(|j| {
            let mut a = self.bias[j];
            for (g, dk) in self.gain[j * TANGENT_DIM..(j + 1) * TANGENT_DIM].iter().zip(&d) {
                a -= g * dk;
            }
            (a + f64::from(v[j])).clamp(-1.0, 1.0) as f32
        })
    }
}

/// The action applied for the sequence value `v` at the state `x`: `v` itself, or the
/// feedback's `clip(a(x) + v)`.
#[inline(always)]
fn applied_at(obj: &Objective<'_>, x: &State, v: &[f32]) -> Action {
    match obj.feedback {
        Some(f) => f.applied(obj.config, x, v),
        None => v.try_into().expect("7 actions"),
    }
}

/// A quadratic cost-to-go `V(x) = δxᵀ M δx` in the tangent coordinates of the upright
/// equilibrium ([`tangent_deviation`]), `M` symmetric positive semi-definite: e.g. the
/// value function of the LQR of the reward's quadratic terms (`rmp_gym.LQRPolicy`), which
/// prices what the horizon leaves undone in the reward's units.
#[derive(Debug, Clone, PartialEq)]
pub struct TerminalCost {
    m: Vec<f64>,
}

/// Tangent coordinates of [`TerminalCost`]: `(δρ, δρ̇, Θ_L, δΩ_L, Θ_PL, δΩ_PL, δs, δṡ)`.
pub const TANGENT_DIM: usize = 20;

impl TerminalCost {
    /// `M` from its `20 × 20` entries, row by row: finite and symmetric (to 1e-9 of its
    /// largest entry), with a non-negative diagonal.
    pub fn new(m: &[f64]) -> Result<Self> {
        let n = TANGENT_DIM;
        if m.len() != n * n {
            return Err(RmpError::Invalid {
                field: "terminal".into(),
                why: format!("{} entries, not {}", m.len(), n * n),
            });
        }
        error::finite("terminal", m.iter().copied())?;
        let scale = m.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        error::in_range("terminal", scale, 0.0, bounds::MAX_MATRIX_ENTRY)?;
        for i in 0..n {
            if m[i * n + i] < 0.0 {
                return Err(RmpError::Invalid {
                    field: format!("terminal[{i}][{i}]"),
                    why: "negative diagonal entry".into(),
                });
            }
            for j in 0..i {
                if (m[i * n + j] - m[j * n + i]).abs() > 1e-9 * scale {
                    return Err(RmpError::Invalid {
                        field: format!("terminal[{i}][{j}]"),
                        why: "not symmetric".into(),
                    });
                }
            }
        }
        Ok(Self { m: m.to_vec() })
    }

    /// `δxᵀ M δx` at `x`, summed row by row in order.
    #[inline]
    pub fn value(&self, config: &EnvConfig, x: &State) -> f64 {
        let d = tangent_deviation(config, x);
        let mut v = 0.0;
        for (row, di) in self.m.chunks_exact(TANGENT_DIM).zip(&d) {
            let mut r = 0.0;
            for (mij, dj) in row.iter().zip(&d) {
                r += mij * dj;
            }
            v += di * r;
        }
        v
    }
}

/// The deviation of `x` from the upright equilibrium of the task's targets at the current
/// heading, in the tangent coordinates `(δρ, δρ̇, Θ_L, δΩ_L, Θ_PL, δΩ_PL, δs, δṡ)`:
/// `Θ_L = Φ (e3 × Γ_L)/‖e3 × Γ_L‖` (`Φ` the tilt; no yaw component), `Θ_PL = 0` (the
/// proof-mass assembly's attitude is free at the equilibrium). `rmp_gym.LQRPolicy`'s
/// `deviation`, for one state.
pub fn tangent_deviation(config: &EnvConfig, x: &State) -> [f64; TANGENT_DIM] {
    let t = &config.targets;
    let g = x.gamma_l();
    let h = g.x.hypot(g.y);
    let tilt = h.atan2(-g.z);
    let f = if h > 0.0 { tilt / h } else { 1.0 };
    let mut d = [0.0; TANGENT_DIM];
    d[0] = x.rho - t.rho_e;
    d[1] = x.rho_dot;
    d[2] = -f * g.y;
    d[3] = f * g.x;
    for i in 0..3 {
        d[5 + i] = x.omega_l[i];
        d[11 + i] = x.omega_pl[i];
        d[14 + i] = x.s[i] - t.s_e[i];
        d[17 + i] = x.s_dot[i];
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{AutoresetMode, BatchEnv, SEGMENT_WORK as SEGMENT};

    /// The reward alone: no termination or terminal cost beyond the horizon's steps.
    fn bare(config: &EnvConfig) -> Objective<'_> {
        Objective { config, termination_cost: 0.0, terminal: None, feedback: None }
    }

    fn sequences(k: usize, h: usize, salt: usize, scale: f32) -> Vec<f32> {
        (0..k * h * ACT_DIM).map(|j| (((j * 7 + salt * 3) % 17) as f32 / 8.0 - 1.0) * scale).collect()
    }

    /// A rollout's cost is what the env pays: `Σ (1 − r)` of the same actions stepped in a
    /// batch (no push, noise or randomisation), with the reward terms the env reports, and
    /// 1 for each step of the horizon after the episode ended (here at step 17, the leg
    /// past its limit).
    #[test]
    fn a_rollout_costs_what_the_env_pays() {
        let config = EnvConfig::default();
        let x0 = crate::scenario::paper_initial_state();
        let h = 30;
        let seqs: Vec<f32> = sequences(1, h, 1, 0.5)
            .iter()
            .enumerate()
            .map(|(j, a)| if j % 7 == 0 { 0.0 } else { *a })
            .collect();
        let mut env = BatchEnv::new(config, 1, 0, AutoresetMode::Disabled, 1).unwrap();
        env.reset_to_state(0, &x0).unwrap();
        let mut paid = 0.0;
        let mut ended = None;
        for t in 0..h {
            env.step(&seqs[t * ACT_DIM..(t + 1) * ACT_DIM]).unwrap();
            let o = &env.outputs()[0];
            paid += 1.0 - o.info.reward_terms.total();
            if o.terminated {
                paid += (h - 1 - t) as f64;
                ended = Some(t);
                break;
            }
        }
        assert_eq!(ended, Some(16), "the episode ends within the horizon");
        let mut cost = [0.0];
        for kernel in Kernel::supported() {
            rollout_costs(kernel, &bare(&config), &x0, None, h, &seqs, &mut cost);
            assert_eq!(cost[0], paid, "{kernel:?}");
        }
        // Before the end, step by step.
        rollout_costs(Kernel::best(), &bare(&config), &x0, None, 10, &seqs[..70], &mut cost);
        let mut env = BatchEnv::new(config, 1, 0, AutoresetMode::Disabled, 1).unwrap();
        env.reset_to_state(0, &x0).unwrap();
        let mut paid = 0.0;
        for t in 0..10 {
            env.step(&seqs[t * ACT_DIM..(t + 1) * ACT_DIM]).unwrap();
            paid += 1.0 - env.outputs()[0].info.reward_terms.total();
        }
        assert_eq!(cost[0], paid);
    }

    /// A rollout that falls is charged 1 for each step of the horizon left.
    #[test]
    fn an_ended_rollout_is_charged_the_rest_of_the_horizon() {
        let config = EnvConfig::default();
        let mut x0 = crate::scenario::paper_initial_state();
        x0.rho = config.params.rho_max - 1e-6;
        x0.rho_dot = 1.0; // past ρ_max within the first step
        let mut cost = [0.0];
        rollout_costs(Kernel::best(), &bare(&config), &x0, None, 10, &[0.0; 70], &mut cost);
        assert!(cost[0] >= 10.0 - 1.0 && cost[0] <= 10.0, "{}", cost[0]);
    }

    /// Every kernel and a scalar tail give the same costs, bit for bit.
    #[test]
    fn kernels_agree() {
        let config = EnvConfig::default();
        let x0 = crate::scenario::paper_initial_state();
        let (k, h) = (11, 12);
        let seqs = sequences(k, h, 2, 0.9);
        let m: Vec<f64> = (0..400).map(|j| if j % 21 == 0 { 1.0 + (j % 7) as f64 } else { 0.0 }).collect();
        let terminal = TerminalCost::new(&m).unwrap();
        let g: Vec<f64> = (0..140).map(|j| ((j % 11) as f64 - 5.0) * 0.01).collect();
        let feedback = Feedback::new(&g, &[0.1, 0.0, -0.1, 0.2, 0.0, 0.0, 0.3]).unwrap();
        let obj = Objective {
            config: &config,
            termination_cost: 7.0,
            terminal: Some(&terminal),
            feedback: Some(&feedback),
        };
        let mut want = vec![0.0; k];
        rollout_costs(Kernel::Scalar, &obj, &x0, Some([0.1; 7]), h, &seqs, &mut want);
        for kernel in Kernel::supported() {
            let mut got = vec![0.0; k];
            rollout_costs(kernel, &obj, &x0, Some([0.1; 7]), h, &seqs, &mut got);
            assert_eq!(got, want, "{kernel:?}");
        }
    }

    /// The plan of env `i` does not depend on the other envs, the thread count or the
    /// pieces `keep_going` cuts the work into; an interrupted plan changes nothing.
    #[test]
    fn plans_are_independent_of_batch_threads_and_pieces() {
        let config = EnvConfig::default();
        let settings = MppiSettings { samples: 37, horizon: 9, ..MppiSettings::default() };
        let mut env = BatchEnv::new(config, 3, 4, AutoresetMode::NextStep, 1).unwrap();
        env.step(&[0.0; 21]).unwrap();
        let states: Vec<State> = (0..3).map(|i| *env.state(i)).collect();
        let mut alone = [0f32; 7];
        let mut one = Mppi::new(config, settings, 1, 6, 1).unwrap();
        for _ in 0..2 {
            one.plan(&states[2..], &mut alone, &mut || true).unwrap();
        }
        for (threads, segment_work) in [(1, SEGMENT), (2, SEGMENT), (3, SEGMENT), (1, 50), (2, 7)] {
            let mut all = Mppi::new(config, settings, 3, 4, threads).unwrap();
            all.segment_work = segment_work;
            let mut a = [0f32; 21];
            let mut calls = 0;
            for _ in 0..2 {
                all.plan(&states, &mut a, &mut || {
                    calls += 1;
                    true
                })
                .unwrap();
            }
            assert_eq!(a[14..], alone, "{threads} threads, segments of {segment_work}");
            assert_eq!(calls > 0, segment_work < SEGMENT);
            let before = all.plans.clone();
            let r = all.plan(&states, &mut a, &mut || false);
            if calls > 0 {
                assert!(matches!(r, Err(RmpError::Interrupted)));
                assert_eq!(all.plans, before);
            }
        }
    }

    /// Small pieces: `keep_going` is called inside a long plan, and stopping there leaves
    /// the planners as they were.
    #[test]
    fn a_long_plan_can_be_stopped() {
        let config = EnvConfig::default();
        let settings = MppiSettings { samples: 64, horizon: 10, ..MppiSettings::default() };
        let mut mppi = Mppi::new(config, settings, 1, 0, 1).unwrap();
        mppi.segment_work = 200; // ten samples of 20 integrator steps a piece
        let before = mppi.plans.clone();
        let x = crate::scenario::paper_initial_state();
        let mut a = [0f32; 7];
        assert!(matches!(mppi.plan(&[x], &mut a, &mut || false), Err(RmpError::Interrupted)));
        assert_eq!(mppi.plans, before);
    }
}
