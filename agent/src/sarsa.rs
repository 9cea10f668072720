//! Tabular Sarsa(λ) with replacing traces, for flat actions and for options (SMDP).
//!
//! A decision is an action (or option) `a` taken in state `s` that ran for `k ≥ 1`
//! primitive steps, earned `R = Σ_{i<k} γ^i r_i` and led to `s'`, where the policy picks
//! `a'`. The update is
//!
//! ```text
//! δ = R + γ^k Q(s', a') − Q(s, a)         (δ = R − Q(s, a) if s' is terminal)
//! e(s, a) ← 1                              (replacing trace)
//! Q(x, b) ← Q(x, b) + α δ e(x, b)          for every traced pair
//! e(x, b) ← d_k e(x, b), dropped when < trace_threshold
//! ```
//!
//! with `d_k = λγ^k` ([`TraceDecay::PerDecision`], the default) or `(λγ)^k`
//! ([`TraceDecay::PerStep`]). With `k = 1` at every decision this is exactly flat
//! Sarsa(λ). [`Sarsa::update`] reports a decision the episode goes on from, [`Sarsa::end`]
//! one that ended it. A terminal state ([`End::Terminal`]) is never bootstrapped; a timeout
//! ([`End::Truncated`]) is not terminal: it bootstraps from `Q(s', a')`, then clears the traces.
//!
//! Actions are picked ε-greedily with `ε = SarsaParams::epsilon(t)`, `t` the learner's own
//! count of primitive steps (the sum of the `k`s it was given). Ties for the greedy action
//! are broken uniformly at random with the caller's rng, so an untrained table with equal
//! `Q₀` does not always favour action 0; one draw is made only when there is a tie.
//!
//! States are any `Copy + Eq + Hash` key (a Top-N tuple, a navigation tuple, a grid cell);
//! the table hashes them with a fixed hasher, so a run never depends on a random seed of
//! `std`'s hasher. Q rows live in one arena; only meeting a new state allocates.
//!
//! ```
//! use soda_agent::sarsa::{End, Sarsa};
//! use soda_shared::config::SarsaParams;
//! use soda_shared::seed::{stream, Purpose};
//!
//! // A corridor of 5 cells; action 1 moves right, action 0 left; cell 4 is the goal.
//! let params = SarsaParams { epsilon_0: 0.1, epsilon_inf: 0.1, ..SarsaParams::navigation() };
//! let mut learner: Sarsa<u8> = Sarsa::new(params, 2);
//! let mut rng = stream(1, 0, Purpose::Agent);
//! let mut last = 0;
//! for _ in 0..50 {
//!     let (mut s, mut a) = (0u8, learner.begin(0, &mut rng));
//!     let mut steps = 0;
//!     loop {
//!         s = if a == 1 { s + 1 } else { s.saturating_sub(1) };
//!         steps += 1;
//!         if s == 4 {
//!             learner.end(0.0, 1, End::Terminal, &mut rng);
//!             break;
//!         }
//!         a = learner.update(-1.0, 1, s, &mut rng);
//!     }
//!     last = steps;
//! }
//! assert!(last < 10, "the corridor is learned: {last} steps");
//! ```

use rand::RngExt;
use soda_shared::config::{SarsaParams, TraceDecay};
use soda_shared::seed::SodaRng;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hash, Hasher};

/// A small fixed hasher (the Fx multiply-rotate, finished with SplitMix64's mixer):
/// deterministic across runs and platforms, and fast on short integer keys.
#[derive(Debug, Default, Clone, Copy)]
pub struct KeyHasher {
    hash: u64,
}

impl KeyHasher {
    const K: u64 = 0x51_7c_c1_b7_27_22_0a_95;
    #[inline]
    fn add(&mut self, word: u64) {
        self.hash = (self.hash.rotate_left(5) ^ word).wrapping_mul(Self::K);
    }
}

