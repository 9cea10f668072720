//! The Growing Neural Gas (Fritzke 1995), with every disputed choice taken from [`GngParams`].
//!
//! One signal ξ is one call of [`Gng::train_one`]. The first two signals only place the two
//! initial units (w_0 = ξ_1, w_1 = ξ_2; linked iff `link_initial`); every later signal is an
//! *adaptation step*, Fritzke's steps 2–9:
//!
//! 1. s1, s2 = the nearest and second-nearest units (ties: the lower index).
//! 2. `E_s1 += ‖ξ − w_s1‖²` (or `‖ξ − w_s1‖` with `error = plain`), measured before the move.
//! 3. The edge update, before the move iff `move_new_s2` (then a newly linked s2 moves too):
//!    `age_then_refresh` ages every edge of s1 by one, then sets s1–s2 to age 0 (creating it);
//!    `refresh_then_age` sets s1–s2 to 0 first, then ages, so s1–s2 ends at age 1.
//! 4. `w_s1 += ε_b (ξ − w_s1)`, `w_n += ε_n (ξ − w_n)` for every neighbour n of s1.
//! 5. Edges with `age > a_max` (`≥` with `edge_removal = at_least`) are removed; with
//!    `remove_isolated`, so are the units they leave without edges. Only s1's edges age, so
//!    only they are checked. Removing a unit shifts the later units down one index (the
//!    survivors keep their order).
//! 6. If an insertion is due and growth is not stopped: q = the unit of largest error, f =
//!    q's neighbour of largest error (ties: the lower index); `w_r = (w_q + w_f) / 2` is
//!    appended as the last unit, edge q–f is replaced by q–r and r–f (age 0),
//!    `E_q ×= α`, `E_f ×= α`, and `E_r` follows `new_unit_error`. A q without neighbours
//!    (only possible with `remove_isolated = false`) inserts nothing.
//!    *Due*: with `insertion_counter = global`, the number of adaptation steps is a multiple
//!    of λ; with `since_last`, λ steps have been counted since the last insertion, counting
//!    only steps while growth is not stopped. *Stopped*: `units ≥ max_units`, or the mean
//!    error per unit is below `error_threshold`.
//! 7. Every error decays: `E ×= d` (`multiply`) or `E −= β E` (`subtract`).
//!
//! Counting adaptation steps (not signals) for λ makes a network initialised from two
//! signals behave, step for step, like Fritzke's network initialised at those two points.
//! Prototypes are f32 (scans are f32); errors and statistics are f64.

use crate::kernel::{sq_dist, sq_dist_f64};
use rand::RngExt;
use soda_shared::config::{
    Decay, EdgeOrder, EdgeRemoval, ErrorMeasure, GngParams, InsertionCounter, Invalid, NewUnitError, Validate,
};
use soda_shared::seed::SodaRng;

/// The widest input a network takes (storage for `max_units` prototypes is reserved up front).
pub const MAX_DIM: usize = 1 << 20;

/// Marks "no edge" in the adjacency matrix.
const NO_EDGE: u32 = u32::MAX;

/// Words of a neighbour bitset (one bit per possible unit).
const WORDS: usize = soda_shared::msg::MAX_UNITS / 64;
type Bits = [u64; WORDS];

/// The set bits of `b`, ascending.
fn bits(b: Bits) -> impl Iterator<Item = usize> {
    (0..WORDS).flat_map(move |w| {
        let mut x = b[w];
        std::iter::from_fn(move || {
            (x != 0).then(|| {
                let t = x.trailing_zeros() as usize;
                x &= x - 1;
                w * 64 + t
            })
        })
    })
}

