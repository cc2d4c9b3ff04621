//! Exact floating-point operation count of one env-step's integration, by running the
//! generic RKMK4 step over a counting scalar:
//!
//! ```text
//! cargo run --release --example flop_count
//! ```
//!
//! [`Counted`] is an `f64` ([`Real`] with one lane) whose operators count themselves. The
//! dynamics and the integrator are written once over [`Real`], so the count is exactly the
//! arithmetic every lane of the `lanes`/`lanes_avx2` batch kernels performs per env (and
//! the scalar kernel too, up to what the compiler folds). The default task is one env-step
//! = `substeps` (2) RKMK4 steps of `h = 0.01` s of `Model::Full` under the held input; the
//! result is checked bit for bit against the `f64` [`rkmk4_step`].
//!
//! What is counted, and what not:
//! * `+ − × ÷` and unary `−` on the scalar, including nalgebra's own: its generic 3×3
//!   products go through `gemv`/`gemm` as `α·a·x + β·y` with `α = β = 1`, so many
//!   multiplications have the constant one as an operand. Those are counted apart
//!   ("×1"): LLVM folds `x · 1.0 → x` (exact in IEEE arithmetic) once the constant is
//!   inlined, so they are not executed (checked on the assembly of nalgebra's `f64`
//!   `Matrix3 * Vector3`: 9 multiplications, not 24; `Matrix3 * Matrix3`: 27, not 72).
//!   The ×1 count is the same for every state, as structural ones are; a product with an
//!   operand that merely *equals* 1.0 would be put there too.
//! * `map`/`zip_map` calls, the per-lane functions (`atan2`, `sin`, `cos` of the two-DOF
//!   ankle): counted as "function calls", each one libm call per lane.
//! * `any_lane` calls (the Taylor-series switches of `exp` and `dexp⁻¹`) and how many are
//!   past the series. Past it, `so3_exp_trig`/`dexp_inv_trig` compute their coefficients
//!   in plain `f64` between `lane()` and `set_lane()`: that arithmetic is **not** seen by
//!   the counter. Reading the source, `exp` does `√, sin, cos` and 3 flops (one write of
//!   `a` and one of `b`), `dexp⁻¹` does `√, sin, cos` and 6 flops (one write of `c`); the
//!   lane writes tell the two apart and the uncounted flops are printed from that.
//! * Negations are sign flips (a bitwise xor), shown but not included in "flops".
//! * The count is of the operations the source asks for. The compiler may merge repeated
//!   subexpressions (`b·x·y` appears twice in `so3_exp_of`, the parameter-only
//!   `total_mass` in every `derivative_of`), so the executed count can be a few per cent
//!   lower; it never adds operations (no contraction into FMA, no reassociation).

use nalgebra::Vector3;
use num_traits::{One, Zero};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rmp_core::env::{EnvConfig, action_to_input, start::sample_start};
use rmp_core::integrator::{rkmk4_step, rkmk4_step_of};
use rmp_core::lanes::Real;
use rmp_core::model::{Inertial, InputOf, Model, StateOf, derivative, derivative_of};
use rmp_core::{Input, Integrator, State};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

/// What the counters count.
#[derive(Debug, Clone, Copy)]
enum Op {
    Add,
    Sub,
    /// Every multiplication, those by one included.
    Mul,
    /// Multiplications with an operand equal to 1.0.
    MulByOne,
    Div,
    Neg,
    /// `map`/`zip_map` calls (libm functions, one lane each).
    Call,
    /// `any_lane` calls: the Taylor-series switches.
    Switch,
    /// Switches that took the trigonometric branch.
    PastSeries,
    /// `set_lane` calls (inside the trigonometric branches).
    LaneWrite,
}
const OPS: usize = 10;

static COUNTS: [AtomicU64; OPS] = [const { AtomicU64::new(0) }; OPS];

#[inline(always)]
fn bump(op: Op) {
    COUNTS[op as usize].fetch_add(1, Relaxed);
}

/// An `f64` whose arithmetic counts itself.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Counted(f64);

macro_rules! counted_op {
    ($tr:ident, $f:ident, $tra:ident, $fa:ident, $op:tt, $kind:expr) => {
        impl $tr for Counted {
            type Output = Self;
            #[inline(always)]
            fn $f(self, rhs: Self) -> Self {
                bump($kind);
                Counted(self.0 $op rhs.0)
            }
        }
        impl $tra for Counted {
            #[inline(always)]
            fn $fa(&mut self, rhs: Self) {
                *self = $tr::$f(*self, rhs);
            }
        }
    };
}
counted_op!(Add, add, AddAssign, add_assign, +, Op::Add);
counted_op!(Sub, sub, SubAssign, sub_assign, -, Op::Sub);
counted_op!(Div, div, DivAssign, div_assign, /, Op::Div);

