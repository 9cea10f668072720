//! The statistics the experiments report: means with standard errors, learning curves binned
//! over episodes and averaged over trials, and the spread of a cloud of end points (Fig. 3).
//!
//! Every ± in a figure or a summary is one standard error of the mean, `s.e. = s / √n`, with
//! `s` the sample standard deviation (divisor `n − 1`) over independent units: trials for a
//! learning curve, episodes for a bar.

/// The mean of a sample and its spread.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Number of values.
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation, `√(Σ(x − x̄)² / (n − 1))`; 0 when `n = 1`.
    pub sd: f64,
    /// Standard error of the mean, `sd / √n`; 0 when `n = 1` (one value says nothing of spread).
    pub se: f64,
}

impl Summary {
    /// `mean − se`, `mean + se`: the ends of a ±1 s.e. bar.
    pub fn band(&self) -> (f64, f64) {
        (self.mean - self.se, self.mean + self.se)
    }

    /// True if the ±1 s.e. intervals of `self` and `other` do not touch.
    pub fn separated_from(&self, other: &Summary) -> bool {
        let (a0, a1) = self.band();
        let (b0, b1) = other.band();
        a1 < b0 || b1 < a0
    }
}

impl std::fmt::Display for Summary {
    /// `mean ± se (n = …)`, with as many digits as the s.e. makes meaningful.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let digits = if self.se > 0.0 { (2.0 - self.se.log10().floor()).clamp(0.0, 6.0) as usize } else { 2 };
        write!(f, "{:.*} ± {:.*} (n = {})", digits, self.mean, digits, self.se, self.n)
    }
}

/// The arithmetic mean, or `None` for an empty sample.
pub fn mean(xs: &[f64]) -> Option<f64> {
    if xs.is_empty() { None } else { Some(xs.iter().sum::<f64>() / xs.len() as f64) }
}

/// Mean, sample standard deviation and standard error, or `None` for an empty sample.
/// Two passes (mean, then squared deviations) so large means do not cancel the variance.
pub fn summarize(xs: &[f64]) -> Option<Summary> {
    let m = mean(xs)?;
    let n = xs.len();
    let sd = if n > 1 { (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1) as f64).sqrt() } else { 0.0 };
    Some(Summary { n, mean: m, sd, se: sd / (n as f64).sqrt() })
}

/// One point of a learning curve: the mean over trials of one bin of episodes.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CurvePoint {
    /// First episode of the bin (0-based).
    pub first: usize,
    /// Episodes in the bin (the last bin may be shorter).
    pub width: usize,
    /// Across trials of each trial's mean over the bin; `n` counts the trials that reached it.
    pub summary: Summary,
}

impl CurvePoint {
    /// The bin's centre on a 1-based episode axis: episode `first + 1` to `first + width`.
    pub fn x(&self) -> f64 {
        self.first as f64 + (self.width as f64 + 1.0) / 2.0
    }
}

/// A learning curve from per-trial series (`trials[t][e]` = value of episode `e` of trial `t`).
///
/// Episodes are grouped in bins of `window` (1 = no smoothing). Each trial contributes the mean
/// of its own values in the bin, then the bin is summarised across trials, so the s.e. is over
/// independent trials, as the paper's "± one standard error" over agents. A trial shorter than
/// the others (an unfinished run) contributes to the bins it reached; a bin no trial reached
/// is not emitted. `window = 0` is treated as 1.
pub fn learning_curve(trials: &[Vec<f64>], window: usize) -> Vec<CurvePoint> {
    let window = window.max(1);
    let longest = trials.iter().map(Vec::len).max().unwrap_or(0);
    let mut out = Vec::with_capacity(longest.div_ceil(window));
    let mut per_trial = Vec::with_capacity(trials.len());
    for first in (0..longest).step_by(window) {
        per_trial.clear();
        for t in trials {
            let end = (first + window).min(t.len());
            if first < end {
                per_trial.push(mean(&t[first..end]).unwrap_or(f64::NAN));
            }
        }
        let width = window.min(longest - first);
        if let Some(summary) = summarize(&per_trial) {
            out.push(CurvePoint { first, width, summary });
        }
    }
    out
}

