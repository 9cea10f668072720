//! One episode's numbers and the one list of them that the text line and the CSV share.

use soda_agent::NavKey;
use std::collections::{BTreeSet, HashSet};

/// One episode's numbers, gathered tick by tick.
#[derive(Default, Clone)]
pub struct Ep {
    pub steps: u64,
    pub decisions: u64,
    pub goal: bool,
    pub tf_steps: u64,
    pub hc_steps: u64,
    pub tf_legs: u64,
    pub hc_legs: u64,
    /// Legs cut by the episode's end.
    pub tf_cut: u64,
    pub hc_cut: u64,
    /// Length of the leg cut by the end.
    pub cut_len: u64,
    pub tf_end_stall: u64,
    pub hc_long: u64,
    pub longest_hc: u64,
    pub longest_tf: u64,
    /// HC legs that ended (Eq. 4) after a window of stalled steps.
    pub hc_end_stalled: u64,
    pub stall_steps: u64,
    /// Steps in 100-step blocks that moved the robot less than 0.25 m.
    pub still_steps: u64,
    pub min_geo: f32,
    pub min_euclid: f64,
    pub tiles: BTreeSet<(u16, u16)>,
    pub states: HashSet<NavKey>,
    /// Over the states visited this episode, at its end: mean max_a Q(s, a).
    pub mean_max_q: f64,
    pub table_states: usize,
    pub epsilon: f64,
    pub end: (f64, f64),
    /// Metres driven (sum of pose displacements).
    pub path: f64,
    /// TF legs and their steps by progress action (forward, backward, left, right).
    pub tf_by_progress: [(u64, u64); 4],
    /// Metres the TF legs moved the robot (start to end of each leg).
    pub tf_metres: f64,
    /// HC steps that turned in place.
    pub hc_turn_steps: u64,
    /// Σ|Δf_w| and steps for turning and for straight commands (w the winner before the step).
    pub dturn: (f64, u64),
    pub dfwd: (f64, u64),
}

impl Ep {
    /// The numbers both outputs give, by name, in order.
    fn columns(&self) -> [(&'static str, String); 26] {
        [
            ("steps", self.steps.to_string()),
            ("goal", (self.goal as u8).to_string()),
            ("decisions", self.decisions.to_string()),
            ("tf_steps", self.tf_steps.to_string()),
            ("tf_legs", self.tf_legs.to_string()),
            ("tf_cut", self.tf_cut.to_string()),
            ("tf_stall_ends", self.tf_end_stall.to_string()),
            ("longest_tf", self.longest_tf.to_string()),
            ("hc_steps", self.hc_steps.to_string()),
            ("hc_legs", self.hc_legs.to_string()),
            ("hc_cut", self.hc_cut.to_string()),
            ("hc_over_500", self.hc_long.to_string()),
            ("longest_hc", self.longest_hc.to_string()),
            ("hc_end_stalled", self.hc_end_stalled.to_string()),
            ("cut_leg_len", self.cut_len.to_string()),
            ("stall_steps", self.stall_steps.to_string()),
            ("still_steps", self.still_steps.to_string()),
            ("geo_min", format!("{:.2}", self.min_geo)),
            ("euclid_min", format!("{:.2}", self.min_euclid)),
            ("tiles", self.tiles.len().to_string()),
            ("states", self.states.len().to_string()),
            ("table_states", self.table_states.to_string()),
            ("mean_max_q", format!("{:.2}", self.mean_max_q)),
            ("epsilon", format!("{:.4}", self.epsilon)),
            ("end_x", format!("{:.2}", self.end.0)),
            ("end_y", format!("{:.2}", self.end.1)),
        ]
    }

    pub fn csv_header() -> String {
        Ep::default().columns().map(|(name, _)| name).join(",")
    }

    pub fn csv_row(&self) -> String {
        self.columns().map(|(_, v)| v).join(",")
    }

    /// Episode `k` as one line: the columns, then where the robot went and how the feature
    /// changed.
    pub fn line(&self, k: usize) -> String {
        let columns: Vec<String> = self.columns().iter().map(|(n, v)| format!("{n} {v}")).collect();
        format!(
            "ep {k:3}: {} | path {:.0} m TF {:.0} m, TF legs/steps by progress {:?}, HC turn {:.0}%, |Δf| turn {:.4} fwd {:.4}",
            columns.join(" "),
            self.path,
            self.tf_metres,
            self.tf_by_progress,
            100.0 * self.hc_turn_steps as f64 / self.hc_steps.max(1) as f64,
            self.dturn.0 / self.dturn.1.max(1) as f64,
            self.dfwd.0 / self.dfwd.1.max(1) as f64
        )
    }
}