impl Mul for Counted {
    type Output = Self;
    #[inline(always)]
    fn mul(self, rhs: Self) -> Self {
        bump(Op::Mul);
        if self.0 == 1.0 || rhs.0 == 1.0 {
            bump(Op::MulByOne);
        }
        Counted(self.0 * rhs.0)
    }
}
impl MulAssign for Counted {
    #[inline(always)]
    fn mul_assign(&mut self, rhs: Self) {
        *self = Mul::mul(*self, rhs);
    }
}

impl Neg for Counted {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        bump(Op::Neg);
        Counted(-self.0)
    }
}

impl Zero for Counted {
    fn zero() -> Self {
        Counted(0.0)
    }
    fn is_zero(&self) -> bool {
        self.0 == 0.0
    }
}

impl One for Counted {
    fn one() -> Self {
        Counted(1.0)
    }
}

impl Real for Counted {
    const LANES: usize = 1;
    fn splat(x: f64) -> Self {
        Counted(x)
    }
    fn lane(self, _: usize) -> f64 {
        self.0
    }
    fn set_lane(&mut self, _: usize, x: f64) {
        bump(Op::LaneWrite);
        self.0 = x;
    }
    fn any_lane(self, f: impl Fn(f64) -> bool) -> bool {
        bump(Op::Switch);
        let past = f(self.0);
        if past {
            bump(Op::PastSeries);
        }
        past
    }
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        bump(Op::Call);
        Counted(f(self.0))
    }
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        bump(Op::Call);
        Counted(f(self.0, other.0))
    }
}

/// A snapshot of the counters.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Counts([u64; OPS]);

impl Counts {
    /// The counts since the last `take`, and reset them.
    fn take() -> Self {
        Self(std::array::from_fn(|i| COUNTS[i].swap(0, Relaxed)))
    }
    fn get(&self, op: Op) -> u64 {
        self.0[op as usize]
    }
    /// `+ − × ÷`, multiplications by one included.
    fn flops(&self) -> u64 {
        self.get(Op::Add) + self.get(Op::Sub) + self.get(Op::Mul) + self.get(Op::Div)
    }
    /// [`Counts::flops`] without the multiplications by one (folded by the compiler).
    fn executed(&self) -> u64 {
        self.flops() - self.get(Op::MulByOne)
    }
    /// Switches past the series: (`exp`, `dexp⁻¹`). `exp` writes two lanes (`a`, `b`),
    /// `dexp⁻¹` one (`c`).
    fn trig_branches(&self) -> (u64, u64) {
        let (hits, writes) = (self.get(Op::PastSeries), self.get(Op::LaneWrite));
        (writes - hits, 2 * hits - writes)
    }
    /// The `f64` flops of the trigonometric branches, not seen by the counter (from the
    /// source of `so3_exp_trig` and `dexp_inv_trig`), and their `√, sin, cos` calls.
    fn uncounted(&self) -> (u64, u64) {
        let (e, d) = self.trig_branches();
        (3 * e + 6 * d, 3 * (e + d))
    }
}

impl Add for Counts {
    type Output = Self;
    fn add(self, rhs: Self) -> Self {
        Self(std::array::from_fn(|i| self.0[i] + rhs.0[i]))
    }
}

fn counted_state(x: &State) -> StateOf<Counted> {
    x.map(|v| Counted(*v))
}

fn bits(x: &StateOf<Counted>) -> [u64; State::LEN] {
    x.map(|v| v.0).to_array().map(f64::to_bits)
}

