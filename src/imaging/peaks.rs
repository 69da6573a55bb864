//! Peak finding and sub-pixel localization in one frame.
//!
//! 1. Band-pass: Gaussian smoothing (σ = 1 px) minus a box-mean background over
//!    (4r+1)² px, r the fit radius;
//! 2. candidates: pixels that are the maximum of their (2s+1)² neighbourhood (s the
//!    minimum separation) and exceed `threshold` × the largest filtered value;
//! 3. localization: least-squares fit of A exp(−|x − x₀|²/2σ²) + B to the raw pixels of
//!    the (2r+1)² window (Levenberg–Marquardt, ≤ 30 iterations). A symmetric model fitted
//!    to all pixels of the blob has no preference for pixel centres, so there is no
//!    pixel locking (unlike a centroid of thresholded pixels). The per-peak error is
//!    √(σ_res² ((JᵀJ)⁻¹_xx + (JᵀJ)⁻¹_yy)/2), σ_res² the residual variance.

use super::Frame;

/// One localized peak.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// x (column) in px.
    pub x: f64,
    /// y (row) in px.
    pub y: f64,
    /// Fitted amplitude above the local background.
    pub amplitude: f64,
    /// Fitted Gaussian width σ in px.
    pub sigma: f64,
    /// Estimated 1σ localization error per coordinate, px.
    pub error: f64,
}

/// Peak finding parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakParams {
    /// Fit window half-width r in px.
    pub radius: usize,
    /// Minimum separation of two peaks in px.
    pub separation: usize,
    /// Candidates must exceed this fraction of the largest band-passed value.
    pub threshold: f64,
}

impl PeakParams {
    /// Parameters for blobs spaced `spacing_px` apart: r ≈ spacing/3, separation ≈ spacing/2.
    pub fn for_spacing(spacing_px: f64) -> PeakParams {
        PeakParams {
            radius: ((spacing_px / 3.0).round() as usize).clamp(2, 20),
            separation: ((spacing_px / 2.0).floor() as usize).clamp(1, 40),
            threshold: 0.25,
        }
    }
}

/// Separable 1D pass: out[i] = Σ_k w[k] in[i + k − h] with clamped edges, along rows
/// (`horizontal`) or columns.
fn convolve(src: &[f64], w: usize, h: usize, kernel: &[f64], horizontal: bool) -> Vec<f64> {
    let half = kernel.len() / 2;
    let mut out = vec![0.0; src.len()];
    for r in 0..h {
        for c in 0..w {
            let mut s = 0.0;
            for (k, wk) in kernel.iter().enumerate() {
                let (rr, cc) = if horizontal {
                    (r, (c + k).saturating_sub(half).min(w - 1))
                } else {
                    ((r + k).saturating_sub(half).min(h - 1), c)
                };
                s += wk * src[rr * w + cc];
            }
            out[r * w + c] = s;
        }
    }
    out
}

/// Box mean of half-width `b` along rows or columns by running sums, edges clamped.
fn box_mean(src: &[f64], w: usize, h: usize, b: usize, horizontal: bool) -> Vec<f64> {
    let (len, lines) = if horizontal { (w, h) } else { (h, w) };
    let at = |line: usize, i: usize| {
        if horizontal {
            line * w + i
        } else {
            i * w + line
        }
    };
    let mut out = vec![0.0; src.len()];
    let norm = 1.0 / (2 * b + 1) as f64;
    for line in 0..lines {
        let get = |i: isize| src[at(line, i.clamp(0, len as isize - 1) as usize)];
        let mut sum: f64 = (-(b as isize)..=b as isize).map(get).sum();
        for i in 0..len {
            out[at(line, i)] = sum * norm;
            sum += get(i as isize + b as isize + 1) - get(i as isize - b as isize);
        }
    }
    out
}

