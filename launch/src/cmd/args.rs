//! What every command's flags share: value parsers that name the flag's allowed range, and the
//! defaults that are the same across commands (seed 1, one pipeline per core).

/// The default run seed of every command.
pub const DEFAULT_SEED: u64 = 1;

/// The default number of pipelines: one per core (a speed knob only; results do not depend on it).
pub fn default_pipelines() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// A finite number > 0 (clap value parser): `--radius 0.2`.
pub fn positive_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number"))?;
    if !v.is_finite() || v <= 0.0 {
        return Err(format!("`{s}` must be a finite number greater than 0"));
    }
    Ok(v)
}

/// A finite number ≥ 0 (clap value parser).
pub fn non_negative_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number"))?;
    if !v.is_finite() || v < 0.0 {
        return Err(format!("`{s}` must be a finite number, 0 or more"));
    }
    Ok(v)
}

/// A whole number ≥ 1 (clap value parser): `--pipelines 2`, `--epochs 5`.
pub fn at_least_one(s: &str) -> Result<usize, String> {
    let v: usize = s.trim().parse().map_err(|_| format!("`{s}` is not a whole number"))?;
    if v == 0 {
        return Err("0 is not allowed: use 1 or more".into());
    }
    Ok(v)
}

/// A whole number ≥ 1 (clap value parser), as `u64`: `--steps 30000`.
pub fn at_least_one_u64(s: &str) -> Result<u64, String> {
    at_least_one(s).map(|v| v as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_outside_their_range_are_refused_with_the_range() {
        assert_eq!(positive_f64("0.2"), Ok(0.2));
        for bad in ["0", "-1", "nan", "inf", "x"] {
            assert!(positive_f64(bad).is_err(), "{bad}");
        }
        assert!(positive_f64("-1").unwrap_err().contains("greater than 0"));
        assert_eq!(non_negative_f64("0"), Ok(0.0));
        assert!(non_negative_f64("-0.5").is_err());
        assert_eq!(at_least_one("3"), Ok(3));
        assert!(at_least_one("0").unwrap_err().contains("1 or more"));
        assert!(at_least_one("-2").is_err());
        assert!(default_pipelines() >= 1);
    }
}
