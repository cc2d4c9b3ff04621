//! The lowest layer's promise ([`rmp_core::lanes`]): every lane of the generic RKMK4
//! step and of the derivative over `Lanes<4>` is the scalar `f64` computation of that
//! env, bit for bit. (An integration test: it needs the model and the integrator above
//! the lanes, and reads lanes only through the state's public walks.)

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rmp_core::integrator::rkmk4_step_of;
use rmp_core::lanes::Lanes;
use rmp_core::model::{Inertial, Input, InputOf, Model, Params, State, StateOf, derivative, derivative_of};
use rmp_core::{Integrator, math};

const L: usize = 4;

/// The states as one lane state, state `i` in lane `i`.
fn gather_state(x: &[State; L]) -> StateOf<Lanes<L>> {
    let mut out = StateOf::splat(Lanes([0.0; L]));
    for (i, x) in x.iter().enumerate() {
        out.zip_apply(x, |o, v| o.0[i] = *v);
    }
    out
}

fn bits(x: &State) -> [u64; State::LEN] {
    x.to_array().map(f64::to_bits)
}

/// Lane `i` of a lane state.
fn lane_of(x: &StateOf<Lanes<L>>, i: usize) -> State {
    let mut out = State::splat(0.0);
    out.zip_apply(x, |o, v| *o = v.0[i]);
    out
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
            rmp_core::model::cardan_attitude(w.x, w.y)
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
            assert_eq!(bits(&lane_of(&yl, i)), bits(&y), "step, trial {trial}, lane {i}, model {model:?}");
        }
    }
    assert!(crossed > 1000, "only {crossed} lanes crossed the series switch");
}