/// Running maximum of half-width `s` along rows or columns (edges clamped).
fn max_filter(src: &[f64], w: usize, h: usize, s: usize, horizontal: bool) -> Vec<f64> {
    let (len, lines) = if horizontal { (w, h) } else { (h, w) };
    let at = |line: usize, i: usize| {
        if horizontal {
            line * w + i
        } else {
            i * w + line
        }
    };
    let mut out = vec![0.0; src.len()];
    for line in 0..lines {
        for i in 0..len {
            let (lo, hi) = (i.saturating_sub(s), (i + s).min(len - 1));
            out[at(line, i)] = (lo..=hi)
                .map(|j| src[at(line, j)])
                .fold(f64::NEG_INFINITY, f64::max);
        }
    }
    out
}

/// The band-passed frame (smoothing minus background).
pub fn band_pass(frame: &Frame, radius: usize) -> Vec<f64> {
    let (w, h) = (frame.width, frame.height);
    let g: Vec<f64> = (-3..=3)
        .map(|i: i32| (-(i * i) as f64 / 2.0).exp())
        .collect();
    let norm: f64 = g.iter().sum();
    let g: Vec<f64> = g.iter().map(|x| x / norm).collect();
    let smooth = convolve(&convolve(&frame.pixels, w, h, &g, true), w, h, &g, false);
    let b = 2 * radius;
    let background = box_mean(&box_mean(&frame.pixels, w, h, b, true), w, h, b, false);
    smooth
        .iter()
        .zip(&background)
        .map(|(s, b)| (s - b).max(0.0))
        .collect()
}

/// Find and localize the peaks of a frame (edges clamped: a blob cut by the frame's
/// edge is not localized).
pub fn find_peaks(frame: &Frame, p: &PeakParams) -> Vec<Peak> {
    let (w, h) = (frame.width, frame.height);
    if w == 0 || h == 0 {
        return Vec::new();
    }
    let f = band_pass(frame, p.radius);
    let h_win = (p.separation / 2).max(1);
    let dilated = max_filter(&max_filter(&f, w, h, h_win, true), w, h, h_win, false);
    let accepted = candidates(&f, &dilated, w, h, p, false);
    accepted
        .into_iter()
        .filter_map(|(r, c)| localize(frame, c, r, p.radius))
        .collect()
}

/// Find and localize the peaks of a periodic frame — one whose right edge continues at
/// its left and whose bottom continues at its top (a periodic box's camera): every
/// filter, the separation of two peaks and each localization window wrap around, so a
/// blob cut by an edge is found once, whole. Positions are in [0, w) x [0, h).
///
/// Implementation: the frame padded on every side by a margin m of its own periodic
/// continuation, m = ⌊s/2⌋ + 2r + 4 px (reach of the band-pass, 2r, plus the maximum
/// window, plus slack), is filtered as a plain frame; inside the original frame the
/// padded filters are then those of the periodic frame exactly.
pub fn find_peaks_periodic(frame: &Frame, p: &PeakParams) -> Vec<Peak> {
    let (w, h) = (frame.width, frame.height);
    if w == 0 || h == 0 {
        return Vec::new();
    }
    let h_win = (p.separation / 2).max(1);
    let m = h_win + 2 * p.radius + 4;
    let (pw, ph) = (w + 2 * m, h + 2 * m);
    let wrap = |i: usize, n: usize| (i as isize - m as isize).rem_euclid(n as isize) as usize;
    let padded = Frame {
        width: pw,
        height: ph,
        pixels: (0..ph)
            .flat_map(|r| (0..pw).map(move |c| (r, c)))
            .map(|(r, c)| frame.at(wrap(r, h), wrap(c, w)))
            .collect(),
    };
    let fp = band_pass(&padded, p.radius);
    let dp = max_filter(&max_filter(&fp, pw, ph, h_win, true), pw, ph, h_win, false);
    let inner = |src: &[f64]| -> Vec<f64> {
        (0..h)
            .flat_map(|r| (0..w).map(move |c| (r, c)))
            .map(|(r, c)| src[(r + m) * pw + c + m])
            .collect()
    };
    let accepted = candidates(&inner(&fp), &inner(&dp), w, h, p, true);
    accepted
        .into_iter()
        .filter_map(|(r, c)| localize(&padded, c + m, r + m, p.radius))
        .map(|pk| Peak {
            x: (pk.x - m as f64).rem_euclid(w as f64),
            y: (pk.y - m as f64).rem_euclid(h as f64),
            ..pk
        })
        .collect()
}

