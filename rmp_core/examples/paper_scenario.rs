//! Run the paper's Section 5 simulation and write it as CSV at 100 Hz.
//!
//! ```text
//! cargo run --release --example paper_scenario -- --out paper.csv
//! ```

use rmp_core::scenario::paper_scenario;
use std::io::{BufWriter, Write};

fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let out = args.iter().position(|a| a == "--out").and_then(|i| args.get(i + 1)).cloned();
    let targets = rmp_core::Targets::default();
    let trajectory = paper_scenario();
    let sink: Box<dyn Write> = match &out {
        Some(path) => Box::new(std::fs::File::create(path)?),
        None => Box::new(std::io::stdout()),
    };
    let mut w = BufWriter::new(sink);
    writeln!(
        w,
        "t,rho,rho_dot,phi_deg,omega_l_1,omega_l_2,omega_l_3,omega_p_1,omega_p_2,omega_p_3,\
         ds_1,ds_2,ds_3,tau_l_1,tau_l_2,tau_l_3,f_l,u_s_1,u_s_2,u_s_3,lyapunov_v,energy"
    )?;
    for r in &trajectory {
        let x = &r.state;
        let (wp, ds) = (x.omega_p(), x.s - targets.s_e);
        let v = [
            r.t,
            x.rho,
            x.rho_dot,
            x.tilt().to_degrees(),
            x.omega_l.x,
            x.omega_l.y,
            x.omega_l.z,
            wp.x,
            wp.y,
            wp.z,
            ds.x,
            ds.y,
            ds.z,
            r.input.tau_l.x,
            r.input.tau_l.y,
            r.input.tau_l.z,
            r.input.f_l,
            r.input.u_s.x,
            r.input.u_s.y,
            r.input.u_s.z,
            r.lyapunov,
            r.energy,
        ];
        let line: Vec<String> = v.iter().map(|x| format!("{x:.9e}")).collect();
        writeln!(w, "{}", line.join(","))?;
    }
    w.flush()?;
    if let Some(path) = out {
        let last = trajectory.last().expect("non-empty");
        eprintln!(
            "wrote {} rows to {path}; at t = {} s: tilt = {:.3e} deg, rho - rho_e = {:.3e} m, V = {:.3e}",
            trajectory.len(),
            last.t,
            last.state.tilt().to_degrees(),
            last.state.rho - targets.rho_e,
            last.lyapunov
        );
    }
    Ok(())
}
