//! Floquet analysis of one parametrically forced, damped normal mode — the damped
//! Mathieu (Hill) equation
//!
//! ```text
//! ẍ + γ ẋ + ω² (1 + h cos(Ω t + φ)) x = 0,        period T = 2π/Ω.
//! ```
//!
//! **Monodromy.** The state (x, ẋ) obeys ẏ = A(t) y with A = [[0, 1], [−ω²(1 + h cos Ωt), −γ]].
//! One period is propagated with the fourth-order Magnus integrator (Blanes, Casas & Ros
//! 2000): on each of N steps, with A₁, A₂ at the Gauss points t + (½ ∓ √3/6)Δ,
//! `Ω₄ = Δ/2 (A₁ + A₂) + (√3/12) Δ² [A₂, A₁]` and the step is exp(Ω₄), evaluated in
//! closed form for a 2 x 2 matrix. tr Ω₄ = −γΔ exactly, so det M = e^{−γT} to rounding,
//! and the exponential is exact for frozen coefficients, so the error depends on how
//! well the modulation (not the oscillation) is resolved: it is O(N⁻⁴). The phase φ only
//! shifts time and does not change the multipliers.
//!
//! **Multipliers.** μ₁ μ₂ = e^{−γT}, μ₁ + μ₂ = tr M. The mode is unstable when
//! |tr M| > 1 + e^{−γT} (its largest |μ| exceeds 1); growth rate σ = ln max|μ| / T
//! (s⁻¹; −γ/2 inside the stable regions). An unforced mode (h = 0) never grows (exactly:
//! constant coefficients), and a computed excess of |tr M| over 1 + e^{−γT} within the
//! rounding of the period's product of steps ([`ROUNDING_MARGIN`], relative) is not
//! taken as growth: such a mode is reported stable with σ ≤ 0. (A tongue's excess grows
//! as h², so growth is resolved from h ~ 1e-6 on.) In the standard form x'' + (a − 2q cos 2τ)x = 0
//! (τ = Ωt/2): a = 4ω²/Ω², q = −2hω²/Ω².
//!
//! **Response frequency.** Inside a tongue the multipliers are real: tr M < 0 means the
//! r-th tongue with r odd (r = 1: the principal one, response at f_mr/2), tr M > 0 with r
//! even (r = 2: response at f_mr); r is the order closest to 2f/f_mr of that parity, and
//! the response is r f_mr/2. Outside the tongues the response is the Floquet frequency
//! (k ± arccos(tr M/(2√det M))/2π) f_mr nearest the mode's own frequency.

use std::f64::consts::PI;

/// Largest γT/2 for which tr M is taken through the undamped y = e^{γt/2} x (whose
/// growth e^{γT/2} must stay representable).
pub const MAX_DAMPING_EXPONENT: f64 = 300.0;

/// One mode's forced, damped oscillator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hill {
    /// ω in s⁻¹ (≥ 0).
    pub omega: f64,
    /// γ in s⁻¹ (≥ 0).
    pub gamma: f64,
    /// Depth h.
    pub depth: f64,
    /// Ω = 2π f_mr in s⁻¹ (> 0).
    pub drive: f64,
}

/// Magnus steps per period per (1 + 2 × oscillations of the mode per period) for the
/// accurate analysis: the O(N⁻⁴) error in tr M is then ≲ 1e-9 relative (checked in the
/// tests by doubling). The error grows with the number of oscillations per period, which
/// is why the step count follows it.
pub const ACCURATE_STEPS: usize = 64;

/// The same for stability charts: 6.4x fewer steps, tr M to ≲ 1e-5 relative.
pub const CHART_STEPS: usize = 10;

/// Relative rounding of tr M over a period's product of up to ~10⁵ 2 x 2 steps (each
/// ~1e-16, in coordinates whose condition grows with ω): a smaller excess of |tr M|
/// over 1 + e^{−γT} is not taken as growth.
pub const ROUNDING_MARGIN: f64 = 1e-12;

/// Whether a monodromy of trace `trace` and determinant `det` = e^{−γT} grows beyond
/// rounding: |tr M| > (1 + det)(1 + [`ROUNDING_MARGIN`]).
pub fn grows(trace: f64, det: f64) -> bool {
    trace.abs() > (1.0 + det) * (1.0 + ROUNDING_MARGIN)
}

/// The growth rate σ (s⁻¹) of a mode of damping `gamma` under forcing of period
/// `period` and whether it grows, from tr M and det M = e^{−γT}
/// ([`Hill::growth_from_trace`] with det given, for loops over many traces of one mode;
/// `forced`: h ≠ 0, without which nothing grows).
pub fn growth(trace: f64, det: f64, gamma: f64, period: f64, forced: bool) -> (f64, bool) {
    let disc = 0.25 * trace * trace - det;
    let unstable = forced && grows(trace, det);
    if disc > 0.0 {
        let sigma = (0.5 * trace.abs() + disc.sqrt()).ln() / period;
        (if unstable { sigma } else { sigma.min(0.0) }, unstable)
    } else {
        // Complex multipliers have |μ| = √det = e^{−γT/2} exactly (also where √det
        // underflows); an unresolved excess is no growth.
        (-0.5 * gamma, unstable)
    }
}

