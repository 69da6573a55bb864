//! The square lattice of pattern peaks: sites, bonds, boundaries, displacement fields.
//!
//! An n x n block of sites at R = a (ix, iy), site index `i = ix * n + iy` (the
//! convention of every trajectory file). Degrees of freedom are interleaved:
//! `u[2 i]` is the x displacement of site i, `u[2 i + 1]` its y displacement, both in
//! the length unit of the lattice constant a.
//!
//! Central harmonic springs join nearest neighbours (k1, bond vectors (±a, 0), (0, ±a))
//! and next-nearest neighbours (k2, bond vectors (±a, ±a)). For a bond with unit
//! vector e the linearized force on site i is `-k (e·(u_i - u_j)) e`.
//!
//! Boundaries:
//! - periodic: bonds wrap around the block; for n = 2 a site is joined to the same
//!   neighbour by two distinct bonds (the two periodic images), as Bloch theory requires;
//! - fixed: one ring of sites around the block is held at rest, and every bond to it is
//!   kept (an [`Partner::Anchor`]);
//! - free: bonds that would leave the block are dropped.
//!
//! ```
//! use granlat::lattice::Lattice;
//! use granlat::scene::Scene;
//! let scene = Scene::from_toml_str(
//!     "name = \"l\"\n[lattice]\nsize = 4\nboundary = \"periodic\"\n[coupling]\nf_bz_hz = 2.0\nnext_nearest_ratio = 0.5\n",
//!     "l.toml",
//! ).unwrap();
//! let l = Lattice::from_scene(&scene);
//! assert_eq!((l.sites_count(), l.dof()), (16, 32));
//! // Periodic: every site has 4 nearest and 4 next-nearest bonds, each shared by two.
//! assert_eq!(l.bonds().len(), 16 * 8 / 2);
//! assert!((l.f_bz_hz() - 2.0).abs() < 1e-12); // k1 = m (π f_BZ)²
//! ```

use serde::Deserialize;
use std::f64::consts::{PI, SQRT_2};
use std::fmt;

/// Boundary of the n x n block of sites.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Boundary {
    /// Sites wrap around: site (n, iy) is site (0, iy).
    Periodic,
    /// One extra ring of sites around the block is held at rest; every nearest and
    /// next-nearest bond to it is kept.
    Fixed,
    /// Bonds leaving the block are dropped.
    Free,
}

impl fmt::Display for Boundary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Boundary::Periodic => "periodic",
            Boundary::Fixed => "fixed",
            Boundary::Free => "free",
        })
    }
}

/// A boundary name that is none of `periodic`, `fixed`, `free`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("it must be periodic, fixed or free")]
pub struct UnknownBoundary;

impl std::str::FromStr for Boundary {
    type Err = UnknownBoundary;
    /// `periodic`, `fixed` or `free`.
    fn from_str(text: &str) -> Result<Boundary, UnknownBoundary> {
        match text {
            "periodic" => Ok(Boundary::Periodic),
            "fixed" => Ok(Boundary::Fixed),
            "free" => Ok(Boundary::Free),
            _ => Err(UnknownBoundary),
        }
    }
}

/// Which kind of spring a bond is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BondKind {
    /// Nearest neighbour, rest length a, spring k1.
    Nearest,
    /// Next-nearest neighbour (diagonal), rest length √2 a, spring k2.
    NextNearest,
}

/// The other end of a bond.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Partner {
    /// A site of the block.
    Site(usize),
    /// A site of the fixed ring, held at rest at `R_i + rest`.
    Anchor,
}

/// One spring, counted once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bond {
    /// The site the bond starts at.
    pub i: usize,
    /// The site (or fixed anchor) it ends at.
    pub partner: Partner,
    /// Rest vector from site i to its partner (length units of a).
    pub rest: [f64; 2],
    /// Nearest or next-nearest.
    pub kind: BondKind,
}

impl Bond {
    /// Unit vector e along the rest vector.
    pub fn unit(&self) -> [f64; 2] {
        let len = self.rest[0].hypot(self.rest[1]);
        [self.rest[0] / len, self.rest[1] / len]
    }
}

/// The four half-bond directions (in units of a): every other bond is one of these
/// reversed, so each spring is listed exactly once.
pub const HALF_BONDS: [([i64; 2], BondKind); 4] = [
    ([1, 0], BondKind::Nearest),
    ([0, 1], BondKind::Nearest),
    ([1, 1], BondKind::NextNearest),
    ([1, -1], BondKind::NextNearest),
];

/// Spring constants in units of m s⁻² (force per length).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Springs {
    /// Nearest-neighbour spring k1.
    pub k1: f64,
    /// Next-nearest-neighbour spring k2.
    pub k2: f64,
    /// Quartic anharmonicity β (bond energy k/2 s² + β k/(4 a²) s⁴).
    pub quartic: f64,
}

impl Springs {
    /// Spring constant of a bond of this kind.
    pub fn of(&self, kind: BondKind) -> f64 {
        match kind {
            BondKind::Nearest => self.k1,
            BondKind::NextNearest => self.k2,
        }
    }
}

/// A uniform square lattice: n x n sites of mass m, lattice constant a, one boundary.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    /// n, the number of sites along each side.
    pub size: usize,
    /// Lattice constant a.
    pub spacing: f64,
    /// Mass m of every site.
    pub mass: f64,
    /// Boundary condition.
    pub boundary: Boundary,
    /// The springs.
    pub springs: Springs,
}