/// A Growing Neural Gas network being trained.
///
/// Storage is sized for `max_units` at construction, so training allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct Gng {
    params: GngParams,
    dim: usize,
    /// Row-major prototypes, `units × dim`.
    w: Vec<f32>,
    err: Vec<f64>,
    /// Edge ages, a symmetric `cap × cap` matrix (row stride `cap`); [`NO_EDGE`] if absent.
    adj: Vec<u32>,
    /// The same edges as one bitset per unit, so walking a unit's edges costs its degree.
    nbr: Vec<Bits>,
    /// Euclidean length of each edge, same layout as `adj` (0 where there is no edge): kept
    /// current for the edges whose ends moved, so σ costs no distances per tick.
    len: Vec<f64>,
    cap: usize,
    signals: u64,
    steps: u64,
    since_insert: u64,
    removed: u64,
}

/// The counters a network carries besides its units and edges (what a model file stores).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counters {
    /// Every signal seen, the two initial ones included.
    pub signals: u64,
    /// Adaptation steps (signals after the first two).
    pub steps: u64,
    /// Steps counted toward the next insertion (`since_last` counter).
    pub since_insert: u64,
    /// Units removed for being isolated.
    pub removed: u64,
}

impl Gng {
    /// An empty network; its first two signals become its two initial units.
    ///
    /// # Panics
    /// If `params` fail [`Validate`] or `dim` is 0; use [`Gng::try_new`] to get the reason.
    pub fn new(params: GngParams, dim: usize) -> Gng {
        match Self::try_new(params, dim) {
            Ok(g) => g,
            Err(i) => panic!("Gng::new: `{}` {}; fix: {}", i.field, i.problem, i.fix),
        }
    }

    /// [`Gng::new`], returning what is wrong with the parameters instead of panicking.
    pub fn try_new(params: GngParams, dim: usize) -> Result<Gng, Invalid> {
        params.validate()?;
        if dim == 0 {
            return Err(Invalid::new("dim", "is 0", "give inputs of at least one number"));
        }
        if dim > MAX_DIM {
            return Err(Invalid::new("dim", format!("is {dim}, over {MAX_DIM}"), "reduce the inputs' dimension"));
        }
        let cap = params.max_units;
        Ok(Gng {
            w: Vec::with_capacity(cap * dim),
            err: Vec::with_capacity(cap),
            adj: vec![NO_EDGE; cap * cap],
            nbr: vec![[0; WORDS]; cap],
            len: vec![0.0; cap * cap],
            cap,
            dim,
            params,
            signals: 0,
            steps: 0,
            since_insert: 0,
            removed: 0,
        })
    }

    /// Rebuilds a network from its parts (a model file's contents), checking that they fit.
    ///
    /// `prototypes` is row-major `units × dim`; `edges` are `(i, j, age)` with `i ≠ j`.
    pub(crate) fn from_parts(
        params: GngParams,
        dim: usize,
        prototypes: Vec<f32>,
        errors: Vec<f64>,
        edges: &[(u32, u32, u32)],
        counters: Counters,
    ) -> Result<Gng, Invalid> {
        let units = errors.len();
        // Lengths first: a file's dim must not make us reserve storage its data lacks.
        if Some(prototypes.len()) != units.checked_mul(dim) {
            return Err(Invalid::new(
                "prototypes",
                format!("hold {} numbers for {units} units of dimension {dim}", prototypes.len()),
                "write units × dim numbers",
            ));
        }
        let mut g = Self::try_new(params, dim)?;
        if units > g.cap {
            return Err(Invalid::new("units", format!("{units} > max_units {}", g.cap), "raise max_units"));
        }
        if prototypes.iter().any(|v| !v.is_finite()) || errors.iter().any(|e| !e.is_finite()) {
            return Err(Invalid::new("prototypes", "hold a non-finite number", "retrain the network"));
        }
        for &(i, j, age) in edges {
            let (i, j) = (i as usize, j as usize);
            if i >= units || j >= units || i == j || age == NO_EDGE {
                return Err(Invalid::new(
                    "edges",
                    format!("has edge ({i}, {j}, age {age}) in {units} units"),
                    "retrain the network",
                ));
            }
            if g.adj[i * g.cap + j] != NO_EDGE {
                return Err(Invalid::new("edges", format!("has edge ({i}, {j}) twice"), "retrain the network"));
            }
            g.set_edge(i, j, age);
        }
        g.w.extend_from_slice(&prototypes);
        g.err.extend_from_slice(&errors);
        for i in 0..units {
            g.refresh_lengths(i);
        }
        g.signals = counters.signals;
        g.steps = counters.steps;
        g.since_insert = counters.since_insert;
        g.removed = counters.removed;
        Ok(g)
    }

