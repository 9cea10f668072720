//! The seeding scheme: one run seed, many independent reproducible streams.
//!
//! A stream is named by the trial it serves and the purpose it is drawn for; its seed is a
//! SplitMix64-style hash of (run seed, trial, purpose). Streams are keyed by *trial*, not
//! by the pipeline and slot that happen to host it, so a result depends only on the run seed
//! and the trial index: the in-process runner, one pipeline of 64 slots or two pipelines of
//! 32 give the same numbers. Each process draws only its own purposes, so processes never
//! share a stream, and slots never share one because trials never do.
//!
//! The generator is `Xoshiro256PlusPlus`, whose output rand documents as portable and stable.

use rand::SeedableRng;
pub use rand::rngs::Xoshiro256PlusPlus as SodaRng;

/// What a stream is for. Adding a purpose never changes the streams of the others.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Purpose {
    /// Motor noise (Eq. 6), sim.
    Motor = 1,
    /// Laser noise, sim.
    Laser = 2,
    /// Random free poses for resets, sim.
    Reset = 3,
    /// Sampling order of `soda gng fit --shuffle` (online GNG training is deterministic).
    Gng = 4,
    /// Action selection (ε-greedy, ties), agent.
    Agent = 5,
    /// Random walks while babbling, agent.
    Babble = 6,
    /// Launcher-level draws: fresh run ids, bench inputs (no experiment choice is random).
    Experiment = 7,
}

/// SplitMix64's finaliser: a bijection on u64 with good avalanche.
const fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of one stream.
pub fn stream_seed(run_seed: u64, trial: u64, purpose: Purpose) -> u64 {
    const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;
    let a = mix(run_seed.wrapping_add(GOLDEN));
    let b = mix(a ^ trial.wrapping_mul(GOLDEN).wrapping_add(1));
    mix(b ^ (purpose as u64).wrapping_mul(0xd6e8_feb8_6659_fd93))
}

/// The generator of one stream.
pub fn stream(run_seed: u64, trial: u64, purpose: Purpose) -> SodaRng {
    SodaRng::seed_from_u64(stream_seed(run_seed, trial, purpose))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;
    use std::collections::HashSet;

    #[test]
    fn same_key_same_stream() {
        let mut a = stream(7, 3, Purpose::Motor);
        let mut b = stream(7, 3, Purpose::Motor);
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
    }

    #[test]
    fn every_key_gets_its_own_seed() {
        let purposes = [
            Purpose::Motor,
            Purpose::Laser,
            Purpose::Reset,
            Purpose::Gng,
            Purpose::Agent,
            Purpose::Babble,
            Purpose::Experiment,
        ];
        let mut seen = HashSet::new();
        for run in 0..8u64 {
            for trial in 0..64u64 {
                for p in purposes {
                    assert!(seen.insert(stream_seed(run, trial, p)), "collision at {run} {trial} {p:?}");
                }
            }
        }
    }

    #[test]
    fn neighbouring_streams_are_uncorrelated() {
        // First draws of adjacent trials agree in about half their bits, as independent
        // uniform words would (32 ± a few); a weak mix would give far more agreement.
        let mut agree = 0u32;
        let n = 2000u64;
        for t in 0..n {
            let x = stream(1, t, Purpose::Laser).next_u64();
            let y = stream(1, t + 1, Purpose::Laser).next_u64();
            agree += 64 - (x ^ y).count_ones();
        }
        let mean = agree as f64 / n as f64;
        assert!((mean - 32.0).abs() < 0.5, "mean agreeing bits {mean}");
    }
}
