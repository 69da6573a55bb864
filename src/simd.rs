//! The vector units kernels run on: one decision for the whole process, one way to
//! compile a kernel for them, one override.
//!
//! Every kernel with a vector build asks [`level`] which build to run. Two kinds exist:
//! - *compiled-for* kernels, one portable Rust body built again under
//!   `#[target_feature]` for wider units — written with `kernel!`, which makes the
//!   dispatcher taking a [`Level`] (clamped to what the CPU has);
//! - *hand-written* kernels in `std::arch` intrinsics (the square stencil, the error
//!   norm), run when `level() >= Level::Avx`.
//!
//! Each vector build gives the same bits as the portable one — no fused multiply–add,
//! no reordered sums — and each has a test that says so, calling every level the CPU has
//! against the portable body. So the choice changes the speed, never the answer.
//!
//! The override: `GRANLAT_SIMD=portable` (or `avx`, `avx2`, `avx512f`) caps the level for
//! the whole process; CI runs the whole suite once under `portable`. An unknown value is
//! read as `portable` here (the library does not print); front ends refuse it in one line
//! through [`requested`].

use std::sync::OnceLock;

/// The environment variable that caps the vector level.
pub const OVERRIDE: &str = "GRANLAT_SIMD";

/// A vector level, ordered by width: each includes the ones below it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Level {
    /// The portable build (x86-64 baseline SSE2, or any other architecture).
    Portable,
    /// 256-bit floating point (AVX).
    Avx,
    /// 256-bit integer and FMA-era instructions (AVX2).
    Avx2,
    /// 512-bit foundation (AVX-512F).
    Avx512f,
}

impl Level {
    /// Every level, narrowest first.
    pub const ALL: [Level; 4] = [Level::Portable, Level::Avx, Level::Avx2, Level::Avx512f];

    /// Its name in reports and in [`OVERRIDE`]: "portable", "avx", "avx2", "avx512f".
    pub fn name(self) -> &'static str {
        match self {
            Level::Portable => "portable",
            Level::Avx => "avx",
            Level::Avx2 => "avx2",
            Level::Avx512f => "avx512f",
        }
    }

    /// The level of a name (as [`Level::name`]; "baseline" is accepted for "portable").
    pub fn parse(name: &str) -> Option<Level> {
        match name.trim().to_ascii_lowercase().as_str() {
            "portable" | "baseline" => Some(Level::Portable),
            "avx" => Some(Level::Avx),
            "avx2" => Some(Level::Avx2),
            "avx512f" => Some(Level::Avx512f),
            _ => None,
        }
    }

    /// This level, or the widest the CPU has if that is narrower: what may run.
    pub fn supported(self) -> Level {
        self.min(detected())
    }

    /// The level a `#[target_feature(enable = F)]` build needs (at compile time in
    /// `kernel!`: an unknown feature does not compile).
    pub const fn of_feature(feature: &str) -> Level {
        match feature.as_bytes() {
            b"avx" => Level::Avx,
            b"avx2" => Level::Avx2,
            b"avx512f" => Level::Avx512f,
            _ => panic!("simd::kernel!: a feature must be \"avx\", \"avx2\" or \"avx512f\""),
        }
    }
}

/// The widest level this CPU has (detected once).
pub fn detected() -> Level {
    static DETECTED: OnceLock<Level> = OnceLock::new();
    *DETECTED.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            match (has!("avx"), has!("avx2"), has!("avx512f")) {
                (true, true, true) => Level::Avx512f,
                (true, true, false) => Level::Avx2,
                (true, false, _) => Level::Avx,
                _ => Level::Portable,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            Level::Portable
        }
    })
}

/// [`OVERRIDE`] in the environment, unknown value refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownLevel(pub String);

impl std::fmt::Display for UnknownLevel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{OVERRIDE}={:?}: not a vector level; set it to portable, avx, avx2 or avx512f, or unset it",
            self.0
        )
    }
}

impl std::error::Error for UnknownLevel {}

/// The level [`OVERRIDE`] asks for: `None` when it is unset or empty.
pub fn requested() -> Result<Option<Level>, UnknownLevel> {
    match std::env::var(OVERRIDE) {
        Ok(v) if v.trim().is_empty() => Ok(None),
        Ok(v) => Level::parse(&v).map(Some).ok_or(UnknownLevel(v)),
        Err(std::env::VarError::NotPresent) => Ok(None),
        Err(std::env::VarError::NotUnicode(v)) => Err(UnknownLevel(v.to_string_lossy().into())),
    }
}

