//! Small cases worked by hand, invariants as properties, and 2-D behaviour.
//!
//! The hand cases use dyadic rates (ε_b ½, ε_n ¼, α ½, d ½) on small integers, so every
//! number is exact in binary and compared with `==`.

use super::*;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

fn exact() -> GngParams {
    GngParams {
        epsilon_b: 0.5,
        epsilon_n: 0.25,
        alpha: 0.5,
        lambda: 1000,
        decay: Decay::Multiply { d: 0.5 },
        ..GngParams::default()
    }
}

fn feed(g: &mut Gng, xs: &[f32]) {
    for &x in xs {
        g.train_one(&[x]);
    }
}

fn protos(g: &Gng) -> Vec<f32> {
    g.prototypes().to_vec()
}

fn errs(g: &Gng) -> Vec<f64> {
    (0..g.units()).map(|i| g.error(i)).collect()
}

fn edges(g: &Gng) -> Vec<(usize, usize, u32)> {
    g.edges().collect()
}

#[test]
fn first_two_signals_place_the_units_unlinked() {
    let mut g = Gng::new(exact(), 1);
    feed(&mut g, &[0.0, 4.0]);
    assert_eq!((g.units(), g.signals(), g.steps()), (2, 2, 0));
    assert_eq!(protos(&g), [0.0, 4.0]);
    assert_eq!(errs(&g), [0.0, 0.0]);
    assert!(edges(&g).is_empty());
    let mut l = Gng::new(GngParams { link_initial: true, ..exact() }, 1);
    feed(&mut l, &[0.0, 4.0]);
    assert_eq!(edges(&l), [(0, 1, 0)]);
}

#[test]
fn fritzke_order_squared_error() {
    let mut g = Gng::new(exact(), 1);
    // ξ = 2 is 2 from both units: the tie goes to unit 0. E_0 += 4; w_0 → 1; unit 1 is not
    // yet a neighbour so it stays; then edge 0–1 is made at age 0; errors halve.
    feed(&mut g, &[0.0, 4.0, 2.0]);
    assert_eq!(protos(&g), [1.0, 4.0]);
    assert_eq!(errs(&g), [2.0, 0.0]);
    assert_eq!(edges(&g), [(0, 1, 0)]);
    // ξ = 5: s1 = 1 (d² 1), s2 = 0. w_1 → 4.5, w_0 → 1 + ¼·4 = 2; the edge ages to 1 and is
    // refreshed to 0.
    feed(&mut g, &[5.0]);
    assert_eq!(protos(&g), [2.0, 4.5]);
    assert_eq!(errs(&g), [1.0, 0.5]);
    assert_eq!(edges(&g), [(0, 1, 0)]);
}

#[test]
fn plain_error_adds_the_distance() {
    let mut g = Gng::new(GngParams { error: ErrorMeasure::Plain, ..exact() }, 1);
    feed(&mut g, &[0.0, 4.0, 2.0, 5.0]);
    // E_0: (0 + 2)·½ = 1, then ·½; E_1: (0 + 1)·½.
    assert_eq!(errs(&g), [0.5, 0.5]);
    assert_eq!(protos(&g), [2.0, 4.5]);
}

#[test]
fn refresh_then_age_leaves_the_winning_edge_at_one() {
    let mut g = Gng::new(GngParams { edge_order: EdgeOrder::RefreshThenAge, ..exact() }, 1);
    feed(&mut g, &[0.0, 4.0, 2.0]);
    assert_eq!(edges(&g), [(0, 1, 1)]);
    feed(&mut g, &[5.0]);
    assert_eq!(edges(&g), [(0, 1, 1)]);
    assert_eq!(protos(&g), [2.0, 4.5]);
}

#[test]
fn a_new_s2_moves_only_when_asked() {
    let mut g = Gng::new(GngParams { move_new_s2: true, ..exact() }, 1);
    feed(&mut g, &[0.0, 4.0, 2.0]);
    // The edge exists before the move, so w_1 → 4 + ¼·(2 − 4).
    assert_eq!(protos(&g), [1.0, 3.5]);
    assert_eq!(edges(&g), [(0, 1, 0)]);
    // Linked initial units: unit 1 is a neighbour from the start.
    let mut l = Gng::new(GngParams { link_initial: true, ..exact() }, 1);
    feed(&mut l, &[0.0, 4.0, 2.0]);
    assert_eq!(protos(&l), [1.0, 3.5]);
}

