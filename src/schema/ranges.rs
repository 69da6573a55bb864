//! The ranges of the numbers that scenes and command-line options (and the Python
//! keywords) both take, in one table: a scene key and the option for the same quantity
//! check against the same [`Range`], so `--blob` and `camera.blob` cannot drift apart.

use crate::io::num;

/// An interval of allowed values, each end open or closed, and what a value is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: f64,
    /// Upper end (may be infinite).
    pub hi: f64,
    /// Whether `lo` itself is allowed.
    pub lo_closed: bool,
    /// Whether `hi` itself is allowed.
    pub hi_closed: bool,
    /// What the number is, with its unit ("a width", "lattice constants").
    pub what: &'static str,
    /// Its unit, after the interval ("" when dimensionless).
    pub unit: &'static str,
}

impl Range {
    /// Whether `x` is finite and inside.
    pub fn contains(&self, x: f64) -> bool {
        x.is_finite()
            && (if self.lo_closed {
                x >= self.lo
            } else {
                x > self.lo
            })
            && (if self.hi_closed {
                x <= self.hi
            } else {
                x < self.hi
            })
    }

    /// What is allowed, in words: "a width in (0, 1) lattice constants".
    pub fn allowed(&self) -> String {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!(
            "{} in {}{}, {}{}{unit}",
            self.what,
            if self.lo_closed { "[" } else { "(" },
            num(self.lo),
            num(self.hi),
            if self.hi_closed { "]" } else { ")" },
        )
    }
}

/// The camera's Gaussian blob width σ (`camera.blob`, `render --blob`): a blob as wide
/// as a lattice constant merges the peaks.
pub const BLOB: Range = Range {
    lo: 0.0,
    hi: 1.0,
    lo_closed: false,
    hi_closed: false,
    what: "a width",
    unit: "lattice constants",
};

/// The camera's read noise, a fraction of full scale (`camera.noise`, `render --noise`).
pub const NOISE: Range = Range {
    lo: 0.0,
    hi: 0.5,
    lo_closed: true,
    hi_closed: false,
    what: "a fraction of full scale",
    unit: "",
};

/// A modulation depth h asked of a job (a chart's largest depth, a prediction's h):
/// `forcing.depth` may be 0 (no forcing), a depth asked for may not.
pub const DEPTH: Range = Range {
    lo: 0.0,
    hi: 1.0,
    lo_closed: false,
    hi_closed: true,
    what: "a depth",
    unit: "",
};

/// A rate in Hz: the strobe rate of frames and the scenes' mode and modulation rates
/// (`coupling.f_bz_hz`, `forcing.rate_hz`, `--sample-hz`).
pub const RATE_HZ: Range = Range {
    lo: 1e-6,
    hi: 1e6,
    lo_closed: true,
    hi_closed: true,
    what: "a rate",
    unit: "Hz",
};

/// The DEM camera's resolution (`dem.camera.pixels_per_diameter`, `track
/// --pixels-per-diameter` for a LAMMPS dump).
pub const PIXELS_PER_DIAMETER: Range = Range {
    lo: 0.5,
    hi: 16.0,
    lo_closed: true,
    hi_closed: true,
    what: "a resolution",
    unit: "pixels per grain diameter",
};

/// A figure's type scale (`--font-scale`).
pub const FONT_SCALE: Range = Range {
    lo: 0.25,
    hi: 8.0,
    lo_closed: true,
    hi_closed: true,
    what: "a scale",
    unit: "",
};

#[cfg(test)]
mod tests {
    use super::*;

    /// Open ends exclude, closed ends include, nothing non-finite is inside; the words
    /// show the interval as written.
    #[test]
    fn ends_and_words() {
        assert!(!BLOB.contains(0.0) && BLOB.contains(0.5) && !BLOB.contains(1.0));
        assert!(NOISE.contains(0.0) && !NOISE.contains(0.5));
        assert!(DEPTH.contains(1.0) && !DEPTH.contains(0.0));
        assert!(!RATE_HZ.contains(f64::NAN) && !RATE_HZ.contains(f64::INFINITY));
        assert_eq!(BLOB.allowed(), "a width in (0, 1) lattice constants");
        assert_eq!(NOISE.allowed(), "a fraction of full scale in [0, 0.5)");
    }
}
