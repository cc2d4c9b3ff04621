//! Roll Theorem 1 out as an expert on `N` seeded starts of the default task and report
//! its success rate, falls and how often it saturates the action box.
//!
//! ```text
//! cargo run --release --example expert_rollout -- [N] [seed]
//! ```

use rmp_core::env::{ACT_DIM, AutoresetMode, BatchEnv, EnvConfig, OBS_DIM, Termination, expert_actions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1000);
    let seed: u64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(0);
    let config = EnvConfig::default();
    let mut env = BatchEnv::new(config, n, seed, AutoresetMode::Disabled, 2).expect("valid config");
    let (mut obs, mut act) = (vec![0f32; n * OBS_DIM], vec![0f32; n * ACT_DIM]);
    let mut done = vec![false; n];
    let mut reasons = vec![Termination::None; n];
    let mut success = vec![false; n];
    let (mut saturated, mut active) = (0usize, 0usize);
    let t0 = std::time::Instant::now();
    for _ in 0..config.max_episode_steps {
        for (i, o) in env.outputs().iter().enumerate() {
            obs[i * OBS_DIM..(i + 1) * OBS_DIM].copy_from_slice(&o.obs);
        }
        expert_actions(&config, &config.gains, &obs, &mut act);
        for i in 0..n {
            if !done[i] {
                active += 1;
                saturated += act[i * ACT_DIM..(i + 1) * ACT_DIM].iter().any(|a| a.abs() >= 1.0) as usize;
            }
        }
        env.step(&act).expect("finite actions");
        for (i, o) in env.outputs().iter().enumerate() {
            if !done[i] && (o.terminated || o.truncated) {
                done[i] = true;
                reasons[i] = o.info.reason;
                success[i] = o.info.is_success;
            }
        }
    }
    let wins = success.iter().filter(|s| **s).count();
    let fell = reasons.iter().filter(|r| **r != Termination::None).count();
    println!(
        "N = {n}, seed = {seed}: success {wins}/{n} = {:.1}%, terminated {fell}, saturated steps {:.2}%, {:.2} s",
        100.0 * wins as f64 / n as f64,
        100.0 * saturated as f64 / active as f64,
        t0.elapsed().as_secs_f64()
    );
    for r in Termination::NAMES.iter().skip(1) {
        let k = reasons.iter().filter(|x| x.name() == *r).count();
        if k > 0 {
            println!("  {r}: {k}");
        }
    }
}
