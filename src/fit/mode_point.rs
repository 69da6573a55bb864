//! One fitted normal mode — its symmetry line, wavevector, polarization, the coefficients
//! of ω² = α k1/m + β k2/m and its measured frequency — and when a mode's line is resolved
//! well enough to be used: what the Bloch modes ([`super::springs`]) and the fixed or
//! free lattice's normal modes ([`super::finite`]) share.

use super::whittle::ModeFit;

/// Smallest line-over-floor ratio σ²/(B γ/2π) of a mode that is used.
pub const MIN_SNR: f64 = 10.0;

/// Whether a mode's Whittle fit is used by the spring fit: its line stands above the
/// floor ([`MIN_SNR`]) and above a flat spectrum ([`ModeFit::detected`]), with a finite
/// frequency and error.
pub(super) fn resolved(m: &ModeFit) -> bool {
    m.snr > MIN_SNR && m.detected() && m.omega.is_finite() && m.omega_stderr.is_finite()
}

/// Which symmetry line a mode lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Line {
    /// Γ–X, q = (q, 0).
    GammaX,
    /// X–M, q = (π/a, q).
    XM,
    /// Γ–M, q = (q, q).
    GammaM,
    /// A normal mode of a fixed or free lattice ([`super::finite`]).
    Normal,
}

impl Line {
    /// Short name as in modes_fitted.csv: `G-X`, `X-M`, `M-G`.
    pub fn name(self) -> &'static str {
        match self {
            Line::GammaX => "G-X",
            Line::XM => "X-M",
            Line::GammaM => "M-G",
            Line::Normal => "mode",
        }
    }
}

/// One fitted mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModePoint {
    /// The symmetry line.
    pub line: Line,
    /// Wavevector (1/length).
    pub q: [f64; 2],
    /// Polarization (unit vector).
    pub polarization: [f64; 2],
    /// The normal mode's index (ascending frequency at the trial ratio) of a fixed or
    /// free lattice, whose modes have no q; None for Bloch modes.
    pub mode: Option<usize>,
    /// ω² = α k1/m + β k2/m: the coefficient α (s⁰, 1/length⁰: pᵀDp per unit k1/m).
    pub alpha: f64,
    /// The coefficient β of k2/m.
    pub beta: f64,
    /// ω₀/2π (Hz) and its standard error.
    pub frequency_hz: f64,
    /// Standard error of `frequency_hz`.
    pub frequency_stderr_hz: f64,
    /// The equipartition ω/2π (Hz) and its error, when it could be formed.
    pub equipartition_hz: Option<(f64, f64)>,
}
