//! Learning parameters of the options and the navigation agents (paper §4.2–§4.4).

use super::{Invalid, Validate, non_negative, positive, within};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Tabular Sarsa(λ) with replacing traces and annealed ε-greedy selection.
/// `ε_t = ε_∞ + (ε_0 − ε_∞)·2^(−t/h)`, t counted in the learner's own primitive steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SarsaParams {
    /// λ, the eligibility-trace decay (per decision or per step: `trace_decay`), no unit (0–1).
    pub lambda: f64,
    /// α, the learning rate, no unit (0–1).
    pub alpha: f64,
    /// γ, the discount per primitive step, no unit (0–1).
    pub gamma: f64,
    /// ε_0, the probability of a random action at the start, no unit (0–1).
    pub epsilon_0: f64,
    /// ε_∞, the probability of a random action it anneals to, no unit (0–1).
    pub epsilon_inf: f64,
    /// h, the half-life of ε, in primitive steps.
    pub half_life: f64,
    /// Initial Q value of every state-action pair, in reward units.
    pub q0: f64,
    /// Traces below this are dropped, so a long episode stays cheap; no unit.
    pub trace_threshold: f64,
    /// How traces decay after a decision that lasted k primitive steps (SMDP updates).
    pub trace_decay: TraceDecay,
}

/// The decay of eligibility traces after a temporally extended decision of k steps.
/// Both reduce to the flat `λγ` when k = 1; they differ for options (with γ = 1, the
/// navigation setting, `PerStep` gives λ^k and `PerDecision` gives λ).
///
/// The default is `PerDecision`: λ is the SMDP learner's per-decision parameter. Measured on
/// the T-maze options agent (1 trial, seed 1, 300 episodes): with `PerDecision` episodes fell
/// from ~9,500 to ~900 steps after episode 200; with `PerStep` (a trace is gone after one
/// option of ~40 steps, 0.9^40 ≈ 0.015) no block of 10 episodes reached the goal more than
/// 4 times.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum TraceDecay {
    /// `(λγ)^k`: as if λγ applied at every primitive step the option took.
    PerStep,
    /// `λ·γ^k`: λ once per decision, γ per step (BURLAP's `SarsaLam`).
    #[default]
    PerDecision,
}

impl Default for SarsaParams {
    /// The navigation learner of §4.4.
    fn default() -> Self {
        Self::navigation()
    }
}

impl SarsaParams {
    /// §4.4: λ 0.9, α 0.1, γ 1.0, Q₀ 0, ε 0.1 → 0.01, half-life 100,000 primitive steps.
    pub fn navigation() -> Self {
        Self {
            lambda: 0.9,
            alpha: 0.1,
            gamma: 1.0,
            epsilon_0: 0.1,
            epsilon_inf: 0.01,
            half_life: 100_000.0,
            q0: 0.0,
            trace_threshold: 1e-4,
            trace_decay: TraceDecay::PerDecision,
        }
    }
    /// §4.2: λ 0.9, α 0.1, γ 1.0, ε 1.0 → 0.001 with half-life 400 steps, Q₀ 0.
    pub fn trajectory_following() -> Self {
        Self { epsilon_0: 1.0, epsilon_inf: 0.001, half_life: 400.0, ..Self::navigation() }
    }
    /// §4.3: λ 0.9, α 0.1, γ 0.997, no ε-greedy, Q₀ 1.0 (optimistic).
    pub(crate) fn hill_climbing() -> Self {
        Self { gamma: 0.997, epsilon_0: 0.0, epsilon_inf: 0.0, q0: 1.0, ..Self::navigation() }
    }
    /// ε after `t` steps.
    pub fn epsilon(&self, t: u64) -> f64 {
        if self.half_life <= 0.0 {
            return self.epsilon_inf;
        }
        self.epsilon_inf + (self.epsilon_0 - self.epsilon_inf) * (-(t as f64) / self.half_life).exp2()
    }
    fn check(&self, at: &str) -> Result<(), Invalid> {
        within(&format!("{at}.lambda"), self.lambda, 0.0, 1.0)?;
        within(&format!("{at}.alpha"), self.alpha, 0.0, 1.0)?;
        within(&format!("{at}.gamma"), self.gamma, 0.0, 1.0)?;
        within(&format!("{at}.epsilon_0"), self.epsilon_0, 0.0, 1.0)?;
        within(&format!("{at}.epsilon_inf"), self.epsilon_inf, 0.0, 1.0)?;
        non_negative(&format!("{at}.half_life"), self.half_life)?;
        if !self.q0.is_finite() {
            return Err(Invalid::new(format!("{at}.q0"), "is not finite", "use a finite number"));
        }
        non_negative(&format!("{at}.trace_threshold"), self.trace_threshold)
    }
}