/// Units at 0 and 4, then ξ = 2 (step 1) and ξ = 5 (step 2) with λ = 2: an insertion between
/// q = 0 (E 2) and f = 1 (E 1) at w_r = 3.25.
fn inserted(new_unit_error: NewUnitError) -> Gng {
    let mut g = Gng::new(GngParams { lambda: 2, new_unit_error, ..exact() }, 1);
    feed(&mut g, &[0.0, 4.0, 2.0]);
    assert_eq!(g.units(), 2);
    feed(&mut g, &[5.0]);
    assert_eq!(protos(&g), [2.0, 4.5, 3.25]);
    assert_eq!(edges(&g), [(0, 2, 0), (1, 2, 0)]);
    g
}

#[test]
fn insertion_halves_q_and_f_and_sets_the_new_error() {
    // Before the insertion E = [2, 1]; E_q = 1, E_f = ½; then all halve.
    assert_eq!(errs(&inserted(NewUnitError::AlphaEq)), [0.5, 0.25, 0.5]);
    assert_eq!(errs(&inserted(NewUnitError::MeanQf)), [0.5, 0.25, 0.375]);
    assert_eq!(errs(&inserted(NewUnitError::Zero)), [0.5, 0.25, 0.0]);
}

#[test]
fn decay_kinds_follow_their_formulas() {
    for (decay, f) in [
        (Decay::Multiply { d: 0.9 }, (|e: f64| e * 0.9) as fn(f64) -> f64),
        (Decay::Subtract { beta: 0.1 }, |e: f64| e - 0.1 * e),
    ] {
        let mut g = Gng::new(GngParams { decay, ..exact() }, 1);
        feed(&mut g, &[0.0, 4.0, 2.0, 5.0]);
        let e0 = f(f(4.0));
        let e1 = f(1.0);
        assert_eq!(errs(&g), [e0, e1], "{decay:?}");
    }
}

/// Units at 0 and 4, threshold 1 on the mean error, λ = 2: step 1 (ξ = 0) adds no error, so
/// growth is stopped; step 2 (ξ = 10) is not.
fn counted(counter: InsertionCounter) -> Gng {
    let p = GngParams { lambda: 2, insertion_counter: counter, error_threshold: Some(1.0), ..exact() };
    let mut g = Gng::new(p, 1);
    feed(&mut g, &[0.0, 4.0, 0.0, 10.0]);
    g
}

#[test]
fn the_global_counter_inserts_on_multiples_of_lambda() {
    let mut g = counted(InsertionCounter::Global);
    // Step 2: w = [2.5, 7], E = [0, 36]; insert r = 4.75 between q = 1 and f = 0.
    assert_eq!(protos(&g), [2.5, 7.0, 4.75]);
    assert_eq!(errs(&g), [0.0, 9.0, 9.0]);
    feed(&mut g, &[10.0]);
    assert_eq!(g.units(), 3, "step 3 is not a multiple of λ");
}

#[test]
fn the_since_last_counter_skips_stopped_steps() {
    let mut g = counted(InsertionCounter::SinceLast);
    // Step 1 did not count, so nothing is due yet at step 2.
    assert_eq!(protos(&g), [2.5, 7.0]);
    assert_eq!(errs(&g), [0.0, 18.0]);
    // Step 3 (ξ = 10): E_1 = 27, w = [4.375, 8.5], then r = 6.4375 with E = 13.5.
    feed(&mut g, &[10.0]);
    assert_eq!(protos(&g), [4.375, 8.5, 6.4375]);
    assert_eq!(errs(&g), [0.0, 6.75, 6.75]);
    assert_eq!(g.counters().since_insert, 0);
}

