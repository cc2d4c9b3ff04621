//! Criterion bench of the batched environment step (`BatchEnv::step`): env-steps per
//! second at N = 1, 16, 256, 4096, 65536 on 1 and 2 threads, default task (50 Hz,
//! two RKMK4 substeps of 0.01 s, next-step autoreset), constant mid-range actions,
//! with the best kernel of the CPU; and, at N = 4096 on one thread, every kernel that the
//! CPU runs (scalar, baseline SIMD lanes, AVX2 lanes), to show what the lanes buy.
//!
//! ```text
//! cargo bench -p rmp_core --bench batch
//! ```

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rmp_core::env::{ACT_DIM, AutoresetMode, BatchEnv, EnvConfig, Kernel};
use std::time::Duration;

fn batch_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("BatchEnv::step");
    group.warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2)).sample_size(10);
    for &n in &[1usize, 16, 256, 4096, 65536] {
        for threads in [1usize, 2] {
            if n < 64 && threads > 1 {
                continue; // below PARALLEL_MIN_ENVS the step runs on one thread anyway
            }
            let mut env =
                BatchEnv::new(EnvConfig::default(), n, 0, AutoresetMode::NextStep, threads).unwrap();
            // A small torque keeps every env busy without ending episodes early.
            let actions: Vec<f32> =
                (0..n * ACT_DIM).map(|k| if k % ACT_DIM == 1 { 0.05 } else { 0.0 }).collect();
            group.throughput(Throughput::Elements(n as u64));
            group.bench_with_input(BenchmarkId::new(format!("{threads} thread(s)"), n), &n, |b, _| {
                b.iter(|| env.step(&actions).unwrap())
            });
        }
    }
    group.finish();
}

fn kernels(c: &mut Criterion) {
    let mut group = c.benchmark_group("BatchEnv::step kernels");
    group.warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2)).sample_size(10);
    let n = 4096;
    let actions: Vec<f32> = (0..n * ACT_DIM).map(|k| if k % ACT_DIM == 1 { 0.05 } else { 0.0 }).collect();
    for kernel in Kernel::supported() {
        let mut env = BatchEnv::new(EnvConfig::default(), n, 0, AutoresetMode::NextStep, 1).unwrap();
        env.set_kernel(kernel).unwrap();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new(kernel.name(), n), &n, |b, _| {
            b.iter(|| env.step(&actions).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, batch_step, kernels);
criterion_main!(benches);