/// The accepted peak pixels (row, column), in row-major order, of a band-passed frame
/// `f` and its dilation: local maxima above `threshold` x the largest value, then the
/// strongest candidate wins within `separation` px (Euclidean; by the minimum image
/// when `periodic`) — a square window alone would also suppress diagonal neighbours at
/// separation·√2.
fn candidates(
    f: &[f64],
    dilated: &[f64],
    w: usize,
    h: usize,
    p: &PeakParams,
    periodic: bool,
) -> Vec<(usize, usize)> {
    let max = f.iter().copied().fold(0.0, f64::max);
    if max <= 0.0 {
        return Vec::new();
    }
    let thr = p.threshold * max;
    let mut cands: Vec<(f64, usize, usize)> = Vec::new();
    for r in 0..h {
        for c in 0..w {
            let v = f[r * w + c];
            if v >= thr && v >= dilated[r * w + c] {
                cands.push((v, r, c));
            }
        }
    }
    cands.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let cell = p.separation.max(1);
    // Periodic: whole cells of at least `cell` px tile each side, so the neighbours of a
    // cell (across the seam too) hold every candidate within `separation`.
    let (ncr, ncc) = ((h / cell).max(1), (w / cell).max(1));
    let cell_of = |r: usize, c: usize| {
        if periodic {
            (r * ncr / h, c * ncc / w)
        } else {
            (r / cell, c / cell)
        }
    };
    let near_cells = |g: usize, n: usize| -> Vec<usize> {
        if periodic {
            let mut v: Vec<usize> = [n - 1, 0, 1].iter().map(|d| (g + d) % n).collect();
            v.sort_unstable();
            v.dedup();
            v
        } else {
            (g.saturating_sub(1)..=g + 1).collect()
        }
    };
    let delta = |a: usize, b: usize, n: usize| {
        let d = a as isize - b as isize;
        if periodic {
            let n = n as isize;
            d - n * ((2 * d + n).div_euclid(2 * n))
        } else {
            d
        }
    };
    let mut grid: std::collections::HashMap<(usize, usize), Vec<(usize, usize)>> =
        std::collections::HashMap::new();
    let sep2 = (p.separation * p.separation) as isize;
    let mut accepted: Vec<(usize, usize)> = Vec::new();
    for &(_, r, c) in &cands {
        let (gr, gc) = cell_of(r, c);
        let near = near_cells(gr, ncr).into_iter().any(|a| {
            near_cells(gc, ncc).into_iter().any(|b| {
                grid.get(&(a, b)).is_some_and(|list| {
                    list.iter().any(|&(rr, cc)| {
                        let (dr, dc) = (delta(rr, r, h), delta(cc, c, w));
                        dr * dr + dc * dc < sep2
                    })
                })
            })
        });
        if !near {
            grid.entry((gr, gc)).or_default().push((r, c));
            accepted.push((r, c));
        }
    }
    accepted.sort_unstable();
    accepted
}

