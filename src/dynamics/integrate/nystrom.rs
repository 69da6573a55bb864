//! `dop853_nystrom`: DOP853 in Nyström form on the lattice with its damping transformed
//! away step by step.
//!
//! Within a step from x the substitution w(τ) = e^{qτ} u(x + τ), q = γ/2, turns
//! `ü = a(u, t) − γ u̇` into a second-order system without a first derivative,
//!
//! ```text
//! ẅ = g(τ, w) = e^{qτ} [a(e^{−qτ} w, x + τ) + q² e^{−qτ} w],   w(0) = u₀,  ẇ(0) = p₀ = v₀ + q u₀,
//! ```
//!
//! exact for any γ, and u = e^{−qτ} w, u̇ = e^{−qτ}(ẇ − q w) map back. DOP853 on the
//! first-order form (w, p = ẇ) has the stage derivatives of w equal to the stage
//! values of p, P_s = p₀ + h Σ_j a_sj g_j, so its stages collapse to
//!
//! ```text
//! W_s = w₀ + c_s h p₀ + h² Σ_j ā_sj g_j,   ā = A·A,   g_s = g(c_s h, W_s),
//! ```
//!
//! and the velocity stages are never formed (g does not depend on them). The new state,
//! both error estimates and the dense output are DOP853's, written the same way
//! (b̄ = b·A, Ē = E·A, D̄ = D·A on the w half). The method is DOP853 applied to (w, p),
//! so it has DOP853's order, error estimate, step control (Hairer's, from
//! [`super::dormand_prince`], with the error measured on (u, v) as the first-order
//! solver does) and stability; what changes is the work of a stage: one sum over
//! displacement-sized vectors (the 2N components of u) instead of two sums over (u, v),
//! on half the stored vectors, and no first-order copy. The slow twin in the tests runs the first-order
//! in-place DOP853 on the transformed system, one step at a time.
//!
//! Hairer's stiffness test becomes h·(‖g₁₃ − g₁₂‖/‖W₁₃ − W₁₂‖)^{1/2} (stages 12 and 13
//! both at τ = h): the same estimate of h|λ| (λ = ±i ω for an oscillation, whose
//! accelerations differ by ω² times the displacements) against the same boundary.

use super::dormand_prince::{
    self as dp, dop853_error, Clock, Control, Controller, Pair, Sampling, Stats, StiffnessTest,
    Stop,
};
use super::first_order::Lattice;
use super::stage_sums::{combine, error_sums, Terms};
use super::tableau::dop853 as t8;
use super::Model;

/// DOP853 with its FSAL evaluation (stage 13, index 12) and 3 dense-output stages.
const S: usize = 16;

/// DOP853's coefficients in Nyström form (products of the published tableau, in f64).
struct Tableau {
    /// ā = A·A, row s for stage s (0-based; row 12 is b̄, the FSAL stage's).
    abar: [[f64; S]; S],
    /// b̄ = b·A.
    bbar: [f64; S],
    /// 8th-order weights b (stages 0..12).
    b: [f64; S],
    /// 5th-order error weights E, their Σ, and Ē = E·A.
    e5: ([f64; S], f64, [f64; S]),
    /// 3rd-order error weights b − b̂₃ (on stages 0, 8, 11), their Σ, and their ·A.
    e3: ([f64; S], f64, [f64; S]),
    /// Dense-output weights D_i, their Σ, and D_i·A, i = 4..=7.
    d: [([f64; S], f64, [f64; S]); 4],
}

impl Tableau {
    fn new() -> Tableau {
        // The full A, with the FSAL stage's row (index 12) equal to b.
        let mut a = [[0.0; S]; S];
        for (s, row) in a.iter_mut().enumerate().skip(1) {
            let src: &[f64] = if s == 12 { &t8::B } else { t8::A[s - 1] };
            row[..src.len()].copy_from_slice(src);
        }
        let times_a = |w: &[f64; S]| -> [f64; S] {
            std::array::from_fn(|l| (0..S).map(|j| w[j] * a[j][l]).sum())
        };
        let padded = |src: &[f64]| -> [f64; S] {
            let mut w = [0.0; S];
            w[..src.len()].copy_from_slice(src);
            w
        };
        let with_sums = |w: [f64; S]| (w, w.iter().sum::<f64>(), times_a(&w));
        let b = padded(&t8::B);
        let mut e3 = b;
        for (j, bhh) in [0, 8, 11].into_iter().zip(t8::BHH) {
            e3[j] -= bhh;
        }
        Tableau {
            abar: std::array::from_fn(|s| times_a(&a[s])),
            bbar: times_a(&b),
            b,
            e5: with_sums(padded(&t8::E[..12])),
            e3: with_sums(e3),
            d: std::array::from_fn(|i| with_sums(t8::D[i])),
        }
    }
}

