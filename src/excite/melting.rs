//! The predicted melting time: each growing mode's second moments carried exactly by its
//! Floquet propagators, with the bath's injected covariance, until ⟨γ_M⟩ reaches the
//! melting line (see the module docs of [`crate::excite`]).

use super::modes::{Drive, ModeInfo};
use crate::floquet::{FloquetResult, Hill, ACCURATE_STEPS};
use crate::mat2::{expm, mul, Mat2, IDENTITY};
use std::collections::HashMap;
use std::f64::consts::PI;

/// The melting value of γ_M.
pub const MELTING_LINDEMANN: f64 = 0.1;

/// Phases per period at which γ_M is evaluated.
const PHASES: usize = 32;

/// Propagators Φ(τ_j) and injected covariances Q(τ_j) at τ_j = jT/PHASES, j = 1..=PHASES,
/// for noise intensity `noise` = 2γk_BT/m.
fn phase_maps(hill: &Hill, noise: f64) -> Vec<(Mat2, Mat2)> {
    let per_phase = (hill.steps(ACCURATE_STEPS) / PHASES).max(4);
    let dt = hill.period() / (PHASES * per_phase) as f64;
    let mut phi = IDENTITY;
    let mut q = [[0.0; 2]; 2];
    let mut out = Vec::with_capacity(PHASES);
    for j in 0..PHASES {
        for s in 0..per_phase {
            let t = (j * per_phase + s) as f64 * dt;
            let m = hill.magnus_exponent(t, dt);
            let mh = scale(&m, 0.5);
            let e = expm(&m);
            // Noise over the step, midpoint rule: E_½ diag(0, noise Δ) E_½ᵀ.
            let eh = expm(&mh);
            let d = [
                [eh[0][1] * eh[0][1], eh[0][1] * eh[1][1]],
                [eh[1][1] * eh[0][1], eh[1][1] * eh[1][1]],
            ];
            q = add(&sandwich(&e, &q), &scale(&d, noise * dt));
            phi = mul(&e, &phi);
        }
        out.push((phi, q));
    }
    out
}

fn add(a: &Mat2, b: &Mat2) -> Mat2 {
    [
        [a[0][0] + b[0][0], a[0][1] + b[0][1]],
        [a[1][0] + b[1][0], a[1][1] + b[1][1]],
    ]
}
fn scale(a: &Mat2, s: f64) -> Mat2 {
    [[a[0][0] * s, a[0][1] * s], [a[1][0] * s, a[1][1] * s]]
}
/// e S eᵀ.
fn sandwich(e: &Mat2, s: &Mat2) -> Mat2 {
    let et = [[e[0][0], e[1][0]], [e[0][1], e[1][1]]];
    mul(&mul(e, s), &et)
}

/// Per unstable mode: its weight, the period map and the initial moments.
struct Grower {
    weight: f64,
    phases: Vec<(Mat2, Mat2)>,
    sigma0: Mat2,
}

impl Grower {
    /// Moments after `n` whole periods: (M, Q)ⁿ applied to Σ₀ by binary powering.
    fn after(&self, n: u64) -> Mat2 {
        let (m, q) = self.phases[PHASES - 1];
        let (mut pm, mut pq) = (IDENTITY, [[0.0; 2]; 2]); // accumulated map for the bits so far
        let (mut bm, mut bq) = (m, q); // map of 2^k periods
        let mut k = n;
        while k > 0 {
            if k & 1 == 1 {
                // Apply the accumulated map, then 2^k more periods.
                pq = add(&sandwich(&bm, &pq), &bq);
                pm = mul(&bm, &pm);
            }
            bq = add(&sandwich(&bm, &bq), &bq);
            bm = mul(&bm, &bm);
            k >>= 1;
        }
        add(&sandwich(&pm, &self.sigma0), &pq)
    }

    /// γ_M contribution at phase j (1..=PHASES) of the period after moments `s`.
    fn at(&self, s: &Mat2, j: usize) -> f64 {
        let (phi, q) = self.phases[j - 1];
        self.weight * add(&sandwich(&phi, s), &q)[0][0]
    }
}

