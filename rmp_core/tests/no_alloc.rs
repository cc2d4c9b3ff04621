//! The batched step allocates nothing: after construction, `BatchEnv::step` (on one
//! thread, the caller's) and `BatchEnv::reset` write into buffers the batch already owns.
//! A counting global allocator sees every heap allocation of this test binary; the test
//! counts those made during 1000 steps (with autoresets, pushes, observation noise and
//! domain randomisation switched on, so that every branch of the step runs) and asserts
//! there are none.
//!
//! Also states the memory each env holds (`BatchEnv` keeps one `Slot` and one `EnvOutput`
//! per env).

#![allow(unsafe_code)] // a GlobalAlloc impl is unsafe by definition; it only forwards to System

use rmp_core::env::{ACT_DIM, AutoresetMode, BatchEnv, DomainRandomization, EnvConfig, Kernel, Pushes};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Count only this thread's allocations (the test harness runs tests on other threads).
    static TRACKING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if TRACKING.with(Cell::get) {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    }
}

// SAFETY: forwards every call to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn batch_step_and_reset_allocate_nothing() {
    let config = EnvConfig {
        max_episode_steps: 50, // many autoresets within the run
        pushes: Pushes { probability: 0.1, impulse: [0.5, 2.0] },
        obs_noise_std: 0.01,
        randomization: DomainRandomization {
            mass_frac: 0.2,
            inertia_frac: 0.2,
            ..DomainRandomization::default()
        },
        ..EnvConfig::default()
    };
    for (mode, kernel) in [AutoresetMode::NextStep, AutoresetMode::SameStep]
        .into_iter()
        .flat_map(|m| Kernel::supported().map(move |k| (m, k)))
    {
        let n = 128;
        let mut env = BatchEnv::new(config, n, 3, mode, 1).unwrap();
        env.set_kernel(kernel).unwrap();
        let actions: Vec<f32> = (0..n * ACT_DIM).map(|k| ((k * 37 % 19) as f32 / 9.0) - 1.0).collect();
        let seeds: Vec<Option<u64>> = (0..n as u64).map(Some).collect();
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        TRACKING.with(|t| t.set(true));
        let mut ended = 0usize;
        for _ in 0..1000 {
            env.step(&actions).unwrap();
            ended += env.outputs().iter().filter(|o| o.terminated || o.truncated).count();
        }
        env.reset(Some(&seeds), None).unwrap();
        TRACKING.with(|t| t.set(false));
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(
            after - before,
            0,
            "{mode:?} {kernel:?}: {} heap allocations in 1000 steps",
            after - before
        );
        assert!(ended >= n, "{mode:?}: only {ended} episode ends, the autoreset path did not run");
    }
}

#[test]
fn memory_per_env_is_stated() {
    // State: 26 f64 of configuration and rates = 256 bytes with the two 3×3 rotations.
    assert_eq!(std::mem::size_of::<rmp_core::State>(), 256);
    // Outputs of one env (two observations, flags, two infos).
    let out = std::mem::size_of::<rmp_core::env::EnvOutput>();
    println!("State {} B, EnvOutput {out} B", std::mem::size_of::<rmp_core::State>());
    assert!(out <= 512, "EnvOutput is {out} bytes");
}
