//! The differential-drive base: motor noise (Eq. 6), one Euler step, and the compass.

use crate::geom::{Pose2, wrap_angle};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use soda_shared::config::MotorNoise;
use std::f64::consts::{FRAC_PI_4, FRAC_PI_8, TAU};

/// Eq. 6 in SI units: `v̂ = v + (k_vv|v| + k_vω|ω|)·z₁`, `ω̂ = ω + (k_ωv|v| + k_ωω|ω|)·z₂`,
/// `z₁, z₂ ~ N(0, 1)` drawn in that order. Exact (and drawing nothing) if the noise is off.
pub(crate) fn noisy_command(noise: &MotorNoise, v: f64, omega: f64, rng: &mut impl Rng) -> (f64, f64) {
    if !noise.enabled {
        return (v, omega);
    }
    let sd_v = noise.k_vv * v.abs() + noise.k_vw * omega.abs();
    let sd_w = noise.k_wv * v.abs() + noise.k_ww * omega.abs();
    let z1: f64 = StandardNormal.sample(rng);
    let z2: f64 = StandardNormal.sample(rng);
    (v + sd_v * z1, omega + sd_w * z2)
}

/// One Euler step of `dt` seconds from the start-of-step heading (as Stage integrates):
/// `x' = x + v·dt·cos θ`, `y' = y + v·dt·sin θ`, `θ' = wrap(θ + ω·dt)`.
pub(crate) fn euler(p: Pose2, v: f64, omega: f64, dt: f64) -> Pose2 {
    let (s, c) = p.theta.sin_cos();
    Pose2::new(p.x + v * dt * c, p.y + v * dt * s, wrap_angle(p.theta + omega * dt))
}

/// The eight-point compass: sector `⌊(θ + π/8) / (π/4)⌋ mod 8` of `θ` taken in `[0, 2π)`.
/// Sector 0 is centred on east and covers `[−22.5°, 22.5°)`; sectors count counter-clockwise
/// (2 = north, 4 = west, 6 = south).
pub(crate) fn compass_sector(theta: f64) -> u8 {
    let t = theta.rem_euclid(TAU);
    (((t + FRAC_PI_8) / FRAC_PI_4).floor() as i64).rem_euclid(8) as u8
}

#[cfg(test)]
mod tests {
    use super::*;
    use soda_shared::seed::{Purpose, stream};

    #[test]
    fn compass_sectors_at_their_boundaries() {
        let d = |deg: f64| compass_sector(deg.to_radians());
        assert_eq!(d(0.0), 0);
        assert_eq!(d(22.49), 0);
        assert_eq!(d(22.51), 1);
        assert_eq!(d(-22.49), 0);
        assert_eq!(d(-22.51), 7);
        assert_eq!(d(90.0), 2);
        assert_eq!(d(180.0), 4);
        assert_eq!(d(-180.0), 4);
        assert_eq!(d(-90.0), 6);
        assert_eq!(d(337.51), 0);
        assert_eq!(d(337.49), 7);
        // Exactly on a boundary a heading belongs to the sector counter-clockwise of it.
        assert_eq!(compass_sector(FRAC_PI_8), 1);
        assert_eq!(compass_sector(3.0 * FRAC_PI_8), 2);
        for k in 0..8 {
            assert_eq!(compass_sector(k as f64 * FRAC_PI_4), k as u8);
        }
    }

    #[test]
    fn euler_moves_along_the_start_heading() {
        let p = euler(Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2), 0.25, 1.0, 0.1);
        assert!((p.x - 1.0).abs() < 1e-15 && (p.y - 2.025).abs() < 1e-15);
        assert!((p.theta - (std::f64::consts::FRAC_PI_2 + 0.1)).abs() < 1e-15);
    }

    #[test]
    fn noise_off_is_exact() {
        let mut rng = stream(1, 0, Purpose::Motor);
        let off = MotorNoise { enabled: false, ..MotorNoise::default() };
        assert_eq!(noisy_command(&off, 0.25, -0.3, &mut rng), (0.25, -0.3));
    }

    /// Mean and sd of v̂ and ω̂ over 200 000 draws match Eq. 6. The standard error of a mean
    /// is sd/√n ≈ 0.0022·sd, of an sd about sd/√(2n) ≈ 0.0016·sd; the tolerances are > 4 of them.
    #[test]
    fn motor_noise_matches_eq_6() {
        let noise = MotorNoise::default();
        let mut rng = stream(7, 3, Purpose::Motor);
        let (v, w) = (0.5, 20f64.to_radians());
        let n = 200_000;
        let (mut sv, mut sv2, mut sw, mut sw2) = (0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let (a, b) = noisy_command(&noise, v, w, &mut rng);
            sv += a;
            sv2 += a * a;
            sw += b;
            sw2 += b * b;
        }
        let n = n as f64;
        let (mv, mw) = (sv / n, sw / n);
        let (dv, dw) = ((sv2 / n - mv * mv).sqrt(), (sw2 / n - mw * mw).sqrt());
        let want_dv = 0.1 * v + 0.1 * w;
        let want_dw = 0.2 * v + 0.1 * w;
        assert!((mv - v).abs() < 0.01 * want_dv, "mean v̂ {mv}");
        assert!((mw - w).abs() < 0.01 * want_dw, "mean ω̂ {mw}");
        assert!((dv / want_dv - 1.0).abs() < 0.01, "sd v̂ {dv} want {want_dv}");
        assert!((dw / want_dw - 1.0).abs() < 0.01, "sd ω̂ {dw} want {want_dw}");
    }
}