/// Each trial's mean over its last `fraction` of episodes (at least one episode), summarised
/// across trials: the "asymptote" of a learning curve. Empty trials are skipped.
pub fn tail_summary(trials: &[Vec<f64>], fraction: f64) -> Option<Summary> {
    let tails: Vec<f64> = trials
        .iter()
        .filter(|t| !t.is_empty())
        .filter_map(|t| {
            let k = ((t.len() as f64 * fraction).round() as usize).clamp(1, t.len());
            mean(&t[t.len() - k..])
        })
        .collect();
    summarize(&tails)
}

/// Euclidean distance between two points.
pub fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The mean distance over all unordered pairs of distinct points (Fig. 3, bottom), or `None`
/// with fewer than two points.
pub fn mean_pairwise_distance(points: &[[f64; 2]]) -> Option<f64> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let mut sum = 0.0;
    for i in 0..n {
        for j in i + 1..n {
            sum += distance(points[i], points[j]);
        }
    }
    Some(sum / (n * (n - 1) / 2) as f64)
}

/// The spread of an end-point cloud with an honest error bar: for each point, its mean distance
/// to the other points, summarised over the points.
///
/// The mean of these per-point means is exactly [`mean_pairwise_distance`]; the s.e. is over
/// the `n` points rather than the `n(n−1)/2` pairs, which are not independent (every point is
/// in `n − 1` of them), so it does not shrink with the square of the sample.
pub fn pairwise_distance_summary(points: &[[f64; 2]]) -> Option<Summary> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let per_point: Vec<f64> = (0..n)
        .map(|i| (0..n).filter(|&j| j != i).map(|j| distance(points[i], points[j])).sum::<f64>() / (n - 1) as f64)
        .collect();
    summarize(&per_point)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12 * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn summary_of_known_sample() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, Σ(x−x̄)² = 32, s² = 32/7.
        let s = summarize(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert_eq!(s.n, 8);
        assert!(close(s.mean, 5.0));
        assert!(close(s.sd, (32.0f64 / 7.0).sqrt()));
        assert!(close(s.se, (32.0f64 / 7.0).sqrt() / 8f64.sqrt()));
        assert_eq!(summarize(&[]), None);
        assert_eq!(mean(&[]), None);
        let one = summarize(&[3.5]).unwrap();
        assert_eq!((one.n, one.mean, one.sd, one.se), (1, 3.5, 0.0, 0.0));
    }

    #[test]
    fn variance_survives_a_large_offset() {
        let s = summarize(&[1e9 + 1.0, 1e9 + 2.0, 1e9 + 3.0]).unwrap();
        assert!((s.sd - 1.0).abs() < 1e-6, "{}", s.sd);
    }

    #[test]
    fn separation_of_error_bars() {
        let a = Summary { n: 5, mean: 10.0, sd: 0.0, se: 1.0 };
        let b = Summary { n: 5, mean: 12.5, sd: 0.0, se: 1.0 };
        let c = Summary { n: 5, mean: 11.5, sd: 0.0, se: 1.0 };
        assert!(a.separated_from(&b) && b.separated_from(&a));
        assert!(!a.separated_from(&c));
    }

    #[test]
    fn display_rounds_to_the_error() {
        let s = Summary { n: 5, mean: 123.456, sd: 0.0, se: 4.321 };
        assert_eq!(s.to_string(), "123.46 ± 4.32 (n = 5)");
        let s = Summary { n: 50, mean: 1234.5, sd: 0.0, se: 56.7 };
        assert_eq!(s.to_string(), "1234.5 ± 56.7 (n = 50)");
    }

    #[test]
    fn learning_curve_bins_then_averages_over_trials() {
        let trials = vec![vec![1.0, 3.0, 5.0, 7.0, 9.0], vec![3.0, 5.0, 7.0, 9.0, 11.0]];
        let c = learning_curve(&trials, 2);
        assert_eq!(c.len(), 3);
        // Bin 0: trial means 2 and 4 → mean 3, sd √2, se 1.
        assert_eq!((c[0].first, c[0].width), (0, 2));
        assert!(close(c[0].summary.mean, 3.0) && close(c[0].summary.se, 1.0));
        assert!(close(c[0].x(), 1.5));
        // Bin 2 holds episode 4 only.
        assert_eq!((c[2].first, c[2].width), (4, 1));
        assert!(close(c[2].summary.mean, 10.0));
        assert!(close(c[2].x(), 5.0));
        // window 1: one point per episode.
        let raw = learning_curve(&trials, 1);
        assert_eq!(raw.len(), 5);
        assert!(close(raw[3].summary.mean, 8.0));
        assert_eq!(learning_curve(&trials, 0), raw);
    }

    #[test]
    fn unfinished_trials_count_where_they_reached() {
        let trials = vec![vec![2.0, 2.0, 2.0, 2.0], vec![4.0, 4.0]];
        let c = learning_curve(&trials, 2);
        assert_eq!(c[0].summary.n, 2);
        assert!(close(c[0].summary.mean, 3.0));
        assert_eq!(c[1].summary.n, 1);
        assert!(close(c[1].summary.mean, 2.0));
        assert!(learning_curve(&[], 3).is_empty());
    }

    #[test]
    fn tail_summary_takes_the_last_fraction_of_each_trial() {
        let trials = vec![(1..=10).map(f64::from).collect::<Vec<_>>(), (11..=20).map(f64::from).collect()];
        // Last 20%: means 9.5 and 19.5.
        let s = tail_summary(&trials, 0.2).unwrap();
        assert!(close(s.mean, 14.5));
        assert!(close(s.se, 5.0));
        // A tiny fraction still takes one episode.
        assert!(close(tail_summary(&trials, 0.001).unwrap().mean, 15.0));
        assert_eq!(tail_summary(&[vec![]], 0.1), None);
    }

    #[test]
    fn pairwise_distances_of_a_square() {
        // Unit square: four sides of 1, two diagonals of √2.
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let want = (4.0 + 2.0 * 2f64.sqrt()) / 6.0;
        assert!(close(mean_pairwise_distance(&sq).unwrap(), want));
        let s = pairwise_distance_summary(&sq).unwrap();
        assert!(close(s.mean, want));
        // Every corner sees the same distances: no spread.
        assert!(s.se.abs() < 1e-15);
        assert_eq!(mean_pairwise_distance(&sq[..1]), None);
        assert_eq!(pairwise_distance_summary(&[]), None);
    }

    #[test]
    fn per_point_means_average_to_the_pairwise_mean() {
        let pts = [[0.0, 0.0], [3.0, 4.0], [6.0, 0.0], [1.0, 7.0], [-2.0, 2.5]];
        let s = pairwise_distance_summary(&pts).unwrap();
        assert!(close(s.mean, mean_pairwise_distance(&pts).unwrap()));
        assert!(s.se > 0.0);
    }

    #[test]
    fn display_digits_follow_the_error_between_none_and_six() {
        let show = |n, mean, se| Summary { n, mean, sd: 0.0, se }.to_string();
        // No spread: two decimals.
        assert_eq!(show(1, 400.0, 0.0), "400.00 ± 0.00 (n = 1)");
        // The s.e.'s third significant digit is the last one shown.
        assert_eq!(show(4, 0.042414, 0.004923), "0.04241 ± 0.00492 (n = 4)");
        assert_eq!(show(3, 58.333, 18.67), "58.3 ± 18.7 (n = 3)");
        assert_eq!(show(4, 88.25, 0.25), "88.250 ± 0.250 (n = 4)");
        assert_eq!(show(3, 1234.4, 100.0), "1234 ± 100 (n = 3)");
        // Never fewer than none, never more than six.
        assert_eq!(show(3, 123_456.7, 4321.0), "123457 ± 4321 (n = 3)");
        assert_eq!(show(2, 1.0, 1e-9), "1.000000 ± 0.000000 (n = 2)");
    }

    #[test]
    fn tail_summary_rounds_the_fraction_to_the_nearest_episode_count() {
        let trial = |n: usize| (1..=n).map(|e| e as f64).collect::<Vec<_>>();
        // 14 × 10 % = 1.4 → the last 1; 15 → 1.5 → the last 2; 25 → 2.5 → the last 3.
        assert!(close(tail_summary(&[trial(14)], 0.1).unwrap().mean, 14.0));
        assert!(close(tail_summary(&[trial(15)], 0.1).unwrap().mean, 14.5));
        assert!(close(tail_summary(&[trial(25)], 0.1).unwrap().mean, 24.0));
        // Across trials of different lengths, each its own tail; the s.e. over the trials.
        let s = tail_summary(&[trial(10), trial(20)], 0.1).unwrap();
        assert_eq!(s.n, 2);
        assert!(close(s.mean, (10.0 + 19.5) / 2.0));
        assert!(close(s.se, 4.75));
    }
}
