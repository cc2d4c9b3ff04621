//! `N` independent RMPs reset and stepped together: the one implementation of the task,
//! serving the single Gymnasium env (`N = 1`), the vector env and SB3's `VecEnv`.
//!
//! Every env owns a ChaCha8 generator (portable and documented, unlike `StdRng`) seeded
//! with `seed_from_u64(seed_i)`; Gymnasium's convention `seed_i = seed + i` makes env `i`
//! of a batch identical to a single env seeded with `seed + i`, whatever `N`, the split
//! into batches and the thread count. A step writes into buffers allocated at
//! construction: it allocates nothing on one thread.

use crate::bounds;
use crate::env::action::episode_limits;
use crate::env::columns::{ColumnsMut, OutputColumns};
use crate::env::episode::{AutoresetMode, Slot, reset_slot, start_episode};
use crate::env::kernel::{Kernel, LANES, step_run};
use crate::env::observation::{ACT_DIM, OBS_DIM, check_rates, observation_bounds};
use crate::env::output::EnvOutput;
use crate::env::reward::{RewardTerms, Termination};
use crate::env::spec::{ActionLimits, EnvConfig};
use crate::error::{self, Result, RmpError};
use crate::model::{Params, State};
use crate::pool::{WorkerPool, check_threads};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Below this many envs a step runs on the calling thread.
const PARALLEL_MIN_ENVS: usize = 64;
// A parallel step splits the batch into runs of PARALLEL_MIN_ENVS / 2 envs: whole
// groups of lanes, so that no run but the last has a ragged tail.
const _: () = assert!((PARALLEL_MIN_ENVS / 2).is_multiple_of(LANES));

/// Integrator steps (envs × `substeps`) per worker thread in one segment of
/// [`BatchEnv::step_columns_interruptible`], the work between two looks for Ctrl-C: about
/// 0.3 s of one core. A step with no more than this per thread runs in one piece.
pub const SEGMENT_WORK: u64 = 1 << 20;

/// `N` RMPs stepped together.
#[derive(Debug)]
pub struct BatchEnv {
    config: EnvConfig,
    autoreset: AutoresetMode,
    pool: WorkerPool,
    kernel: Kernel,
    slots: Vec<Slot>,
    outputs: Vec<EnvOutput>,
    /// The envs as they were before a segmented step, for it to put back if it is
    /// stopped (empty until the first such step; kept after it).
    undo: Undo,
}

/// Copies of the envs before a segmented step: empty, or one slot and one output per env
/// (those of envs the step under way has not reached are stale).
#[derive(Debug, Default)]
struct Undo {
    slots: Vec<Slot>,
    outputs: Vec<EnvOutput>,
}