/// The level kernels run at: what the CPU has, capped by [`OVERRIDE`] (read once; an
/// unknown value caps at the portable build).
pub fn level() -> Level {
    static LEVEL: OnceLock<Level> = OnceLock::new();
    *LEVEL.get_or_init(|| match requested() {
        Ok(Some(cap)) => cap.supported(),
        Ok(None) => detected(),
        Err(_) => Level::Portable,
    })
}

/// Defines a dispatcher that runs a portable body compiled for the widest of the listed
/// target features at or below its `level` argument (clamped to [`detected`]), or the
/// portable build:
///
/// ```ignore
/// simd::kernel! {
///     /// Docs of the dispatcher.
///     pub(crate) fn sum_in[const D: bool, N: Cells](level, x: &[f64], cells: &N) -> f64
///         = sum_portable[D, N] on ["avx512f", "avx2"]
/// }
/// ```
///
/// The body must be `#[inline(always)]` and free of closures that do arithmetic (a
/// closure is not compiled with its caller's target features). Generic parameters go
/// in brackets, with their bounds; the body's generic arguments in brackets after its
/// name; features widest first.
macro_rules! kernel {
    (
        $(#[$attr:meta])*
        $vis:vis fn $name:ident [$($gp:tt)*] ($lv:ident $(, $arg:ident: $ty:ty)* $(,)?)
            $(-> $ret:ty)? = $body:ident [$($ga:tt)*] on [$($feat:literal),+ $(,)?]
    ) => {
        $(#[$attr])*
        $vis fn $name<$($gp)*>($lv: $crate::simd::Level $(, $arg: $ty)*) $(-> $ret)? {
            let $lv = $lv.supported();
            $crate::simd::kernel!(
                @wide $lv [$($feat)+] [$($gp)*] [$($arg: $ty),*] [$($ret)?] $body [$($ga)*]
            );
            let _ = $lv;
            $body::<$($ga)*>($($arg),*)
        }
    };
    (@wide $lv:ident [] $($rest:tt)*) => {};
    (
        @wide $lv:ident [$feat:literal $($more:literal)*] [$($gp:tt)*]
            [$($arg:ident: $ty:ty),*] [$($ret:ty)?] $body:ident [$($ga:tt)*]
    ) => {
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = $feat)]
            fn wide<$($gp)*>($($arg: $ty),*) $(-> $ret)? {
                $body::<$($ga)*>($($arg),*)
            }
            if $lv >= const { $crate::simd::Level::of_feature($feat) } {
                // SAFETY: the level is clamped to what this CPU has (`detected`).
                return unsafe { wide::<$($ga)*>($($arg),*) };
            }
        }
        $crate::simd::kernel!(
            @wide $lv [$($more)*] [$($gp)*] [$($arg: $ty),*] [$($ret)?] $body [$($ga)*]
        );
    };
}
pub(crate) use kernel;

/// The levels a twin test runs: every one this CPU has, whatever [`OVERRIDE`] says.
#[cfg(test)]
pub(crate) fn testable() -> impl Iterator<Item = Level> {
    Level::ALL.into_iter().filter(|l| *l <= detected())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_parse_are_inverse_and_ordered_by_width() {
        for l in Level::ALL {
            assert_eq!(Level::parse(l.name()), Some(l));
        }
        assert_eq!(Level::parse(" Baseline "), Some(Level::Portable));
        assert_eq!(Level::parse("sse9"), None);
        assert!(Level::Portable < Level::Avx && Level::Avx2 < Level::Avx512f);
        assert!(level() <= detected());
    }

    #[inline(always)]
    fn dot<const SCALE: bool>(x: &[f64], y: &[f64]) -> f64 {
        let mut lanes = [0.0; 4];
        for (i, (a, b)) in x.iter().zip(y).enumerate() {
            lanes[i % 4] += a * b;
        }
        let s = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
        if SCALE {
            0.5 * s
        } else {
            s
        }
    }

    kernel! {
        fn dot_in[const SCALE: bool](level, x: &[f64], y: &[f64]) -> f64
            = dot[SCALE] on ["avx512f", "avx2", "avx"]
    }

    /// The macro's dispatcher at every level (even above the CPU's: clamped) gives the
    /// portable body's bits.
    #[test]
    fn a_kernel_gives_the_portable_bits_at_every_level() {
        let x: Vec<f64> = (0..37).map(|i| (i as f64 * 0.37).sin()).collect();
        let y: Vec<f64> = (0..37).map(|i| (i as f64 * 1.1).cos()).collect();
        for l in Level::ALL {
            assert_eq!(
                dot_in::<true>(l, &x, &y).to_bits(),
                dot::<true>(&x, &y).to_bits()
            );
            assert_eq!(
                dot_in::<false>(l, &x, &y).to_bits(),
                dot::<false>(&x, &y).to_bits()
            );
        }
    }
}
