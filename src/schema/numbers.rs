//! The numbers a command line takes, checked the way a scene's keys are: each parser
//! returns the number, or why it is refused ("it must be …"), for the option's one-line
//! error. The ranges are the scenes' own.

/// A command-line number that must be finite and positive (a rate, a scale, a width).
pub fn positive(text: &str) -> Result<f64, String> {
    checked(text, |x| x > 0.0, "a positive number")
}

/// A command-line number that must be finite and at least 0 (a frequency).
pub fn non_negative(text: &str) -> Result<f64, String> {
    checked(text, |x| x >= 0.0, "a number >= 0")
}

/// A strobe rate in Hz, 1e-6 ..= 1e6 (the range of the scene's rates).
pub fn strobe_hz(text: &str) -> Result<f64, String> {
    checked(
        text,
        |x| (1e-6..=1e6).contains(&x),
        "a rate in 1e-6 ..= 1e6 Hz",
    )
}

/// A figure's type scale, 0.25 ..= 8.
pub fn font_scale(text: &str) -> Result<f64, String> {
    checked(text, |x| (0.25..=8.0).contains(&x), "a scale in 0.25 ..= 8")
}

/// A modulation depth h in (0, 1].
pub fn depth(text: &str) -> Result<f64, String> {
    checked(text, |x| x > 0.0 && x <= 1.0, "a depth in (0, 1]")
}

/// A camera blob width σ in lattice constants, 0 < σ < 2.
pub fn blob(text: &str) -> Result<f64, String> {
    checked(
        text,
        |x| x > 0.0 && x < 2.0,
        "a width in (0, 2) lattice constants",
    )
}

/// A read-noise level, a fraction of full scale in [0, 0.5).
pub fn noise(text: &str) -> Result<f64, String> {
    checked(text, |x| (0.0..0.5).contains(&x), "a fraction in [0, 0.5)")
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
