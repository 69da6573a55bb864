//! Contact laws: linear spring-dashpot (or Hertzian) normal force and the
//! Cundall–Strack tangential spring with Coulomb cap, in the exact form of LAMMPS's
//! `gran/hooke/history` (and `fix wall/gran hooke/history` for flat walls), so that a
//! deck exported by [`super::lammps`] runs the same physics.
//!
//! For an overlap δ = r_i + r_j − |x_i − x_j| > 0 along the unit normal n (from j to i),
//! relative surface velocity v = v_i − v_j + n × (r_i ω_i + r_j ω_j):
//!
//! - normal force on i: F_n = (k_n δ − m_eff γ_n v·n) n (no clamp, as LAMMPS);
//! - tangential: ξ += v_t Δt, ξ ← ξ − (ξ·n) n, F_t = −k_t ξ − m_eff γ_t v_t, and if
//!   |F_t| > μ|F_n| it is scaled to μ|F_n| with ξ reset consistently;
//! - torque on i: −r_i n × F_t; on j: −r_j n × F_t.
//!
//! k_t = 2k_n/7 (LAMMPS's default; any ratio k_t/k_n may be set) and γ_t = γ_n/2. γ_n
//! follows from the restitution e at the reference effective mass: for the continuous
//! equation γ_n = 2|ln e|√(k_n/m_eff)/√(π² + ln² e) ([`damping_rate`]); for the step the
//! engine takes, the rate at which its velocity Verlet gives e ([`damping_rate_at`]),
//! so that the restitution stays on the law at steps of a few per contact.
//!
//! The restitution is either constant or Bizon et al.'s (PRL 80, 57, 1998)
//! velocity-dependent law e(v_n) = 1 − B (v_n/√(g d))^(3/4) for v_n < √(g d) and
//! e₀ = 1 − B above, v_n the normal approach speed. A soft-sphere contact gets it to
//! first order by fixing its γ_n from the approach speed of its first step of overlap,
//! kept in the contact's history until the contact opens again.

use std::f64::consts::PI;

/// The normal contact model, shared by the grain–grain and grain–plate laws: the scene's
/// `dem.grains.contact`, the run's [`super::Params::contact`], a checkpoint's record and
/// the LAMMPS pair style all read this one value.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ContactModel {
    /// Linear spring-dashpot (LAMMPS `gran/hooke/history`).
    #[default]
    Hooke,
    /// Hertzian: spring and dashpot scaled by √(δ/d) (LAMMPS `gran/hertz/history`).
    Hertz,
}

impl std::fmt::Display for ContactModel {
    /// The scene's and the checkpoint's name: "hooke" or "hertz".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ContactModel::Hooke => "hooke",
            ContactModel::Hertz => "hertz",
        })
    }
}

impl ContactModel {
    /// The factor on spring and dashpot of a contact whose overlap times effective
    /// radius is `delta_r` = δ r_eff (d²): √(δ r_eff) for Hertz, 1 for Hooke.
    #[inline(always)]
    pub fn scale(self, delta_r: f64) -> f64 {
        match self {
            ContactModel::Hooke => 1.0,
            ContactModel::Hertz => delta_r.sqrt(),
        }
    }
}

/// A contact's memory: the tangential spring's stretch ξ (components 0..3) and, under
/// Bizon's law, the normal damping rate γ_n fixed when the contact closed (component 3;
/// 0 while the grains do not touch, > 0 once they do). All zero for a new pair.
pub type History = [f64; 4];

/// How the normal restitution is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Restitution {
    /// One e for every collision: γ_n is the law's.
    Constant,
    /// Bizon's e(v_n) = 1 − B min(v_n/√(g d), 1)^(3/4), γ_n from it at the reference
    /// effective mass `meff`, fixed when a contact closes.
    Bizon {
        /// The slope B (e₀ = 1 − B at and above √(g d)).
        slope: f64,
        /// Reference effective mass of the law's γ_n.
        meff: f64,
    },
}

/// Bizon's restitution at normal approach speed `vn` (in √(g d)):
/// e = 1 − B min(v_n, 1)^(3/4).
pub fn bizon_restitution(slope: f64, vn: f64) -> f64 {
    1.0 - slope * vn.clamp(0.0, 1.0).powf(0.75)
}

