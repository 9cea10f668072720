//! What an environment's caller configures beside [`crate::EnvConfig`]'s choices: `--set`
//! overrides of the agent's and the simulator's configs, and the tile grid a map has.

use serde::{Deserialize, Serialize};
use soda_shared::config::set::{self, SetError};
use soda_shared::config::{AgentConfig, Invalid, SimConfig, Validate};
use soda_sim::Map;

/// The configs a `--set PATH=VALUE` reaches: `agent.…` and `sim.…`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Configs {
    agent: AgentConfig,
    sim: SimConfig,
}

impl Validate for Configs {
    fn validate(&self) -> Result<(), Invalid> {
        self.agent.validate().map_err(|i| i.under("agent"))?;
        self.sim.validate().map_err(|i| i.under("sim"))
    }
}

/// `agent` and `sim` with every `PATH=VALUE` of `sets` applied in order, as `soda experiment
/// --set` applies them (`agent.tf.stall_terminates=true`, `sim.forward_speed=0.5`), then
/// checked; the error is the CLI's message.
pub fn apply_sets<S: AsRef<str>>(
    agent: &AgentConfig,
    sim: &SimConfig,
    sets: &[S],
) -> Result<(AgentConfig, SimConfig), SetError> {
    let c = set::apply_valid(&Configs { agent: agent.clone(), sim: sim.clone() }, sets)?;
    Ok((c.agent, c.sim))
}

/// The tiles along x and y that a world on `map` numbers its positions in (`sim.tile_size`,
/// else the map's), or `None` where it has no tiles: one more than the largest tile index a
/// position within the map's bounds gets.
pub fn tile_grid(map: &Map, sim: &SimConfig) -> Option<(u16, u16)> {
    sim.tile_size.or(map.tile_size).map(|size| {
        let (x0, y0, x1, y1) = map.bounds();
        let cells = |span: f64| ((span / size + sim.tile_shift).floor() + 1.0).clamp(1.0, f64::from(u16::MAX)) as u16;
        (cells(x1 - x0), cells(y1 - y0))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_reach_both_configs_and_refuse_with_the_cli_message() {
        let (a, s) = (AgentConfig::default(), SimConfig::default());
        let (a2, s2) = apply_sets(&a, &s, &["agent.tf.stall_terminates=true", "sim.forward_speed=0.5"]).unwrap();
        assert!(a2.tf.stall_terminates && s2.forward_speed == 0.5);
        let e = apply_sets(&a, &s, &["agent.tf.stall_ends=true"]).unwrap_err().to_string();
        assert!(e.contains("has no field `stall_ends`") && e.contains("fix:"), "{e}");
        let e = apply_sets(&a, &s, &["agent.nav.sarsa.alpha=2"]).unwrap_err().to_string();
        assert!(e.contains("agent.nav.sarsa.alpha"), "{e}");
    }

    #[test]
    fn the_tile_grid_covers_the_map() {
        let aces = Map::builtin("aces3").unwrap();
        let (nx, ny) = tile_grid(&aces, &SimConfig::default()).expect("ACES has tiles");
        let (x0, y0, x1, y1) = aces.bounds();
        let size = aces.tile_size.unwrap();
        assert_eq!((nx, ny), (((x1 - x0) / size) as u16 + 1, ((y1 - y0) / size) as u16 + 1));
        assert_eq!(tile_grid(&Map::builtin("tmaze").unwrap(), &SimConfig::default()), None);
    }
}
