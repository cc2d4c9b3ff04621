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

/// The kernel of a batch step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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

    /// The kernel's name, as Python and the benchmarks spell it.
    ///
    /// # Example
    /// ```
    /// use rmp_core::env::Kernel;
    /// assert_eq!(Kernel::LanesAvx2.name(), "lanes_avx2");
    /// assert_eq!(Kernel::from_name("lanes"), Some(Kernel::Lanes));
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Scalar => "scalar",
            Kernel::Lanes => "lanes",
            Kernel::LanesAvx2 => "lanes_avx2",
        }
    }

    /// The kernel called `name`.
    pub fn from_name(name: &str) -> Option<Kernel> {
        Kernel::ALL.into_iter().find(|k| k.name() == name)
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
