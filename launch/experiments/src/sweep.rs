//! `soda sweep`: one experiment over a grid of config variants × seeds, each cell an experiment
//! folder of its own (resumable as any), then `sweep.csv`, a figure and `sweep.md` that set the
//! variants side by side, ± 1 s.e. over seeds.
//!
//! A variant is one value per `--vary PATH=V1|V2|…` (values are TOML, so `[3,4]` stays one
//! value); the grid is every combination, in the order the flags and values were given, each
//! run at seeds 1 … N. Cell `variant/seed-s` is `soda experiment EXPERIMENT --seed s --set …` with
//! the sweep's own `--set` flags first, then the variant's. With `--shard K/N` only the cells at
//! grid positions K−1, K−1+N, … run: shards on several machines can share one sweep folder, and
//! the run without `--shard` that finds every cell finished writes the tables.

use crate::experiment::rows::ExpRow;
use crate::experiment::{
    self, Backend, EPISODES, ExperimentError, Kind, MANIFEST, RunConfig, SUMMARY, Scale, Settings, Shard,
};
use crate::plot::{BarChart, BarPanel, BarSeries, Written, bar_chart};
use crate::stats::{Summary, summarize};
use serde::{Deserialize, Serialize};
use soda_runner::results::read_rows;
use soda_sim::Placement;
use soda_sim::map::{parse_goal, parse_start};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The sweep's definition, `sweep.json`: a folder holds one sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    pub experiment: Kind,
    pub scale: Scale,
    /// Seeds 1 ..= `seeds`.
    pub seeds: u32,
    /// `--vary` flags, in order.
    pub vary: Vec<Vary>,
    /// `--set` flags every cell takes, before its variant's.
    pub sets: Vec<String>,
    /// `--map`, as `soda experiment` takes it (absent: the experiment's own).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<String>,
    /// `--start` and `--goal`, as typed (`X,Y,THETA_DEG`; `X0,Y0,X1,Y1` or `X,Y,R`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<String>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub goals: Vec<String>,
}

impl Sweep {
    /// `--start` and `--goal` parsed again, naming the flag that does not parse.
    pub fn placement(&self) -> Result<Placement, ExperimentError> {
        let bad = |flag: &str, e: String| ExperimentError::Invalid {
            experiment: self.experiment,
            problem: format!("sweep.json's {flag} does not parse: {e}"),
            fix: format!("give {flag} as `soda experiment` takes it"),
        };
        Ok(Placement {
            start: self.start.as_deref().map(parse_start).transpose().map_err(|e| bad("--start", e))?,
            goals: self.goals.iter().map(|g| parse_goal(g)).collect::<Result<_, _>>().map_err(|e| bad("--goal", e))?,
        })
    }
}

/// `--vary PATH=V1|V2|…`: one config field and the values it takes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vary {
    pub path: String,
    pub values: Vec<String>,
}

/// Parses `--vary PATH=V1|V2|…` (a clap value parser).
pub fn parse_vary(s: &str) -> Result<Vary, String> {
    let form = "give PATH=V1|V2|… with a config path as --set takes it, e.g. --vary agent.hc.max_steps=none|50|100";
    let (path, values) = s.split_once('=').ok_or_else(|| format!("`{s}` has no `=`; fix: {form}"))?;
    let path = path.trim();
    if path.is_empty() {
        return Err(format!("`{s}` has no path before `=`; fix: {form}"));
    }
    let values: Vec<String> = values.split('|').map(|v| v.trim().to_owned()).collect();
    if let Some(i) = values.iter().position(String::is_empty) {
        return Err(format!("`{s}`: value {} is empty; fix: {form}", i + 1));
    }
    if let Some(v) = values.iter().enumerate().find_map(|(i, v)| values[..i].contains(v).then_some(v)) {
        return Err(format!("`{s}`: the value `{v}` is given twice; fix: list each value once"));
    }
    Ok(Vary { path: path.to_owned(), values })
}

/// One cell of the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// `path=value` per `--vary`, joined by `, ` (`base` without any).
    pub variant: String,
    /// The variant's `--set` flags (after the sweep's).
    pub sets: Vec<String>,
    pub seed: u64,
    /// Its experiment folder: `OUT/<variant as a folder name>/seed-<s>`.
    pub dir: PathBuf,
}