/// The transformed accelerations g(τ, U) = e^{qτ}(a(U, t) + q² U) of the stage whose
/// displacement is U = e^{−qτ} W, into `g`.
fn accelerations<M: Model>(model: &M, q: f64, tau: f64, t: f64, u: &[f64], g: &mut [f64]) {
    if q == 0.0 {
        return model.accelerations(u, t, g);
    }
    let scale = (q * tau).exp();
    model.accelerations_affine(u, t, scale, scale * q * q, g);
}

/// Integrate the lattice model from y = (u, v) (2N + 2N values, advanced in place to
/// t0 + samples·dt), calling `sample(k, t_k, (u, v)(t_k))` at every t_k of `at`, with
/// the step control of `control` (Hairer's DOP853 defaults from [`Control::hairer`]).
pub fn integrate<M: Model, E>(
    model: &M,
    control: &Control,
    at: Sampling,
    y: &mut [f64],
    mut sample: impl FnMut(usize, f64, &[f64]) -> Result<(), E>,
) -> Result<Stats, Stop<E>> {
    let Sampling { t0, samples, .. } = at;
    let n = y.len() / 2;
    let mut stats = Stats::default();
    if samples == 0 {
        return Ok(stats);
    }
    let tab = Tableau::new();
    let q = 0.5 * model.damping();
    let mut clock = Clock::new(at);
    let t_end = clock.t_end();
    let h_max = control.h_max.min(t_end - t0);
    let zeros = |len: usize| vec![0.0; len];
    let mut g: Vec<Vec<f64>> = (0..S).map(|_| zeros(n)).collect();
    let (mut us, mut p0, mut w1, mut p1) = (zeros(n), zeros(n), zeros(n), zeros(n));
    let (mut ynew, mut e5, mut e3, mut out) =
        (zeros(2 * n), zeros(2 * n), zeros(2 * n), zeros(2 * n));
    let mut rcont: Vec<Vec<f64>> = (0..8).map(|_| zeros(2 * n)).collect();

    // g₀ = a(u₀) + q² u₀; the first step from the first-order f₀ = (v₀, a(u₀) − γ v₀).
    let mut h = {
        let mut f0 = zeros(2 * n);
        let (fu, fa) = f0.split_at_mut(n);
        fu.copy_from_slice(&y[n..]);
        model.accelerations(&y[..n], t0, fa);
        for ((gi, ai), ui) in g[0].iter_mut().zip(fa.iter()).zip(&y[..n]) {
            *gi = ai + q * q * ui;
        }
        for (ai, vi) in fa.iter_mut().zip(&y[n..]) {
            *ai -= 2.0 * q * vi;
        }
        stats.evaluations += 1;
        if control.h_first > 0.0 {
            control.h_first.min(h_max)
        } else {
            stats.evaluations += 1;
            let (mut y1, mut f1) = (zeros(2 * n), zeros(2 * n));
            let first_order = Lattice::new(model, n);
            dp::initial_step(
                &first_order,
                8.0,
                control,
                h_max,
                t0,
                y,
                &f0,
                &mut y1,
                &mut f1,
            )
        }
    };
    let momentum = |y: &[f64], p0: &mut [f64]| combine(p0, Some(&y[n..]), &[(q, &y[..n])]);
    momentum(y, &mut p0);
    let mut ctl = Controller::new(Pair::Dop853, control, h_max);
    let mut stiffness = StiffnessTest::default();
    let (mut x, mut last) = (t0, false);
    while !last {
        last = clock.clip(x, &mut h)?;
        let h2 = h * h;
        // Stages 1..=11 (g₁₂, the FSAL slot, is not among their terms).
        let st = Step { h, q, x };
        for s in 1..12 {
            stage(&tab, model, st, s, y, &p0, &mut g, 1.0, &mut us);
        }
        stats.evaluations += 11;
        let sig = (-q * h).exp();
        // w₁ = w₀ + h p₀ + h² Σ b̄ g, p₁ = p₀ + h Σ b g; u₁ = e^{−qh} w₁, v₁ = e^{−qh} p₁ − q u₁.
        let sum = |base: &[(f64, &[f64])], w: &[f64; S], scale: f64, out: &mut [f64]| {
            let mut t = Terms::new();
            for &(c, x) in base {
                t.push(c, x);
            }
            for (wj, gj) in w[..12].iter().zip(&g) {
                t.push(scale * wj, gj);
            }
            combine(out, None, t.get());
        };
        sum(&[(1.0, &y[..n]), (h, &p0)], &tab.bbar, h2, &mut w1);
        sum(&[(1.0, &p0)], &tab.b, h, &mut p1);
        {
            let (nu, nv) = ynew.split_at_mut(n);
            combine(nu, None, &[(sig, &w1)]);
            combine(nv, None, &[(sig, &p1), (-q, nu)]);
        }
        // Error estimates on (u, v): e_u = e^{−qh} e_w, e_v = e^{−qh} e_p − q e_u, with
        // e_w = Σw·p₀ + h Σ (w·A) g and e_p = Σ w g for DOP853's two error weights w.
        for (&(w, wsum, wa), e) in [(&tab.e5, &mut e5), (&tab.e3, &mut e3)] {
            let (eu, ev) = e.split_at_mut(n);
            sum(&[(sig * wsum, &p0)], &wa, sig * h, eu);
            sum(&[], &w, sig, ev);
            for (v, u) in ev.iter_mut().zip(eu.iter()) {
                *v -= q * u;
            }
        }
        let (s5, s3) = error_sums(control.scale(), y, &ynew, &e5, Some(&e3));
        let (accepted, h_new) = ctl.judge(dop853_error(s5, s3, h, 2 * n), h);
        if !accepted {
            last = false;
            stats.reject();
            h = h_new;
            continue;
        }
        stats.accepted += 1;
        // The next step's g₀ = a(u₁) + q² u₁; in this step's variables g₁₃ = e^{qh} g₀.
        accelerations(model, q, 0.0, x + h, &ynew[..n], &mut g[12]);
        stats.evaluations += 1;
        if stiffness.due(stats.accepted) {
            // us still holds stage 12's (index 11) displacement, at τ = h like u₁.
            let (mut dg, mut du) = (0.0, 0.0);
            for i in 0..n {
                dg += (g[12][i] - sig * g[11][i]).powi(2);
                du += (ynew[i] - us[i]).powi(2);
            }
            let h_lam = if du > 0.0 {
                h * (dg / du).sqrt().sqrt()
            } else {
                0.0
            };
            if stiffness.record(h_lam, 6.1) {
                return Err(Stop::Stiff { t: x });
            }
        }
        let x_new = if last { t_end } else { x + h };
        if clock.due(x_new).is_some() {
            dense(
                &tab, model, st, y, &p0, &w1, &p1, &mut g, &mut rcont, &mut us,
            );
            stats.evaluations += 3;
            while let Some((i, t)) = clock.due(x_new) {
                let yk: &[f64] = if last && clock.is_final(i) {
                    &ynew
                } else {
                    let theta = (t - x) / h;
                    dp::dense_eval(&rcont, theta, &mut out);
                    // (w, p)(θh) to (u, v).
                    let s = (-q * theta * h).exp();
                    let (ou, ov) = out.split_at_mut(n);
                    for (u, v) in ou.iter_mut().zip(ov.iter_mut()) {
                        *u *= s;
                        *v = s * *v - q * *u;
                    }
                    &out
                };
                sample(i, t, yk).map_err(Stop::Sample)?;
                clock.take();
            }
        }
        y.copy_from_slice(&ynew);
        momentum(y, &mut p0);
        g.swap(0, 12);
        x = x_new;
        h = h_new;
    }
    Ok(stats)
}

