//! Periodograms of a complex series: the plain two-sided one and tapered ones
//! (Hann, DPSS multitaper) for the (k, f) spectra.

use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// Two-sided periodogram (Δ/T)|X_m|², FFT order.
pub fn periodogram(x: &[Complex64], dt: f64) -> Vec<f64> {
    let mut y = x.to_vec();
    FftPlanner::<f64>::new()
        .plan_fft_forward(y.len())
        .process(&mut y);
    let s = dt / x.len() as f64;
    y.iter().map(|c| c.norm_sqr() * s).collect()
}

/// Data tapers for displayed spectra (the fit itself needs none: it models the
/// rectangular window's leakage exactly).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Taper {
    /// No taper (the raw periodogram).
    Rect,
    /// Hann window, normalized to unit power.
    Hann,
    /// Five sine tapers averaged (Riedel & Sidorenko 1995): lower variance, less leakage.
    Multitaper,
}

impl Taper {
    /// The taper's name as the user reads it.
    pub fn name(self) -> &'static str {
        match self {
            Taper::Rect => "no taper",
            Taper::Hann => "Hann taper",
            Taper::Multitaper => "five sine tapers",
        }
    }
}

/// Two-sided tapered spectrum estimate in the units of [`periodogram`], FFT order.
pub fn tapered_periodogram(x: &[Complex64], dt: f64, taper: Taper) -> Vec<f64> {
    let t = x.len();
    let apply = |w: &dyn Fn(usize) -> f64| -> Vec<f64> {
        let norm = (0..t).map(|k| w(k) * w(k)).sum::<f64>() / t as f64;
        let y: Vec<Complex64> = x
            .iter()
            .enumerate()
            .map(|(k, v)| v * (w(k) / norm.sqrt()))
            .collect();
        periodogram(&y, dt)
    };
    match taper {
        Taper::Rect => periodogram(x, dt),
        Taper::Hann => apply(&|k| (PI * (k as f64 + 0.5) / t as f64).sin().powi(2)),
        Taper::Multitaper => {
            let mut sum = vec![0.0; t];
            for m in 1..=5 {
                let p = apply(&|k| (PI * m as f64 * (k + 1) as f64 / (t + 1) as f64).sin());
                sum.iter_mut().zip(p).for_each(|(s, v)| *s += v / 5.0);
            }
            sum
        }
    }
}
