//! The one switch between the hand-written vector code and the portable
//! code, shared by every crate that has vector code (`perception`'s kernels,
//! `sim`'s AVX2 sensor build).
//!
//! [`PORTABLE_VARIABLE`] (`PLACEBENCH_PORTABLE`) set to anything but `0` or
//! the empty string forces the portable code everywhere: [`vector_paths`]
//! then reports no AVX2, FMA or SSE2. It is read once, at the first call,
//! and holds for the rest of the process.
//!
//! ```
//! use observations::dispatch::{forces_portable, vector_paths};
//! use std::ffi::OsStr;
//! assert!(forces_portable(Some(OsStr::new("1"))));
//! assert!(!forces_portable(Some(OsStr::new("0"))));
//! assert!(!forces_portable(None));
//! let paths = vector_paths();
//! assert!(!paths.portable_forced || !paths.avx2);
//! ```

use std::sync::OnceLock;

/// The environment variable that forces the portable code everywhere
/// (see the module docs).
pub const PORTABLE_VARIABLE: &str = "PLACEBENCH_PORTABLE";

/// Which vector paths the kernels take on this CPU, after the switch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VectorPaths {
    /// AVX2 (x86-64 only).
    pub avx2: bool,
    /// FMA (x86-64 only; used only together with AVX2).
    pub fma: bool,
    /// SSE2 (part of every x86-64 CPU; off only under the switch).
    pub sse2: bool,
    /// Whether [`PORTABLE_VARIABLE`] forced the portable code.
    pub portable_forced: bool,
}

impl VectorPaths {
    /// What this CPU offers, whatever the switch says.
    pub fn of_this_cpu() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            Self {
                avx2: std::arch::is_x86_feature_detected!("avx2"),
                fma: std::arch::is_x86_feature_detected!("fma"),
                sse2: true,
                portable_forced: false,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            Self::PORTABLE
        }
    }

    /// No vector path at all.
    pub const PORTABLE: Self = Self {
        avx2: false,
        fma: false,
        sse2: false,
        portable_forced: false,
    };

    /// AVX2 and FMA both.
    pub fn avx2_fma(&self) -> bool {
        self.avx2 && self.fma
    }
}

/// Whether a value of [`PORTABLE_VARIABLE`] forces the portable code: any
/// value but `0` and the empty string.
pub fn forces_portable(value: Option<&std::ffi::OsStr>) -> bool {
    value.is_some_and(|v| !v.is_empty() && v != "0")
}

/// The vector paths the kernels take: this CPU's, or none when
/// [`PORTABLE_VARIABLE`] forces the portable code. Decided once per process.
pub fn vector_paths() -> VectorPaths {
    static PATHS: OnceLock<VectorPaths> = OnceLock::new();
    *PATHS.get_or_init(|| {
        if forces_portable(std::env::var_os(PORTABLE_VARIABLE).as_deref()) {
            VectorPaths {
                portable_forced: true,
                ..VectorPaths::PORTABLE
            }
        } else {
            VectorPaths::of_this_cpu()
        }
    })
}
