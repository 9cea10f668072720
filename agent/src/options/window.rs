//! Eq. 4's k-Markov termination window (§3.4), one home for its three readings.

use soda_shared::config::{HcStopRule, HcWindowFill};

/// The k-Markov termination test of Eq. 4 over the last `c_w` changes `Δf_i`.
///
/// `β = 1` when the window's statistic ([`HcStopRule`]) is below `c_stop`. The window fills
/// one step at a time from the option's start (the first Δ is the change over the first
/// step). With [`HcWindowFill::Full`] the option cannot terminate until it holds `c_w`
/// changes, so an HC option runs at least `c_w` steps, and the sum is divided by `c_w`;
/// with [`HcWindowFill::Partial`] it is tested from the first step, divided by what it
/// holds. The sum is recomputed over the window each step, so it never drifts.
#[derive(Debug, Clone, PartialEq)]
pub struct HcWindow {
    deltas: Box<[f64]>,
    len: usize,
    head: usize,
    rule: HcStopRule,
    fill: HcWindowFill,
}

impl HcWindow {
    /// # Panics
    /// If `c_w` is 0.
    pub(crate) fn new(c_w: usize, rule: HcStopRule, fill: HcWindowFill) -> Self {
        assert!(c_w > 0, "HcWindow: c_w must be at least 1");
        Self { deltas: vec![0.0; c_w].into_boxed_slice(), len: 0, head: 0, rule, fill }
    }
    pub(crate) fn clear(&mut self) {
        self.len = 0;
        self.head = 0;
    }
    /// Adds `Δf` of the latest step (signed; the rule takes magnitudes where it needs them).
    pub(crate) fn push(&mut self, delta: f64) {
        self.deltas[self.head] = delta;
        self.head = (self.head + 1) % self.deltas.len();
        self.len = (self.len + 1).min(self.deltas.len());
    }
    pub(crate) fn is_full(&self) -> bool {
        self.len == self.deltas.len()
    }
    /// The rule's average over what the window holds: the sum over `c_w` on a full-window
    /// test, over the changes held on a partial one (0 when empty).
    pub(crate) fn mean(&self) -> f64 {
        let held = &self.deltas[..self.len];
        let sum = match self.rule {
            HcStopRule::MeanAbs => held.iter().map(|d| d.abs()).sum::<f64>(),
            HcStopRule::AbsMean => held.iter().sum::<f64>().abs(),
            HcStopRule::Mean => held.iter().sum::<f64>(),
        };
        let over = match self.fill {
            HcWindowFill::Full => self.deltas.len(),
            HcWindowFill::Partial => self.len.max(1),
        };
        sum / over as f64
    }
    /// Eq. 4.
    pub(crate) fn terminates(&self, c_stop: f64) -> bool {
        let ready = match self.fill {
            HcWindowFill::Full => self.is_full(),
            HcWindowFill::Partial => self.len > 0,
        };
        ready && self.mean() < c_stop
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use HcStopRule::*;
    use HcWindowFill::*;

    #[test]
    fn hc_window_terminates_only_when_full_and_flat() {
        let mut w = HcWindow::new(3, HcStopRule::MeanAbs, HcWindowFill::Full);
        w.push(0.0);
        w.push(0.0);
        assert!(!w.terminates(0.005), "2 of 3: not full yet");
        w.push(0.0);
        assert!(w.terminates(0.005));
        w.push(0.03); // window 0, 0, 0.03: mean 0.01
        assert!(!w.terminates(0.005));
        w.push(-0.003);
        w.push(0.001); // 0.03, 0.003, 0.001
        assert!((w.mean() - (0.03 + 0.003 + 0.001) / 3.0).abs() < 1e-15);
        w.push(0.001); // 0.003, 0.001, 0.001
        assert!((w.mean() - 0.005 / 3.0).abs() < 1e-15);
        assert!(w.terminates(0.005));
    }

    #[test]
    fn hc_window_readings_differ_at_a_peak_and_on_the_way_down() {
        // An oscillation about a peak: up and down by 4 × c_stop.
        let peak = [0.02, -0.02, 0.02, -0.02];
        let on = |rule, fill, deltas: &[f64]| {
            let mut w = HcWindow::new(4, rule, fill);
            deltas.iter().for_each(|&d| w.push(d));
            w.terminates(0.005)
        };
        assert!(!on(MeanAbs, Full, &peak), "Σ|Δf|/c_w = 0.02: the printed reading climbs on");
        assert!(on(AbsMean, Full, &peak), "|ΣΔf|/c_w = 0: stops at the top");
        assert!(on(Mean, Full, &peak));
        let down = [-0.02, -0.02, -0.02, -0.02];
        assert!(!on(AbsMean, Full, &down), "falling fast is a change: |−0.02| ≥ c_stop");
        assert!(on(Mean, Full, &down), "the signed mean stops on the way down");
        assert!(!on(Mean, Full, &down[..3]), "not full yet");
        assert!(on(Mean, Partial, &down[..1]), "a partial window is tested from the first step");
        // Binary fractions, so the means are exact.
        let mut w = HcWindow::new(4, Mean, Partial);
        w.push(0.5);
        w.push(-0.25);
        assert_eq!(w.mean(), 0.125, "the partial mean divides by what it holds");
        assert!(!w.terminates(0.125));
        w.push(-0.25);
        assert!(w.terminates(0.125));
    }
}
