mod common;
use common::*;
use nalgebra::Vector3;
use rmp_core::model::{cardan_attitude, cardan_beta};
use rmp_core::{Integrator, Model, State, derivative, energy};

#[test]
fn explore() {
    let p = undamped();
    let bias = -p.total_mass() * p.g;
    let (alpha, beta, alpha_dot, beta_dot) = (0.5_f64, -0.4_f64, 0.7, -0.6);
    let omega_l = Vector3::new(alpha_dot * beta.cos(), beta_dot, alpha_dot * beta.sin());
    let x0 = State { r_l: cardan_attitude(alpha, beta), omega_l, ..moving_state() };
    let mut u = |_: f64, x: &State| springs(x, bias);
    let etot = |x: &State| energy(&p, x) + spring_energy(x) - bias * x.rho;
    for h in [4e-3f64, 2e-3, 1e-3] {
        let n = (20.0 / h).round() as usize;
        let mut x = x0;
        let (mut cn, mut fam, mut de, mut lam, mut pw, mut wn) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for i in 0..n {
            x = Integrator::Rkmk4.step(&p, Model::TwoDofAnkle, &x, i as f64 * h, h, &mut u);
            let b = cardan_beta(&x.r_l);
            let nn = Vector3::new(-b.sin(), 0.0, b.cos());
            cn = cn.max(nn.dot(&x.omega_l).abs());
            fam = fam.max(x.r_l[(0, 1)].abs());
            de = de.max((etot(&x) - etot(&x0)).abs());
            let d = derivative(&p, Model::TwoDofAnkle, &x, &u(0.0, &x));
            lam = lam.max(d.constraint_torque.norm());
            pw = pw.max(d.constraint_torque.dot(&x.omega_l).abs());
            wn = wn.max(x.omega_l.norm());
        }
        println!(
            "h={h:e} |n.W|={cn:.3e} |R01|={fam:.3e} dE={de:.3e} rel={:.3e} lam={lam:.3e} P_c={pw:.3e} |W|max={wn:.3} tilt_end={:.3}",
            de / etot(&x0).abs(),
            x.tilt()
        );
    }
}