impl Sweep {
    /// Every cell, variants in the order given (the last `--vary` fastest), seeds innermost.
    pub fn cells(&self, out: &Path) -> Vec<Cell> {
        let mut variants: Vec<Vec<(String, String)>> = vec![Vec::new()];
        for v in &self.vary {
            variants = variants
                .into_iter()
                .flat_map(|pre| {
                    v.values.iter().map(move |x| {
                        let mut p = pre.clone();
                        p.push((v.path.clone(), x.clone()));
                        p
                    })
                })
                .collect();
        }
        let mut cells = Vec::new();
        for (i, parts) in variants.iter().enumerate() {
            let variant = if parts.is_empty() {
                "base".to_owned()
            } else {
                parts.iter().map(|(p, v)| format!("{p}={v}")).collect::<Vec<_>>().join(", ")
            };
            let folder = format!("{i:03}-{}", folder_name(&variant));
            for seed in 1..=u64::from(self.seeds) {
                let mut sets = self.sets.clone();
                sets.extend(parts.iter().map(|(p, v)| format!("{p}={v}")));
                cells.push(Cell {
                    variant: variant.clone(),
                    sets,
                    seed,
                    dir: out.join(&folder).join(format!("seed-{seed}")),
                });
            }
        }
        cells
    }
}

/// `variant` as a folder name: letters, digits and `.=-_` kept, the rest `_`, at most 80 bytes.
fn folder_name(variant: &str) -> String {
    let s: String =
        variant.chars().map(|c| if c.is_ascii_alphanumeric() || ".=-_".contains(c) { c } else { '_' }).collect();
    s.chars().take(80).collect()
}

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct SweepSettings {
    pub sweep: Sweep,
    pub out: PathBuf,
    /// Continue the sweep already in `out`.
    pub resume: bool,
    pub shard: Option<Shard>,
    pub pipelines: usize,
    pub backend: Backend,
    pub progress: bool,
    pub command_line: Vec<String>,
}

/// What a sweep wrote.
#[derive(Debug)]
pub struct SweepOutcome {
    /// Cells run by this invocation, and those finished before it.
    pub ran: usize,
    pub skipped: usize,
    /// Cells of other shards not finished yet (the tables wait for them).
    pub waiting: usize,
    /// `sweep.csv`, `sweep.md` and the figure, once every cell is finished.
    pub tables: Option<(PathBuf, PathBuf, Written)>,
}

pub const SWEEP: &str = "sweep.json";

/// Runs (or continues) a sweep, then writes its tables when every cell is finished.
pub fn run(s: &SweepSettings) -> Result<SweepOutcome, ExperimentError> {
    let sw = &s.sweep;
    let cells = sw.cells(&s.out);
    // Every cell's config resolves before anything runs, so a bad --vary fails at once.
    let mut configs = Vec::with_capacity(cells.len());
    let place = sw.placement()?;
    for c in &cells {
        let config = RunConfig::resolve(sw.experiment, sw.scale, c.seed, sw.map.as_deref(), &place, &c.sets)?;
        configs.push(config);
    }
    let def = s.out.join(SWEEP);
    if def.exists() {
        let text = std::fs::read_to_string(&def).map_err(experiment::io_err(&def))?;
        let old: Sweep = serde_json::from_str(&text).map_err(|e| ExperimentError::Mismatch {
            path: def.clone(),
            problem: format!("it does not parse ({e})"),
        })?;
        if old != *sw {
            return Err(ExperimentError::Mismatch {
                path: def.clone(),
                problem:
                    "it holds another sweep (experiment, scale, seeds, --vary, --set, --map, --start or --goal differ)"
                        .into(),
            });
        }
        if !s.resume && s.shard.is_none() {
            return Err(ExperimentError::Exists { out: s.out.clone() });
        }
    } else {
        std::fs::create_dir_all(&s.out).map_err(experiment::io_err(&s.out))?;
        let text = serde_json::to_string_pretty(sw).expect("a sweep serialises");
        let tmp = def.with_extension("json.tmp");
        std::fs::write(&tmp, text + "\n").map_err(experiment::io_err(&tmp))?;
        std::fs::rename(&tmp, &def).map_err(experiment::io_err(&def))?;
    }

    let mine: Vec<usize> = (0..cells.len()).filter(|&p| s.shard.is_none_or(|k| k.holds(p))).collect();
    let bar =
        if s.progress { indicatif::ProgressBar::new(mine.len() as u64) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} cells, eta {eta}  {msg}")
            .expect("a fixed template")
            .progress_chars("=> "),
    );
    let (mut ran, mut skipped) = (0, 0);
    for &p in &mine {
        let (c, config) = (&cells[p], &configs[p]);
        bar.set_message(format!("{} seed {}", c.variant, c.seed));
        if finished(&c.dir) {
            skipped += 1;
        } else {
            let settings = Settings {
                kind: sw.experiment,
                scale: sw.scale,
                out: c.dir.clone(),
                seed: c.seed,
                resume: c.dir.join(MANIFEST).exists() || c.dir.join(EPISODES).exists(),
                pipelines: s.pipelines,
                command_line: s.command_line.clone(),
                shard: None,
                progress: false,
                backend: s.backend,
                sets: c.sets.clone(),
            };
            experiment::run_config(&settings, config.clone())?;
            ran += 1;
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let waiting = cells.iter().filter(|c| !finished(&c.dir)).count();
    let tables = if waiting == 0 { Some(write_tables(s, &cells)?) } else { None };
    Ok(SweepOutcome { ran, skipped, waiting, tables })
}

/// A cell whose experiment wrote its report.
fn finished(dir: &Path) -> bool {
    dir.join(SUMMARY).is_file() && dir.join(MANIFEST).is_file() && dir.join(EPISODES).is_file()
}

/// One row of `sweep.csv`: one agent of one cell.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    pub variant: String,
    pub seed: u64,
    pub agent: String,
    pub episodes: usize,
    /// Mean steps an episode over the last 10 % of each trial's episodes (at least one).
    pub last10_steps: f64,
    pub all_steps: f64,
    /// Fraction of those episodes that reached the goal (or ended by the option's own rule).
    pub last10_goal_rate: f64,
    pub all_goal_rate: f64,
}

