//! The dispersion relation of a scene's lattice: every normal mode, the (1,1)_T branch
//! in the paper's units (Fig. 2(a)), and both Bloch branches along Γ–X–M–Γ.
//!
//! Pure numerics: [`Dispersion::compute`] returns the tables; `crate::cli` writes them
//! (modes.csv, branch_11T.csv, dispersion.csv) and `crate::plot` draws them.

use crate::lattice::Boundary;
use crate::lattice::Lattice;
use crate::modes::{self, bloch, path, ModesError};

/// Which Bloch branch a path sample belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Branch {
    /// Polarization more nearly parallel to q.
    Longitudinal,
    /// Polarization more nearly perpendicular to q.
    Transverse,
}

impl Branch {
    /// "L" or "T", as written in dispersion.csv.
    pub fn label(self) -> &'static str {
        match self {
            Branch::Longitudinal => "L",
            Branch::Transverse => "T",
        }
    }
}

/// One Bloch branch sample on the path Γ–X–M–Γ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSample {
    /// Arc length along the path from Γ (inverse length units).
    pub position: f64,
    /// Wavevector (qx, qy).
    pub q: [f64; 2],
    /// Branch.
    pub branch: Branch,
    /// Frequency in Hz.
    pub frequency_hz: f64,
}

/// One (1,1)_T mode of the periodic lattice: k_j = j 4π/(√2 a n).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchPoint {
    /// j = 0..n/2, the wavenumber in the paper's unit 4π/(√2 a N).
    pub k_index: usize,
    /// k_j in inverse length units.
    pub k: f64,
    /// Frequency in Hz.
    pub frequency_hz: f64,
}

/// Everything `granlat dispersion` reports.
#[derive(Debug, Clone)]
pub struct Dispersion {
    /// The lattice.
    pub lattice: Lattice,
    /// All 2 n² mode frequencies of the finite lattice with its boundary, ascending (Hz).
    pub modes_hz: Vec<f64>,
    /// Zero modes among them (|ω²| ≤ ZERO_TOL ω²_max).
    pub zero_modes: usize,
    /// (1,1)_T branch j = 0..n/2 (periodic lattices only).
    pub branch_11t: Option<Vec<BranchPoint>>,
    /// Both Bloch branches along Γ–X–M–Γ (the bulk dispersion, any boundary).
    pub path: Vec<PathSample>,
    /// Physics warnings (soft branches, floppy modes).
    pub warnings: Vec<String>,
}

impl Dispersion {
    /// Compute the modes of `lattice` and its Bloch bands with `points_per_edge`
    /// samples on Γ–X (see [`path::gamma_x_m_gamma`]).
    pub fn compute(lattice: &Lattice, points_per_edge: usize) -> Result<Dispersion, ModesError> {
        let omega_sq = modes::lattice_omega_sq(lattice)?;
        let warnings = modes::warnings(lattice, Some(&omega_sq));
        let zero_modes = modes::count_zero_modes(&omega_sq);
        let modes_hz = omega_sq.iter().map(|&w| bloch::omega_sq_to_hz(w)).collect();
        let n = lattice.size;
        let branch_11t = (lattice.boundary == Boundary::Periodic).then(|| {
            (0..=n / 2)
                .map(|j| {
                    let k = path::k_11t(j, n, lattice.spacing);
                    BranchPoint {
                        k_index: j,
                        k,
                        frequency_hz: bloch::branch_11t_hz(lattice, k),
                    }
                })
                .collect()
        });
        let mut samples = Vec::new();
        for p in path::gamma_x_m_gamma(lattice.spacing, points_per_edge) {
            let m = bloch::modes_at(lattice, p.q);
            let f = m.frequencies_hz();
            let l = m.longitudinal(p.q);
            for (b, branch) in [(l, Branch::Longitudinal), (1 - l, Branch::Transverse)] {
                samples.push(PathSample {
                    position: p.position,
                    q: p.q,
                    branch,
                    frequency_hz: f[b],
                });
            }
        }
        Ok(Dispersion {
            lattice: lattice.clone(),
            modes_hz,
            zero_modes,
            branch_11t,
            path: samples,
            warnings,
        })
    }

    /// Closed-form frequencies at the zone corners (Hz): X upper √((k1+k2)/m)/π,
    /// X lower √(k2/m)/π, and M (both branches) √(k1/m)/π = f_BZ.
    pub fn corner_frequencies_hz(&self) -> CornerFrequencies {
        let l = &self.lattice;
        let pi = std::f64::consts::PI;
        CornerFrequencies {
            x_upper: ((l.springs.k1 + l.springs.k2) / l.mass).sqrt() / pi,
            x_lower: (l.springs.k2 / l.mass).sqrt() / pi,
            m: (l.springs.k1 / l.mass).sqrt() / pi,
        }
    }
}

/// Closed-form frequencies at the X and M points, Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CornerFrequencies {
    /// X point, (1,0)_L: √((k1+k2)/m)/π.
    pub x_upper: f64,
    /// X point, (1,0)_T: √(k2/m)/π.
    pub x_lower: f64,
    /// M point, both branches: √(k1/m)/π = f_BZ.
    pub m: f64,
}