use crate::mat2::{expm, mul, Mat2, IDENTITY};

impl Hill {
    /// Period T = 2π/Ω.
    pub fn period(&self) -> f64 {
        2.0 * PI / self.drive
    }

    /// Magnus steps per period for `per_unit` steps per (1 + 2 ω T/2π).
    pub fn steps(&self, per_unit: usize) -> usize {
        let oscillations = self.omega * self.period() / (2.0 * PI);
        per_unit * (1.0 + 2.0 * oscillations).ceil().min(1e6) as usize
    }

    /// tr M over one period by the half-period symmetry (for γT/2 above
    /// [`MAX_DAMPING_EXPONENT`], where e^{γT/2} overflows, the damped monodromy's trace): with x = e^{−γt/2} y the mode
    /// obeys ÿ + p(t) y = 0, p = ω²(1 + h cos Ωt) − γ²/4 even in t, so for the
    /// fundamental solutions y₁ (1, 0), y₂ (0, 1) at T/2, tr M_y = 2(y₁ẏ₂ + ẏ₁y₂) and
    /// tr M = e^{−γT/2} tr M_y. `steps` counts steps per full period (half are taken).
    pub fn trace(&self, steps: usize) -> f64 {
        if 0.5 * self.gamma * self.period() > MAX_DAMPING_EXPONENT {
            // e^{γT/2} tr M_y would be ∞ · 0: the damped monodromy itself, whose entries
            // decay.
            let m = self.monodromy(steps.max(1));
            return m[0][0] + m[1][1];
        }
        let half = (steps / 2).max(1);
        let dt = 0.5 * self.period() / half as f64;
        let shift = 0.25 * self.gamma * self.gamma;
        let r = 3f64.sqrt() / 6.0;
        let w = 3f64.sqrt() / 12.0 * dt * dt;
        let mut p = IDENTITY;
        for k in 0..half {
            let t = k as f64 * dt;
            let p1 = self.stiffness(t + (0.5 - r) * dt) - shift;
            let p2 = self.stiffness(t + (0.5 + r) * dt) - shift;
            // Ω₄ for A_i = [[0, 1], [−p_i, 0]]: [A₂, A₁] = (p₂ − p₁) diag(1, −1).
            let c = w * (p2 - p1);
            let step = expm(&[[c, dt], [-0.5 * dt * (p1 + p2), -c]]);
            p = mul(&step, &p);
        }
        let (y1, v1, y2, v2) = (p[0][0], p[1][0], p[0][1], p[1][1]);
        (-0.5 * self.gamma * self.period()).exp() * 2.0 * (y1 * v2 + v1 * y2)
    }

    /// ω²(1 + h cos Ω t).
    fn stiffness(&self, t: f64) -> f64 {
        self.omega * self.omega * (1.0 + self.depth * (self.drive * t).cos())
    }

    /// One Magnus-4 step from t over Δ: the exponential of [`Hill::magnus_exponent`].
    fn step(&self, t: f64, dt: f64) -> Mat2 {
        expm(&self.magnus_exponent(t, dt))
    }