/// Trajectory-following options TF_ij (§3.3, §4.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct TfConfig {
    /// The TF options' learner (§4.2).
    pub sarsa: SarsaParams,
    /// N of the Top-N state, in units (prototypes): the top three winners (§4.2).
    pub top_n: usize,
    /// c_TF, the weight of the corrective component of Eq. 3, no unit: 0.1 (§4.2).
    pub c_tf: f64,
    /// Also terminate (β = 1) on a stalled step. Not in Eq. 1: our reading. A robot that
    /// drives into a wall sees the same scan every tick, so under Eq. 1 alone its TF option
    /// (and the open-loop macro) would never end and the episode would run to its timeout.
    pub stall_terminates: bool,
}

impl Default for TfConfig {
    fn default() -> Self {
        Self { sarsa: SarsaParams::trajectory_following(), top_n: 3, c_tf: 0.1, stall_terminates: true }
    }
}

/// Hill-climbing options HC_i (§3.4, §4.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct HcConfig {
    /// The HC options' learner (§4.3).
    pub sarsa: SarsaParams,
    /// N of the Top-N state, in units (prototypes): 4 (§4.3 shows n = 4).
    pub top_n: usize,
    /// c_w, the window of Eq. 4: 10 steps.
    pub c_w: usize,
    /// c_stop, the threshold of Eq. 4, a change of feature value (features lie in 0–1, no unit): 0.005.
    pub c_stop: f64,
    /// c_R1, the weight of Δf in Eq. 5, reward per unit of feature value: 10.
    pub c_r1: f64,
    /// c_R2, the step penalty of Eq. 5, reward per primitive step: 0.001.
    pub c_r2: f64,
    /// The hard-coded HC macro (the baseline) takes its best probe only if that raises the
    /// feature by more than this (a feature value, no unit); else it stops. 0: "stop when no probe improves f". Not in
    /// the paper. Measured (T-maze, seed 1, 200 episodes): with 0 the macro ran 50–180 steps
    /// an episode, with c_stop (0.005) 23–32 steps, at much the same maximum feature.
    pub macro_min_gain: f64,
    /// Cut a learned HC option off after this many primitive steps (a truncation: its learner
    /// bootstraps). Not in the paper, whose Eq. 4 is the only termination: `None` (the
    /// default) is the paper's rule. Why a cap can be needed under `stop_rule = "mean_abs"`:
    /// turning changes a feature by about 0.02 a step (4 × c_stop) on the T-maze, so an
    /// untrained HC that spins in place never meets Eq. 4 and can run for a thousand steps
    /// inside one navigation decision.
    pub max_steps: Option<u32>,
    /// Multiplies a¹ (the forward part) of every action the HC options and the HC macro take,
    /// no unit. Not in the paper, whose one motor interface (§4.4: 500 mm/s in ACES) serves
    /// every option: `None` (the default) is the paper's rule. 0.5 in ACES climbs at the
    /// T-maze's 250 mm/s while TF keeps 500 mm/s: a diagnostic of whether Eq. 4 can end an HC
    /// option there.
    pub forward_factor: Option<f64>,
    /// Which average of the window's step-to-step changes Eq. 4 compares with c_stop. The
    /// printed equation is garbled (its summation index is not in the summand), so each
    /// reading is a setting.
    pub stop_rule: HcStopRule,
    /// When Eq. 4 may first end an option: once the window holds c_w changes (the equation's
    /// y_{t−c_w} … y_t), or from the first step on a window that fills from the option's start.
    pub window_fill: HcWindowFill,
    /// Also end a learned HC option (β = 1, terminal) on a step where its unit no longer wins,
    /// as the options framework ends an option outside its initiation set. Not in the paper,
    /// whose Eq. 4 is the only HC termination: `false` (the default) is the paper's rule.
    pub ends_outside: bool,
}