/// Gaussian fit around pixel (c, r) over a window of half-width `radius` (damped
/// Gauss–Newton, one pass over the window per iteration; start from a parabolic fit of
/// the log-intensities of the 3 x 3 neighbourhood).
pub fn localize(frame: &Frame, c: usize, r: usize, radius: usize) -> Option<Peak> {
    let (w, h) = (frame.width, frame.height);
    let (c0, c1) = (c.saturating_sub(radius), (c + radius).min(w - 1));
    let (r0, r1) = (r.saturating_sub(radius), (r + radius).min(h - 1));
    let px: Vec<(f64, f64, f64)> = (r0..=r1)
        .flat_map(|rr| (c0..=c1).map(move |cc| (cc as f64, rr as f64)))
        .map(|(x, y)| (x, y, frame.at(y as usize, x as usize)))
        .collect();
    if px.len() < 9 || c == 0 || r == 0 || c + 1 >= w || r + 1 >= h {
        return None;
    }
    let bg = px.iter().map(|p| p.2).fold(f64::INFINITY, f64::min);
    let lg = |rr: usize, cc: usize| (frame.at(rr, cc) - bg).max(1e-12).ln();
    let parab = |m: f64, z: f64, p: f64| {
        let d = m - 2.0 * z + p;
        if d < 0.0 {
            (0.5 * (m - p) / d).clamp(-0.5, 0.5)
        } else {
            0.0
        }
    };
    let dx = parab(lg(r, c - 1), lg(r, c), lg(r, c + 1));
    let dy = parab(lg(r - 1, c), lg(r, c), lg(r + 1, c));
    let curv = (2.0 * lg(r, c) - lg(r, c - 1) - lg(r, c + 1)).max(0.05);
    let mut th = [
        frame.at(r, c) - bg,
        c as f64 + dx,
        r as f64 + dy,
        (1.0 / curv).sqrt().clamp(0.3, radius as f64),
        bg,
    ];
    // One pass: cost, JᵀJ (upper triangle) and Jᵀr at θ.
    let pass = |th: &[f64; 5]| -> (f64, [[f64; 5]; 5], [f64; 5]) {
        let (mut cost, mut jtj, mut jtr) = (0.0, [[0.0; 5]; 5], [0.0; 5]);
        let s2 = th[3] * th[3];
        for &(x, y, v) in &px {
            let (ex, ey) = (x - th[1], y - th[2]);
            let rr2 = ex * ex + ey * ey;
            let e = (-rr2 / (2.0 * s2)).exp();
            let g = th[0] * e;
            let res = v - g - th[4];
            let j = [e, g * ex / s2, g * ey / s2, g * rr2 / (s2 * th[3]), 1.0];
            cost += res * res;
            for a in 0..5 {
                jtr[a] += j[a] * res;
                for b in a..5 {
                    jtj[a][b] += j[a] * j[b];
                }
            }
        }
        (cost, jtj, jtr)
    };
    let solve = |jtj: &[[f64; 5]; 5], jtr: &[f64; 5], lambda: f64| {
        let m = nalgebra::Matrix5::from_fn(|a, b| if a <= b { jtj[a][b] } else { jtj[b][a] } * if a == b { 1.0 + lambda } else { 1.0 });
        m.lu().solve(&nalgebra::Vector5::from_column_slice(jtr))
    };
    let (mut cost, mut jtj, mut jtr) = pass(&th);
    let mut lambda = 1e-4;
    for _ in 0..40 {
        let step = solve(&jtj, &jtr, lambda)?;
        let trial: [f64; 5] = std::array::from_fn(|a| th[a] + step[a]);
        if trial[3] <= 0.2 {
            lambda *= 10.0;
            continue;
        }
        let (c_trial, j2, r2) = pass(&trial);
        if c_trial < cost {
            let converged = step[1].abs() < 1e-5 && step[2].abs() < 1e-5;
            (th, cost, jtj, jtr) = (trial, c_trial, j2, r2);
            lambda = (lambda * 0.3).max(1e-9);
            if converged {
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e8 {
                break;
            }
        }
    }
    if th[0] <= 0.0
        || (th[1] - c as f64).abs() > radius as f64
        || (th[2] - r as f64).abs() > radius as f64
        || th[3] > 2.0 * radius as f64
    {
        return None;
    }
    // Error estimate from the residual variance and (JᵀJ)⁻¹ at the optimum.
    let full = nalgebra::Matrix5::from_fn(|a, b| if a <= b { jtj[a][b] } else { jtj[b][a] });
    let cov = full.try_inverse()?;
    let var = cost / (px.len() as f64 - 5.0).max(1.0);
    let error = (var * 0.5 * (cov[(1, 1)] + cov[(2, 2)])).max(0.0).sqrt();
    Some(Peak {
        x: th[1],
        y: th[2],
        amplitude: th[0],
        sigma: th[3],
        error,
    })
}