    /// The fourth-order Magnus exponent Ω₄ of the step from t over Δ (the step's
    /// propagator is e^{Ω₄}): Ω₄ = Δ/2 (A₁ + A₂) + √3/12 Δ² [A₂, A₁] with A_i = [[0, 1],
    /// [−p_i, −γ]] at the Gauss points t + (1/2 ∓ √3/6) Δ.
    pub fn magnus_exponent(&self, t: f64, dt: f64) -> Mat2 {
        let r = 3f64.sqrt() / 6.0;
        let (p1, p2) = (
            self.stiffness(t + (0.5 - r) * dt),
            self.stiffness(t + (0.5 + r) * dt),
        );
        // A_i = [[0, 1], [−p_i, −γ]] at the two Gauss points; the commutator in full.
        let a1 = [[0.0, 1.0], [-p1, -self.gamma]];
        let a2 = [[0.0, 1.0], [-p2, -self.gamma]];
        let (x, y) = (mul(&a2, &a1), mul(&a1, &a2));
        let w = 3f64.sqrt() / 12.0 * dt * dt;
        let mut m = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                m[i][j] = 0.5 * dt * (a1[i][j] + a2[i][j]) + w * (x[i][j] - y[i][j]);
            }
        }
        m
    }

    /// Propagator of (x, ẋ) from t = 0 to t = `until` (0 ≤ until ≤ T typically) with
    /// `steps` Magnus steps.
    pub fn propagator(&self, until: f64, steps: usize) -> Mat2 {
        self.propagator_from(0.0, until, steps)
    }

    /// Propagator from t = `from` over `length` with `steps` Magnus steps.
    pub fn propagator_from(&self, from: f64, length: f64, steps: usize) -> Mat2 {
        let dt = length / steps.max(1) as f64;
        let mut p = IDENTITY;
        for k in 0..steps.max(1) {
            p = mul(&self.step(from + k as f64 * dt, dt), &p);
        }
        p
    }

    /// The monodromy matrix over one period with `steps` steps.
    pub fn monodromy(&self, steps: usize) -> Mat2 {
        self.propagator(self.period(), steps)
    }

    /// Floquet analysis to ≲ 1e-9 in tr M ([`ACCURATE_STEPS`]).
    pub fn analyse(&self) -> FloquetResult {
        self.analyse_with(self.steps(ACCURATE_STEPS))
    }

    /// The growth rate σ (s⁻¹) and whether the mode grows, from tr M (as
    /// [`Hill::analyse_with`] reports them): real multipliers give σ = ln(|tr|/2 +
    /// √(tr²/4 − det))/T, capped at 0 unless the excess is resolved ([`grows`]); complex
    /// ones |μ| = √det, σ = −γ/2.
    pub fn growth_from_trace(&self, trace: f64) -> (f64, bool) {
        let det = (-self.gamma * self.period()).exp();
        growth(trace, det, self.gamma, self.period(), self.depth != 0.0)
    }

    /// Floquet analysis with `steps` Magnus steps per period.
    pub fn analyse_with(&self, steps: usize) -> FloquetResult {
        let trace = self.trace(steps);
        let det = (-self.gamma * self.period()).exp();
        let disc = 0.25 * trace * trace - det;
        let multiplier = if disc > 0.0 {
            0.5 * trace.abs() + disc.sqrt()
        } else {
            det.sqrt()
        };
        let f_mr = self.drive / (2.0 * PI);
        let f_q = self.omega / (2.0 * PI);
        let response_hz = if disc > 0.0 {
            // Real multipliers: tongue order r of the sign's parity nearest 2 f_q / f_mr.
            let odd = trace < 0.0;
            let x = 2.0 * f_q / f_mr;
            let r = if odd {
                (2.0 * ((x - 1.0) / 2.0).round() + 1.0).max(1.0)
            } else {
                (2.0 * (x / 2.0).round()).max(0.0)
            };
            r * f_mr / 2.0
        } else {
            let nu = (0.5 * trace / det.sqrt()).clamp(-1.0, 1.0).acos() / (2.0 * PI);
            let k = (f_q / f_mr).round();
            [k - 1.0, k, k + 1.0]
                .iter()
                .flat_map(|&k| [(k + nu) * f_mr, (k - nu) * f_mr])
                .map(f64::abs)
                .min_by(|a, b| (a - f_q).abs().total_cmp(&(b - f_q).abs()))
                .unwrap_or(f_q)
        };
        let (growth_rate, unstable) = self.growth_from_trace(trace);
        FloquetResult {
            trace,
            multiplier,
            growth_rate,
            response_hz,
            unstable,
        }
    }

    /// The smallest depth h in [0, h_max] at which the mode is unstable ([`grows`]), by
    /// scanning `scan` equal intervals and bisecting the first change to 1e-12 in h; None
    /// if it stays stable. Without forcing (h = 0) nothing grows, so the scan starts above 0.
    pub fn threshold_depth(&self, h_max: f64, scan: usize) -> Option<f64> {
        let steps = self.steps(ACCURATE_STEPS);
        let det = (-self.gamma * self.period()).exp();
        let g = |h: f64| {
            let t = Hill { depth: h, ..*self }.trace(steps);
            if grows(t, det) {
                1.0
            } else {
                -1.0
            }
        };
        let mut lo = 0.0;
        for i in 1..=scan.max(1) {
            let hi = h_max * i as f64 / scan.max(1) as f64;
            if g(hi) > 0.0 {
                let (mut a, mut b) = (lo, hi);
                while b - a > 1e-12 {
                    let mid = 0.5 * (a + b);
                    if g(mid) > 0.0 {
                        b = mid;
                    } else {
                        a = mid;
                    }
                }
                return Some(b);
            }
            lo = hi;
        }
        None
    }
}

/// What the Floquet analysis of one mode gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloquetResult {
    /// tr M.
    pub trace: f64,
    /// Largest |μ| over one period.
    pub multiplier: f64,
    /// σ = ln(multiplier)·f_mr in s⁻¹.
    pub growth_rate: f64,
    /// Frequency of the response in Hz.
    pub response_hz: f64,
    /// Whether the mode grows (|tr M| > 2 cosh(γT/2)).
    pub unstable: bool,
}

/// Standard Mathieu parameters (a, q) of a mode: a = 4ω²/Ω², q = −2hω²/Ω².
pub fn mathieu_aq(h: &Hill) -> (f64, f64) {
    let r = h.omega * h.omega / (h.drive * h.drive);
    (4.0 * r, -2.0 * h.depth * r)
}