#[test]
fn growth_stops_at_max_units() {
    let mut g = Gng::new(GngParams { lambda: 1, max_units: 3, ..exact() }, 1);
    feed(&mut g, &[0.0, 4.0, 2.0, 5.0, 1.0, 3.0, 6.0, 0.5]);
    assert_eq!(g.units(), 3);
}

/// Units −10, 0, 10, 20 (errors 1..4); edges 1–0 age 1, 1–2 age 0, 2–3 age 0; a_max = 2.
/// ξ = 1 makes s1 = 1, s2 = 2; the edge 1–0 reaches age 2.
fn old_edge(edge_removal: EdgeRemoval, edge_order: EdgeOrder, remove_isolated: bool) -> Gng {
    let p = GngParams { a_max: 2, edge_removal, edge_order, remove_isolated, ..exact() };
    let c = Counters { signals: 2, ..Counters::default() };
    let mut g = Gng::from_parts(
        p,
        1,
        vec![-10.0, 0.0, 10.0, 20.0],
        vec![1.0, 2.0, 3.0, 4.0],
        &[(1, 0, 1), (1, 2, 0), (2, 3, 0)],
        c,
    )
    .unwrap();
    g.train_one(&[1.0]);
    g
}

#[test]
fn edges_at_a_max_survive_older_than_and_die_at_least() {
    for order in [EdgeOrder::AgeThenRefresh, EdgeOrder::RefreshThenAge] {
        let kept = old_edge(EdgeRemoval::OlderThan, order, true);
        // w_1 → ½; its neighbours 0 and 2 move by ¼ toward 1; unit 3 stays.
        assert_eq!(protos(&kept), [-7.25, 0.5, 7.75, 20.0]);
        assert_eq!(errs(&kept), [0.5, 1.5, 1.5, 2.0]);
        let s12 = if order == EdgeOrder::AgeThenRefresh { 0 } else { 1 };
        assert_eq!(edges(&kept), [(0, 1, 2), (1, 2, s12), (2, 3, 0)], "{order:?}");

        // Removing edge 1–0 isolates unit 0, which goes; the others shift down one index.
        let cut = old_edge(EdgeRemoval::AtLeast, order, true);
        assert_eq!(protos(&cut), [0.5, 7.75, 20.0]);
        assert_eq!(errs(&cut), [1.5, 1.5, 2.0]);
        assert_eq!(edges(&cut), [(0, 1, s12), (1, 2, 0)]);
        assert_eq!(cut.units_removed(), 1);
        assert_eq!(cut.components(), 1);

        let lonely = old_edge(EdgeRemoval::AtLeast, order, false);
        assert_eq!(lonely.units(), 4);
        assert_eq!(edges(&lonely), [(1, 2, s12), (2, 3, 0)]);
        assert_eq!(lonely.components(), 2);
    }
}

#[test]
fn removing_a_unit_keeps_the_matrix_consistent() {
    let cut = old_edge(EdgeRemoval::AtLeast, EdgeOrder::AgeThenRefresh, true);
    // The freed row and column read as no edge, and the next steps work on the shifted net.
    assert_eq!(cut.edge_age(0, 3), None);
    assert_eq!(cut.neighbours(1).collect::<Vec<_>>(), [0, 2]);
    let mut g = cut;
    g.train_one(&[19.0]);
    assert_eq!(g.prototype(2), &[19.5]);
}

#[test]
fn isolated_q_inserts_nothing() {
    // remove_isolated off, q = unit 2 has no neighbour.
    let p = GngParams { lambda: 1, remove_isolated: false, ..exact() };
    let c = Counters { signals: 3, steps: 0, ..Counters::default() };
    let mut g = Gng::from_parts(p, 1, vec![0.0, 1.0, 50.0], vec![0.0, 0.0, 100.0], &[(0, 1, 0)], c).unwrap();
    g.train_one(&[0.0]);
    assert_eq!(g.units(), 3);
}