/// The statistic of Eq. 4 over the window's last c_w changes Δf = f_t − f_{t−1}.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum HcStopRule {
    /// `Σ|Δf| / c_w`: the bars on each change, as printed. An option oscillating about a peak
    /// changes f by several c_stop a step and so does not stop there.
    MeanAbs,
    /// `|Σ Δf| / c_w = |f_t − f_{t−c_w}| / c_w`: the magnitude of "the average step-to-step
    /// change"; steps up and down about a peak cancel, so the option stops at the top.
    AbsMean,
    /// `Σ Δf / c_w = (f_t − f_{t−c_w}) / c_w`: the signed average; also stops on the way down.
    /// The default: the text's "the average step-to-step change … falls below a small fixed
    /// threshold", which ends the climb where f stops rising, "at the local maximum".
    #[default]
    Mean,
}

/// When the window of Eq. 4 is tested.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum HcWindowFill {
    /// Only once it holds c_w changes: an HC option runs at least c_w steps.
    #[default]
    Full,
    /// From the first step, averaging the changes since the option started (at most c_w).
    Partial,
}

impl Default for HcConfig {
    fn default() -> Self {
        Self {
            sarsa: SarsaParams::hill_climbing(),
            top_n: 4,
            c_w: 10,
            c_stop: 0.005,
            c_r1: 10.0,
            c_r2: 0.001,
            macro_min_gain: 0.0,
            max_steps: None,
            forward_factor: None,
            stop_rule: HcStopRule::default(),
            window_fill: HcWindowFill::Full,
            ends_outside: false,
        }
    }
}

/// The navigation task (§4.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct NavConfig {
    /// The navigation learner over primitives, macros or options (§4.4).
    pub sarsa: SarsaParams,
    /// Reward on reaching the goal, in reward units: 0.
    pub reward_goal: f64,
    /// Reward for a primitive step, in reward units: −1.
    pub reward_step: f64,
    /// Reward for a primitive step that stalls, in reward units: −6 (in place of the step's −1).
    pub reward_stall: f64,
    /// Primitive steps before an episode times out: 10,000 (30,000 in ACES).
    pub timeout: u64,
    /// Add the position tile to the state (ACES).
    pub use_tile: bool,
}

impl Default for NavConfig {
    fn default() -> Self {
        Self {
            sarsa: SarsaParams::navigation(),
            reward_goal: 0.0,
            reward_step: -1.0,
            reward_stall: -6.0,
            timeout: 10_000,
            use_tile: false,
        }
    }
}

/// Everything an agent is configured with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(default, deny_unknown_fields)]
pub struct AgentConfig {
    /// The navigation task (§4.4).
    pub nav: NavConfig,
    /// Trajectory-following options TF_ij (§3.3, §4.2).
    pub tf: TfConfig,
    /// Hill-climbing options HC_i (§3.4, §4.3).
    pub hc: HcConfig,
    /// The random walk that trains the GNG (§2.1).
    pub babble: BabbleConfig,
}

impl AgentConfig {
    /// The ACES navigation task (§4.4): a 30,000-step timeout, the position tile in the state.
    pub fn aces() -> Self {
        let mut a = Self::default();
        a.nav.timeout = 30_000;
        a.nav.use_tile = true;
        a
    }
}

/// The random walk over A⁰ that trains the GNG (§2.1): hold a uniformly random primitive
/// for a uniformly random number of ticks in `min_hold..=max_hold`, and draw a new one at
/// once on a stalled step. Not given in the paper: our choice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct BabbleConfig {
    /// The shortest hold of a primitive, ticks: 1.
    pub min_hold: u32,
    /// The longest hold of a primitive, ticks: 30 (0.75 m forward or 60° of turn at the T-maze's
    /// motor basis).
    pub max_hold: u32,
    /// The walk over TF options (ACES) also ends the running option on a stalled step (a
    /// truncation for its learner), as the primitive walk draws a new primitive. Off by default,
    /// as in PLASTK, whose options end only by their own termination: with the exit, the TF
    /// learners bootstrap from the stalled state instead of ending at Eq. 2's terminal 0, and
    /// on the ACES probe every one of three networks learned worse.
    pub stall_ends_option: bool,
}

