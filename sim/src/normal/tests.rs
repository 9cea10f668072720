use super::*;
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use soda_shared::seed::{Purpose, stream};

/// `|got − want|` in units of the last place of `want`.
fn ulps(got: f64, want: f64) -> f64 {
    let ulp = f64::from_bits(want.abs().to_bits() + 1) - want.abs();
    (got - want).abs() / ulp
}

#[test]
fn the_kernels_are_within_two_ulps_of_libm() {
    let mut rng = stream(7, 0, Purpose::Experiment);
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..200_000u64 {
        // ln over the whole range of u, by its 32-bit grid and at random.
        let u = if i < 1000 { 1.0 - (i as f64) * 2f64.powi(-32) } else { 2f64.powi(-32) + rng.random::<f64>() };
        let u = u.min(1.0);
        if u < 1.0 {
            worst.0 = worst.0.max(ulps(ln(u), u.ln()));
        } else {
            assert_eq!(ln(u), 0.0);
        }
        let x = (rng.random::<f64>() - 0.5) * std::f64::consts::FRAC_PI_2;
        worst.1 = worst.1.max(ulps(sin_kernel(x), x.sin()));
        worst.2 = worst.2.max(ulps(cos_kernel(x), x.cos()));
    }
    assert!(worst.0 <= 2.0 && worst.1 <= 2.0 && worst.2 <= 2.0, "ln, sin, cos: worst {worst:?} ulps");
}

#[test]
fn the_extreme_words_give_zero_and_the_largest_radius() {
    assert_eq!(pair(0), (0.0, 0.0), "u = 1 gives ρ = 0");
    let rho_max = (64.0 * std::f64::consts::LN_2).sqrt();
    // h = 2³² − 1 gives u = 2⁻³²; the angle's quadrant and offset only turn it.
    for low in [0u64, 0x3FFF_FFFF, 0x4000_0000, 0x8000_0000, 0xC000_0000, 0xFFFF_FFFF] {
        let (a, b) = pair(0xFFFF_FFFF_0000_0000 | low);
        assert!(((a * a + b * b).sqrt() / rho_max - 1.0).abs() < 1e-14, "{low:#x}: ({a}, {b})");
    }
    // Quadrant j turns the angle by j quarter turns.
    let (c, s) = pair(0x8000_0000_2000_0000);
    for j in 1..4u64 {
        let (a, b) = pair(0x8000_0000_2000_0000 | (j << 30));
        let want = match j {
            1 => (-s, c),
            2 => (-c, -s),
            _ => (s, -c),
        };
        assert_eq!((a, b), want, "quadrant {j}");
    }
}

#[test]
fn a_batch_takes_one_word_a_pair_and_both_paths_agree() {
    let (mut a, mut b) = (stream(3, 1, Purpose::Laser), stream(3, 1, Purpose::Laser));
    let (mut x, mut y) = ([0.0; BATCH], [0.0; BATCH]);
    for _ in 0..2000 {
        fill(&mut a, &mut x);
        fill_portable(&mut b, &mut y);
        assert_eq!(x.map(f64::to_bits), y.map(f64::to_bits));
    }
    let mut c = stream(3, 1, Purpose::Laser);
    for _ in 0..2000 * WORDS {
        c.next_u64();
    }
    assert_eq!(a.next_u64(), c.next_u64(), "2000 batches took 2000 × {WORDS} words");
    // The first word's pair, by the formulas.
    let w = stream(3, 1, Purpose::Laser).next_u64();
    let mut first = [0.0; BATCH];
    fill(&mut stream(3, 1, Purpose::Laser), &mut first);
    assert_eq!((first[0], first[WORDS]), pair(w));
}

/// 400,000 draws against as many from `rand_distr`'s ziggurat: the two-sample
/// Kolmogorov–Smirnov distance below its 0.1 % critical value (1.95·√(2/n)), the moments and
/// the two-sided 3σ tail within 5 standard errors of N(0, 1)'s, and no correlation between
/// the two draws of a word or between neighbours.
#[test]
fn the_draws_are_standard_normal() {
    const N: usize = 400_000;
    let mut rng = stream(11, 0, Purpose::Laser);
    let mut ours = Vec::with_capacity(N);
    let mut pairs = 0.0;
    let mut batch = [0.0; BATCH];
    while ours.len() < N {
        fill(&mut rng, &mut batch);
        pairs += (0..WORDS).map(|i| batch[i] * batch[WORDS + i]).sum::<f64>();
        ours.extend_from_slice(&batch);
    }
    ours.truncate(N);
    let n = N as f64;
    let se = 1.0 / n.sqrt();
    let mean = ours.iter().sum::<f64>() / n;
    let m2 = ours.iter().map(|z| z * z).sum::<f64>() / n;
    let m3 = ours.iter().map(|z| z.powi(3)).sum::<f64>() / n;
    let m4 = ours.iter().map(|z| z.powi(4)).sum::<f64>() / n;
    assert!(mean.abs() < 5.0 * se, "mean {mean}");
    assert!((m2 - 1.0).abs() < 5.0 * 2f64.sqrt() * se, "variance {m2}");
    assert!(m3.abs() < 5.0 * 15f64.sqrt() * se, "third moment {m3}");
    assert!((m4 - 3.0).abs() < 5.0 * 96f64.sqrt() * se, "fourth moment {m4}");
    let p3 = 0.002_699_796;
    let tail = ours.iter().filter(|z| z.abs() > 3.0).count() as f64 / n;
    assert!((tail - p3).abs() < 5.0 * (p3 * (1.0 - p3) / n).sqrt(), "P(|z| > 3) = {tail}");
    let within_word = pairs / (N / 2) as f64;
    assert!(within_word.abs() < 5.0 * (2.0 / n).sqrt(), "E[z₁z₂] of a word {within_word}");
    let neighbours = ours.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / n;
    assert!(neighbours.abs() < 5.0 * se, "E[z_i z_(i+1)] {neighbours}");

    let mut zig = stream(12, 0, Purpose::Laser);
    let mut theirs: Vec<f64> = (0..N).map(|_| StandardNormal.sample(&mut zig)).collect();
    ours.sort_by(f64::total_cmp);
    theirs.sort_by(f64::total_cmp);
    let (mut i, mut j, mut d) = (0, 0, 0.0f64);
    while i < N && j < N {
        if ours[i] <= theirs[j] {
            i += 1;
        } else {
            j += 1;
        }
        d = d.max((i as f64 - j as f64).abs() / n);
    }
    let critical = 1.95 * (2.0 / n).sqrt();
    assert!(d < critical, "KS distance {d} ≥ {critical}");
}

