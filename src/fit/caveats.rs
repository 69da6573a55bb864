//! What a fit should be read with: the record checked against what the lattice model
//! assumes — sites displaced by less than a lattice constant, a strobe fast enough for
//! the fastest mode, the declared boundary, thermal fluctuations, a plausible k2/k1.
//! Each failed check is one sentence for fit.json's `caveats` and the command line.
//! (A record that cannot be a lattice's at all — displacements beyond half the lattice,
//! the sign of wrapped periodic coordinates — is refused before any fit runs.)

use super::{FitReport, SpringFit};
use crate::io::sig;
use crate::lattice::Boundary;
use crate::lattice::{Lattice, Springs};
use crate::trajectory::Trajectory;

/// Fraction of site-frames displaced by more than a/2 (each then nearer another site than
/// its own) above which the record is not read as a harmonic crystal's.
pub const MAX_FAR_FRACTION: f64 = 0.01;

/// χ²/dof of the f_BZ fit above which the (1,1)_T points do not follow the sine law
/// (p < 1e-4 for 16 points).
pub const MAX_SINE_CHI2_DOF: f64 = 3.0;

/// Fewest modes behind a k2/k1 that is read without a caveat.
pub const FEW_MODES: usize = 12;

/// The ratio of the opposite edges' relative displacement variance to that of
/// neighbouring sites, ⟨|u(0, y) − u(n−1, y)|²⟩ / ⟨|u_i − u_j|²⟩ over nearest-neighbour
/// pairs (both axes): about 1 when the edges are neighbours (a periodic lattice), well
/// above it when they are n − 1 sites apart. None below 4 x 4 sites or without motion.
pub fn edge_ratio(traj: &Trajectory) -> Option<f64> {
    let n = traj.size;
    if n < 4 || traj.samples() == 0 {
        return None;
    }
    let (mut edge, mut edges, mut near, mut nears) = (0.0, 0usize, 0.0, 0usize);
    let d2 = |u: &[f64], i: usize, j: usize| {
        (u[2 * i] - u[2 * j]).powi(2) + (u[2 * i + 1] - u[2 * j + 1]).powi(2)
    };
    for k in 0..traj.samples() {
        let u = traj.sample(k);
        for a in 0..n {
            // Opposite edges along x (ix = 0 and n − 1) and along y.
            edge += d2(u, a, (n - 1) * n + a) + d2(u, a * n, a * n + n - 1);
            edges += 2;
            for b in 0..n - 1 {
                near += d2(u, b * n + a, (b + 1) * n + a) + d2(u, a * n + b, a * n + b + 1);
                nears += 2;
            }
        }
    }
    let (edge, near) = (edge / edges as f64, near / nears as f64);
    (near > 0.0).then_some(edge / near)
}