#[test]
fn batch_training_is_reproducible_and_shuffles_per_epoch() {
    let data: Vec<f32> = (0..60).map(|k| (k % 13) as f32).collect();
    let run = |seed: Option<u64>| {
        let mut g = Gng::new(GngParams { lambda: 10, ..GngParams::default() }, 2);
        let mut rng = seed.map(SodaRng::seed_from_u64);
        g.train_batch(&data, 3, rng.as_mut());
        g
    };
    assert_eq!(run(Some(1)), run(Some(1)));
    assert_ne!(run(Some(1)), run(Some(2)));
    let ordered = run(None);
    assert_eq!(ordered.signals(), 90);
    // In order is the same as feeding the rows by hand.
    let mut by_hand = Gng::new(GngParams { lambda: 10, ..GngParams::default() }, 2);
    for _ in 0..3 {
        for r in data.chunks(2) {
            by_hand.train_one(r);
        }
    }
    assert_eq!(ordered, by_hand);
    let mut order = Vec::new();
    let mut rng = SodaRng::seed_from_u64(5);
    epoch_order(10, Some(&mut rng), &mut order);
    let mut sorted = order.clone();
    sorted.sort();
    assert_eq!(sorted, (0..10).collect::<Vec<_>>());
    assert_ne!(order, sorted);
}

fn uniform_square(n: usize, seed: u64) -> Vec<f32> {
    let mut rng = SodaRng::seed_from_u64(seed);
    (0..2 * n).map(|_| rng.random::<f32>()).collect()
}

#[test]
fn a_uniform_square_is_covered_and_quantization_error_falls_with_growth() {
    let p = GngParams { max_units: 60, ..GngParams::default() };
    let mut g = Gng::new(p, 2);
    let train = uniform_square(30_000, 11);
    let test = uniform_square(2_000, 12);
    let mut checkpoints = Vec::new();
    for (t, x) in train.chunks_exact(2).enumerate() {
        g.train_one(x);
        if [500, 1_500, 3_000, 6_000, 30_000].contains(&(t + 1)) {
            checkpoints.push((g.units(), g.quantization_error(&test).unwrap()));
        }
    }
    for w in checkpoints.windows(2) {
        assert!(w[1].0 > w[0].0 || w[1].0 == 60, "units did not grow: {checkpoints:?}");
        assert!(w[1].1 < w[0].1, "quantization error did not fall: {checkpoints:?}");
    }
    assert_eq!(g.units(), 60);
    // Every quarter of the square holds a fair share of the units (15 expected).
    let mut quarters = [0; 4];
    for i in 0..g.units() {
        let w = g.prototype(i);
        assert!((0.0..=1.0).contains(&w[0]) && (0.0..=1.0).contains(&w[1]));
        quarters[(w[0] >= 0.5) as usize + 2 * (w[1] >= 0.5) as usize] += 1;
    }
    assert!(quarters.iter().all(|&q| q >= 10), "{quarters:?}");
    assert_eq!(g.components(), 1);
    // 60 units tile the unit square: cells of area 1/60, expected squared error ≈ 0.0028.
    assert!(checkpoints.last().unwrap().1 < 0.004, "{checkpoints:?}");
}

#[test]
fn two_separated_blobs_become_two_components() {
    let mut rng = SodaRng::seed_from_u64(3);
    let n = Normal::new(0.0f32, 0.5).unwrap();
    let mut g = Gng::new(GngParams { max_units: 40, ..GngParams::default() }, 2);
    for t in 0..30_000 {
        let c = if t % 2 == 0 { 0.0 } else { 10.0 };
        g.train_one(&[c + n.sample(&mut rng), c + n.sample(&mut rng)]);
    }
    assert_eq!(g.components(), 2);
    let near = |c: f32| (0..g.units()).filter(|&i| (g.prototype(i)[0] - c).abs() < 3.0).count();
    assert_eq!(near(0.0) + near(10.0), g.units(), "a unit stayed in the gap");
    assert!(near(0.0) >= 10 && near(10.0) >= 10);
}

