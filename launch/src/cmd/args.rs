//! What every command's flags share: value parsers that name the flag's allowed range, and the
//! defaults that are the same across commands (seed 1, one pipeline per core).

/// The default run seed of every command.
pub const DEFAULT_SEED: u64 = 1;

/// A finite number > 0 (clap value parser): `--radius 0.2`.
pub(crate) fn positive_f64(s: &str) -> Result<f64, String> {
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
pub(crate) fn at_least_one(s: &str) -> Result<usize, String> {
    let v: usize = s.trim().parse().map_err(|_| format!("`{s}` is not a whole number"))?;
    if v == 0 {
        return Err("0 is not allowed: use 1 or more".into());
    }
    Ok(v)
}

pub use soda_experiments::experiment::{MAX_PIPELINES, default_pipelines};

/// Most robots in one run (`--trials`, `--gngs`, `--slots`): each holds its network, its
/// learner's tables and its frame buffers, tens of kilobytes to megabytes, allocated at start.
pub const MAX_ROBOTS: usize = 100_000;

/// A whole number from 1 to `MAX` (clap value parser): `--pipelines 2`, `--trials 30`.
pub(crate) fn one_to<const MAX: usize>(s: &str) -> Result<usize, String> {
    let v: usize = s.trim().parse().map_err(|_| format!("`{s}` is not a whole number from 1 to {MAX}"))?;
    match v {
        0 => Err(format!("0 is not allowed: use 1 to {MAX}")),
        v if v > MAX => Err(format!("{v} is more than this command takes: use 1 to {MAX}")),
        v => Ok(v),
    }
}

/// A whole number ≥ 1 (clap value parser), as `u64`: `--steps 30000`.
pub(crate) fn at_least_one_u64(s: &str) -> Result<u64, String> {
    at_least_one(s).map(|v| v as u64)
}

/// A run id or a prefix of one (clap value parser): 1 to 16 hex digits, lower case as `soda runs`
/// prints them. An empty prefix would match whichever single run is alive.
pub(crate) fn run_id_prefix(s: &str) -> Result<String, String> {
    let t = s.trim().to_ascii_lowercase();
    if t.is_empty() || t.len() > 16 || !t.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(format!("`{s}` is not a run id: give 1 to 16 hex digits of one, as `soda runs` lists them"));
    }
    Ok(t)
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
        assert_eq!(one_to::<256>("256"), Ok(256));
        assert!(one_to::<256>("257").unwrap_err().contains("use 1 to 256"));
        assert!(one_to::<256>("0").unwrap_err().contains("use 1 to 256"));
        assert!(one_to::<256>("4e9").unwrap_err().contains("not a whole number"));
    }

    #[test]
    fn run_ids_are_hex_prefixes() {
        assert_eq!(run_id_prefix("D565").unwrap(), "d565");
        for bad in ["", " ", "xyz", "0123456789abcdef0"] {
            assert!(run_id_prefix(bad).unwrap_err().contains("1 to 16 hex digits"), "{bad:?}");
        }
    }
}