/// The caveats of a record's fits: `fit` the (1,1)_T fit (periodic records), `springs`
/// the joint fit of both ratios, when they ran.
pub fn caveats(
    traj: &Trajectory,
    fit: Option<&FitReport>,
    springs: Option<&SpringFit>,
) -> Vec<String> {
    let mut out = Vec::new();
    let values = traj.displacements.len() / 2;
    if values > 0 {
        let far = traj
            .displacements
            .chunks_exact(2)
            .filter(|u| u[0].hypot(u[1]) > 0.5)
            .count();
        let fraction = far as f64 / values as f64;
        if fraction > MAX_FAR_FRACTION {
            out.push(format!(
                "{}% of site-frames are displaced by more than a/2 (nearer another site than their own): the lattice is melted or the displacements are not measured from their sites, and a harmonic fit does not describe it",
                sig(100.0 * fraction, 2)
            ));
        }
    }
    if let Some(r) = edge_ratio(traj) {
        // Periodic edges are neighbours (ratio ≈ 1); open ones are n − 1 sites apart.
        if traj.boundary != Boundary::Periodic && r < 1.5 {
            out.push(format!(
                "the opposite edges move together as neighbours do (their relative motion is {} of a bond's): the record looks periodic, but meta.json says boundary = {}",
                sig(r, 2),
                traj.boundary
            ));
        } else if traj.boundary == Boundary::Periodic && r > 3.0 {
            out.push(format!(
                "the opposite edges do not move as neighbours (their relative motion is {}x a bond's): the record looks open, but meta.json says boundary = periodic",
                sig(r, 2)
            ));
        }
    }
    let nyquist = 0.5 * traj.sample_hz;
    let f_max = match springs {
        Some(s) if s.k1_over_m.value.is_finite() && s.k1_over_m.value > 0.0 => {
            let lattice = Lattice {
                springs: Springs {
                    k1: s.k1_over_m.value,
                    k2: s.k2_over_m.map_or(0.0, |e| e.value.max(0.0)),
                    quartic: 0.0,
                },
                ..Lattice::geometry(traj.size, 1.0, Boundary::Periodic)
            };
            Some(crate::dynamics::max_bloch_omega(&lattice) / (2.0 * std::f64::consts::PI))
        }
        _ => fit.map(|r| r.f_bz.value).filter(|f| f.is_finite()),
    };
    // Aliasing folds a mode above Nyquist back below it, so the fitted lattice alone
    // cannot show it: also a measured mode near Nyquist, or a (1,1)_T branch that falls
    // with k where the sine rises (the fold), names an under-sampled record.
    let measured = fit
        .iter()
        .flat_map(|r| r.points.iter().map(|p| p.frequency_hz))
        .chain(
            springs
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.frequency_hz)),
        )
        .fold(0.0, f64::max);
    let folds = fit.is_some_and(|r| {
        r.points.windows(2).any(|w| {
            w[1].k_index > w[0].k_index
                && w[0].frequency_hz - w[1].frequency_hz
                    > 3.0 * w[0].frequency_stderr_hz.hypot(w[1].frequency_stderr_hz)
        })
    });
    let why = if let Some(f) = f_max.filter(|&f| f > nyquist) {
        Some(format!(
            "the fastest mode of the fitted lattice ({} Hz) lies above",
            sig(f, 4)
        ))
    } else if folds {
        Some("the (1,1)_T frequencies fall with k where f_BZ |sin(k a/(2√2))| rises, as a branch folded at".to_string())
    } else if measured > 0.9 * nyquist {
        Some(format!(
            "modes are measured up to {} Hz, within 10 % of",
            sig(measured, 4)
        ))
    } else {
        None
    };
    if let Some(why) = why {
        out.push(format!(
            "under-sampled: {why} the Nyquist frequency ({} Hz at {} Hz sampling), so faster modes alias onto slower ones: strobe faster",
            sig(nyquist, 4),
            sig(traj.sample_hz, 4)
        ));
    }
    if let Some(r) = fit {
        if r.f_bz.chi2_dof > MAX_SINE_CHI2_DOF {
            out.push(format!(
                "the (1,1)_T frequencies scatter about f_BZ |sin(k a/(2√2))| by χ²/dof = {} > {MAX_SINE_CHI2_DOF}: the fluctuations are not a thermal lattice's (driven, or a coloured bath), the branch is not the model's sine, or the points' errors are too small",
                sig(r.f_bz.chi2_dof, 3)
            ));
        }
        if !r.f_bz_equipartition.value.is_finite() {
            out.push("no equipartition estimate of f_BZ could be formed: the spectral fit has no independent check".into());
        }
        if r.disagree {
            out.push(format!(
                "the spectral f_BZ ({} ± {} Hz) and the equipartition one ({} ± {} Hz) differ by more than 3 combined standard errors: the fluctuations may not be thermal",
                sig(r.f_bz.value, 5),
                sig(r.f_bz.stderr, 2),
                sig(r.f_bz_equipartition.value, 5),
                sig(r.f_bz_equipartition.stderr, 2)
            ));
        }
    }
    if let Some(s) = springs {
        if s.equipartition.is_none() {
            out.push("no equipartition estimate of the spring ratios could be formed: the joint fit has no independent check".into());
        }
        if s.disagree {
            out.push("the spectral and equipartition spring ratios differ by more than 3 combined standard errors: the fluctuations may not be thermal".into());
        }
        if let Some(q) = s.ratio {
            let used = s.points.len() - s.set_aside.len();
            if q.value > 1.0 {
                out.push(format!(
                    "k2/k1 = {} > 1: next-nearest springs stiffer than the nearest ones are unlike a pattern's lattice; check the sites' spacing and the boundary",
                    sig(q.value, 3)
                ));
            }
            if used < FEW_MODES {
                out.push(format!(
                    "k2/k1 rests on only {used} modes (fewer than {FEW_MODES}): a longer record or a larger lattice resolves more"
                ));
            }
        }
    }
    out
}