const HEADER: &str = "variant,seed,agent,episodes,last10_steps,all_steps,last10_goal_rate,all_goal_rate";

/// The rows of one cell's `episodes.csv`, per agent in the order they first appear.
fn cell_rows(c: &Cell) -> Result<Vec<SweepRow>, ExperimentError> {
    let rows = read_rows::<ExpRow>(&c.dir.join(EPISODES))?;
    let mut agents: Vec<String> = Vec::new();
    let mut trials: BTreeMap<(usize, u64), Vec<&ExpRow>> = BTreeMap::new();
    for r in &rows {
        let a = agents.iter().position(|x| *x == r.agent).unwrap_or_else(|| {
            agents.push(r.agent.clone());
            agents.len() - 1
        });
        trials.entry((a, r.trial_id)).or_default().push(r);
    }
    let goal = soda_shared::msg::Outcome::Goal as u8;
    let rate = |rs: &[&ExpRow]| rs.iter().filter(|r| r.outcome == goal).count() as f64 / rs.len().max(1) as f64;
    let steps = |rs: &[&ExpRow]| rs.iter().map(|r| r.steps as f64).sum::<f64>() / rs.len().max(1) as f64;
    Ok(agents
        .iter()
        .enumerate()
        .map(|(a, agent)| {
            let mut all: Vec<&ExpRow> = Vec::new();
            let mut tail: Vec<&ExpRow> = Vec::new();
            for ((_, _), rs) in trials.range((a, 0)..=(a, u64::MAX)) {
                let mut rs = rs.clone();
                rs.sort_by_key(|r| r.episode);
                let k = ((rs.len() as f64 * 0.1).round() as usize).clamp(1, rs.len());
                tail.extend_from_slice(&rs[rs.len() - k..]);
                all.extend(rs);
            }
            SweepRow {
                variant: c.variant.clone(),
                seed: c.seed,
                agent: agent.clone(),
                episodes: all.len(),
                last10_steps: steps(&tail),
                all_steps: steps(&all),
                last10_goal_rate: rate(&tail),
                all_goal_rate: rate(&all),
            }
        })
        .collect())
}

/// `value` as a CSV field: quoted when it holds a comma or a quote.
fn field(value: &str) -> String {
    if value.contains([',', '"', '\n']) { format!("\"{}\"", value.replace('"', "\"\"")) } else { value.to_owned() }
}