/// The normal damping rate of a linear spring k_n that gives restitution `e` for a
/// collision of effective mass `meff`: γ_n = 2|ln e|√(k_n/m_eff)/√(π² + ln² e).
pub fn damping_rate(kn: f64, e: f64, meff: f64) -> f64 {
    let l = e.max(1e-12).ln().abs();
    2.0 * l * (kn / meff).sqrt() / (PI * PI + l * l).sqrt()
}

/// The normal damping rate at which a linear contact k_n of effective mass `meff`,
/// integrated by this engine's velocity Verlet at step `dt` (half kick, drift, force at
/// the half-step velocity, half kick: LAMMPS's `nve/sphere`), rebounds with restitution
/// `e` (0 < e ≤ 1); `dt` = 0 gives the continuous [`damping_rate`].
///
/// In contact, one step maps (δ, v_½) by M = [[1, Δt], [−ω₀²Δt, 1 − γΔt − ω₀²Δt²]]
/// (ω₀² = k_n/m_eff), so det M = 1 − γΔt and the overlap runs as ρ^k sin kθ with
/// ρ = √(1 − γΔt), cos θ = (2 − γΔt − ω₀²Δt²)/(2ρ): a collision lasts π/θ steps and
/// returns e = ρ^(π/θ). That is solved for γ by Newton's method from the continuous rate
/// (its Δt² correction makes it converge in two or three iterations; five are taken, the
/// same for every call, so the rate is a fixed function of its inputs). The entry and
/// exit of a contact between steps spread single collisions about this e; over the
/// phase of the contact relative to the steps their mean is e (`tests/dem/step.rs`).
pub fn damping_rate_at(kn: f64, e: f64, meff: f64, dt: f64) -> f64 {
    let g0 = damping_rate(kn, e, meff);
    if dt == 0.0 || e >= 1.0 {
        return g0;
    }
    let w2dt2 = kn / meff * dt * dt;
    // ln e of the discrete map at rate γ: (π/θ) ln ρ.
    let log_e = |g: f64| {
        let u = (1.0 - g * dt).max(f64::MIN_POSITIVE);
        let c = ((1.0 + u - w2dt2) / (2.0 * u.sqrt())).clamp(-1.0, 1.0);
        let theta = c.acos().max(f64::MIN_POSITIVE);
        0.5 * PI / theta * u.ln()
    };
    let target = e.max(1e-12).ln();
    let mut g = g0;
    for _ in 0..5 {
        let h = 1e-6 * g.max(1e-12);
        let (f, f1) = (log_e(g) - target, log_e(g + h) - target);
        let slope = (f1 - f) / h;
        if !(slope.is_finite() && slope != 0.0) {
            break;
        }
        let next = g - f / slope;
        if !(next.is_finite() && next > 0.0 && next * dt < 1.0) {
            break;
        }
        g = next;
    }
    g
}

/// One contact law (grain–grain or grain–wall).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Law {
    /// Normal stiffness k_n (m g/d).
    pub kn: f64,
    /// Tangential stiffness k_t.
    pub kt: f64,
    /// Normal damping rate γ_n (1/√(d/g)), force −m_eff γ_n v_n.
    pub gamma_n: f64,
    /// Tangential damping rate γ_t.
    pub gamma_t: f64,
    /// Coulomb friction coefficient μ.
    pub mu: f64,
    /// Constant restitution (γ_n above) or Bizon's.
    pub restitution: Restitution,
    /// The step to which γ_n is calibrated ([`damping_rate_at`]; 0: the continuous
    /// equation's [`damping_rate`]). Bizon's law calibrates each contact's rate to it.
    pub step: f64,
}

impl Law {
    /// The law with restitution `e` for a collision of effective mass `meff` (the
    /// continuous equation's γ_n; [`Law::at_step`] calibrates it to a step).
    pub fn from_restitution(kn: f64, e: f64, meff: f64, mu: f64) -> Law {
        Law::from_restitution_at(kn, e, meff, mu, 0.0)
    }

    /// The law with restitution `e` at effective mass `meff` for the step `dt`
    /// ([`damping_rate_at`]; 0: continuous).
    pub fn from_restitution_at(kn: f64, e: f64, meff: f64, mu: f64, dt: f64) -> Law {
        let gamma_n = damping_rate_at(kn, e, meff, dt);
        Law {
            kn,
            kt: 2.0 / 7.0 * kn,
            gamma_n,
            gamma_t: 0.5 * gamma_n,
            mu,
            restitution: Restitution::Constant,
            step: dt,
        }
    }