/// h, q = γ/2 and the start x of a step.
#[derive(Clone, Copy)]
struct Step {
    h: f64,
    q: f64,
    x: f64,
}

/// Stage `s` of the step: its displacement U_s = e^{−q c_s h}(w₀ + c_s h p₀ +
/// h² Σ_j ā_sj g_j) into `us`, then its g_s = g(c_s h, U_s) into g[s]; `fsal` is the
/// weight of g[12] (the next step's g₀, which is this step's g₁₃ over e^{qh}).
#[allow(clippy::too_many_arguments)]
fn stage<M: Model>(
    tab: &Tableau,
    model: &M,
    st: Step,
    s: usize,
    y: &[f64],
    p0: &[f64],
    g: &mut [Vec<f64>],
    fsal: f64,
    us: &mut [f64],
) {
    let Step { h, q, x } = st;
    let (tau, h2) = (t8::C[s] * h, h * h);
    let sig = (-q * tau).exp();
    let (done, rest) = g.split_at_mut(s);
    let mut t = Terms::new();
    t.push(sig, &y[..p0.len()]);
    t.push(sig * tau, p0);
    for (j, gj) in done.iter().enumerate() {
        let w = if j == 12 { fsal } else { 1.0 };
        t.push(sig * h2 * tab.abar[s][j] * w, gj);
    }
    combine(us, None, t.get());
    accelerations(model, q, tau, x + tau, us, &mut rest[0]);
}