fn write_tables(s: &SweepSettings, cells: &[Cell]) -> Result<(PathBuf, PathBuf, Written), ExperimentError> {
    let mut rows = Vec::new();
    for c in cells {
        rows.extend(cell_rows(c)?);
    }
    let mut csv = format!("{HEADER}\n");
    for r in &rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{}",
            field(&r.variant),
            r.seed,
            field(&r.agent),
            r.episodes,
            r.last10_steps,
            r.all_steps,
            r.last10_goal_rate,
            r.all_goal_rate
        );
    }
    let csv_path = s.out.join("sweep.csv");
    std::fs::write(&csv_path, csv).map_err(experiment::io_err(&csv_path))?;

    // Per variant and agent, over seeds.
    let mut variants: Vec<String> = Vec::new();
    let mut agents: Vec<String> = Vec::new();
    for r in &rows {
        if !variants.contains(&r.variant) {
            variants.push(r.variant.clone());
        }
        if !agents.contains(&r.agent) {
            agents.push(r.agent.clone());
        }
    }
    let over_seeds = |v: &str, a: &str, f: fn(&SweepRow) -> f64| -> Option<Summary> {
        summarize(&rows.iter().filter(|r| r.variant == v && r.agent == a).map(f).collect::<Vec<_>>())
    };
    let panel = |title: &str, y: &str, bound: Option<f64>, f: fn(&SweepRow) -> f64| BarPanel {
        title: title.into(),
        y_label: y.into(),
        categories: variants.clone(),
        series: agents
            .iter()
            .enumerate()
            .map(|(i, a)| BarSeries {
                label: a.clone(),
                // A navigation agent in its colour of Figs. 6 and 9; other series in turn.
                colour: a.parse::<soda_shared::NavAgent>().map_or(i, |k| k.index()),
                values: variants.iter().map(|v| over_seeds(v, a, f)).collect(),
            })
            .collect(),
        bound,
    };
    let sw = &s.sweep;
    let chart = BarChart {
        title: format!("Sweep of {} ({} scale), ± 1 s.e. over {} seeds", sw.experiment, sw.scale.name(), sw.seeds),
        panels: vec![
            panel("Steps an episode, last 10 %", "steps", None, |r| r.last10_steps),
            panel("Goal rate, last 10 %", "fraction of episodes", Some(1.0), |r| r.last10_goal_rate),
        ],
    };
    let figure = bar_chart(&s.out.join("sweep"), &chart)?;

    let mut md = format!(
        "# Sweep of `{}` at {} scale\n\n{} variant(s) × seeds 1–{}; each cell is an experiment folder below this one.\n\
         Means ± 1 s.e. over seeds of each seed's value (a seed's value: the mean over its trials' episodes).\n\n\
         | variant | agent | steps, last 10 % | steps, all | goal rate, last 10 % | goal rate, all |\n|---|---|---|---|---|---|\n",
        sw.experiment,
        sw.scale.name(),
        variants.len(),
        sw.seeds
    );
    let show = |x: Option<Summary>| x.map_or_else(|| "–".to_owned(), |x| x.to_string());
    for v in &variants {
        for a in &agents {
            let _ = writeln!(
                md,
                "| {v} | {a} | {} | {} | {} | {} |",
                show(over_seeds(v, a, |r| r.last10_steps)),
                show(over_seeds(v, a, |r| r.all_steps)),
                show(over_seeds(v, a, |r| r.last10_goal_rate)),
                show(over_seeds(v, a, |r| r.all_goal_rate)),
            );
        }
    }
    let vary: String = sw.vary.iter().map(|v| format!(" --vary '{}={}'", v.path, v.values.join("|"))).collect();
    let sets: String = sw.sets.iter().map(|x| format!(" --set '{x}'")).collect();
    let place: String = sw
        .map
        .iter()
        .map(|m| format!(" --map {m}"))
        .chain(sw.start.iter().map(|s| format!(" --start {s}")))
        .chain(sw.goals.iter().map(|g| format!(" --goal {g}")))
        .collect();
    let _ = write!(
        md,
        "\nRows: `sweep.csv`; figure: `sweep.svg`, `sweep.png`.\nRepeat with: `soda sweep {} --scale {} --seeds {}{place}{vary}{sets}`.\n",
        sw.experiment,
        sw.scale.name(),
        sw.seeds
    );
    let md_path = s.out.join("sweep.md");
    std::fs::write(&md_path, md).map_err(experiment::io_err(&md_path))?;
    Ok((csv_path, md_path, figure))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep(vary: &[&str], seeds: u32) -> Sweep {
        Sweep {
            experiment: Kind::Tf,
            scale: Scale::Test,
            seeds,
            vary: vary.iter().map(|v| parse_vary(v).unwrap()).collect(),
            sets: vec!["protocol.episodes=3".into()],
            map: None,
            start: None,
            goals: vec![],
        }
    }

    #[test]
    fn a_sweep_keeps_its_placement_as_typed_and_reads_it_back() {
        let mut sw = sweep(&["gng.max_units=35"], 1);
        sw.experiment = Kind::Aces;
        sw.start = Some("23.5,-18.6,180".into());
        sw.goals = vec!["-0.5,-17.6,1.2".into()];
        let json = serde_json::to_string(&sw).unwrap();
        assert_eq!(serde_json::from_str::<Sweep>(&json).unwrap(), sw);
        let place = sw.placement().unwrap();
        assert_eq!(place.goals.len(), 1);
        assert_eq!(place.start.map(|s| s.to_string()).as_deref(), Some("23.5,-18.6,180"));
        // A sweep.json written before these fields existed still reads.
        let old = r#"{"experiment":"tf","scale":"test","seeds":1,"vary":[],"sets":[]}"#;
        assert!(serde_json::from_str::<Sweep>(old).unwrap().placement().unwrap().is_empty());
        sw.goals = vec!["1,2".into()];
        let e = sw.placement().unwrap_err().to_string();
        assert!(e.contains("--goal") && e.contains("fix"), "{e}");
    }

    #[test]
    fn vary_flags_parse_into_a_grid_of_variants_times_seeds() {
        let v = parse_vary("gng.max_units=35|60|100").unwrap();
        assert_eq!((v.path.as_str(), v.values.len()), ("gng.max_units", 3));
        assert_eq!(parse_vary("protocol.top_ns=[3,4]|[5]").unwrap().values, ["[3,4]", "[5]"], "arrays stay whole");
        for (bad, want) in
            [("x", "has no `=`"), ("=1|2", "no path"), ("a=1||2", "value 2 is empty"), ("a=1|1", "given twice")]
        {
            let e = parse_vary(bad).unwrap_err();
            assert!(e.contains(want), "{bad}: {e}");
        }
        let cells = sweep(&["agent.hc.max_steps=none|50", "gng.max_units=35|60"], 2).cells(Path::new("/o"));
        assert_eq!(cells.len(), 8);
        assert_eq!(cells[0].variant, "agent.hc.max_steps=none, gng.max_units=35");
        assert_eq!(cells[2].variant, "agent.hc.max_steps=none, gng.max_units=60", "the last --vary fastest");
        assert_eq!(
            (cells[1].seed, cells[1].dir.clone()),
            (2, PathBuf::from("/o/000-agent.hc.max_steps=none__gng.max_units=35/seed-2"))
        );
        assert_eq!(cells[7].sets, ["protocol.episodes=3", "agent.hc.max_steps=50", "gng.max_units=60"]);
        assert_eq!(sweep(&[], 1).cells(Path::new("/o"))[0].variant, "base");
    }

    #[test]
    fn a_sweep_runs_its_cells_resumes_and_writes_its_tables_once_all_are_done() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("sw");
        let settings = |shard, resume| SweepSettings {
            sweep: sweep(&["protocol.macro_runs=2|3"], 2),
            out: out.clone(),
            resume,
            shard,
            pipelines: 1,
            backend: Backend::InProcess,
            progress: false,
            command_line: vec![],
        };
        // Shard 1 of 2 first: half the cells, no tables yet.
        let o = run(&settings(Some(Shard { index: 1, count: 2 }), false)).unwrap();
        assert_eq!((o.ran, o.skipped, o.waiting, o.tables.is_none()), (2, 0, 2, true));
        let e = run(&settings(None, false)).unwrap_err().to_string();
        assert!(e.contains("--resume"), "{e}");
        let o = run(&settings(None, true)).unwrap();
        assert_eq!((o.ran, o.skipped, o.waiting), (2, 2, 0));
        let (csv, md, fig) = o.tables.unwrap();
        let text = std::fs::read_to_string(&csv).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], HEADER);
        // 2 variants × 2 seeds × 2 agents (learned, macro).
        assert_eq!(lines.len(), 1 + 8, "{text}");
        assert!(lines[1].starts_with("protocol.macro_runs=2,1,"), "{}", lines[1]);
        // The numbers are the cell's own rows.
        let cell = &sweep(&["protocol.macro_runs=2|3"], 2).cells(&out)[0];
        let rows = read_rows::<ExpRow>(&cell.dir.join(EPISODES)).unwrap();
        let learned: Vec<&ExpRow> = rows.iter().filter(|r| r.agent == lines[1].split(',').nth(2).unwrap()).collect();
        let mean = learned.iter().map(|r| r.steps as f64).sum::<f64>() / learned.len() as f64;
        assert_eq!(lines[1].split(',').nth(5).unwrap().parse::<f64>().unwrap(), mean);
        assert!(std::fs::read_to_string(md).unwrap().contains("| protocol.macro_runs=3 |"));
        assert!(fig.svg.is_file() && fig.png.is_file());
        // Another sweep in the same folder is refused.
        let other = SweepSettings { sweep: sweep(&["protocol.macro_runs=4"], 2), ..settings(None, true) };
        assert!(run(&other).unwrap_err().to_string().contains("another sweep"));
        // A bad path fails before anything runs.
        let bad = SweepSettings {
            sweep: sweep(&["protocol.nope=1"], 1),
            out: dir.path().join("bad"),
            ..settings(None, false)
        };
        assert!(run(&bad).is_err() && !dir.path().join("bad").exists());
    }
}
