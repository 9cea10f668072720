//! `soda bench [--json] [--maps A,B,…]`: [`soda_pipeline::bench`]'s throughput figures, or its
//! comparison of maps, printed.

use anyhow::{Result, anyhow};
use soda_pipeline::bench::{Figures, MapFigures, Plan, Ring, measure, measure_maps};
use soda_shared::names::RunId;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The map of every run: a built-in name (tmaze, aces, aces3, aces3-traced) or the path of a
    /// .toml or map_server .yaml file; the T-maze's set-up (speed, laser) whatever the map.
    #[arg(long, default_value = "tmaze")]
    pub map: String,
    /// Compare maps instead (two or more, comma-separated): the in-process batched run of the
    /// mix on each, the maps in turn for `--repeats` rounds, and each map's cost a trial-step
    /// over the first's, round by round (no pipeline, single-slot or ring runs).
    #[arg(long, value_delimiter = ',', num_args = 1.., conflicts_with = "map")]
    pub maps: Vec<String>,
    /// Print the figures as JSON.
    #[arg(long)]
    pub json: bool,
    /// Slots per pipeline of the batched run.
    #[arg(long, default_value_t = 64)]
    pub slots: usize,
    /// Pipelines of the batched run.
    #[arg(long, default_value_t = 2)]
    pub pipelines: usize,
    /// Ticks of the single-slot run.
    #[arg(long, default_value_t = 30_000)]
    pub ticks: u64,
    /// Ticks of the batched runs (runs of 2,000 ticks last about half a second and scatter
    /// widely on a shared machine).
    #[arg(long, default_value_t = 10_000)]
    pub batch_ticks: u64,
    /// Round trips of the bare ring.
    #[arg(long, default_value_t = 50_000)]
    pub rounds: u64,
    /// Repeats of the batched runs (pipeline per core, pipeline placed by the kernel,
    /// in-process, in turn); the figures are the medians.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub repeats: u32,
    /// Scratch folder (default: a fresh one under the system's temp dir).
    #[arg(long)]
    pub dir: Option<PathBuf>,
}

/// Role of one process of the bare ring (internal: `soda bench-ring`).
#[derive(Debug, clap::Args)]
pub struct RingArgs {
    #[arg(long)]
    pub run: String,
    #[arg(long)]
    pub role: u32,
    #[arg(long)]
    pub rounds: u64,
}

pub fn run(a: Args) -> Result<()> {
    let tmp;
    let dir = match &a.dir {
        Some(d) => d.clone(),
        None => {
            tmp = std::env::temp_dir().join(format!("soda-bench-{}", std::process::id()));
            tmp
        }
    };
    std::fs::create_dir_all(&dir)?;
    let plan = Plan {
        map: a.map.clone(),
        slots: a.slots,
        pipelines: a.pipelines,
        ticks: a.ticks,
        batch_ticks: a.batch_ticks,
        rounds: a.rounds,
        repeats: a.repeats as usize,
    };
    if a.maps.is_empty() {
        let f = measure(&plan, &dir, &std::env::current_exe()?)?;
        emit(&f, a.json, |f| print_figures(f, &a))?;
    } else {
        let f = measure_maps(&a.maps, &plan, &dir)?;
        emit(&f, a.json, |f| print_maps(f, a.batch_ticks))?;
    }
    if a.dir.is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    Ok(())
}

/// The figures as JSON, or as `text` prints them.
fn emit<T: serde::Serialize>(f: &T, json: bool, text: impl FnOnce(&T)) -> Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(f)?);
    } else {
        text(f);
    }
    Ok(())
}

/// `soda bench`'s figures as text.
fn print_figures(f: &Figures, a: &Args) {
    println!("map: {}", f.map);
    println!("single-slot lockstep through the pipeline: {:>10.0} ticks/s", f.single_slot_ticks_per_s);
    println!("batched runs: {} slots x {} pipelines, agents {}", a.slots, a.pipelines, f.batched_agents.join(", "));
    println!("  medians of {} repeats ({} trial-steps a run):", f.repeats.len(), f.batched_trial_steps);
    println!(
        "  through the pipeline, a core each:     {:>10.0} trial-steps/s ({:.2} µs a trial-step)",
        f.batched_trial_steps_per_s, f.batched_us_per_trial_step
    );
    println!("  through the pipeline, kernel-placed:   {:>10.0} trial-steps/s", f.batched_free_trial_steps_per_s);
    println!(
        "  in-process runner ({} threads):         {:>10.0} trial-steps/s ({:.2} µs a trial-step)",
        a.pipelines, f.in_process_trial_steps_per_s, f.in_process_us_per_trial_step
    );
    let st = f.in_process_stage_us;
    println!(
        "  in-process stages, µs of one thread a trial-step: sim {:.2}, perception {:.2}, agent {:.2}",
        st.sim, st.perception, st.agent
    );
    println!(
        "batched pipeline / in-process:           {:>10.2} (kernel-placed {:.2})",
        f.batched_over_in_process, f.batched_free_over_in_process
    );
    for (i, r) in f.repeats.iter().enumerate() {
        println!(
            "  repeat {}: pipeline {:.0} (kernel-placed {:.0}), in-process {:.0} trial-steps/s",
            i + 1,
            r.pipeline,
            r.pipeline_free,
            r.in_process
        );
    }
    println!(
        "bare iceoryx2 ring of three processes:   {:>10.0} round trips/s ({:.1} µs a round)",
        f.ring_round_trips_per_s, f.ring_us_per_round
    );
}

/// `soda bench --maps`' figures as text: every round, the medians, and the costs over the first
/// map.
fn print_maps(f: &MapFigures, ticks: u64) {
    println!(
        "in-process runner, {} slots x {} threads of {}, {ticks} ticks, on {} in turn:",
        f.batched_slots,
        f.batched_pipelines,
        f.batched_agents.join(", "),
        f.maps.join(", ")
    );
    for (r, rates) in f.rounds.iter().enumerate() {
        let each: Vec<String> = f.maps.iter().zip(rates).map(|(m, x)| format!("{m} {x:.0}")).collect();
        println!("  round {}: {} trial-steps/s", r + 1, each.join(", "));
    }
    for (m, map) in f.maps.iter().enumerate() {
        let st = f.stage_us[m];
        println!(
            "{map}: median {:.0} trial-steps/s; µs of one thread a trial-step: sim {:.2}, perception {:.2}, agent {:.2}",
            f.trial_steps_per_s[m], st.sim, st.perception, st.agent
        );
    }
    for (m, map) in f.maps.iter().enumerate().skip(1) {
        let each: Vec<String> = f.cost_over_first[m].iter().map(|c| format!("{c:.2}")).collect();
        println!(
            "{map}: a trial-step costs {:.2}x one on {} (median; round by round {})",
            f.median_cost_over_first[m],
            f.maps[0],
            each.join(", ")
        );
    }
}

/// One process of the bare ring (internal).
pub fn ring(a: RingArgs) -> Result<()> {
    let run: RunId = a.run.parse().map_err(|e: String| anyhow!(e))?;
    Ok(soda_pipeline::bench::ring(Ring { run, role: a.role, rounds: a.rounds })?)
}