    pub fn params(&self) -> &GngParams {
        &self.params
    }
    pub fn dim(&self) -> usize {
        self.dim
    }
    pub fn units(&self) -> usize {
        self.err.len()
    }
    /// Every signal seen, the two initial ones included.
    pub fn signals(&self) -> u64 {
        self.signals
    }
    /// Adaptation steps: signals after the two that placed the initial units.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Units removed so far for being left without edges.
    pub fn units_removed(&self) -> u64 {
        self.removed
    }
    pub fn counters(&self) -> Counters {
        Counters { signals: self.signals, steps: self.steps, since_insert: self.since_insert, removed: self.removed }
    }
    /// The prototype `w_i`.
    pub fn prototype(&self, i: usize) -> &[f32] {
        &self.w[i * self.dim..(i + 1) * self.dim]
    }
    /// All prototypes, row-major `units × dim`.
    pub fn prototypes(&self) -> &[f32] {
        &self.w
    }
    /// The accumulated error `E_i`.
    pub fn error(&self, i: usize) -> f64 {
        self.err[i]
    }
    /// The age of edge i–j, if there is one.
    pub fn edge_age(&self, i: usize, j: usize) -> Option<u32> {
        let n = self.units();
        if i >= n || j >= n {
            return None;
        }
        let a = self.adj[i * self.cap + j];
        (a != NO_EDGE).then_some(a)
    }
    /// Every edge once, as `(i, j, age)` with `i < j`, in order of i then j.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize, u32)> + '_ {
        (0..self.units()).flat_map(move |i| {
            bits(self.nbr[i]).filter(move |&j| j > i).map(move |j| (i, j, self.adj[i * self.cap + j]))
        })
    }
    pub fn edge_count(&self) -> usize {
        self.edges().count()
    }
    /// The neighbours of unit i, in index order.
    pub fn neighbours(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        bits(self.nbr[i])
    }

    /// `σ` of the features (§3.1): `feature_width` × [`Gng::mean_edge_length`].
    pub fn feature_sigma(&self) -> f64 {
        self.params().feature_width * self.mean_edge_length()
    }

    /// The mean Euclidean length of the graph's edges; 0 without edges.
    ///
    /// Each length is `sqrt(‖w_i − w_j‖²)` with the square from the f32 lane kernel (relative
    /// error ~1e-7), cached and updated when an end moves; the sum is in f64, in edge order,
    /// so the value equals a fresh computation bit for bit.
    pub fn mean_edge_length(&self) -> f64 {
        let (mut sum, mut count) = (0.0f64, 0u64);
        for i in 0..self.units() {
            for j in bits(self.nbr[i]).filter(|&j| j > i) {
                sum += self.len[i * self.cap + j];
                count += 1;
            }
        }
        if count == 0 { 0.0 } else { sum / count as f64 }
    }

    /// Connected components of the graph (an isolated unit is a component of its own).
    pub fn components(&self) -> usize {
        let n = self.units();
        let mut seen = vec![false; n];
        let mut stack = Vec::new();
        let mut count = 0;
        for start in 0..n {
            if seen[start] {
                continue;
            }
            count += 1;
            seen[start] = true;
            stack.push(start);
            while let Some(u) = stack.pop() {
                for v in self.neighbours(u) {
                    if !seen[v] {
                        seen[v] = true;
                        stack.push(v);
                    }
                }
            }
        }
        count
    }

    /// The nearest unit to `x` and its squared distance (f32 search, ties to the lower index).
    pub fn nearest(&self, x: &[f32]) -> Option<(usize, f32)> {
        let (s1, d1, _, _) = self.nearest_two(x);
        (s1 != usize::MAX).then_some((s1, d1))
    }

    /// Mean over the rows of `data` (row-major, `dim` wide) of the squared distance to the
    /// nearest unit, accumulated in f64. `None` with no units or no rows.
    pub fn quantization_error(&self, data: &[f32]) -> Option<f64> {
        assert_eq!(data.len() % self.dim, 0, "data is not a whole number of rows of {}", self.dim);
        let rows = data.len() / self.dim;
        if rows == 0 || self.units() == 0 {
            return None;
        }
        let mut sum = 0.0;
        for x in data.chunks_exact(self.dim) {
            let (s1, _) = self.nearest(x)?;
            sum += sq_dist_f64(x, self.prototype(s1));
        }
        Some(sum / rows as f64)
    }

    /// One online signal (see the module docs for the steps).
    ///
    /// # Panics
    /// If `x.len() != self.dim()`.
    pub fn train_one(&mut self, x: &[f32]) {
        assert_eq!(x.len(), self.dim, "GNG signal of {} numbers, network of dimension {}", x.len(), self.dim);
        self.signals += 1;
        if self.units() < 2 {
            self.w.extend_from_slice(x);
            self.err.push(0.0);
            if self.units() == 2 && self.params.link_initial {
                self.set_edge(0, 1, 0);
                self.refresh_lengths(0);
            }
            return;
        }
        self.steps += 1;
        let p = &self.params;
        let (s1, d1, s2, _) = self.nearest_two(x);
        self.err[s1] += match p.error {
            ErrorMeasure::Squared => d1 as f64,
            ErrorMeasure::Plain => (d1 as f64).sqrt(),
        };
        if p.move_new_s2 {
            self.update_edges(s1, s2);
        }
        self.adapt(s1, x);
        if !self.params.move_new_s2 {
            self.update_edges(s1, s2);
        }
        // Every unit that moved is s1 or now its neighbour; only their edges changed length.
        self.refresh_lengths(s1);
        for j in bits(self.nbr[s1]) {
            self.refresh_lengths(j);
        }
        self.remove_old_edges(s1);
        self.maybe_insert();
        match self.params.decay {
            Decay::Multiply { d } => self.err.iter_mut().for_each(|e| *e *= d),
            Decay::Subtract { beta } => self.err.iter_mut().for_each(|e| *e -= beta * *e),
        }
    }

    /// Trains on every row of `data` (row-major, `dim` wide) for `epochs` passes: in row order
    /// without `rng`, else in a fresh [`epoch_order`] shuffle per pass.
    pub fn train_batch(&mut self, data: &[f32], epochs: usize, mut rng: Option<&mut SodaRng>) {
        assert_eq!(data.len() % self.dim, 0, "data is not a whole number of rows of {}", self.dim);
        let rows = data.len() / self.dim;
        let mut order = Vec::with_capacity(rows);
        for _ in 0..epochs {
            epoch_order(rows, rng.as_deref_mut(), &mut order);
            for &r in &order {
                self.train_one(&data[r * self.dim..(r + 1) * self.dim]);
            }
        }
    }

    /// s1, d1, s2, d2 by one pass of squared distances; `usize::MAX` where absent.
    fn nearest_two(&self, x: &[f32]) -> (usize, f32, usize, f32) {
        let (mut s1, mut d1, mut s2, mut d2) = (usize::MAX, f32::INFINITY, usize::MAX, f32::INFINITY);
        for (i, w) in self.w.chunks_exact(self.dim).enumerate() {
            let d = sq_dist(x, w);
            // Strict comparisons: on a tie the earlier (lower) index keeps its rank.
            if d < d1 || s1 == usize::MAX {
                (s2, d2) = (s1, d1);
                (s1, d1) = (i, d);
            } else if d < d2 || s2 == usize::MAX {
                (s2, d2) = (i, d);
            }
        }
        (s1, d1, s2, d2)
    }

    /// Moves s1 by ε_b and its current neighbours by ε_n toward `x`.
    fn adapt(&mut self, s1: usize, x: &[f32]) {
        let (eb, en) = (self.params.epsilon_b as f32, self.params.epsilon_n as f32);
        let dim = self.dim;
        for (wk, &xk) in self.w[s1 * dim..(s1 + 1) * dim].iter_mut().zip(x) {
            *wk += eb * (xk - *wk);
        }
        for j in bits(self.nbr[s1]) {
            for (wk, &xk) in self.w[j * dim..(j + 1) * dim].iter_mut().zip(x) {
                *wk += en * (xk - *wk);
            }
        }
    }

    fn update_edges(&mut self, s1: usize, s2: usize) {
        match self.params.edge_order {
            EdgeOrder::AgeThenRefresh => {
                self.age_edges(s1);
                self.set_edge(s1, s2, 0);
            }
            EdgeOrder::RefreshThenAge => {
                self.set_edge(s1, s2, 0);
                self.age_edges(s1);
            }
        }
    }

    fn age_edges(&mut self, s1: usize) {
        for j in bits(self.nbr[s1]) {
            let a = self.adj[s1 * self.cap + j];
            // Saturate below NO_EDGE so an ancient edge never reads as absent.
            self.set_edge(s1, j, a.saturating_add(1).min(NO_EDGE - 1));
        }
    }

    /// Recomputes the lengths of all of unit u's edges.
    fn refresh_lengths(&mut self, u: usize) {
        for v in bits(self.nbr[u]) {
            let l = (sq_dist(self.prototype(u), self.prototype(v)) as f64).sqrt();
            self.len[u * self.cap + v] = l;
            self.len[v * self.cap + u] = l;
        }
    }

    fn set_edge(&mut self, i: usize, j: usize, age: u32) {
        self.adj[i * self.cap + j] = age;
        self.adj[j * self.cap + i] = age;
        if age == NO_EDGE {
            // Keep `len` a pure function of the edges, so equal networks compare equal.
            self.len[i * self.cap + j] = 0.0;
            self.len[j * self.cap + i] = 0.0;
            self.nbr[i][j / 64] &= !(1 << (j % 64));
            self.nbr[j][i / 64] &= !(1 << (i % 64));
        } else {
            self.nbr[i][j / 64] |= 1 << (j % 64);
            self.nbr[j][i / 64] |= 1 << (i % 64);
        }
    }

    fn too_old(&self, age: u32) -> bool {
        match self.params.edge_removal {
            EdgeRemoval::OlderThan => age > self.params.a_max,
            EdgeRemoval::AtLeast => age >= self.params.a_max,
        }
    }

    fn remove_old_edges(&mut self, s1: usize) {
        // Units that lost an edge, as a bitset (max_units ≤ 256): no allocation per step.
        let mut lost = [0u64; soda_shared::msg::MAX_UNITS / 64];
        for j in bits(self.nbr[s1]) {
            let a = self.adj[s1 * self.cap + j];
            if self.too_old(a) {
                self.set_edge(s1, j, NO_EDGE);
                lost[j / 64] |= 1 << (j % 64);
            }
        }
        if !self.params.remove_isolated {
            return;
        }
        // s1 keeps its fresh s1–s2 edge (validation keeps it young enough), so only the
        // units it dropped can be isolated. Remove from the top so lower indices stay valid.
        for j in (0..self.units()).rev() {
            if lost[j / 64] & (1 << (j % 64)) != 0 && self.neighbours(j).next().is_none() {
                self.remove_unit(j);
            }
        }
    }

    /// Removes unit `r`, shifting the units above it down one index.
    fn remove_unit(&mut self, r: usize) {
        let n = self.units();
        let (cap, dim) = (self.cap, self.dim);
        self.w.copy_within((r + 1) * dim..n * dim, r * dim);
        self.w.truncate((n - 1) * dim);
        self.err.remove(r);
        remove_row_col(&mut self.adj, cap, n, r, NO_EDGE);
        remove_row_col(&mut self.len, cap, n, r, 0.0);
        // Rare: rebuild the bitsets from the shifted matrix.
        for i in 0..n {
            self.nbr[i] = [0; WORDS];
            for j in 0..n - 1 {
                if i < n - 1 && self.adj[i * cap + j] != NO_EDGE {
                    self.nbr[i][j / 64] |= 1 << (j % 64);
                }
            }
        }
        self.removed += 1;
    }

    fn growth_stopped(&self) -> bool {
        let n = self.units();
        if n >= self.params.max_units {
            return true;
        }
        match self.params.error_threshold {
            Some(t) => self.err.iter().sum::<f64>() / (n as f64) < t,
            None => false,
        }
    }

    fn maybe_insert(&mut self) {
        let stopped = self.growth_stopped();
        let due = match self.params.insertion_counter {
            InsertionCounter::Global => self.steps.is_multiple_of(self.params.lambda) && !stopped,
            InsertionCounter::SinceLast => {
                if !stopped {
                    self.since_insert += 1;
                }
                !stopped && self.since_insert >= self.params.lambda
            }
        };
        if !due {
            return;
        }
        self.since_insert = 0;
        let q = argmax((0..self.units()).map(|i| self.err[i]));
        let Some(f) =
            self.neighbours(q).map(|j| (j, self.err[j])).fold(None, |best: Option<(usize, f64)>, (j, e)| match best {
                Some((_, be)) if be >= e => best,
                _ => Some((j, e)),
            })
        else {
            return;
        };
        let f = f.0;
        let r = self.units();
        let dim = self.dim;
        for k in 0..dim {
            let v = 0.5 * (self.w[q * dim + k] + self.w[f * dim + k]);
            self.w.push(v);
        }
        let alpha = self.params.alpha;
        self.err[q] *= alpha;
        self.err[f] *= alpha;
        let er = match self.params.new_unit_error {
            NewUnitError::AlphaEq => self.err[q],
            NewUnitError::MeanQf => 0.5 * (self.err[q] + self.err[f]),
            NewUnitError::Zero => 0.0,
        };
        self.err.push(er);
        self.set_edge(q, f, NO_EDGE);
        self.set_edge(q, r, 0);
        self.set_edge(r, f, 0);
        self.refresh_lengths(r);
    }
}

