//! Primitive actions in the motor basis (paper §2.1, §4.1) and the TF action sets (Eq. 3).
//!
//! An action `a = [a¹, a²]` is a point of the motor space in units of the motor basis
//! `u¹ = [forward_speed, 0]`, `u² = [0, turn_rate]`; the command is `(v, ω) = (a¹u¹, a²u²)`.
//! `A⁰` holds the positive and negative unit vectors of each axis, in this order:
//! forward `[1, 0]`, backward `[−1, 0]`, left `[0, 1]`, right `[0, −1]`.

use soda_shared::config::SimConfig;

/// A point of the motor space in units of the motor basis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Action {
    /// a¹, in units of u¹ (forward speed).
    pub forward: f64,
    /// a², in units of u² (turn rate, counter-clockwise positive).
    pub turn: f64,
}

impl Action {
    pub const fn new(forward: f64, turn: f64) -> Self {
        Self { forward, turn }
    }
    pub(crate) fn dot(self, o: Action) -> f64 {
        self.forward * o.forward + self.turn * o.turn
    }
    pub(crate) fn scaled(self, c: f64) -> Self {
        Self::new(self.forward * c, self.turn * c)
    }
    pub(crate) fn plus(self, o: Action) -> Self {
        Self::new(self.forward + o.forward, self.turn + o.turn)
    }
    /// Standing still.
    pub const IDLE: Action = Action::new(0.0, 0.0);
}

/// Primitive actions `A⁰` (m = 2, so 2m = 4).
pub const A0: [Action; 4] =
    [Action::new(1.0, 0.0), Action::new(-1.0, 0.0), Action::new(0.0, 1.0), Action::new(0.0, -1.0)];
/// `A⁰[k]` as the HC options and the HC macro take it: a¹ multiplied by `forward_factor`
/// (`HcConfig::forward_factor`; `None`, the paper, is `A⁰[k]` itself).
pub(crate) fn hc_action(k: usize, forward_factor: Option<f64>) -> Action {
    let a = A0[k];
    Action::new(a.forward * forward_factor.unwrap_or(1.0), a.turn)
}
/// Names of the members of `A⁰`, by index.
pub const A0_NAMES: [&str; 4] = ["forward", "backward", "left", "right"];
/// Indices into `A⁰`.
pub const FORWARD: usize = 0;
pub const BACKWARD: usize = 1;
pub const LEFT: usize = 2;
pub const RIGHT: usize = 3;

/// The index in `A⁰` of the inverse of `A⁰[i]` (forward ↔ backward, left ↔ right).
pub(crate) const fn inverse(i: usize) -> usize {
    i ^ 1
}

/// Each `a_i ∈ A⁰` has exactly two orthogonal members of `A⁰` (m = 2), so `|A_ij^TF| = 3`.
pub const TF_ACTIONS: usize = 3;

/// Eq. 3: `A_ij^TF = {a_i} ∪ {a_i + c_TF a_k : a_k ∈ A⁰, a_kᵀa_i = 0}`, the progress action
/// first, then the corrections in `A⁰` order. For forward and c_TF = 0.1:
/// `[1, 0], [1, 0.1], [1, −0.1]` (§4.2).
pub(crate) fn tf_actions(progress: usize, c_tf: f64) -> [Action; TF_ACTIONS] {
    let a = A0[progress];
    let mut out = [a; TF_ACTIONS];
    let mut n = 1;
    for k in A0 {
        if k.dot(a) == 0.0 {
            out[n] = a.plus(k.scaled(c_tf));
            n += 1;
        }
    }
    debug_assert_eq!(n, TF_ACTIONS);
    out
}

/// Turns actions into motor commands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorBasis {
    /// |u¹|, m/s.
    pub forward_speed: f64,
    /// |u²|, rad/s.
    pub turn_rate: f64,
}

impl MotorBasis {
    pub fn from_sim(sim: &SimConfig) -> Self {
        Self { forward_speed: sim.forward_speed, turn_rate: sim.turn_rate() }
    }
    /// `(v, ω)` in m/s and rad/s.
    pub fn command(&self, a: Action) -> (f32, f32) {
        ((a.forward * self.forward_speed) as f32, (a.turn * self.turn_rate) as f32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq3_action_sets_are_progress_plus_small_orthogonal_corrections() {
        assert_eq!(tf_actions(FORWARD, 0.1), [Action::new(1.0, 0.0), Action::new(1.0, 0.1), Action::new(1.0, -0.1)]);
        assert_eq!(
            tf_actions(BACKWARD, 0.1),
            [Action::new(-1.0, 0.0), Action::new(-1.0, 0.1), Action::new(-1.0, -0.1)]
        );
        assert_eq!(tf_actions(LEFT, 0.1), [Action::new(0.0, 1.0), Action::new(1.0 * 0.1, 1.0), Action::new(-0.1, 1.0)]);
        assert_eq!(tf_actions(RIGHT, 0.5), [Action::new(0.0, -1.0), Action::new(0.5, -1.0), Action::new(-0.5, -1.0)]);
    }

    #[test]
    fn hc_actions_scale_only_the_forward_part() {
        assert_eq!([0, 1, 2, 3].map(|k| hc_action(k, None)), A0);
        let slow = [0, 1, 2, 3].map(|k| hc_action(k, Some(0.5)));
        assert_eq!(slow, [Action::new(0.5, 0.0), Action::new(-0.5, 0.0), A0[LEFT], A0[RIGHT]]);
    }

    #[test]
    fn a0_inverses_and_commands() {
        for i in 0..4 {
            assert_eq!(A0[inverse(i)], A0[i].scaled(-1.0));
        }
        let b = MotorBasis::from_sim(&SimConfig::default());
        assert_eq!(b.command(A0[FORWARD]), (0.25, 0.0));
        let (v, w) = b.command(A0[RIGHT]);
        assert_eq!(v, 0.0);
        assert!((w as f64 + 20f64.to_radians()).abs() < 1e-7);
    }
}