impl Default for BabbleConfig {
    fn default() -> Self {
        Self { min_hold: 1, max_hold: 30, stall_ends_option: false }
    }
}

impl Validate for AgentConfig {
    fn validate(&self) -> Result<(), Invalid> {
        self.nav.sarsa.check("nav.sarsa")?;
        self.tf.sarsa.check("tf.sarsa")?;
        self.hc.sarsa.check("hc.sarsa")?;
        if self.nav.timeout == 0 {
            return Err(Invalid::new("nav.timeout", "is 0", "use a number of steps ≥ 1 (the paper: 10000)"));
        }
        for (f, n) in [("tf.top_n", self.tf.top_n), ("hc.top_n", self.hc.top_n)] {
            if n == 0 || n > crate::msg::MAX_TOP_N {
                return Err(Invalid::new(f, format!("is {n}"), format!("use 1 to {}", crate::msg::MAX_TOP_N)));
            }
        }
        non_negative("tf.c_tf", self.tf.c_tf)?;
        if self.hc.c_w == 0 {
            return Err(Invalid::new("hc.c_w", "is 0", "use a window of at least 1 step (the paper: 10)"));
        }
        positive("hc.c_stop", self.hc.c_stop)?;
        if self.hc.max_steps == Some(0) {
            return Err(Invalid::new("hc.max_steps", "is 0", "leave it out (no limit, the paper) or use ≥ 1"));
        }
        if let Some(k) = self.hc.forward_factor {
            positive("hc.forward_factor", k)?;
        }
        non_negative("hc.c_r1", self.hc.c_r1)?;
        non_negative("hc.c_r2", self.hc.c_r2)?;
        non_negative("hc.macro_min_gain", self.hc.macro_min_gain)?;
        if self.babble.min_hold == 0 || self.babble.max_hold < self.babble.min_hold {
            return Err(Invalid::new(
                "babble.min_hold",
                format!("is {} with max_hold {}", self.babble.min_hold, self.babble.max_hold),
                "use 1 ≤ min_hold ≤ max_hold (defaults 1 and 30)",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn epsilon_halves_toward_its_floor() {
        let p = SarsaParams::trajectory_following();
        assert_eq!(p.epsilon(0), 1.0);
        let half = p.epsilon_inf + (p.epsilon_0 - p.epsilon_inf) / 2.0;
        assert!((p.epsilon(400) - half).abs() < 1e-12);
        assert!((p.epsilon(1_000_000) - p.epsilon_inf).abs() < 1e-9);
        assert_eq!(SarsaParams::hill_climbing().epsilon(0), 0.0);
    }

    #[test]
    fn added_fields_parse_default_and_validate() {
        let p = std::path::Path::new("agent.toml");
        let c: AgentConfig = crate::config::from_toml_str("[nav.sarsa]\ntrace_decay = \"per_step\"\n", p).unwrap();
        assert_eq!(c.nav.sarsa.trace_decay, TraceDecay::PerStep);
        assert_eq!(c.tf.sarsa.trace_decay, TraceDecay::PerDecision);
        assert!(c.tf.stall_terminates);
        let err = crate::config::from_toml_str::<AgentConfig>("[babble]\nmin_hold = 5\nmax_hold = 2\n", p).unwrap_err();
        assert!(err.to_string().contains("babble.min_hold"), "{err}");
        assert_eq!(c.hc.max_steps, None, "the paper's HC has no step limit");
        let c: AgentConfig = crate::config::from_toml_str("[hc]\nmax_steps = 50\n", p).unwrap();
        assert_eq!(c.hc.max_steps, Some(50));
        let err = crate::config::from_toml_str::<AgentConfig>("[hc]\nmax_steps = 0\n", p).unwrap_err();
        assert!(err.to_string().contains("hc.max_steps"), "{err}");
    }
}