/// Deletes row r and column r of the top-left n × n block of a `cap`-strided matrix, shifting
/// the rest up and left, and fills the freed last row and column.
fn remove_row_col<T: Copy>(m: &mut [T], cap: usize, n: usize, r: usize, fill: T) {
    for i in r..n - 1 {
        m.copy_within((i + 1) * cap..(i + 1) * cap + n, i * cap);
    }
    for i in 0..n - 1 {
        m.copy_within(i * cap + r + 1..i * cap + n, i * cap + r);
        m[i * cap + n - 1] = fill;
    }
    m[(n - 1) * cap..(n - 1) * cap + n].fill(fill);
}

/// Index of the largest value; ties to the lower index.
fn argmax(values: impl Iterator<Item = f64>) -> usize {
    let mut best = (0, f64::NEG_INFINITY);
    for (i, v) in values.enumerate() {
        if v > best.1 {
            best = (i, v);
        }
    }
    best.0
}

/// Fills `order` with the row indices `0..rows` of one training pass: in order without
/// `rng`, else a Fisher–Yates shuffle drawn from it (u64 draws, portable across platforms).
pub fn epoch_order(rows: usize, rng: Option<&mut SodaRng>, order: &mut Vec<usize>) {
    order.clear();
    order.extend(0..rows);
    if let Some(rng) = rng {
        for i in (1..rows).rev() {
            let j = rng.random_range(0..=i as u64) as usize;
            order.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests;
