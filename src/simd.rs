//! The vector units of this CPU, detected once for the whole process: every kernel with
//! a vector build (the lattice stencil, the Dormand–Prince stage sums and error norm)
//! asks here which one to run. Each vector build gives the same bits as the portable
//! one (tested), so the choice changes the speed, never the answer.

use std::sync::OnceLock;

/// Which x86-64 vector extensions the CPU has (all false elsewhere).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Simd {
    /// 256-bit floating point (AVX).
    pub avx: bool,
    /// 256-bit integer and FMA-era instructions (AVX2).
    pub avx2: bool,
    /// 512-bit foundation (AVX-512F).
    pub avx512f: bool,
}

impl Simd {
    /// The widest of them by name, for reports: "avx512f", "avx2", "avx" or "baseline".
    pub fn name(self) -> &'static str {
        match (self.avx512f, self.avx2, self.avx) {
            (true, ..) => "avx512f",
            (false, true, _) => "avx2",
            (false, false, true) => "avx",
            _ => "baseline",
        }
    }
}

/// This CPU's vector units (detected on the first call).
pub fn simd() -> Simd {
    static DETECTED: OnceLock<Simd> = OnceLock::new();
    *DETECTED.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            Simd {
                avx: std::arch::is_x86_feature_detected!("avx"),
                avx2: std::arch::is_x86_feature_detected!("avx2"),
                avx512f: std::arch::is_x86_feature_detected!("avx512f"),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            Simd {
                avx: false,
                avx2: false,
                avx512f: false,
            }
        }
    })
}