/// The largest `|approx − exact|` of ρ (over `h`, at the angle φ ≈ 7·10⁻¹⁰ whose cosine is 1 in
/// both) and of the draws at the largest ρ (over the low word), each `step`-th value and the
/// ends of every range where a formula changes.
fn approx_worst(step: usize) -> (f64, f64) {
    let around = |c: u64| c.saturating_sub(4096)..=(c + 4096).min(u32::MAX as u64);
    let values = |step: usize| {
        (0..=u32::MAX as u64)
            .step_by(step)
            .chain(around(0))
            .chain(around(1 << 28))
            .chain(around(1 << 30))
            .chain(around(1 << 31))
            .chain(around(3 << 30))
            .chain(around(u32::MAX as u64))
    };
    let zero_angle = 1u64 << 29;
    let mut rho = 0.0f64;
    for h in values(step) {
        let x = (h << 32) | zero_angle;
        let (a, _) = approx_pair(x);
        rho = rho.max((a as f64 - pair(x).0).abs());
    }
    let mut draw = 0.0f64;
    for l in values(step) {
        let x = 0xFFFF_FFFF_0000_0000 | l;
        let ((a, b), (c, s)) = (approx_pair(x), pair(x));
        draw = draw.max((a as f64 - c).abs()).max((b as f64 - s).abs());
    }
    (rho, draw)
}

/// `|ρ_a T_a − ρ T| ≤ |ρ_a − ρ|·|T_a| + ρ|T_a − T|` plus the f32 product's rounding, for every
/// word. The first term is at most the worst radius error (`|T_a| ≤ 1 + 10⁻⁶`). The second is at
/// most `ρ_max|T_a − T|`, and the worst draw at the largest radius is at least that less the
/// radius error and a rounding there: so twice the worst radius error, plus the worst draw at
/// the largest radius, plus two roundings of the largest draw (`|z| ≤ 6.7`), bound them all.
fn approx_bound((rho, draw): (f64, f64)) -> f64 {
    2.0 * rho * (1.0 + 1e-6) + draw + 2.0 * 6.7 * f64::from(f32::EPSILON)
}

#[test]
fn approx_is_within_its_bound() {
    let worst = approx_worst(1021);
    let bound = approx_bound(worst);
    assert!(bound * 20.0 <= APPROX_ERR, "worst (ρ, draw) {worst:?}: bound {bound:e}");
    assert!(worst.0 > 0.0 && worst.1 > 0.0, "f32 arithmetic cannot be exact everywhere: {worst:?}");
    // Where both are exact by construction.
    assert_eq!(approx_pair(0), (0.0, 0.0));
    // A batch puts each word's draws where `fill` does.
    let words: [u64; WORDS] = std::array::from_fn(|i| (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let (mut fast, mut exact) = ([0.0f32; BATCH], [0.0f64; BATCH]);
    approx(&words, &mut fast);
    transform_words(&words, &mut exact);
    for (k, (&a, &e)) in fast.iter().zip(&exact).enumerate() {
        assert!((a as f64 - e).abs() <= APPROX_ERR / 20.0, "draw {k}: {a} vs {e}");
    }
    let mut lanes = [0.0f32; BATCH];
    approx_lanes(&words, &mut lanes);
    assert_eq!(fast.map(f32::to_bits), lanes.map(f32::to_bits), "the AVX2 and baseline paths agree");
    // Drawing and computing chunk by chunk gives the same words and draws as apart.
    let mut rng = stream(3, 1, Purpose::Experiment);
    let want = draw_words(&mut rng.clone());
    let (mut drawn, mut fused) = ([0u64; WORDS], [0.0f32; BATCH]);
    draw_approx(&mut rng, &mut drawn, &mut fused);
    assert_eq!(drawn, want);
    approx(&want, &mut fast);
    assert_eq!(fused.map(f32::to_bits), fast.map(f32::to_bits), "fused and apart agree");
    let mut apart = stream(3, 1, Purpose::Experiment);
    draw_words(&mut apart);
    assert_eq!(rng.next_u64(), apart.next_u64(), "both leave the stream at the same place");
}

/// Every one of the 2³² radii and 2³² angles (about four minutes in release):
/// `cargo test --release -p soda-sim approx_exhaustive -- --ignored`.
#[test]
#[ignore]
fn approx_exhaustive() {
    let worst = approx_worst(1);
    let bound = approx_bound(worst);
    println!("worst (ρ, draw) {worst:?}: bound {bound:e}, {:.0}× under APPROX_ERR", APPROX_ERR / bound);
    assert!(bound * 20.0 <= APPROX_ERR);
}