impl Hasher for KeyHasher {
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.add(u64::from_le_bytes(c.try_into().expect("8-byte chunk")));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut buf = [0u8; 8];
            buf[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(buf) ^ ((rest.len() as u64) << 56));
        }
    }
    fn write_u8(&mut self, i: u8) {
        self.add(i as u64);
    }
    fn write_u16(&mut self, i: u16) {
        self.add(i as u64);
    }
    fn write_u32(&mut self, i: u32) {
        self.add(i as u64);
    }
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
    fn finish(&self) -> u64 {
        let mut z = self.hash;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

/// How the episode of a decision ended (see [`Sarsa::end`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End<S> {
    /// The episode reached a terminal state: no bootstrap.
    Terminal,
    /// The episode was cut off (a timeout) in this state, which is not terminal: bootstrap
    /// from the policy's action there.
    Truncated(S),
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Trace {
    row: u32,
    action: u32,
    e: f64,
}

/// A tabular Sarsa(λ) learner over states `S` and actions `0..n_actions`.
#[derive(Debug, Clone)]
pub struct Sarsa<S> {
    params: SarsaParams,
    n_actions: usize,
    index: HashMap<S, u32, BuildHasherDefault<KeyHasher>>,
    /// Row `r` holds `Q(s_r, ·)` at `q[r·n .. (r+1)·n]`.
    q: Vec<f64>,
    traces: Vec<Trace>,
    /// Primitive steps learned from (drives ε).
    steps: u64,
    /// The pair whose outcome the next `update` or `end` reports.
    current: Option<(u32, u32)>,
}

impl<S: Copy + Eq + Hash> Sarsa<S> {
    /// A learner whose every `Q(s, a)` starts at `params.q0`.
    ///
    /// # Panics
    /// If `n_actions` is 0.
    pub fn new(params: SarsaParams, n_actions: usize) -> Self {
        assert!(n_actions > 0, "Sarsa::new: a learner needs at least one action");
        Self {
            params,
            n_actions,
            index: HashMap::default(),
            q: Vec::new(),
            traces: Vec::new(),
            steps: 0,
            current: None,
        }
    }

    pub fn params(&self) -> &SarsaParams {
        &self.params
    }
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }
    /// Primitive steps this learner has learned from (the `t` of `ε_t`).
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// The ε the next selection uses.
    pub fn epsilon(&self) -> f64 {
        self.params.epsilon(self.steps)
    }
    /// Distinct states met so far.
    pub fn states(&self) -> usize {
        self.index.len()
    }
    /// Pairs that currently carry a trace.
    pub fn traces(&self) -> usize {
        self.traces.len()
    }
    /// True between [`Sarsa::begin`] and [`Sarsa::end`].
    pub fn in_episode(&self) -> bool {
        self.current.is_some()
    }
    /// `Q(s, ·)`, or `None` if `s` was never met (then every value is `Q₀`).
    pub fn q_values(&self, s: &S) -> Option<&[f64]> {
        self.index.get(s).map(|&r| self.row(r))
    }
    /// `Q(s, a)`.
    pub fn value(&self, s: &S, a: usize) -> f64 {
        self.q_values(s).map_or(self.params.q0, |row| row[a])
    }
    /// Every met state with its row, in no particular order (for inspection and tests).
    pub fn table(&self) -> impl Iterator<Item = (&S, &[f64])> {
        self.index.iter().map(|(s, &r)| (s, self.row(r)))
    }

    /// Every met state with its row, sorted by state: an order that depends only on the
    /// table's content (what a saved file is written in).
    pub fn sorted_table(&self) -> Vec<(S, &[f64])>
    where
        S: Ord,
    {
        let mut rows: Vec<(S, &[f64])> = self.table().map(|(s, q)| (*s, q)).collect();
        rows.sort_by_key(|r| r.0);
        rows
    }

    /// Replaces what this learner learned by `rows` (each `n_actions` long) and the step
    /// count `steps` (its ε clock); no decision is current and no trace is left. The
    /// parameters stay this learner's. Returns the length of the first row of another width.
    pub(crate) fn restore(&mut self, steps: u64, rows: &[(S, Vec<f64>)]) -> Result<(), usize> {
        if let Some((_, bad)) = rows.iter().find(|(_, q)| q.len() != self.n_actions) {
            return Err(bad.len());
        }
        self.index.clear();
        self.q.clear();
        self.traces.clear();
        self.current = None;
        self.steps = steps;
        for (s, q) in rows {
            let r = self.row_of(*s);
            self.q[r as usize * self.n_actions..(r as usize + 1) * self.n_actions].copy_from_slice(q);
        }
        Ok(())
    }

    fn row(&self, r: u32) -> &[f64] {
        let n = self.n_actions;
        &self.q[r as usize * n..(r as usize + 1) * n]
    }

    fn row_of(&mut self, s: S) -> u32 {
        if let Some(&r) = self.index.get(&s) {
            return r;
        }
        let r = u32::try_from(self.index.len()).expect("Sarsa: more than 2^32 states");
        self.q.resize(self.q.len() + self.n_actions, self.params.q0);
        self.index.insert(s, r);
        r
    }

    /// The greedy action of row `r`, ties broken uniformly with `rng`.
    fn argmax(&self, r: u32, rng: &mut SodaRng) -> u32 {
        let row = self.row(r);
        let mut best = f64::NEG_INFINITY;
        let mut ties = 0u32;
        for &v in row {
            if v > best {
                best = v;
                ties = 1;
            } else if v == best {
                ties += 1;
            }
        }
        let mut pick = if ties > 1 { rng.random_range(0..ties) } else { 0 };
        for (a, &v) in row.iter().enumerate() {
            if v == best {
                if pick == 0 {
                    return a as u32;
                }
                pick -= 1;
            }
        }
        unreachable!("a row always has a maximum")
    }

    /// ε-greedy: with probability ε a uniformly random action, else the greedy one.
    fn select_row(&self, r: u32, rng: &mut SodaRng) -> u32 {
        let eps = self.epsilon();
        if eps > 0.0 && rng.random::<f64>() < eps {
            rng.random_range(0..self.n_actions as u32)
        } else {
            self.argmax(r, rng)
        }
    }

    /// The ε-greedy action in `s`, without learning anything (a new `s` gets a row).
    pub fn select(&mut self, s: S, rng: &mut SodaRng) -> usize {
        let r = self.row_of(s);
        self.select_row(r, rng) as usize
    }

    /// The greedy action in `s` (ties broken with `rng`), without exploring or learning.
    pub fn greedy(&mut self, s: S, rng: &mut SodaRng) -> usize {
        let r = self.row_of(s);
        self.argmax(r, rng) as usize
    }

    /// Starts an episode in `s`: clears all traces and returns the first action.
    pub fn begin(&mut self, s: S, rng: &mut SodaRng) -> usize {
        self.traces.clear();
        let r = self.row_of(s);
        let a = self.select_row(r, rng);
        self.current = Some((r, a));
        a as usize
    }

    /// Reports the outcome of the current decision, after which the episode goes on from
    /// `next`: it lasted `k ≥ 1` primitive steps and earned the discounted reward
    /// `reward = Σ_{i<k} γ^i r_i` (see [`SmdpReturn`]). Returns the next action, picked in
    /// `next`, which becomes the current decision.
    ///
    /// # Panics
    /// If no decision is current (call [`Sarsa::begin`] first) or `k` is 0.
    pub fn update(&mut self, reward: f64, k: u32, next: S, rng: &mut SodaRng) -> usize {
        let taken = self.take_current(k);
        let following = self.pick(next, rng);
        let gamma_k = self.params.gamma.powi(k as i32);
        self.learn(taken, reward + gamma_k * self.q_of(following));
        let p = &self.params;
        let d = match p.trace_decay {
            TraceDecay::PerStep => (p.lambda * p.gamma).powi(k as i32),
            TraceDecay::PerDecision => p.lambda * gamma_k,
        };
        let threshold = p.trace_threshold;
        self.traces.retain_mut(|t| {
            t.e *= d;
            t.e >= threshold
        });
        self.current = Some(following);
        following.1 as usize
    }

    /// Reports the outcome of the current decision, which ended the episode as `end` says,
    /// like [`Sarsa::update`]; then clears the traces. No decision is current afterwards.
    ///
    /// # Panics
    /// If no decision is current (call [`Sarsa::begin`] first) or `k` is 0.
    pub fn end(&mut self, reward: f64, k: u32, end: End<S>, rng: &mut SodaRng) {
        let taken = self.take_current(k);
        let target = match end {
            End::Terminal => reward,
            End::Truncated(s) => {
                let following = self.pick(s, rng);
                reward + self.params.gamma.powi(k as i32) * self.q_of(following)
            }
        };
        self.learn(taken, target);
        self.traces.clear();
    }

    /// Takes the current decision, which lasted `k` steps, and counts those steps (before
    /// the next selection: they drive its ε).
    fn take_current(&mut self, k: u32) -> (u32, u32) {
        let pair = self.current.take().expect("Sarsa: no current decision; call begin first");
        assert!(k > 0, "Sarsa: a decision lasts at least one step");
        self.steps += k as u64;
        pair
    }

    /// The policy's (row, action) pair in `s` (a new `s` gets a row).
    fn pick(&mut self, s: S, rng: &mut SodaRng) -> (u32, u32) {
        let r = self.row_of(s);
        (r, self.select_row(r, rng))
    }

    fn q_of(&self, (row, action): (u32, u32)) -> f64 {
        self.q[row as usize * self.n_actions + action as usize]
    }

    /// `δ = target − Q(taken)`, applied along every trace after a replacing trace on `taken`.
    fn learn(&mut self, taken: (u32, u32), target: f64) {
        let (row, action) = taken;
        let delta = target - self.q_of(taken);
        match self.traces.iter_mut().find(|t| t.row == row && t.action == action) {
            Some(t) => t.e = 1.0,
            None => self.traces.push(Trace { row, action, e: 1.0 }),
        }
        let step = self.params.alpha * delta;
        let n = self.n_actions;
        for t in &self.traces {
            self.q[t.row as usize * n + t.action as usize] += step * t.e;
        }
    }

    /// Forgets the current decision without learning from it (and clears the traces).
    pub(crate) fn abandon(&mut self) {
        self.current = None;
        self.traces.clear();
    }
}

