"""A worked example: fit a thermal lattice made with numpy, and draw the fitted (1,1)_T
dispersion next to granlat's own curve.

    python python/examples/thermal_dispersion.py [OUT.png]

The record: a 34 x 34 periodic lattice (f_BZ = 1.8 Hz, k2/k1 = 0.1, damping γ =
0.3 1/s) in thermal equilibrium, 2048 strobes at 8 Hz. Its normal modes come from
granlat (``bloch``: the frequency and polarization of both branches at every allowed
wavevector); numpy gives each mode a thermal history — a damped oscillator in a heat
bath, sampled exactly (its position and velocity a Gaussian linear recursion with the
oscillator's own propagator, the variance k_B T/(m ω²) of equipartition) — and sums the
modes' standing waves into displacements (T, N, 2). ``granlat.fit`` then recovers f_BZ, γ,
k1/m and k2/m with their standard errors, from the arrays alone.
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import granlat  # noqa: E402

N, F_BZ, RATIO, GAMMA = 34, 1.8, 0.1, 0.3  # sites per side, Hz, k2/k1, 1/s
FS, SAMPLES, KT = 8.0, 2048, 1e-4  # strobe rate (Hz), strobes, k_B T (m a² s⁻²)


def thermal_record(seed=1):
    """Displacements (SAMPLES, N², 2) of the thermal lattice, in units of a."""
    rng = np.random.default_rng(seed)
    scene = granlat.Scene(
        lattice={"size": N, "boundary": "periodic"},
        coupling={"f_bz_hz": F_BZ, "next_nearest_ratio": RATIO},
    )
    m = 2 * np.pi * np.arange(N) / N
    q = np.stack(np.meshgrid(m, m, indexing="ij"), -1).reshape(-1, 2)[1:]  # q ≠ 0
    modes = granlat.bloch(scene, q)
    omega = 2 * np.pi * modes["frequency_hz"]  # (M, 2)
    pol = modes["polarization"]  # (M, 2, 2): branch, component
    sites = np.stack(np.meshgrid(np.arange(N), np.arange(N), indexing="ij"), -1).reshape(-1, 2)
    phase = sites @ q.T  # (N², M): q · R
    cos, sin = np.cos(phase), np.sin(phase)
    # Each standing wave's (x, v) is an exact sample of a damped oscillator in a bath:
    # (x, v)_{k+1} = Φ (x, v)_k + w_k, Φ = exp(A Δt), Cov w = Σ − Φ Σ Φᵀ, with the
    # stationary Σ = diag(k_B T/ω², k_B T) (per unit mass; equipartition over the modes).
    dt = 1.0 / FS
    wd = np.sqrt(omega**2 - GAMMA**2 / 4)
    e, c, sn = np.exp(-GAMMA * dt / 2), np.cos(wd * dt), np.sin(wd * dt)
    p11, p12 = e * (c + GAMMA / (2 * wd) * sn), e * sn / wd
    p21, p22 = -e * omega**2 / wd * sn, e * (c - GAMMA / (2 * wd) * sn)
    sx, sv = KT / omega**2 / len(q), KT / len(q)
    q11 = sx - (p11**2 * sx + p12**2 * sv)
    q12 = -(p11 * p21 * sx + p12 * p22 * sv)
    q22 = sv - (p21**2 * sx + p22**2 * sv)
    l11 = np.sqrt(q11)
    l21 = q12 / l11
    l22 = np.sqrt(q22 - l21**2)
    shape = (2,) + omega.shape  # (cos/sin standing wave, M, branch)
    x = rng.normal(size=shape) * np.sqrt(sx)
    v = rng.normal(size=shape) * np.sqrt(sv)
    u = np.empty((SAMPLES, N * N, 2))
    for k in range(SAMPLES):
        z1, z2 = rng.normal(size=shape), rng.normal(size=shape)
        x, v = p11 * x + p12 * v + l11 * z1, p21 * x + p22 * v + l21 * z1 + l22 * z2
        new = x
        # u_i = Σ_q,b [c cos(q·R_i) + s sin(q·R_i)] p_qb
        amp = cos @ (new[0][..., None] * pol).reshape(len(q), 4) + sin @ (
            new[1][..., None] * pol
        ).reshape(len(q), 4)
        u[k] = amp.reshape(N * N, 2, 2).sum(axis=1)
    return scene, u


def main(out="thermal_dispersion.png"):
    scene, u = thermal_record()
    f = granlat.fit(displacements=u, sample_hz=FS, boundary="periodic")
    s = f["summary"]
    curve = granlat.dispersion(scene)["branch_11T"]
    p = f["points"]
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot(curve["k"], curve["frequency_hz"], "-", color="0.4",
            label=f"granlat: the model's (1,1)_T branch, f_BZ = {F_BZ} Hz")
    ax.errorbar(p["k"], p["frequency_hz"], yerr=p["frequency_stderr_hz"], fmt="o", ms=4,
                color="C3", label=f"fit: f_BZ = {s['f_bz_hz']:.4f} ± {s['f_bz_stderr_hz']:.4f} Hz")
    ax.set_xlabel("k (1/a) along (1,1)")
    ax.set_ylabel("frequency (Hz)")
    ax.set_title(f"{N}×{N} thermal lattice made with numpy, {SAMPLES} strobes at {FS:g} Hz")
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"f_BZ = {s['f_bz_hz']:.5f} ± {s['f_bz_stderr_hz']:.5f} Hz (true {F_BZ}); "
          f"γ = {s['damping_rate']:.4f} ± {s['damping_rate_stderr']:.4f} 1/s (true {GAMMA}); "
          f"k2/k1 = {s['next_nearest_ratio']} (true {RATIO}) -> {out}")
    return s


if __name__ == "__main__":
    main(*sys.argv[1:2])
