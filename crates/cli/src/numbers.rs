//! Numbers on the command line, checked where clap reads them.

/// Longest duration a command line may give, seconds (about 115 days):
/// beyond it `Duration` arithmetic and step counts stop making sense.
pub const MAX_SECONDS: f64 = 1e7;

/// A duration in seconds for clap: a finite number above 0 and at most
/// [`MAX_SECONDS`] (`inf`, `nan` and negative times are refused: `inf`
/// panicked in `Duration`, `nan` meant 0, and a NaN time limit never ends).
pub fn seconds(text: &str) -> Result<f64, String> {
    let x: f64 = text.trim().parse().map_err(|_| format!("`{text}` is not a number of seconds"))?;
    if !x.is_finite() || x <= 0.0 || x > MAX_SECONDS {
        return Err(format!("`{text}`: expected seconds above 0 and at most {MAX_SECONDS:e}"));
    }
    Ok(x)
}

#[cfg(test)]
mod seconds_tests {
    use super::seconds;

    #[test]
    fn seconds_are_finite_positive_and_bounded() {
        assert_eq!(seconds("2.5"), Ok(2.5));
        for bad in ["inf", "nan", "-1", "0", "1e300", "abc", ""] {
            assert!(seconds(bad).is_err(), "{bad}");
        }
    }
}
