//! Scalars of the equations of motion: `f64` for one env, or [`Lanes<L>`] for `L` envs
//! at once, lane `i` being env `i`.
//!
//! The model ([`crate::model::derivative_of`]) and the RKMK4 step are written once,
//! generic over [`Real`]. A [`Lanes`] operation is the same IEEE operation applied to
//! every lane (no fused multiply-add, no reordering: Rust never contracts floating-point
//! expressions), and nalgebra's fixed-size products run the same loop for every scalar
//! type, so lane `i` of a [`Lanes`] computation is bit for bit the `f64` computation of
//! env `i`. Branches on a value (the Taylor-series switch of `exp` and `dexp⁻¹`) and the
//! transcendental functions go lane by lane through [`Real::lane`], with the same `f64`
//! code and the same libm as the scalar path.

use nalgebra::{ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign, Scalar};
use num_traits::{One, Zero};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real scalar of the generic model: `f64`, or `L` independent `f64` lanes.
pub trait Real:
    Scalar
    + Copy
    + Zero
    + One
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + ClosedDivAssign
    + Neg<Output = Self>
{
    /// Number of lanes.
    const LANES: usize;
    /// Every lane equal to `x`.
    fn splat(x: f64) -> Self;
    /// Lane `i`.
    fn lane(self, i: usize) -> f64;
    /// Set lane `i` to `x`.
    fn set_lane(&mut self, i: usize, x: f64);
    /// Whether `f` holds for some lane.
    #[inline(always)]
    fn any_lane(self, f: impl Fn(f64) -> bool) -> bool {
        (0..Self::LANES).any(|i| f(self.lane(i)))
    }
    /// Apply `f` to every lane.
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut r = self;
        for i in 0..Self::LANES {
            r.set_lane(i, f(self.lane(i)));
        }
        r
    }
    /// Apply `f` to every pair of lanes.
    #[inline(always)]
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = self;
        for i in 0..Self::LANES {
            r.set_lane(i, f(self.lane(i), other.lane(i)));
        }
        r
    }
}

impl Real for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn set_lane(&mut self, _: usize, x: f64) {
        *self = x;
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        f(self)
    }
    #[inline(always)]
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        f(self, other)
    }
}

/// `L` independent `f64`s with element-wise arithmetic, which LLVM compiles to SIMD
/// instructions: SSE2 on the x86-64 baseline (two instructions per `Lanes<4>` operation),
/// one AVX2 instruction in the batch's run-time-selected AVX2 kernel
/// ([`crate::env::Kernel`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lanes<const L: usize>(pub [f64; L]);

impl<const L: usize> Lanes<L> {
    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self(std::array::from_fn(f))
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $tra:ident, $fa:ident, $op:tt) => {
        impl<const L: usize> $tr for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, rhs: Self) -> Self {
                Self(std::array::from_fn(|i| self.0[i] $op rhs.0[i]))
            }
        }
        impl<const L: usize> $tra for Lanes<L> {
            #[inline(always)]
            fn $fa(&mut self, rhs: Self) {
                for i in 0..L {
                    self.0[i] = self.0[i] $op rhs.0[i];
                }
            }
        }
    };
}
lane_op!(Add, add, AddAssign, add_assign, +);
lane_op!(Sub, sub, SubAssign, sub_assign, -);
lane_op!(Mul, mul, MulAssign, mul_assign, *);
lane_op!(Div, div, DivAssign, div_assign, /);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(self.0.map(|x| -x))
    }
}

impl<const L: usize> Zero for Lanes<L> {
    #[inline(always)]
    fn zero() -> Self {
        Self([0.0; L])
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.0.iter().all(|x| *x == 0.0)
    }
}

impl<const L: usize> One for Lanes<L> {
    #[inline(always)]
    fn one() -> Self {
        Self([1.0; L])
    }
}