/// The discounted return of one decision as its steps come in: `R = Σ_{i<k} γ^i r_i`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmdpReturn {
    gamma: f64,
    ret: f64,
    discount: f64,
    k: u32,
}

impl SmdpReturn {
    pub fn new(gamma: f64) -> Self {
        Self { gamma, ret: 0.0, discount: 1.0, k: 0 }
    }
    /// Adds the reward of the next primitive step.
    pub fn push(&mut self, r: f64) {
        self.ret += self.discount * r;
        self.discount *= self.gamma;
        self.k += 1;
    }
    /// `R` so far.
    pub fn ret(&self) -> f64 {
        self.ret
    }
    /// Steps so far.
    pub fn k(&self) -> u32 {
        self.k
    }
    /// Returns `(R, k)` and starts the next decision.
    pub fn take(&mut self) -> (f64, u32) {
        let out = (self.ret, self.k);
        *self = Self::new(self.gamma);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use soda_shared::seed::{Purpose, stream};

    fn rng() -> SodaRng {
        stream(3, 0, Purpose::Agent)
    }

    fn greedy_params(alpha: f64, gamma: f64, lambda: f64) -> SarsaParams {
        SarsaParams { alpha, gamma, lambda, epsilon_0: 0.0, epsilon_inf: 0.0, q0: 0.0, ..SarsaParams::navigation() }
    }

    /// Chain A → B → C (terminal), one action, r = 1 then 2; α 0.5, γ 0.9, λ 0.8.
    /// Worked by hand:
    /// ep 1: δ_A = 1 + 0.9·0 − 0 = 1 → Q_A = 0.5; e_A = 0.72.
    ///       δ_B = 2 − 0 = 2 → Q_B = 1, Q_A = 0.5 + 0.5·2·0.72 = 1.22.
    /// ep 2: δ_A = 1 + 0.9·1 − 1.22 = 0.68 → Q_A = 1.56; δ_B = 2 − 1 = 1 → Q_B = 1.5,
    ///       Q_A = 1.56 + 0.5·1·0.72 = 1.92.
    #[test]
    fn three_state_chain_matches_hand_worked_updates() {
        let mut l: Sarsa<char> = Sarsa::new(greedy_params(0.5, 0.9, 0.8), 1);
        let mut r = rng();
        let expected = [(1.22, 1.0), (1.92, 1.5)];
        for (qa, qb) in expected {
            l.begin('A', &mut r);
            assert_eq!(l.update(1.0, 1, 'B', &mut r), 0);
            assert_eq!(l.traces(), 1);
            l.end(2.0, 1, End::Terminal, &mut r);
            assert!(!l.in_episode());
            assert!((l.value(&'A', 0) - qa).abs() < 1e-12, "Q_A {}", l.value(&'A', 0));
            assert!((l.value(&'B', 0) - qb).abs() < 1e-12, "Q_B {}", l.value(&'B', 0));
            assert_eq!(l.traces(), 0);
        }
    }

    /// A self-loop A → A → T with r = 0 then 1, α 0.5, γ 1, λ 1: replacing traces keep
    /// e_A at 1 on the revisit (accumulating ones would make it 2).
    /// δ1 = 0 + Q_A − Q_A = 0; then δ2 = 1 − 0 = 1 and Q_A = 0.5·1·1 = 0.5 (accumulating: 1.0).
    #[test]
    fn traces_are_replacing_not_accumulating() {
        let mut l: Sarsa<char> = Sarsa::new(greedy_params(0.5, 1.0, 1.0), 1);
        let mut r = rng();
        l.begin('A', &mut r);
        l.update(0.0, 1, 'A', &mut r);
        l.end(1.0, 1, End::Terminal, &mut r);
        assert!((l.value(&'A', 0) - 0.5).abs() < 1e-12, "{}", l.value(&'A', 0));
    }

    #[test]
    fn traces_below_threshold_are_pruned() {
        // λγ = 0.5, threshold 0.1: a trace lives through 0.5, 0.25, 0.125, then goes.
        let mut p = greedy_params(0.1, 1.0, 0.5);
        p.trace_threshold = 0.1;
        let mut l: Sarsa<u32> = Sarsa::new(p, 1);
        let mut r = rng();
        l.begin(0, &mut r);
        let mut counts = vec![];
        for s in 1..8 {
            l.update(0.0, 1, s, &mut r);
            counts.push(l.traces());
        }
        assert_eq!(counts, [1, 2, 3, 3, 3, 3, 3]);
    }

    #[test]
    fn smdp_decay_follows_the_configured_rule() {
        // One decision of k = 3 steps then a second; the first pair's trace at the second
        // update is d_3: (λγ)^3 or λγ^3. Read it off the Q change: ΔQ_first = α δ d_3.
        for (kind, d3) in
            [(TraceDecay::PerStep, (0.8f64 * 0.9).powi(3)), (TraceDecay::PerDecision, 0.8 * 0.9f64.powi(3))]
        {
            let mut p = greedy_params(0.5, 0.9, 0.8);
            p.trace_decay = kind;
            let mut l: Sarsa<u8> = Sarsa::new(p, 1);
            let mut r = rng();
            l.begin(0, &mut r);
            l.update(0.0, 3, 1, &mut r); // δ = 0: nothing moves
            l.end(1.0, 1, End::Terminal, &mut r); // δ = 1
            assert!((l.value(&0, 0) - 0.5 * d3).abs() < 1e-12, "{kind:?}: {}", l.value(&0, 0));
            assert_eq!(l.value(&1, 0), 0.5);
        }
    }

    /// The discount trap: from s0, option `long` runs 10 steps with r = 0 into s1, where one
    /// step to the terminal earns 10; option `short` reaches the terminal in one step with 5.
    /// With γ = 0.9, Q(s0, long) = γ^10·10 = 3.49 < 5, so `short` is right; a learner that
    /// bootstrapped with γ instead of γ^10 would value `long` at 9 and take it.
    #[test]
    fn discount_trap_uses_gamma_to_the_k() {
        let mut p = greedy_params(0.2, 0.9, 0.0);
        p.epsilon_0 = 0.5;
        p.epsilon_inf = 0.5;
        let mut l: Sarsa<u8> = Sarsa::new(p, 2);
        let mut r = rng();
        for _ in 0..400 {
            let a = l.begin(0, &mut r);
            if a == 0 {
                // long: 10 steps of reward 0 (R = 0), then the one-step action from s1.
                l.update(0.0, 10, 1, &mut r);
                l.end(10.0, 1, End::Terminal, &mut r);
            } else {
                l.end(5.0, 1, End::Terminal, &mut r);
            }
        }
        let long = l.value(&0, 0);
        let short = l.value(&0, 1);
        assert!((long - 0.9f64.powi(10) * 10.0).abs() < 0.05, "Q(s0, long) = {long}");
        assert!((short - 5.0).abs() < 0.05, "Q(s0, short) = {short}");
        assert_eq!(l.greedy(0, &mut r), 1);
    }

    #[test]
    fn truncation_bootstraps_but_terminal_does_not() {
        let mut l: Sarsa<u8> = Sarsa::new(SarsaParams { q0: 2.0, ..greedy_params(0.5, 1.0, 0.0) }, 1);
        let mut r = rng();
        l.begin(0, &mut r);
        l.end(-1.0, 1, End::Truncated(1), &mut r);
        // δ = −1 + 2 − 2 = −1 → 1.5
        assert_eq!(l.value(&0, 0), 1.5);
        assert!(!l.in_episode());
        l.begin(0, &mut r);
        l.end(-1.0, 1, End::Terminal, &mut r);
        // δ = −1 − 1.5 → 1.5 − 1.25
        assert_eq!(l.value(&0, 0), 0.25);
    }

    #[test]
    fn ties_are_broken_by_the_rng_and_only_ties_draw() {
        let mut l: Sarsa<u8> = Sarsa::new(greedy_params(0.5, 1.0, 0.0), 4);
        let mut r = rng();
        let mut seen = [0u32; 4];
        for _ in 0..400 {
            seen[l.greedy(0, &mut r)] += 1;
        }
        assert!(seen.iter().all(|&c| c > 60), "ties spread over all actions: {seen:?}");
        // A unique maximum draws nothing from the rng.
        l.begin(0, &mut r);
        let a = l.update(0.0, 1, 9, &mut r);
        l.end(1.0, 1, End::Terminal, &mut r);
        let (mut r1, mut r2) = (rng(), rng());
        assert_eq!(l.greedy(9, &mut r1), a);
        assert_eq!(l.value(&9, a), 0.5);
        use rand::Rng;
        assert_eq!(r1.next_u64(), r2.next_u64());
    }

    #[test]
    fn epsilon_counts_primitive_steps() {
        let mut l: Sarsa<u8> = Sarsa::new(SarsaParams::trajectory_following(), 3);
        let mut r = rng();
        l.begin(0, &mut r);
        l.update(0.0, 400, 0, &mut r);
        assert_eq!(l.steps(), 400);
        let p = SarsaParams::trajectory_following();
        assert_eq!(l.epsilon(), p.epsilon(400));
    }

    #[test]
    fn smdp_return_discounts_each_step() {
        let mut g = SmdpReturn::new(0.5);
        for r in [1.0, 1.0, 4.0] {
            g.push(r);
        }
        assert_eq!(g.take(), (1.0 + 0.5 + 1.0, 3));
        assert_eq!(g.k(), 0);
    }
}