/// Where one step's results go besides the records.
enum Out<'a> {
    /// The records alone.
    Records,
    /// The records and their columns.
    Columns(ColumnsMut<'a>),
    /// The columns too, after a copy of each env as it was before is saved into the two
    /// slices (the same envs), so that a stopped step can put it back.
    Saving(ColumnsMut<'a>, &'a mut [Slot], &'a mut [EnvOutput]),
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

impl Snapshot {
    /// What a batch could have reached by itself: a valid configuration and thread count,
    /// 1 to [`bounds::MAX_ENVS`] envs with an output each, and in every slot
    /// - scales that the configuration's randomisation can draw;
    /// - at most `max_episode_steps` steps while the episode runs;
    /// - a finite state whose rotations are rotations; while the episode runs, also within
    ///   the limits and the model's joints ([`State::validate_for`]; an ended episode's
    ///   state is past a limit by definition);
    /// - outputs whose observations lie in the observation box, with a reward in `[0, 1]`
    ///   and finite reward terms, and infos within their ranges (tilt in `[0°, 180°]`,
    ///   `V ≥ 0`, no NaN energy);
    /// - flags that agree with each other and with the autoreset mode (see
    ///   [`Snapshot::check_flags`]);
    /// - while the episode runs, rates within the velocity limits (past them the
    ///   episode would have ended).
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
        let (lo, hi) = observation_bounds(&self.config);
        for (i, (slot, out)) in self.slots.iter().zip(&self.outputs).enumerate() {
            for (k, frac) in
                [dr.mass_frac, dr.mass_frac, dr.inertia_frac, dr.inertia_frac].into_iter().enumerate()
            {
                if !(slot.scales[k] >= 1.0 - frac && slot.scales[k] <= 1.0 + frac) {
                    return Err(bad(i, format!("scale {} outside 1 ± {frac}", slot.scales[k])));
                }
            }
            for (what, scale, frac) in [
                ("actuator limit scale", slot.limit_scale, dr.actuator_frac),
                ("noise scale", slot.noise_scale, dr.noise_frac),
            ] {
                if !(scale >= 1.0 - frac && scale <= 1.0) {
                    return Err(bad(i, format!("{what} {scale} outside [1 − {frac}, 1]")));
                }
            }
            if slot.prev_action.is_some_and(|a| a.iter().any(|v| !(-1.0..=1.0).contains(v))) {
                return Err(bad(i, "previous action outside [-1, 1]".into()));
            }
            // An ended episode of the disabled mode counts on if it is stepped again.
            if !slot.done && slot.steps > u64::from(self.config.max_episode_steps) {
                return Err(bad(i, format!("{} steps exceed max_episode_steps", slot.steps)));
            }
            let x = &slot.state;
            if slot.done {
                x.validate_structure()?;
            } else {
                x.validate_for(self.config.model, &self.config.params).map_err(|e| bad(i, e.to_string()))?;
                check_rates(x).map_err(|e| bad(i, e.to_string()))?;
            }
            self.check_flags(slot, out).map_err(|why| bad(i, why))?;
            for (what, info) in [("info", &out.info), ("final_info", &out.final_info)] {
                if !(0.0..=180.0).contains(&info.tilt_deg) {
                    return Err(bad(i, format!("{what}.tilt_deg = {} is outside [0, 180]", info.tilt_deg)));
                }
                if info.lyapunov.is_nan() || info.lyapunov < 0.0 {
                    return Err(bad(i, format!("{what}.lyapunov = {} is negative or NaN", info.lyapunov)));
                }
                if info.energy.is_nan() {
                    return Err(bad(i, format!("{what}.energy is NaN")));
                }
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

impl Snapshot {
    /// The flags a batch writes, as it writes them: `terminated` exactly when the
    /// reported reason is not `none` (the ended episode's, in `final_info`, after a
    /// same-step reset); in next-step and disabled mode the slot is `done` exactly when
    /// its outputs say it ended and never has a final observation; in same-step mode an
    /// ended episode was reset at once (never `done`) and has one exactly when it ended.
    fn check_flags(&self, slot: &Slot, out: &EnvOutput) -> std::result::Result<(), String> {
        let ended = out.terminated || out.truncated;
        let same_step = self.autoreset == AutoresetMode::SameStep;
        if same_step {
            if slot.done {
                return Err("done in same-step mode (an ended episode is reset at once)".into());
            }
            if out.has_final != ended {
                return Err(format!(
                    "has_final = {} but terminated = {}, truncated = {}",
                    out.has_final, out.terminated, out.truncated
                ));
            }
        } else {
            if out.has_final {
                return Err("has_final outside same-step mode".into());
            }
            if slot.done != ended {
                return Err(format!(
                    "done = {} but terminated = {}, truncated = {}",
                    slot.done, out.terminated, out.truncated
                ));
            }
        }
        let reason = if same_step && out.has_final { out.final_info.reason } else { out.info.reason };
        if out.terminated != (reason != Termination::None) {
            return Err(format!("terminated = {} but the reason is {}", out.terminated, reason.name()));
        }
        Ok(())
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
        let pool = WorkerPool::new(threads)?;
        let slot = Slot::new(&config, seed);
        let mut env = Self {
            config,
            autoreset,
            pool,
            kernel: Kernel::best(),
            slots: error::try_vec("num_envs", num_envs, slot)?,
            outputs: error::try_vec("num_envs", num_envs, EnvOutput::default())?,
            undo: Undo::default(),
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
        self.pool.threads()
    }

    /// Change the number of worker threads, 1 to [`bounds::MAX_THREADS`] (results do not
    /// depend on it); an error, changing nothing, outside that range.
    pub fn set_threads(&mut self, threads: usize) -> Result<()> {
        if threads != self.pool.threads() {
            self.pool = WorkerPool::new(threads)?;
        }
        Ok(())
    }

    /// The kernel that integrates a step ([`Kernel::best`] unless set).
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Integrate with `kernel` from the next step on (results do not depend on it);
    /// an error, changing nothing, if this CPU cannot run it.
    pub fn set_kernel(&mut self, kernel: Kernel) -> Result<()> {
        self.kernel = kernel.checked()?;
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
    pub fn episode_limits(&self, i: usize) -> ActionLimits {
        episode_limits(&self.config, self.slots[i].limit_scale)
    }

    /// The observation-noise σ of env `i`'s current episode (`obs_noise_std`, scaled per
    /// episode by `randomization.noise_frac`).
    pub fn episode_obs_noise_std(&self, i: usize) -> f64 {
        self.config.obs_noise_std * self.slots[i].noise_scale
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
        check_rates(state)?;
        let slot = &mut self.slots[i];
        slot.state = *state;
        slot.scales = [1.0; 4];
        slot.limit_scale = 1.0;
        slot.noise_scale = 1.0;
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

    /// [`BatchEnv::step_columns`] for callers that need a long step to be stoppable (the
    /// bindings look for Ctrl-C in `keep_going`). A step of more than [`SEGMENT_WORK`]
    /// integrator steps (`num_envs × substeps`) per worker thread runs in segments of
    /// consecutive envs, each on the worker threads, and `keep_going` is called between two
    /// segments; when it returns `false` the step stops with [`RmpError::Interrupted`] and
    /// the batch is exactly as it was before the step: states, generators, counters and
    /// outputs. A shorter step is [`BatchEnv::step_columns`] itself, and `keep_going` is not
    /// called. Either way the results are bit for bit those of [`BatchEnv::step_columns`].
    ///
    /// To put an interrupted step back, the batch copies each segment's envs before it steps
    /// them and keeps the copies until the step ends: up to one slot and one output per env
    /// (about as much memory again as the batch holds). Where that memory cannot be
    /// reserved, the step runs in one piece, uninterruptible, as [`BatchEnv::step_columns`]
    /// does.
    ///
    /// # Example
    /// ```
    /// use rmp_core::RmpError;
    /// use rmp_core::env::{AutoresetMode, BatchEnv, EnvConfig};
    /// let config = EnvConfig { substeps: 10_000, ..EnvConfig::default() };
    /// let mut env = BatchEnv::new(config, 256, 0, AutoresetMode::NextStep, 1).unwrap();
    /// let before = env.snapshot();
    /// let stop = env.step_columns_interruptible(&[0.0; 256 * 7], false, &mut || false);
    /// assert!(matches!(stop, Err(RmpError::Interrupted)));
    /// assert_eq!(env.snapshot(), before);
    /// ```
    pub fn step_columns_interruptible(
        &mut self,
        actions: &[f32],
        finals: bool,
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Result<OutputColumns> {
        let mut columns = OutputColumns::zeroed(self.num_envs(), finals)?;
        match self.segment_envs() {
            Some(segment) => self.step_segments(actions, &mut columns, segment, keep_going)?,
            None => self.step_with(actions, Some(&mut columns))?,
        }
        Ok(columns)
    }

    /// Whether a step runs on the worker threads (else on the caller's alone).
    fn parallel(&self) -> bool {
        self.pool.threads() > 1 && self.slots.len() >= PARALLEL_MIN_ENVS
    }

    /// The envs of one segment of an interruptible step: [`SEGMENT_WORK`] integrator steps
    /// per worker thread, rounded up to whole runs of a parallel step; `None` where the
    /// whole batch is one segment.
    fn segment_envs(&self) -> Option<usize> {
        let workers = if self.parallel() { self.pool.threads() as u64 } else { 1 };
        let per_env = u64::from(self.config.substeps);
        let run = (PARALLEL_MIN_ENVS / 2) as u64;
        let envs = (SEGMENT_WORK * workers).div_ceil(per_env).div_ceil(run) * run;
        (envs < self.num_envs() as u64).then_some(envs as usize)
    }

    fn step_with(&mut self, actions: &[f32], columns: Option<&mut OutputColumns>) -> Result<()> {
        self.check_actions(actions)?;
        let out = match columns {
            Some(c) => Out::Columns(c.as_mut()),
            None => Out::Records,
        };
        self.step_range(0, actions, out)
    }

    /// [`BatchEnv::step_with`] in segments of `segment` envs, calling `keep_going` between
    /// two (see [`BatchEnv::step_columns_interruptible`]).
    fn step_segments(
        &mut self,
        actions: &[f32],
        columns: &mut OutputColumns,
        segment: usize,
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Result<()> {
        self.check_actions(actions)?;
        let n = self.num_envs();
        // The buffers that hold the envs as they were before the step, kept between
        // steps: only the first long step pays for their pages.
        let mut undo = std::mem::take(&mut self.undo);
        if undo.slots.len() != n {
            undo = Undo::default();
            if undo.slots.try_reserve_exact(n).is_err() || undo.outputs.try_reserve_exact(n).is_err() {
                // No room to undo a stopped step: step in one piece, as `step` does.
                return self.step_range(0, actions, Out::Columns(columns.as_mut()));
            }
            undo.slots.extend_from_slice(&self.slots);
            undo.outputs.extend_from_slice(&self.outputs);
        }
        let mut rest = columns.as_mut();
        let mut result = Ok(());
        let mut stepped = 0;
        for start in (0..n).step_by(segment) {
            if start > 0 && !keep_going() {
                result = Err(RmpError::Interrupted);
                break;
            }
            let end = (start + segment).min(n);
            let (part, tail) = rest.split_at(end - start);
            rest = tail;
            let save = Out::Saving(part, &mut undo.slots[start..end], &mut undo.outputs[start..end]);
            result = self.step_range(start, &actions[start * ACT_DIM..end * ACT_DIM], save);
            if result.is_err() {
                break;
            }
            stepped = end;
        }
        if result.is_err() {
            // Put the stepped envs back as they were (a failed segment stepped none).
            self.slots[..stepped].swap_with_slice(&mut undo.slots[..stepped]);
            self.outputs[..stepped].swap_with_slice(&mut undo.outputs[..stepped]);
        }
        self.undo = undo;
        result
    }

    /// Step the envs from `start` on with `actions` (checked; one row per env) into `out`:
    /// on the worker threads if the batch is [`BatchEnv::parallel`].
    fn step_range(&mut self, start: usize, actions: &[f32], out: Out<'_>) -> Result<()> {
        let end = start + actions.len() / ACT_DIM;
        let parallel = self.parallel();
        let pool = if parallel { Some(self.pool.get()?) } else { None };
        let (config, mode, kernel) = (&self.config, self.autoreset, self.kernel);
        let (slots, outputs) = (&mut self.slots[start..end], &mut self.outputs[start..end]);
        // Runs of PARALLEL_MIN_ENVS / 2 envs (a multiple of LANES); which thread steps
        // an env changes nothing in its result.
        let run = PARALLEL_MIN_ENVS / 2;
        if let Some(pool) = pool {
            let runs = slots
                .par_chunks_mut(run)
                .zip(outputs.par_chunks_mut(run))
                .zip(actions.par_chunks(run * ACT_DIM));
            match out {
                Out::Records => {
                    pool.install(|| runs.for_each(|((s, o), a)| step_run(kernel, config, mode, s, a, o)))
                }
                Out::Columns(c) => {
                    let chunks = c.into_chunks(run);
                    pool.install(|| {
                        runs.zip(chunks).for_each(|(((s, o), a), mut c)| {
                            step_run(kernel, config, mode, s, a, o);
                            c.write(o);
                        })
                    })
                }
                Out::Saving(c, saved_slots, saved_outputs) => {
                    let chunks = c.into_chunks(run);
                    let saved = saved_slots.par_chunks_mut(run).zip(saved_outputs.par_chunks_mut(run));
                    pool.install(|| {
                        runs.zip(saved).zip(chunks).for_each(|((((s, o), a), (ss, so)), mut c)| {
                            ss.clone_from_slice(s);
                            so.copy_from_slice(o);
                            step_run(kernel, config, mode, s, a, o);
                            c.write(o);
                        })
                    })
                }
            }
        } else {
            match out {
                Out::Records => step_run(kernel, config, mode, slots, actions, outputs),
                Out::Columns(mut c) => {
                    step_run(kernel, config, mode, slots, actions, outputs);
                    c.write(outputs);
                }
                Out::Saving(c, saved_slots, saved_outputs) => {
                    // Run by run, so that the copy and the step read the envs once.
                    let runs = slots
                        .chunks_mut(run)
                        .zip(outputs.chunks_mut(run))
                        .zip(actions.chunks(run * ACT_DIM))
                        .zip(saved_slots.chunks_mut(run).zip(saved_outputs.chunks_mut(run)))
                        .zip(c.into_chunks(run));
                    for ((((s, o), a), (ss, so)), mut c) in runs {
                        ss.clone_from_slice(s);
                        so.copy_from_slice(o);
                        step_run(kernel, config, mode, s, a, o);
                        c.write(o);
                    }
                }
            }
        }
        Ok(())
    }

    /// The whole batch as JSON: configuration, states, generators and counters.
    pub fn snapshot(&self) -> String {
        serde_json::to_string(&Snapshot {
            config: self.config,
            autoreset: self.autoreset,
            threads: self.pool.threads(),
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
            pool: WorkerPool::new(s.threads)?,
            kernel: Kernel::best(),
            slots: s.slots,
            outputs: s.outputs,
            undo: Undo::default(),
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
            pool: self.pool.clone(),
            kernel: self.kernel,
            slots: self.slots.clone(),
            outputs: self.outputs.clone(),
            undo: Undo::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    //! The segmented step against the step in one piece: the same results bit for bit
    //! whatever the segment, the thread count and the autoreset mode, and a stopped step
    //! that leaves the batch as it was.
    use super::*;

    fn actions(n: usize, k: usize) -> Vec<f32> {
        (0..n * ACT_DIM).map(|j| (((j * 5 + k * 11) % 13) as f32 / 6.0 - 1.0) * 0.8).collect()
    }

    fn config() -> EnvConfig {
        // Short episodes and noise: autoresets and the generators run within the test.
        EnvConfig { max_episode_steps: 15, obs_noise_std: 0.01, ..EnvConfig::default() }
    }

    #[test]
    fn segments_step_as_one_piece() {
        for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep, AutoresetMode::Disabled] {
            let finals = mode == AutoresetMode::SameStep;
            for (n, threads) in [(1, 1), (5, 1), (100, 1), (100, 3), (130, 2)] {
                for segment in [1, 7, 32, 64, 1000] {
                    let what = format!("{mode:?}, {n} envs, {threads} threads, segments of {segment}");
                    let mut env = BatchEnv::new(config(), n, 3, mode, threads).unwrap();
                    let mut twin = env.clone();
                    for k in 0..40 {
                        let a = actions(n, k);
                        let mut c = OutputColumns::zeroed(n, finals).unwrap();
                        let mut calls = 0;
                        env.step_segments(&a, &mut c, segment, &mut || {
                            calls += 1;
                            true
                        })
                        .unwrap();
                        assert_eq!(calls, n.div_ceil(segment) - 1, "{what}");
                        assert_eq!(c, twin.step_columns(&a, finals).unwrap(), "{what}, step {k}");
                        assert_eq!(env.outputs(), twin.outputs(), "{what}, step {k}");
                        if mode == AutoresetMode::Disabled {
                            let done: Vec<bool> =
                                c.terminated.iter().zip(&c.truncated).map(|(a, b)| *a || *b).collect();
                            env.reset(None, Some(&done)).unwrap();
                            twin.reset(None, Some(&done)).unwrap();
                        }
                    }
                    assert_eq!(env.snapshot(), twin.snapshot(), "{what}");
                }
            }
        }
    }

    #[test]
    fn a_stopped_step_leaves_the_batch_as_it_was() {
        for (threads, mode) in [(1, AutoresetMode::NextStep), (2, AutoresetMode::SameStep)] {
            let finals = mode == AutoresetMode::SameStep;
            let n = 100;
            let mut env = BatchEnv::new(config(), n, 5, mode, threads).unwrap();
            for k in 0..7 {
                env.step(&actions(n, k)).unwrap(); // some episodes ended, some under way
            }
            let twin = env.clone();
            let before = env.snapshot();
            for stop_at in 1..=3 {
                let mut calls = 0;
                let mut c = OutputColumns::zeroed(n, finals).unwrap();
                let r = env.step_segments(&actions(n, 7), &mut c, 32, &mut || {
                    calls += 1;
                    calls < stop_at
                });
                assert!(matches!(r, Err(RmpError::Interrupted)), "{r:?}");
                assert_eq!(env.snapshot(), before, "stopped after {stop_at} segments");
            }
            // From there the batch steps as one that was never stopped, in one piece or in
            // segments (whose saved copies are then stale), and a later stop puts back the
            // step it stopped.
            let mut twin = twin;
            for k in 7..20 {
                let a = actions(n, k);
                let mut c = OutputColumns::zeroed(n, finals).unwrap();
                if k % 2 == 0 {
                    env.step_segments(&a, &mut c, 32, &mut || true).unwrap();
                } else {
                    c = env.step_columns(&a, finals).unwrap();
                }
                assert_eq!(c, twin.step_columns(&a, finals).unwrap());
                let before = env.snapshot();
                let mut c = OutputColumns::zeroed(n, finals).unwrap();
                let mut calls = 0;
                let r = env.step_segments(&actions(n, 99), &mut c, 32, &mut || {
                    calls += 1;
                    calls < 1 + k % 3
                });
                assert!(matches!(r, Err(RmpError::Interrupted)));
                assert_eq!(env.snapshot(), before, "step {k}");
            }
            assert_eq!(env.snapshot(), twin.snapshot());
        }
    }

    #[test]
    fn only_long_steps_are_segmented() {
        let long = EnvConfig { substeps: bounds::MAX_SUBSTEPS, ..EnvConfig::default() };
        let batch =
            |config, n, threads| BatchEnv::new(config, n, 0, AutoresetMode::NextStep, threads).unwrap();
        // The default task's steps at the sizes of training: one piece.
        assert_eq!(batch(EnvConfig::default(), 65_536, 1).segment_envs(), None);
        assert_eq!(batch(EnvConfig::default(), 65_536, 2).segment_envs(), None);
        // At the bounds of the issue: 8192 envs × 10 000 substeps, 128 envs a segment on
        // one thread (1.28e6 integrator steps), 224 on two (whole runs of 32 envs).
        assert_eq!(batch(long, 8192, 1).segment_envs(), Some(128));
        assert_eq!(batch(long, 8192, 2).segment_envs(), Some(224));
        // A single env, even at the most substeps, is one piece.
        assert_eq!(batch(long, 1, 1).segment_envs(), None);
        // The public entry stops such a step between two segments; a short one never asks.
        let mut env = batch(long, 256, 1);
        let before = env.snapshot();
        let r = env.step_columns_interruptible(&[0.0; 256 * ACT_DIM], false, &mut || false);
        assert!(matches!(r, Err(RmpError::Interrupted)));
        assert_eq!(env.snapshot(), before);
        let mut env = batch(EnvConfig::default(), 256, 1);
        env.step_columns_interruptible(&[0.0; 256 * ACT_DIM], false, &mut || panic!("asked")).unwrap();
        // Bad actions are refused before anything is stepped or asked.
        let mut env = batch(long, 256, 1);
        let before = env.snapshot();
        let r = env.step_columns_interruptible(&[f32::NAN; 256 * ACT_DIM], false, &mut || panic!("asked"));
        assert!(matches!(r, Err(RmpError::Invalid { .. })));
        assert_eq!(env.snapshot(), before);
    }
}
