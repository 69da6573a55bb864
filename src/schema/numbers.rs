//! The numbers a command line takes, checked the way a scene's keys are: each parser
//! returns the number, or why it is refused ("it must be …"), for the option's one-line
//! error. The ranges are the scenes' own ([`super::ranges`]).

use super::ranges::{Range, BLOB, DEPTH, FONT_SCALE, NOISE, PIXELS_PER_DIAMETER, RATE_HZ};

/// A command-line number that must be finite and positive (a rate, a scale, a width).
pub fn positive(text: &str) -> Result<f64, String> {
    checked(text, |x| x > 0.0, "a positive number")
}

/// A command-line number that must be finite and at least 0 (a frequency).
pub fn non_negative(text: &str) -> Result<f64, String> {
    checked(text, |x| x >= 0.0, "a number >= 0")
}

/// A strobe rate in Hz ([`RATE_HZ`], the scenes' rates).
pub fn strobe_hz(text: &str) -> Result<f64, String> {
    within(text, &RATE_HZ)
}

/// A figure's type scale ([`FONT_SCALE`]).
pub fn font_scale(text: &str) -> Result<f64, String> {
    within(text, &FONT_SCALE)
}

/// A modulation depth h asked for ([`DEPTH`]).
pub fn depth(text: &str) -> Result<f64, String> {
    within(text, &DEPTH)
}

/// A camera blob width σ in lattice constants ([`BLOB`], `camera.blob`'s).
pub fn blob(text: &str) -> Result<f64, String> {
    within(text, &BLOB)
}

/// A read-noise level, a fraction of full scale ([`NOISE`], `camera.noise`'s).
pub fn noise(text: &str) -> Result<f64, String> {
    within(text, &NOISE)
}

/// A DEM camera's resolution ([`PIXELS_PER_DIAMETER`], `dem.camera.pixels_per_diameter`'s).
pub fn pixels_per_diameter(text: &str) -> Result<f64, String> {
    within(text, &PIXELS_PER_DIAMETER)
}

/// `text` as a number inside `range`, else why not.
pub fn within(text: &str, range: &Range) -> Result<f64, String> {
    checked(text, |x| range.contains(x), &range.allowed())
}

/// `text` as a finite number for which `ok` holds, else why not ("it must be `must`").
pub fn checked(text: &str, ok: impl Fn(f64) -> bool, must: &str) -> Result<f64, String> {
    let x: f64 = text
        .trim()
        .parse()
        .map_err(|_| "it is not a number".to_string())?;
    if !x.is_finite() {
        Err("it must be a finite number".into())
    } else if ok(x) {
        Ok(x)
    } else {
        Err(format!("it must be {must}"))
    }
}
