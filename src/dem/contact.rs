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
//! k_t = 2k_n/7 and γ_t = γ_n/2 (LAMMPS's defaults). γ_n follows from the restitution e
//! at the reference effective mass: γ_n = 2|ln e|√(k_n/m_eff)/√(π² + ln² e).

use std::f64::consts::PI;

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
}

impl Law {
    /// The law with restitution `e` for a collision of effective mass `meff`.
    pub fn from_restitution(kn: f64, e: f64, meff: f64, mu: f64) -> Law {
        let l = e.max(1e-12).ln().abs();
        let gamma_n = 2.0 * l * (kn / meff).sqrt() / (PI * PI + l * l).sqrt();
        Law {
            kn,
            kt: 2.0 / 7.0 * kn,
            gamma_n,
            gamma_t: 0.5 * gamma_n,
            mu,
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

/// The force on i and the tangential force of one contact; updates the history ξ.
#[inline(always)]
pub fn force(law: &Law, touch: &Touch, xi: &mut [f64; 3], dt: f64) -> ([f64; 3], [f64; 3]) {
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
    let fn_mag = scale * (law.kn * delta - meff * law.gamma_n * vn);
    for c in 0..3 {
        xi[c] += vt[c] * dt;
    }
    let xn = dot(*xi, n);
    for c in 0..3 {
        xi[c] -= xn * n[c];
    }
    let kt = scale * law.kt;
    let gt = scale * meff * law.gamma_t;
    let mut ft = [
        -(kt * xi[0] + gt * vt[0]),
        -(kt * xi[1] + gt * vt[1]),
        -(kt * xi[2] + gt * vt[2]),
    ];
    let fs = dot(ft, ft).sqrt();
    let cap = law.mu * fn_mag.abs();
    if fs > cap {
        if dot(*xi, *xi) > 0.0 {
            let r = cap / fs;
            for c in 0..3 {
                xi[c] = r * (xi[c] + gt * vt[c] / kt) - gt * vt[c] / kt;
                ft[c] *= r;
            }
        } else {
            ft = [0.0; 3];
        }
    }
    (
        [
            fn_mag * n[0] + ft[0],
            fn_mag * n[1] + ft[1],
            fn_mag * n[2] + ft[2],
        ],
        ft,
    )
}