    /// Bizon's law with slope B at the reference effective mass `meff`; its constant
    /// γ_n, γ_t are those of e₀ = 1 − B (what a constant-e code such as LAMMPS runs).
    pub fn bizon(kn: f64, slope: f64, meff: f64, mu: f64) -> Law {
        Law {
            restitution: Restitution::Bizon { slope, meff },
            ..Law::from_restitution(kn, 1.0 - slope, meff, mu)
        }
    }

    /// The same law with its damping calibrated to the step `dt` (0: continuous): the
    /// restitution then holds at that step ([`damping_rate_at`]). The constant law's
    /// γ_n is recomputed from its e₀ at the reference mass `meff`.
    pub fn at_step(self, e: f64, meff: f64, dt: f64) -> Law {
        let gamma_n = damping_rate_at(self.kn, e, meff, dt);
        Law {
            gamma_n,
            gamma_t: 0.5 * gamma_n,
            step: dt,
            ..self
        }
    }

    /// The same law with k_t = `ratio` · k_n.
    pub fn with_tangential_ratio(self, ratio: f64) -> Law {
        Law {
            kt: ratio * self.kn,
            ..self
        }
    }
}

/// Dot product.
#[inline(always)]
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product.
#[inline(always)]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The geometry and kinematics of one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touch {
    /// Unit normal from j to i.
    pub n: [f64; 3],
    /// Overlap δ > 0.
    pub delta: f64,
    /// Relative surface velocity.
    pub vrel: [f64; 3],
    /// Effective mass m_i m_j/(m_i + m_j) (m_i for a wall).
    pub meff: f64,
    /// Multiplies k_n, k_t, γ_n, γ_t: 1 for Hooke, the Hertz factor
    /// √(δ r_i r_j/(r_i + r_j)) otherwise.
    pub scale: f64,
}

/// The force on i and the tangential force of one contact; updates its history.
#[inline(always)]
pub fn force(law: &Law, touch: &Touch, xi: &mut History, dt: f64) -> ([f64; 3], [f64; 3]) {
    let Touch {
        n,
        delta,
        vrel,
        meff,
        scale,
    } = *touch;
    let vn = dot(vrel, n);
    let vt = [
        vrel[0] - vn * n[0],
        vrel[1] - vn * n[1],
        vrel[2] - vn * n[2],
    ];
    let (gamma_n, gamma_t) = match law.restitution {
        Restitution::Constant => (law.gamma_n, law.gamma_t),
        Restitution::Bizon { slope, meff: mref } => {
            if xi[3] == 0.0 {
                // The first step of overlap: the approach speed is −v·n. A contact
                // closing at rest (e = 1) keeps the smallest positive rate as its mark.
                let e = bizon_restitution(slope, -vn);
                xi[3] = damping_rate_at(law.kn, e, mref, law.step).max(f64::MIN_POSITIVE);
            }
            (xi[3], 0.5 * xi[3])
        }
    };
    let fn_mag = scale * (law.kn * delta - meff * gamma_n * vn);
    let mut xs = [xi[0], xi[1], xi[2]];
    for c in 0..3 {
        xs[c] += vt[c] * dt;
    }
    let xn = dot(xs, n);
    for c in 0..3 {
        xs[c] -= xn * n[c];
    }
    let kt = scale * law.kt;
    let gt = scale * meff * gamma_t;
    let mut ft = [
        -(kt * xs[0] + gt * vt[0]),
        -(kt * xs[1] + gt * vt[1]),
        -(kt * xs[2] + gt * vt[2]),
    ];
    let fs = dot(ft, ft).sqrt();
    let cap = law.mu * fn_mag.abs();
    if fs > cap {
        if dot(xs, xs) > 0.0 {
            let r = cap / fs;
            for c in 0..3 {
                xs[c] = r * (xs[c] + gt * vt[c] / kt) - gt * vt[c] / kt;
                ft[c] *= r;
            }
        } else {
            ft = [0.0; 3];
        }
    }
    xi[..3].copy_from_slice(&xs);
    (
        [
            fn_mag * n[0] + ft[0],
            fn_mag * n[1] + ft[1],
            fn_mag * n[2] + ft[2],
        ],
        ft,
    )
}
