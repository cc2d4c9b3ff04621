//! Which machine code integrates a batch: one env at a time, or four envs at a time in
//! SIMD lanes compiled for the target's baseline or, chosen at run time, for AVX2.
//!
//! Every kernel gives the same results bit for bit: a [`crate::lanes::Lanes`] operation
//! is the IEEE operation of the scalar code, and Rust never fuses or reorders
//! floating-point operations, whatever instructions are enabled (see [`crate::lanes`]).
//! The choice is about speed alone, so it belongs to the machine, not to the
//! [`crate::env::EnvConfig`]: it is not serialised, and a batch restored from a snapshot
//! takes the best kernel of the machine it runs on.
//!
//! A portable x86-64 build may only assume SSE2, where an operation on four lanes takes
//! two instructions. [`Kernel::LanesAvx2`] compiles the batch step a second time with AVX2
//! enabled: the RKMK4 step, the model, the series of `exp` and `dexp⁻¹` and the per-env
//! tilt and energies, all inlined into one function. What stays out of line runs as
//! baseline code in every kernel: the cold trigonometric branches of `exp` and `dexp⁻¹`,
//! libm, resets and the random generators. [`Kernel::best`] picks the AVX2 kernel when
//! the CPU has AVX2 and FMA.

use crate::env::episode::{
    AutoresetMode, Begun, Slot, begin_advance, end_step, finish_advance, measures_of, reset_slot, step_one,
};
use crate::env::observation::ACT_DIM;
use crate::env::output::EnvOutput;
use crate::env::spec::EnvConfig;
use crate::env::start::scaled_inertial;
use crate::error::Result;
use crate::integrator::rkmk4_step_of;
use crate::lanes::Lanes;
use crate::model::{Input, InputOf, State, StateOf};
use crate::names;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The kernel of a batch step (named as the other enums, by serde: [`crate::names`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kernel {
    /// One env at a time in `f64`.
    Scalar,
    /// Four envs at a time in `Lanes<4>`, compiled for the build target (SSE2 on a
    /// portable x86-64 build).
    Lanes,
    /// Four envs at a time in `Lanes<4>`, compiled for AVX2 (x86-64 CPUs with AVX2 and
    /// FMA, detected at run time).
    LanesAvx2,
}

impl Kernel {
    /// Every kernel, from the slowest.
    pub const ALL: [Kernel; 3] = [Kernel::Scalar, Kernel::Lanes, Kernel::LanesAvx2];

    /// The kernel's name, as Python and the benchmarks spell it ([`names::name_of`]).
    ///
    /// # Example
    /// ```
    /// use rmp_core::env::Kernel;
    /// assert_eq!(Kernel::LanesAvx2.name(), "lanes_avx2");
    /// assert_eq!(Kernel::from_name("lanes").unwrap(), Kernel::Lanes);
    /// assert!(Kernel::from_name("avx512").unwrap_err().to_string().starts_with("kernel: unknown variant"));
    /// ```
    pub fn name(self) -> String {
        names::name_of(self)
    }

    /// The kernel called `name` ([`names::from_name`]).
    pub fn from_name(name: &str) -> Result<Kernel> {
        names::from_name("kernel", name)
    }

    /// Whether this CPU can run the kernel.
    ///
    /// # Example
    /// ```
    /// use rmp_core::env::Kernel;
    /// assert!(Kernel::Scalar.is_supported() && Kernel::Lanes.is_supported());
    /// assert!(Kernel::best().is_supported());
    /// ```
    pub fn is_supported(self) -> bool {
        match self {
            Kernel::Scalar | Kernel::Lanes => true,
            Kernel::LanesAvx2 => has_avx2(),
        }
    }

    /// The kernel, if this CPU can run it; else an error naming the field `kernel`.
    ///
    /// # Example
    /// ```
    /// use rmp_core::env::Kernel;
    /// assert_eq!(Kernel::Scalar.checked().unwrap(), Kernel::Scalar);
    /// ```
    pub fn checked(self) -> Result<Kernel> {
        if self.is_supported() {
            Ok(self)
        } else {
            Err(crate::RmpError::Invalid {
                field: "kernel".into(),
                why: format!("{} needs a CPU with AVX2 and FMA", self.name()),
            })
        }
    }

    /// The fastest kernel this CPU supports.
    pub fn best() -> Kernel {
        if Kernel::LanesAvx2.is_supported() { Kernel::LanesAvx2 } else { Kernel::Lanes }
    }

    /// The kernels this CPU supports, from the slowest.
    pub fn supported() -> impl Iterator<Item = Kernel> {
        Kernel::ALL.into_iter().filter(|k| k.is_supported())
    }
}

#[cfg(target_arch = "x86_64")]
fn has_avx2() -> bool {
    // The detection is cached by std after the first call.
    std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
}

#[cfg(not(target_arch = "x86_64"))]
fn has_avx2() -> bool {
    false
}

/// Envs integrated together by [`step_lanes`]: four `f64` lanes (two SSE2 or one
/// AVX2 register per operation).
pub(crate) const LANES: usize = 4;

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

/// The states of `L` envs as one lane state, env `i` in lane `i`.
#[inline(always)]
fn gather_state<const L: usize>(x: &[&State; L]) -> StateOf<Lanes<L>> {
    let mut out = StateOf::splat(Lanes([0.0; L]));
    for (i, x) in x.iter().enumerate() {
        out.zip_apply(x, |o, v| o.0[i] = *v);
    }
    out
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
    x.all(|v| v.0[i].is_finite())
}

/// Write lane `i` of a lane state into `out`.
#[inline(always)]
fn scatter_state_into<const L: usize>(x: &StateOf<Lanes<L>>, i: usize, out: &mut State) {
    out.zip_apply(x, |o, v| *o = v.0[i]);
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
    let whole = if lanes && config.integrator.is_generic() { slots.len() / LANES * LANES } else { 0 };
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

/// Work that a kernel compiles: [`Compiled::run`] in lanes (`lanes = true`) or one at a
/// time. Its `run` must be `#[inline(always)]`, so that [`run_compiled`] compiles it, and
/// everything it inlines, for AVX2 where the kernel is [`Kernel::LanesAvx2`]. (A closure
/// would not do: its call goes through a shim that is not inlined.)
pub(crate) trait Compiled {
    /// What the work returns.
    type Output;
    /// Do the work.
    fn run(self, lanes: bool) -> Self::Output;
}

/// Run `work` with `kernel`. The batch step and the planner's rollouts ([`crate::mpc`])
/// both go through here.
#[inline(always)]
pub(crate) fn run_compiled<W: Compiled>(kernel: Kernel, work: W) -> W::Output {
    match kernel {
        Kernel::Scalar => work.run(false),
        #[cfg(target_arch = "x86_64")]
        Kernel::LanesAvx2 if Kernel::LanesAvx2.is_supported() => {
            // The one unsafe call of the crate: a function compiled for AVX2 may only run
            // on a CPU that has it.
            #[allow(unsafe_code)]
            // SAFETY: `is_supported` has just checked that this CPU has AVX2 and FMA.
            unsafe {
                in_avx2(work)
            }
        }
        // Callers refuse an unsupported kernel, so this arm serves `Lanes` alone.
        Kernel::Lanes | Kernel::LanesAvx2 => work.run(true),
    }
}

/// [`Compiled::run`] in lanes, compiled for AVX2 with everything it inlines.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn in_avx2<W: Compiled>(work: W) -> W::Output {
    work.run(true)
}

/// A run of consecutive envs to step ([`step_run_with`]).
struct StepRun<'a> {
    config: &'a EnvConfig,
    mode: AutoresetMode,
    slots: &'a mut [Slot],
    actions: &'a [f32],
    outs: &'a mut [EnvOutput],
}

impl Compiled for StepRun<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self, lanes: bool) {
        step_run_with(self.config, self.mode, self.slots, self.actions, self.outs, lanes)
    }
}

/// Step a run of consecutive envs with `kernel`.
pub(crate) fn step_run(
    kernel: Kernel,
    config: &EnvConfig,
    mode: AutoresetMode,
    slots: &mut [Slot],
    actions: &[f32],
    outs: &mut [EnvOutput],
) {
    run_compiled(kernel, StepRun { config, mode, slots, actions, outs })
}
