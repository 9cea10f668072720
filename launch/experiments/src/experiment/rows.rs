//! One row of an experiment's `episodes.csv`: an [`EpisodeRecord`] with the experiment's
//! labels (which agent, which condition, which network, which trial).

use soda_runner::results::Row;
use soda_shared::msg::{EpisodeRecord, Outcome};

/// One finished episode of one experiment unit.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpRow {
    /// `tf`, `hc`, `tmaze` or `aces`.
    pub experiment: String,
    /// The agent compared: `learned` / `macro` (tf, hc), `primitive` / `macros` / `options`.
    pub agent: String,
    /// The condition within the experiment: the start place (tf), the feature and Top-N (hc),
    /// or `-` (navigation).
    pub condition: String,
    /// Index of the babbled network the unit used.
    pub gng: u32,
    /// Index of the trial among the units with the same agent, condition and network.
    pub trial: u32,
    /// The global trial id: the key of the unit's random streams.
    pub trial_id: u64,
    /// 0-based episode index within the unit.
    pub episode: u32,
    pub steps: u64,
    pub decisions: u64,
    pub ret: f64,
    pub outcome: u8,
    pub end_pose: [f32; 3],
    pub max_feature: f32,
}

impl ExpRow {
    /// The row of `rec`, labelled.
    pub(crate) fn from_record(
        experiment: &str,
        agent: &str,
        condition: &str,
        gng: u32,
        trial: u32,
        rec: &EpisodeRecord,
    ) -> Self {
        Self {
            experiment: experiment.to_owned(),
            agent: agent.to_owned(),
            condition: condition.to_owned(),
            gng,
            trial,
            trial_id: u64::from(rec.trial),
            episode: rec.episode,
            steps: rec.steps,
            decisions: rec.decisions,
            ret: rec.ret,
            outcome: rec.outcome,
            end_pose: rec.end_pose,
            max_feature: rec.max_feature,
        }
    }
}

impl Row for ExpRow {
    const HEADER: &'static [&'static str] = &[
        "experiment",
        "agent",
        "condition",
        "gng",
        "trial",
        "trial_id",
        "episode",
        "steps",
        "decisions",
        "return",
        "outcome",
        "end_x",
        "end_y",
        "end_theta",
        "max_feature",
    ];

    fn write_fields(&self, out: &mut Vec<String>) {
        out.extend([
            self.experiment.clone(),
            self.agent.clone(),
            self.condition.clone(),
            self.gng.to_string(),
            self.trial.to_string(),
            self.trial_id.to_string(),
            self.episode.to_string(),
            self.steps.to_string(),
            self.decisions.to_string(),
            // Shortest round-trip form: reading a row back gives the same bits.
            format!("{:?}", self.ret),
            if self.outcome == Outcome::Goal as u8 {
                "goal".into()
            } else if self.outcome == Outcome::Timeout as u8 {
                "timeout".into()
            } else {
                self.outcome.to_string()
            },
            format!("{:?}", self.end_pose[0]),
            format!("{:?}", self.end_pose[1]),
            format!("{:?}", self.end_pose[2]),
            format!("{:?}", self.max_feature),
        ]);
    }

    fn from_fields(f: &[&str]) -> Result<Self, String> {
        fn num<T: std::str::FromStr>(f: &[&str], i: usize) -> Result<T, String> {
            f[i].parse().map_err(|_| format!("column `{}` is `{}`, not a number", ExpRow::HEADER[i], f[i]))
        }
        Ok(Self {
            experiment: f[0].to_owned(),
            agent: f[1].to_owned(),
            condition: f[2].to_owned(),
            gng: num(f, 3)?,
            trial: num(f, 4)?,
            trial_id: num(f, 5)?,
            episode: num(f, 6)?,
            steps: num(f, 7)?,
            decisions: num(f, 8)?,
            ret: num(f, 9)?,
            outcome: match f[10] {
                "goal" => Outcome::Goal as u8,
                "timeout" => Outcome::Timeout as u8,
                o => o.parse().map_err(|_| format!("column `outcome` is `{o}`: use goal or timeout"))?,
            },
            end_pose: [num(f, 11)?, num(f, 12)?, num(f, 13)?],
            max_feature: num(f, 14)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use soda_runner::results::{CsvWriter, read_rows};

    #[test]
    fn rows_round_trip_bit_for_bit() {
        let rec = EpisodeRecord {
            trial: 17,
            episode: 3,
            steps: 412,
            decisions: 11,
            ret: -0.1 - 0.2,
            end_pose: [1.1, 5.3, -3.0],
            max_feature: 0.7,
            outcome: 1,
            ..Default::default()
        };
        let row = ExpRow::from_record("tmaze", "options", "-", 2, 4, &rec);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("episodes.csv");
        CsvWriter::append_rows::<ExpRow>(&p).unwrap().write(&row).unwrap();
        let back = read_rows::<ExpRow>(&p).unwrap();
        assert_eq!(back, vec![row]);
        assert_eq!(back[0].ret.to_bits(), (-0.1f64 - 0.2).to_bits());
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.starts_with("experiment,agent,condition,gng,trial,trial_id,episode,steps,"), "{text}");
        assert!(text.contains(",timeout,"), "{text}");
    }
}