/// DOP853's dense-output coefficients on (w, p) for the accepted step x → x + h, after
/// its stages 14–16 (into g[13..16]; `us` is scratch). g[12] holds the next step's g₀,
/// so this step's g₁₃ is e^{qh}·g[12].
#[allow(clippy::too_many_arguments)]
fn dense<M: Model>(
    tab: &Tableau,
    model: &M,
    st: Step,
    y: &[f64],
    p0: &[f64],
    w1: &[f64],
    p1: &[f64],
    g: &mut [Vec<f64>],
    rcont: &mut [Vec<f64>],
    us: &mut [f64],
) {
    let Step { h, q, .. } = st;
    let n = p0.len();
    let (w0, h2) = (&y[..n], h * h);
    // The weight of g[j] in a sum of this step's g's: e^{qh} for the FSAL slot.
    let e_qh = (q * h).exp();
    let fac = |j: usize| if j == 12 { e_qh } else { 1.0 };
    for s in 13..S {
        stage(tab, model, st, s, y, p0, g, e_qh, us);
    }
    let (r01, rest) = rcont.split_at_mut(2);
    let (r0, r1) = r01.split_at_mut(1);
    {
        let (r0w, r0p) = r0[0].split_at_mut(n);
        r0w.copy_from_slice(w0);
        r0p.copy_from_slice(p0);
        let (r1w, r1p) = r1[0].split_at_mut(n);
        combine(r1w, Some(w1), &[(-1.0, w0)]);
        combine(r1p, Some(p1), &[(-1.0, p0)]);
    }
    let (r1w, r1p) = r1[0].split_at(n);
    let (r2, rest) = rest.split_at_mut(1);
    let (r2w, r2p) = r2[0].split_at_mut(n);
    combine(r2w, None, &[(h, p0), (-1.0, r1w)]);
    combine(r2p, None, &[(h, &g[0]), (-1.0, r1p)]);
    let (r3, higher) = rest.split_at_mut(1);
    let (r3w, r3p) = r3[0].split_at_mut(n);
    combine(r3w, Some(r1w), &[(-h, p1), (-1.0, r2w)]);
    combine(r3p, Some(r1p), &[(-h * fac(12), &g[12]), (-1.0, r2p)]);
    for (r, (d, dsum, da)) in higher.iter_mut().zip(&tab.d) {
        let (rw, rp) = r.split_at_mut(n);
        let (mut tw, mut tp) = (Terms::new(), Terms::new());
        tw.push(h * dsum, p0);
        for (j, gj) in g.iter().enumerate() {
            tw.push(h2 * da[j] * fac(j), gj);
            tp.push(h * d[j] * fac(j), gj);
        }
        combine(rw, None, tw.get());
        combine(rp, None, tp.get());
    }
}
