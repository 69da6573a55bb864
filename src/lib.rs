//! # granlat
//!
//! The square pattern of a vertically vibrated granular layer, strobed at f_d/2, as a
//! crystal of harmonically coupled peaks — after Goldman, Shattuck, Moon, Swift and
//! Swinney, *Lattice Dynamics and Melting of a Nonequilibrium Pattern*, PRL 90, 104302
//! (2003).
//!
//! The module map follows the physics:
//!
//! | module | concept |
//! |---|---|
//! | [`scene`] | a scene file (TOML): lattice, coupling, damping, forcing, bath, run |
//! | [`schema`] | what both scene schemas share: reading, TOML errors, range checks |
//! | [`lattice`] | sites, nearest/next-nearest bonds, boundaries, displacement fields |
//! | [`modes`] | normal modes: analytic Bloch, dense faer, mirror blocks, the 1D row chain |
//! | [`dispersion`] | the dispersion relation a scene's lattice has (Fig. 2(a)) |
//! | [`dynamics`] | the lattice as ODEs: forces, damping, forcing, bath, integrators |
//! | [`simulation`] | a scene's run end to end: method and step choice, trajectory |
//! | [`mat2`] | real 2 x 2 matrices: products, exponential, spectral radius |
//! | [`floquet`] | one mode's damped Mathieu equation: monodromy, multipliers, threshold |
//! | [`excite`] | which mode a forcing pumps, how fast, the stability chart, melting time |
//! | [`modal`] | tier 1: exact mode-by-mode propagation of a linear lattice |
//! | [`plan`] | the tier planner: the cheapest model that answers a job |
//! | [`trajectory`] | the hub type every source produces and every analysis reads |
//! | [`rng`] | the one random stream (xoshiro256++): a seed means the same numbers everywhere |
//! | [`observe`] | Lindemann ratio, energies, (1,1)_T mode power, exact thermal γ_M |
//! | [`fft`] | n-D FFTs of row-major arrays in place |
//! | [`spectral`] | spectra of fields and image stacks; (1,1)_T mode amplitudes |
//! | [`fit`] | f_BZ, damping, k1/m and k2/m from a trajectory (Whittle, equipartition, pencil) |
//! | [`structure`] | correlation length ξ and bond-orientational order Ψ₄ |
//! | [`imaging`] | camera frames: reading, peak localization, tracking, rendering |
//! | [`import`] | the data researchers bring: particle tracks (frame, particle, x, y) to a trajectory |
//! | [`dem`] | the bundled DEM of the vibrated layer: grains, contacts, plate, drive, analysis |
//! | [`roundtrip`] | the camera round trip with known truth: simulate, draw, track, fit |
//! | [`jobs`] | one typed, I/O-free call per job: dispersion, excite, simulate, fit, track, plan, run |
//! | [`plot`] | figures (PNG + SVG, shipped font; feature `plot`) |
//! | [`output`] | the files a run leaves, from typed records: DEM runs, fits, tables (feature `plot`) |
//! | [`simd`] | the CPU's vector units, detected once for every vector kernel |
//! | [`io`] | atomic file output, CSV, JSON, NPY |
//!
//! The `granlat` command line and the benchmarks are the binary's (`src/main.rs`), not
//! the library's: everything they do is a call into the modules above.
//!
//! Conventions: lengths in units of the lattice constant a, time in s, frequencies in
//! Hz, angular frequencies ω = 2π f in s⁻¹. Site index `i = ix * n + iy`; degrees of
//! freedom interleaved `[ux0, uy0, ux1, uy1, ...]`.

#![warn(missing_docs)]

pub mod dem;
pub mod dispersion;
pub mod dynamics;
pub mod excite;
pub mod fft;
pub mod fit;
pub mod floquet;
pub mod imaging;
pub mod import;
pub mod io;
pub mod jobs;
pub mod lattice;
pub mod mat2;
pub mod modal;
pub mod modes;
pub mod observe;
#[cfg(feature = "plot")]
pub mod output;
pub mod plan;
#[cfg(feature = "plot")]
pub mod plot;
pub mod remedy;
pub mod rng;
pub mod roundtrip;
pub mod scene;
pub mod schema;
pub mod simd;
pub mod simulation;
pub mod spectral;
pub mod structure;
pub mod trajectory;