fn params_strategy() -> impl Strategy<Value = GngParams> {
    (
        3u64..15,
        2u32..8,
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
        any::<bool>(),
        prop_oneof![Just(NewUnitError::AlphaEq), Just(NewUnitError::MeanQf), Just(NewUnitError::Zero)],
    )
        .prop_map(|(lambda, a_max, refresh_first, at_least, move_s2, link, plain, since_last, new_err)| {
            GngParams {
                lambda,
                a_max,
                edge_order: if refresh_first { EdgeOrder::RefreshThenAge } else { EdgeOrder::AgeThenRefresh },
                edge_removal: if at_least { EdgeRemoval::AtLeast } else { EdgeRemoval::OlderThan },
                move_new_s2: move_s2,
                link_initial: link,
                error: if plain { ErrorMeasure::Plain } else { ErrorMeasure::Squared },
                insertion_counter: if since_last { InsertionCounter::SinceLast } else { InsertionCounter::Global },
                new_unit_error: new_err,
                max_units: 25,
                ..GngParams::default()
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn invariants_hold_after_every_step(
        params in params_strategy(),
        xs in prop::collection::vec((-5.0f32..5.0, -5.0f32..5.0), 3..400),
    ) {
        let mut g = Gng::new(params.clone(), 2);
        let mut reached_max = false;
        for (a, b) in xs {
            g.train_one(&[a, b]);
            let n = g.units();
            for i in 0..g.cap {
                prop_assert_eq!(g.adj[i * g.cap + i], NO_EDGE, "self-loop at {}", i);
                for j in 0..g.cap {
                    prop_assert_eq!(g.adj[i * g.cap + j], g.adj[j * g.cap + i], "asymmetric {}-{}", i, j);
                    if i >= n || j >= n {
                        prop_assert_eq!(g.adj[i * g.cap + j], NO_EDGE, "edge outside the network");
                    }
                }
            }
            for (_, _, age) in g.edges() {
                match params.edge_removal {
                    EdgeRemoval::OlderThan => prop_assert!(age <= params.a_max),
                    EdgeRemoval::AtLeast => prop_assert!(age < params.a_max),
                }
            }
            if g.steps() > 0 {
                for i in 0..n {
                    prop_assert!(g.neighbours(i).next().is_some(), "unit {} isolated", i);
                }
            }
            reached_max |= n == params.max_units;
            if !reached_max && g.signals() >= 2 {
                prop_assert_eq!(n as u64, 2 + g.steps() / params.lambda - g.units_removed());
            }
            // The bitsets hold exactly the matrix's edges.
            for i in 0..g.cap {
                let want: Vec<usize> = (0..g.cap).filter(|&j| g.adj[i * g.cap + j] != NO_EDGE).collect();
                prop_assert_eq!(bits(g.nbr[i]).collect::<Vec<_>>(), want, "bitset of {}", i);
            }
            // Every cached length is current (0 off the edges), and σ is a fresh one's, to the bit.
            for i in 0..g.cap {
                for j in 0..g.cap {
                    let want = if g.adj[i * g.cap + j] == NO_EDGE { 0.0 } else { (sq_dist(g.prototype(i), g.prototype(j)) as f64).sqrt() };
                    prop_assert_eq!(g.len[i * g.cap + j].to_bits(), want.to_bits(), "length {}-{}", i, j);
                }
            }
            let fresh: Vec<f64> = g.edges().map(|(i, j, _)| (sq_dist(g.prototype(i), g.prototype(j)) as f64).sqrt()).collect();
            let fresh = if fresh.is_empty() { 0.0 } else { fresh.iter().sum::<f64>() / fresh.len() as f64 };
            prop_assert_eq!(g.mean_edge_length().to_bits(), fresh.to_bits());
            prop_assert!(g.prototypes().iter().all(|v| v.is_finite()));
            prop_assert!((0..n).all(|i| g.error(i) >= 0.0));
        }
    }

    #[test]
    fn the_same_signals_give_the_same_network(
        params in params_strategy(),
        xs in prop::collection::vec(-5.0f32..5.0, 6..300),
    ) {
        let mut a = Gng::new(params.clone(), 3);
        let mut b = Gng::new(params, 3);
        for x in xs.chunks_exact(3) {
            a.train_one(x);
            b.train_one(x);
        }
        prop_assert_eq!(a, b);
    }
}
