//! The crate's vector code, behind one dispatch point.
//!
//! The modules that state the papers' methods ([`crate::colour`],
//! [`crate::sonar`]) compute in portable Rust. Where a hot loop gains from
//! hand-written vector code (AVX2 intrinsics, `asm!`) or from being compiled
//! a second time for AVX2, that code is here, each kernel beside its
//! portable twin, and the choice between them is made here only, from
//! [`vector_paths`]:
//!
//! | kernel | computes | vector path (x86-64) | portable path |
//! | --- | --- | --- | --- |
//! | `hls` | 8-bit H, L, S of sixteen pixels | AVX2 intrinsics | the scalar tables of [`crate::colour::spaces`] |
//! | `counting` | the six band counts of a ring | AVX2 conversion interleaved with counting in `asm!` | the same blocks from the scalar tables |
//! | `jeffrey` | `Σ s ln s` for Jeffrey divergence, screened and exact | AVX2 + FMA, AVX2 | the same operations in the same order |
//! | `ecvq` | nearest centroid under ECVQ's cost | AVX2 intrinsics | branch-free portable search |
//! | `ohm` | L1 distance of byte counts | SSE2 `psadbw` | a plain sum |
//! | `Multiversion` | a loop compiled twice (the SOM's epoch) | compiled for AVX2 | compiled for the baseline |
//!
//! Every vector path gives the same bits as its portable twin: each
//! kernel's tests compare the two, and `tests/golden.rs` holds the outputs
//! of every path to one set of digests, on every CPU.
//!
//! # The switch
//! [`PORTABLE_VARIABLE`] (`PLACEBENCH_PORTABLE`) set to anything but `0` or
//! the empty string forces the portable code everywhere: [`vector_paths`]
//! then reports no AVX2, FMA or SSE2, and every kernel takes its portable
//! path. It is read once, at the first dispatch. CI runs the crate's test
//! suite once with it set, so the golden digests are checked on both paths.
//!
//! The 8-bit HLS conversion is the one place where the *vector instruction*
//! itself differs between CPU makers (`rcpps`, an approximate reciprocal);
//! see [`crate::colour::reciprocals::Reciprocals`] for how its default gives the
//! same bits everywhere.

pub(crate) mod counting;
pub(crate) mod ecvq;
pub(crate) mod hls;
pub(crate) mod jeffrey;
pub(crate) mod ohm;

// The switch and the CPU's vector paths are decided in `observations`, so
// that every crate with vector code (this one, `sim`'s sensors) obeys one
// switch, read once per process.
pub use observations::dispatch::{PORTABLE_VARIABLE, VectorPaths, forces_portable, vector_paths};

/// A computation to compile twice, for the baseline and for AVX2, with no
/// hand-written vector code: the compiler vectorises the body for each.
/// [`run`] picks one. The body (`run`, marked `#[inline(always)]` in the
/// implementations) must give the same bits either way, so it must not use
/// `mul_add` (AVX2 code may fuse a multiply and an add only where Rust asks
/// for it, and IEEE 754 basic operations are exact per element).
pub(crate) trait Multiversion {
    /// What the computation gives.
    type Output;
    /// The computation.
    fn run(self) -> Self::Output;
}

/// Runs `m` compiled for AVX2 when [`vector_paths`] allows it, else for the
/// baseline.
#[inline]
pub(crate) fn run<M: Multiversion>(m: M) -> M::Output {
    #[cfg(target_arch = "x86_64")]
    if vector_paths().avx2 {
        // SAFETY: `vector_paths().avx2` is true only when the CPU reports AVX2.
        return unsafe { run_avx2(m) };
    }
    m.run()
}

/// [`Multiversion::run`] compiled for AVX2 (the body is inlined here).
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn run_avx2<M: Multiversion>(m: M) -> M::Output {
    m.run()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::OsStr;

    #[test]
    fn the_switch_reads_any_value_but_zero_and_empty_as_on() {
        assert!(!forces_portable(None));
        assert!(!forces_portable(Some(OsStr::new(""))));
        assert!(!forces_portable(Some(OsStr::new("0"))));
        assert!(forces_portable(Some(OsStr::new("1"))));
        assert!(forces_portable(Some(OsStr::new("yes"))));
    }

    #[test]
    fn the_dispatch_follows_the_switch_in_this_process() {
        let on = forces_portable(std::env::var_os(PORTABLE_VARIABLE).as_deref());
        let paths = vector_paths();
        assert_eq!(paths.portable_forced, on);
        if on {
            assert_eq!(
                (paths.avx2, paths.fma, paths.sse2),
                (false, false, false),
                "{paths:?}"
            );
        } else {
            assert_eq!(paths, VectorPaths::of_this_cpu());
        }
    }
}