/// The counts of one `derivative_of` call and of each substep of one env-step from `x`
/// under `u`, after checking both against the `f64` code bit for bit.
fn count(config: &EnvConfig, x: &State, u: &Input) -> (Counts, Vec<Counts>) {
    assert_eq!(config.integrator, Integrator::Rkmk4, "the count is of the RKMK4 step");
    let p = Inertial::<Counted>::gather(std::slice::from_ref(&config.params));
    let uc = InputOf { f_l: Counted(u.f_l), tau_l: u.tau_l.map(Counted), u_s: u.u_s.map(Counted) };
    let xc = counted_state(x);
    let h = config.h();

    Counts::take();
    let d = derivative_of(&p, config.model, &xc, &uc);
    let per_derivative = Counts::take();
    let d64 = derivative(&config.params, config.model, x, u);
    for (a, b) in [d.rho_ddot, d.omega_l_dot.x, d.omega_l_dot.y, d.omega_pl_dot.z, d.s_ddot.x].iter().zip([
        d64.rho_ddot,
        d64.omega_l_dot.x,
        d64.omega_l_dot.y,
        d64.omega_pl_dot.z,
        d64.s_ddot.x,
    ]) {
        assert_eq!(a.0.to_bits(), b.to_bits(), "derivative_of over Counted differs from f64");
    }

    let (mut yc, mut y) = (xc, *x);
    let mut substeps = Vec::new();
    for k in 0..config.substeps {
        let t = k as f64 * h;
        yc = rkmk4_step_of(&p, config.model, &yc, t, h, &mut |_, _| uc);
        substeps.push(Counts::take());
        y = rkmk4_step(&config.params, config.model, &y, t, h, &mut |_, _| *u);
    }
    assert_eq!(bits(&yc), bits(&counted_state(&y)), "the Counted step differs from the f64 step");
    (per_derivative, substeps)
}

fn main() {
    let config = EnvConfig::default();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    // A start state of the default distribution: within 50° of upright, |Ω_L| ≤ 0.17 rad/s.
    let typical = sample_start(&config, &mut rng);
    let mut a = [0.0, 0.05, -0.02, 0.0, 0.03, -0.01, 0.02];
    let u = action_to_input(&config, &mut a);
    // Fast rates: |h Ω|² ≥ 0.01 at every stage (the half-steps included: |h Ω / 2|² ≈ 0.03).
    let fast = State {
        omega_l: Vector3::new(25.0, -20.0, 15.0),
        omega_pl: Vector3::new(-20.0, 25.0, 20.0),
        ..typical
    };
    let ankle = EnvConfig { model: Model::TwoDofAnkle, ..config };
    let ankle_start = sample_start(&ankle, &mut ChaCha8Rng::seed_from_u64(0));

    let h = config.h();
    println!(
        "One env-step = {} RKMK4 substeps of h = {h} s, constant input; counts per env \
         (one lane). ×1: multiplications by the constant one (folded by the compiler); \
         executed = flops − ×1; fn: libm calls via map/zip_map; series: Taylor-series \
         switches past the series / taken.\n",
        config.substeps
    );
    println!("| scenario | unit | adds | subs | muls | ×1 | divs | negs | flops | executed | fn | series |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let row = |scenario: &str, unit: &str, c: &Counts| {
        println!(
            "| {scenario} | {unit} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}/{} |",
            c.get(Op::Add),
            c.get(Op::Sub),
            c.get(Op::Mul),
            c.get(Op::MulByOne),
            c.get(Op::Div),
            c.get(Op::Neg),
            c.flops(),
            c.executed(),
            c.get(Op::Call),
            c.get(Op::PastSeries),
            c.get(Op::Switch),
        );
    };
    let mut typical_step = Counts::default();
    let mut notes = Vec::new();
    for (name, cfg, x) in [
        ("Full, typical (series)", &config, &typical),
        ("Full, fast (past series)", &config, &fast),
        ("TwoDofAnkle, typical", &ankle, &ankle_start),
    ] {
        let (d, subs) = count(cfg, x, &u);
        let step = subs.iter().fold(Counts::default(), |acc, c| acc + *c);
        row(name, "derivative_of", &d);
        row(name, "RKMK4 substep 1", &subs[0]);
        row(name, &format!("env-step ({} substeps)", subs.len()), &step);
        let (e, dx) = step.trig_branches();
        if e + dx > 0 {
            let (flops, calls) = step.uncounted();
            notes.push(format!(
                "{name}: {e} exp and {dx} dexp⁻¹ past the series per env-step do {flops} more \
                 flops and {calls} √/sin/cos in plain f64, not in the counts above"
            ));
        }
        if name.starts_with("Full, typical") {
            typical_step = step;
        }
    }
    println!();
    for n in notes {
        println!("{n}");
    }
    println!(
        "Bit for bit: every scenario's Counted step equals rmp_core::integrator::rkmk4_step (asserted)."
    );
    println!("flops_per_env_step_integration_with_mul_by_one={}", typical_step.flops());
    println!("flops_per_env_step_integration={}", typical_step.executed());
}
