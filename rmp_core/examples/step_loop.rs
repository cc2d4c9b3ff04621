//! Step a batch of the default task in a loop (for profiling):
//! `cargo run --release --example step_loop -- [N] [steps] [threads] [kernel]`, the kernel
//! being `scalar`, `lanes` or `lanes_avx2` (default: the best this CPU runs).

use rmp_core::env::{ACT_DIM, AutoresetMode, BatchEnv, EnvConfig, Kernel};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let a: Vec<usize> = args.iter().filter_map(|s| s.parse().ok()).collect();
    let (n, steps, threads) =
        (*a.first().unwrap_or(&4096), *a.get(1).unwrap_or(&500), *a.get(2).unwrap_or(&1));
    let kernel = args.iter().find_map(|s| Kernel::from_name(s).ok()).unwrap_or_else(Kernel::best);
    let mut env = BatchEnv::new(EnvConfig::default(), n, 0, AutoresetMode::NextStep, threads).unwrap();
    env.set_kernel(kernel).unwrap();
    let actions: Vec<f32> = (0..n * ACT_DIM).map(|k| if k % ACT_DIM == 1 { 0.05 } else { 0.0 }).collect();
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        env.step(&actions).unwrap();
    }
    let s = t0.elapsed().as_secs_f64();
    println!(
        "{n} envs × {steps} steps on {threads} thread(s), kernel {}: {:.0} env-steps/s",
        kernel.name(),
        (n * steps) as f64 / s
    );
}