/// Predicted time (s) at which ⟨γ_M⟩ first reaches [`MELTING_LINDEMANN`], or None.
/// `temperature` is k_BT of the initial thermal level; `bath` whether the bath keeps
/// injecting noise; `mass` the site mass.
pub fn melting_time(
    modes: &[ModeInfo],
    results: &[FloquetResult],
    drive: &Drive,
    temperature: f64,
    bath: bool,
    mass: f64,
) -> Option<f64> {
    let max_w2 = modes.iter().fold(0.0f64, |m, k| m.max(k.omega * k.omega));
    let zero = |m: &ModeInfo| m.omega * m.omega <= crate::modes::ZERO_TOL * max_w2;
    let noise = if bath {
        2.0 * drive.gamma * temperature / mass
    } else {
        0.0
    };
    let thermal = |m: &ModeInfo| temperature / (mass * m.omega * m.omega);
    let mut background = 0.0;
    let mut stable_initial = 0.0;
    let mut growers = Vec::new();
    for (m, r) in modes.iter().zip(results) {
        if zero(m) || m.weight == 0.0 {
            continue;
        }
        if r.unstable {
            let sigma0 = [[m.x0 * m.x0 + thermal(m), 0.0], [0.0, temperature / mass]];
            growers.push(Grower {
                weight: m.weight,
                phases: Vec::new(),
                sigma0,
            });
        } else {
            background += m.weight * thermal(m);
            stable_initial += m.weight * m.x0 * m.x0;
        }
    }
    // Phase maps only for the distinct unstable frequencies.
    let mut cache: HashMap<u64, Vec<(Mat2, Mat2)>> = HashMap::new();
    for (g, (m, _)) in growers.iter_mut().zip(
        modes
            .iter()
            .zip(results)
            .filter(|(m, r)| !zero(m) && m.weight != 0.0 && r.unstable),
    ) {
        g.phases = cache
            .entry(m.omega.to_bits())
            .or_insert_with(|| phase_maps(&drive.hill(m.omega), noise))
            .clone();
    }
    let period = 2.0 * PI / drive.forcing.omega;
    let level = |n: u64, j: usize| -> f64 {
        background + growers.iter().map(|g| g.at(&g.after(n), j)).sum::<f64>()
    };
    let initial: f64 = background
        + stable_initial
        + growers
            .iter()
            .map(|g| g.weight * g.sigma0[0][0])
            .sum::<f64>();
    if initial >= MELTING_LINDEMANN {
        return Some(0.0);
    }
    if growers.is_empty() {
        return None;
    }
    let peak = |n: u64| (1..=PHASES).map(|j| level(n, j)).fold(0.0, f64::max);
    // Doubling to a period whose peak exceeds the value, then bisection on whole periods.
    let mut hi = 1u64;
    while peak(hi) < MELTING_LINDEMANN {
        if hi >= 1 << 40 {
            return None;
        }
        hi *= 2;
    }
    let mut lo = 0u64;
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if peak(mid) >= MELTING_LINDEMANN {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    // The crossing lies within the period ending at phase PHASES of `lo` … of `hi`:
    // scan the phases of period `lo` (moments after `lo` periods), interpolate linearly.
    let n = if peak(lo) >= MELTING_LINDEMANN {
        lo
    } else {
        hi
    };
    let start = if n == 0 {
        initial
    } else {
        level(n - 1, PHASES)
    };
    let mut prev = (0.0, start);
    for j in 1..=PHASES {
        let value = level(n, j);
        let tau = j as f64 / PHASES as f64;
        if value >= MELTING_LINDEMANN {
            let f = (MELTING_LINDEMANN - prev.1) / (value - prev.1);
            return Some((n as f64 + prev.0 + f * (tau - prev.0)) * period);
        }
        prev = (tau, value);
    }
    Some((n as f64 + 1.0) * period)
}