impl<const L: usize> Real for Lanes<L> {
    const LANES: usize = L;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self([x; L])
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, x: f64) {
        self.0[i] = x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrator::rkmk4_step_of;
    use crate::model::{Inertial, Input, InputOf, Model, Params, State, StateOf, derivative, derivative_of};
    use crate::{Integrator, math};
    use nalgebra::{Matrix3, Vector3};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const L: usize = 4;

    fn gather_state(x: &[State; L]) -> StateOf<Lanes<L>> {
        let v = |f: &dyn Fn(&State) -> Vector3<f64>| Vector3::from_fn(|r, _| Lanes::from_fn(|i| f(&x[i])[r]));
        let m = |f: &dyn Fn(&State) -> Matrix3<f64>| {
            Matrix3::from_fn(|r, c| Lanes::from_fn(|i| f(&x[i])[(r, c)]))
        };
        StateOf {
            rho: Lanes::from_fn(|i| x[i].rho),
            rho_dot: Lanes::from_fn(|i| x[i].rho_dot),
            r_l: m(&|s| s.r_l),
            omega_l: v(&|s| s.omega_l),
            r_pl: m(&|s| s.r_pl),
            omega_pl: v(&|s| s.omega_pl),
            s: v(&|s| s.s),
            s_dot: v(&|s| s.s_dot),
        }
    }

    fn bits(x: &State) -> Vec<u64> {
        [x.rho, x.rho_dot]
            .iter()
            .chain(x.r_l.iter())
            .chain(x.omega_l.iter())
            .chain(x.r_pl.iter())
            .chain(x.omega_pl.iter())
            .chain(x.s.iter())
            .chain(x.s_dot.iter())
            .map(|v| v.to_bits())
            .collect()
    }

    fn lane_of(x: &StateOf<Lanes<L>>, i: usize) -> State {
        crate::env::batch::scatter_state(x, i)
    }

    /// A random state; `fast` rates put `|h Ω|²` past the Taylor-series switch of `exp`
    /// and `dexp⁻¹` (0.01) for `h = 0.01`.
    fn random_state(rng: &mut ChaCha8Rng, model: Model, fast: bool) -> State {
        let mut v =
            |a: f64| Vector3::new(rng.random_range(-a..a), rng.random_range(-a..a), rng.random_range(-a..a));
        let rate = if fast { 40.0 } else { 1.0 };
        let r_l = match model {
            Model::TwoDofAnkle => {
                let w = v(3.0);
                crate::model::cardan_attitude(w.x, w.y)
            }
            _ => math::so3_exp(&v(3.0)),
        };
        let (omega_l, omega_pl, s) = (v(rate), v(rate), v(0.05) + Vector3::repeat(0.075));
        let s_dot = if model == Model::FixedMasses { Vector3::zeros() } else { v(0.2) };
        State {
            rho: 0.35 + v(0.1).x,
            rho_dot: v(0.5).x,
            r_l,
            omega_l,
            r_pl: math::so3_exp(&v(3.0)),
            omega_pl,
            s,
            s_dot,
        }
    }

    /// Every lane of the generic RKMK4 step (and of the derivative) is the scalar
    /// `Integrator::step` (`derivative`) bit for bit: random states, some lanes past the
    /// series switch and others not, per-lane (domain-randomised) parameters and inputs.
    #[test]
    fn lanes_reproduce_the_scalar_step_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut crossed = 0;
        for trial in 0..3000 {
            let model = [Model::Full, Model::FixedMasses, Model::TwoDofAnkle][trial % 3];
            let x: [State; L] = std::array::from_fn(|_| {
                let fast = rng.random::<f64>() < 0.3;
                random_state(&mut rng, model, fast)
            });
            let params: [Params; L] = std::array::from_fn(|_| {
                let mut p = Params::default();
                p.m_l *= rng.random_range(0.8..1.2);
                p.m_p *= rng.random_range(0.8..1.2);
                p.j_l0 *= rng.random_range(0.8..1.2);
                p.j_p0 *= rng.random_range(0.8..1.2);
                p
            });
            let u: [Input; L] = std::array::from_fn(|_| {
                let a: [f64; 7] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                Input::from_array(&[27.0 + 20.0 * a[0], a[1], a[2], a[3], a[4], a[5], a[6]])
            });
            let h = 0.01;
            crossed += x.iter().filter(|s| (s.omega_l * h).norm_squared() >= 1e-2).count();
            let pl = Inertial::<Lanes<L>>::gather(&params);
            let ul = InputOf {
                f_l: Lanes::from_fn(|i| u[i].f_l),
                tau_l: Vector3::from_fn(|r, _| Lanes::from_fn(|i| u[i].tau_l[r])),
                u_s: Vector3::from_fn(|r, _| Lanes::from_fn(|i| u[i].u_s[r])),
            };
            let xl = gather_state(&x);
            let dl = derivative_of(&pl, model, &xl, &ul);
            let yl = rkmk4_step_of(&pl, model, &xl, 0.0, h, &mut |_, _| ul);
            let yl = rkmk4_step_of(&pl, model, &yl, h, h, &mut |_, _| ul);
            for i in 0..L {
                let d = derivative(&params[i], model, &x[i], &u[i]);
                let di = [dl.rho_ddot, dl.omega_l_dot.x, dl.omega_l_dot.z, dl.omega_pl_dot.y, dl.s_ddot.z];
                let ds = [d.rho_ddot, d.omega_l_dot.x, d.omega_l_dot.z, d.omega_pl_dot.y, d.s_ddot.z];
                for (a, b) in di.iter().zip(ds) {
                    assert_eq!(a.0[i].to_bits(), b.to_bits(), "derivative, trial {trial}, lane {i}");
                }
                let mut y = x[i];
                for k in 0..2 {
                    y = Integrator::Rkmk4.step(&params[i], model, &y, k as f64 * h, h, &mut |_, _| u[i]);
                }
                assert_eq!(
                    bits(&lane_of(&yl, i)),
                    bits(&y),
                    "step, trial {trial}, lane {i}, model {model:?}"
                );
            }
        }
        assert!(crossed > 1000, "only {crossed} lanes crossed the series switch");
    }
}