impl Lattice {
    /// The geometry of an n x n lattice without springs (k1 = k2 = 0, unit mass), for
    /// analyses that need only sites and bonds.
    pub fn geometry(size: usize, spacing: f64, boundary: Boundary) -> Lattice {
        Lattice {
            size,
            spacing,
            mass: 1.0,
            boundary,
            springs: Springs {
                k1: 0.0,
                k2: 0.0,
                quartic: 0.0,
            },
        }
    }

    /// Number of sites N = n².
    pub fn sites_count(&self) -> usize {
        self.size * self.size
    }

    /// Number of degrees of freedom, 2 N.
    pub fn dof(&self) -> usize {
        2 * self.sites_count()
    }

    /// Site index of (ix, iy).
    pub fn index(&self, ix: usize, iy: usize) -> usize {
        ix * self.size + iy
    }

    /// (ix, iy) of site index i.
    pub fn coords(&self, i: usize) -> (usize, usize) {
        (i / self.size, i % self.size)
    }

    /// Equilibrium positions R_i = a (ix, iy), in site-index order.
    pub fn sites(&self) -> Vec<[f64; 2]> {
        (0..self.sites_count())
            .map(|i| {
                let (ix, iy) = self.coords(i);
                [ix as f64 * self.spacing, iy as f64 * self.spacing]
            })
            .collect()
    }

    /// Every spring of the lattice once, with the boundary applied.
    pub fn bonds(&self) -> Vec<Bond> {
        let n = self.size as i64;
        let mut bonds = Vec::with_capacity(4 * self.sites_count());
        for i in 0..self.sites_count() {
            let (ix, iy) = self.coords(i);
            for (d, kind) in HALF_BONDS {
                let rest = [d[0] as f64 * self.spacing, d[1] as f64 * self.spacing];
                let (jx, jy) = (ix as i64 + d[0], iy as i64 + d[1]);
                let inside = (0..n).contains(&jx) && (0..n).contains(&jy);
                let partner = match self.boundary {
                    _ if inside => Partner::Site(self.index(jx as usize, jy as usize)),
                    Boundary::Periodic => Partner::Site(
                        self.index(jx.rem_euclid(n) as usize, jy.rem_euclid(n) as usize),
                    ),
                    Boundary::Fixed => Partner::Anchor,
                    Boundary::Free => continue,
                };
                bonds.push(Bond {
                    i,
                    partner,
                    rest,
                    kind,
                });
                // A fixed ring also anchors the site from the opposite side when the
                // reversed half-bond leaves the block: list those anchors here too.
                if self.boundary == Boundary::Fixed {
                    let (hx, hy) = (ix as i64 - d[0], iy as i64 - d[1]);
                    if !((0..n).contains(&hx) && (0..n).contains(&hy)) {
                        bonds.push(Bond {
                            i,
                            partner: Partner::Anchor,
                            rest: [-rest[0], -rest[1]],
                            kind,
                        });
                    }
                }
            }
        }
        bonds
    }

    /// Zone-edge frequency of the (1,1)_T branch, f_BZ = √(4 k1/m)/(2π), in Hz.
    pub fn f_bz_hz(&self) -> f64 {
        (4.0 * self.springs.k1 / self.mass).sqrt() / (2.0 * std::f64::consts::PI)
    }
}

/// A displacement field u_i of every site, interleaved `[ux0, uy0, ux1, uy1, ...]`.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplacementField {
    /// 2 N components in the length unit of a.
    pub u: Vec<f64>,
}

impl DisplacementField {
    /// Every site at rest on its lattice site.
    pub fn zeros(lattice: &Lattice) -> Self {
        DisplacementField {
            u: vec![0.0; lattice.dof()],
        }
    }

    /// The (1,1)_T standing wave: u_i = A p cos(q·R_i) with
    /// q = k_j (1,1)/√2, k_j = j 4π/(√2 a n), p = (1,-1)/√2 and A = `amplitude`
    /// in units of a (so the displacement is `amplitude * spacing` in length units).
    pub fn mode_11t(lattice: &Lattice, k_index: usize, amplitude: f64) -> Self {
        let a = lattice.spacing;
        let k = k_11t(k_index, lattice.size, a);
        let q = k / std::f64::consts::SQRT_2;
        let p = std::f64::consts::FRAC_1_SQRT_2;
        let mut u = Vec::with_capacity(lattice.dof());
        for r in lattice.sites() {
            let c = amplitude * a * (q * (r[0] + r[1])).cos();
            u.extend_from_slice(&[c * p, -c * p]);
        }
        DisplacementField { u }
    }

    /// Displacement of site i.
    pub fn site(&self, i: usize) -> [f64; 2] {
        [self.u[2 * i], self.u[2 * i + 1]]
    }
}

/// Paper's wavenumber unit 4π/(√2 a N) for N (1,1) rows, in inverse length units.
pub fn k_unit_11(n: usize, spacing: f64) -> f64 {
    4.0 * PI / (SQRT_2 * spacing * n as f64)
}

/// k_j = j · 4π/(√2 a n), the j-th (1,1)_T wavenumber of a periodic n x n lattice.
pub fn k_11t(j: usize, n: usize, spacing: f64) -> f64 {
    j as f64 * k_unit_11(n, spacing)
}

/// Zone edge of the (1,1) direction, k_BZ = 2π/(√2 a).
pub fn k_bz_11(spacing: f64) -> f64 {
    2.0 * PI / (SQRT_2 * spacing)
}
