//! Diagnostics for navigation trials on a large map (ACES): how far the goal is, where the
//! robot goes, where its steps go and how its values sink, episode by episode.
//!
//! ```text
//! cargo run --release -p soda-experiments --example aces_diag -- \
//!     [--map aces3] [--gng FILE | --babble-steps N] [--agent options] [--trials 4,5] \
//!     [--episodes 300] [--seed 1] [--set PATH=VALUE ...] [--csv FILE] [--route-only]
//! ```
//!
//! The configuration is the quick ACES experiment's (`RunConfig::resolve`, its default variant
//! included) with the `--set`s applied, so trial ids and seeds give the experiment's episodes
//! bit for bit (the options units of `soda experiment aces` at quick scale are trials 4, 5, 6).
//! Without `--gng` a network is babbled as the experiment's stage 1 babbles network 0.
//!
//! It prints the geodesic route length from the start to the goal (Dijkstra over a 0.1 m grid
//! of the poses where the robot's disc is free, for several clearances), then one line per
//! episode and block summaries; `--csv` writes the per-episode numbers.

mod episode;
mod field;

use clap::Parser;
use episode::Ep;
use field::Field;
use soda_agent::{AgentKind, BabbleKind, NavKey};
use soda_experiments::experiment::{Kind, RunConfig, Scale};
use soda_perception::{FeatureMap, PerceptionSlot};
use soda_runner::{SlotSpec, Slots, TickState, Watch};
use soda_shared::NavAgent;
use soda_shared::msg::{BEAMS, EpisodeRecord, ResetKind};
use soda_sim::{Map, Placement};
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write as _;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

#[derive(Parser)]
struct Args {
    #[arg(long)]
    map: Option<String>,
    #[arg(long)]
    gng: Option<PathBuf>,
    #[arg(long)]
    babble_steps: Option<u64>,
    #[arg(long, default_value = "options")]
    agent: String,
    #[arg(long, value_delimiter = ',', default_value = "4")]
    trials: Vec<u64>,
    #[arg(long, default_value_t = 300)]
    episodes: u32,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long)]
    set: Vec<String>,
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Print the route lengths and stop.
    #[arg(long)]
    route_only: bool,
    /// Print every episode's line (else every 10th and the last 10).
    #[arg(long)]
    all: bool,
    /// Drive straight forward (no motor noise) from these poses X,Y,THETA_DEG (`;`-separated;
    /// `start` is the map's start) with several heading offsets, printing how far each
    /// perceptual neighbourhood (the winner's run) reaches; then stop.
    #[arg(long)]
    probe: Option<String>,
    /// Replace the map's start: X,Y,THETA_DEG.
    #[arg(long, allow_hyphen_values = true)]
    start: Option<String>,
    /// Replace the map's goals: X0,Y0,X1,Y1 or X,Y,R (repeatable).
    #[arg(long, allow_hyphen_values = true)]
    goal: Vec<String>,
}

/// Drives forward from `pose` without motor noise until a stall or 800 steps; returns the
/// winner's runs as (winner, metres).
fn probe(map: &Arc<Map>, cfg: &RunConfig, fm: &FeatureMap, pose: [f32; 3]) -> (Vec<(u16, f64)>, bool) {
    use soda_shared::msg::{FeatureFrame, MotorCommand, ScanFrame};
    let mut sim = cfg.sim.clone();
    sim.motor_noise.enabled = false;
    let mut world = soda_sim::World::new(map.clone(), &sim, 0, cfg.seed, &[0]).expect("world");
    let mut perception = PerceptionSlot::serve(fm.clone());
    let mut scans = vec![ScanFrame::default()];
    let mut f = FeatureFrame::default();
    world.observe(&mut scans);
    let place = MotorCommand { reset: ResetKind::Pose as u8, reset_pose: pose, ..MotorCommand::default() };
    world.step(&[place], &mut scans);
    let mut runs: Vec<(u16, f64)> = Vec::new();
    let mut at = world.pose(0);
    let mut stalled = false;
    for _ in 0..800 {
        perception.process(&scans[0], &mut f);
        if f.stall != 0 {
            stalled = true;
            break;
        }
        let go = MotorCommand { v: sim.forward_speed as f32, ..MotorCommand::default() };
        world.step(&[go], &mut scans);
        let now = world.pose(0);
        let d = ((now.x - at.x).powi(2) + (now.y - at.y).powi(2)).sqrt();
        at = now;
        match runs.last_mut() {
            Some(r) if r.0 == f.winner => r.1 += d,
            _ => runs.push((f.winner, d)),
        }
    }
    (runs, stalled)
}

/// The previous frame: position, winner, the winner's feature value, and the command's v and ω.
type Before = ((f64, f64), u16, f32, f32, f32);

/// The leg of a pair option in flight, inferred from the frames: TF until its prototype stops
/// winning (or a stall, with the stall rule), then HC until the next decision.
#[derive(Clone, Copy, PartialEq)]
enum Leg {
    /// Prototype j, progress action i, where the leg started.
    Tf(u16, usize, (f64, f64)),
    Hc,
}

struct Diag {
    /// Decisions are pair options (TF then HC), not primitive steps.
    pairs: bool,
    use_tile: bool,
    stall_rule: bool,
    field: Arc<Field>,
    goal_centre: (f64, f64),
    ep: Ep,
    leg: Option<Leg>,
    leg_len: u64,
    stall_run: u64,
    block_from: (f64, f64),
    block_len: u64,
    out: Vec<Ep>,
    trial: u64,
    print_all: bool,
    episodes: u32,
    /// The previous frame's pose, winner, its feature value and the command that answered it.
    prev: Option<Before>,
    /// Steps per 10 m tile, and stalls per tile, over the whole trial, by block of episodes.
    tile_steps: BTreeMap<(u32, (u16, u16)), (u64, u64)>,
}

impl Diag {
    fn close_leg(&mut self, cut: bool, at: (f64, f64)) {
        match self.leg {
            Some(Leg::Tf(_, i, from)) => {
                self.ep.tf_by_progress[i].0 += 1;
                self.ep.tf_by_progress[i].1 += self.leg_len;
                self.ep.tf_metres += ((at.0 - from.0).powi(2) + (at.1 - from.1).powi(2)).sqrt();
                self.ep.tf_legs += 1;
                self.ep.longest_tf = self.ep.longest_tf.max(self.leg_len);
                if cut {
                    self.ep.tf_cut += 1;
                    self.ep.cut_len = self.leg_len;
                }
            }
            Some(Leg::Hc) => {
                self.ep.hc_legs += 1;
                self.ep.longest_hc = self.ep.longest_hc.max(self.leg_len);
                if self.leg_len > 500 {
                    self.ep.hc_long += 1;
                }
                if cut {
                    self.ep.hc_cut += 1;
                    self.ep.cut_len = self.leg_len;
                } else if self.stall_run >= 10 {
                    self.ep.hc_end_stalled += 1;
                }
            }
            None => {}
        }
        self.leg = None;
        self.leg_len = 0;
    }
}

impl Watch for Diag {
    fn record(&mut self, r: &EpisodeRecord) {
        self.ep.steps = r.steps;
        self.ep.decisions = r.decisions;
        self.ep.goal = r.outcome == soda_shared::msg::Outcome::Goal as u8;
        self.ep.end = (r.end_pose[0] as f64, r.end_pose[1] as f64);
    }

    fn tick(&mut self, t: &TickState<'_>) {
        let (agent, f, c, p) = (&t.agents[0], &t.features[0], &t.commands[0], &t.poses[0]);
        if c.reset == ResetKind::Halt as u8 && agent.done() && self.out.len() == self.episodes as usize {
            return;
        }
        let ending = c.reset != ResetKind::None as u8;
        // Position and state of this frame.
        if let Some((at, w, fw, v, om)) = self.prev {
            self.ep.path += ((p.x - at.0).powi(2) + (p.y - at.1).powi(2)).sqrt();
            if (w as usize) < f.activations.len() {
                let d = (f.activations[w as usize] - fw).abs() as f64;
                if v == 0.0 && om != 0.0 {
                    self.ep.dturn.0 += d;
                    self.ep.dturn.1 += 1;
                } else if v != 0.0 && om == 0.0 {
                    self.ep.dfwd.0 += d;
                    self.ep.dfwd.1 += 1;
                }
            }
        }
        self.prev = (!ending && (f.winner as usize) < f.activations.len())
            .then(|| ((p.x, p.y), f.winner, f.activations[f.winner as usize], c.v, c.omega));
        let g = self.field.at(p.x, p.y);
        if self.ep.steps == 0 && self.ep.states.is_empty() {
            self.ep.min_geo = f32::INFINITY;
            self.ep.min_euclid = f64::INFINITY;
            self.block_from = (p.x, p.y);
            self.block_len = 0;
        }
        self.ep.min_geo = self.ep.min_geo.min(g);
        self.ep.min_euclid =
            self.ep.min_euclid.min(((p.x - self.goal_centre.0).powi(2) + (p.y - self.goal_centre.1).powi(2)).sqrt());
        self.ep.states.insert(NavKey::of(f, self.use_tile));
        if f.tile.present != 0 {
            self.ep.tiles.insert((f.tile.x, f.tile.y));
            let e = self.tile_steps.entry((self.out.len() as u32 / 50, (f.tile.x, f.tile.y))).or_default();
            e.0 += 1;
            e.1 += f.stall as u64;
        }
        self.ep.stall_steps += f.stall as u64;
        self.stall_run = if f.stall != 0 { self.stall_run + 1 } else { 0 };
        self.block_len += 1;
        if self.block_len == 100 {
            let d = ((p.x - self.block_from.0).powi(2) + (p.y - self.block_from.1).powi(2)).sqrt();
            if d < 0.25 {
                self.ep.still_steps += 100;
            }
            self.block_from = (p.x, p.y);
            self.block_len = 0;
        }
        if ending {
            self.close_leg(true, (p.x, p.y));
            let learner = agent.nav_learner().expect("a navigation agent");
            let maxes: Vec<f64> = self
                .ep
                .states
                .iter()
                .filter_map(|s| learner.q_values(s))
                .map(|q| q.iter().copied().fold(f64::NEG_INFINITY, f64::max))
                .collect();
            self.ep.mean_max_q = maxes.iter().sum::<f64>() / maxes.len().max(1) as f64;
            self.ep.table_states = learner.states();
            self.ep.epsilon = learner.epsilon();
            let ep = std::mem::take(&mut self.ep);
            let k = self.out.len();
            if self.print_all || k.is_multiple_of(10) || k + 10 >= self.episodes as usize {
                println!("trial {} {}", self.trial, ep.line(k));
            }
            self.out.push(ep);
            self.leg = None;
            return;
        }
        // Legs of a pair option (a primitive decision is one step: no legs).
        if c.new_decision != 0 {
            self.close_leg(false, (p.x, p.y));
            if self.pairs {
                self.leg = Some(Leg::Tf(f.winner, c.action as usize % 4, (p.x, p.y)));
            }
        } else if let Some(Leg::Tf(j, _, _)) = self.leg
            && (f.winner != j || (self.stall_rule && f.stall != 0))
        {
            if f.winner == j {
                self.ep.tf_end_stall += 1;
            }
            self.close_leg(false, (p.x, p.y));
            self.leg = Some(Leg::Hc);
        }
        match self.leg {
            Some(Leg::Tf(..)) => self.ep.tf_steps += 1,
            Some(Leg::Hc) => {
                self.ep.hc_steps += 1;
                self.ep.hc_turn_steps += (c.v == 0.0) as u64;
            }
            None => {}
        }
        self.leg_len += 1;
    }
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

fn main() {
    let a = Args::parse();
    let cfg = RunConfig::resolve(Kind::Aces, Scale::Quick, a.seed, a.map.as_deref(), &Placement::default(), &a.set)
        .expect("a valid configuration");
    let site = Placement {
        start: a.start.as_deref().map(|s| soda_sim::map::parse_start(s).expect("a start")),
        goals: Vec::new(),
    };
    let mut map = site.open(&cfg.map).expect("the map opens");
    if !a.goal.is_empty() {
        map.goals.clear();
        for g in &a.goal {
            map.add_goal(soda_sim::map::parse_goal(g).expect("a goal")).expect("a goal in free space");
        }
    }
    let map = Arc::new(map);
    let goal = map.goals.first().expect("a goal").centre();
    println!(
        "map {} start ({:.1}, {:.1}) goal centre ({:.1}, {:.1}), bounds {:?}, robot radius {}",
        map.name,
        map.start.x,
        map.start.y,
        goal.0,
        goal.1,
        map.bounds(),
        cfg.sim.robot_radius
    );
    let r = cfg.sim.robot_radius;
    let mut field = None;
    for clearance in [r, r + 0.1, r + 0.2, r + 0.3, r + 0.5] {
        let fl = Field::new(&map, clearance, 0.1);
        println!(
            "route start → goal with clearance {clearance:.2} m: {:.1} m (straight line {:.1} m)",
            fl.at(map.start.x, map.start.y),
            ((map.start.x - goal.0).powi(2) + (map.start.y - goal.1).powi(2)).sqrt()
        );
        if field.is_none() {
            field = Some(Arc::new(fl));
        }
    }
    let field = field.expect("a field");
    if a.route_only {
        return;
    }
    let fm = match (&a.gng, a.babble_steps) {
        (Some(path), _) => {
            FeatureMap::from_gng(&soda_perception::load_model_expecting(path, BEAMS).expect("a network"))
        }
        (None, steps) => {
            let steps = steps.unwrap_or(cfg.protocol.babble_steps);
            let kind = if cfg.protocol.babble_options { BabbleKind::TfOptions } else { BabbleKind::Primitive };
            let g = soda_runner::babble(map.clone(), &cfg.sim, &cfg.agent, cfg.gng.clone(), kind, cfg.seed, 0, steps)
                .expect("babbling");
            println!("babbled {steps} steps: {} units", g.units());
            FeatureMap::from_gng(&g)
        }
    };
    println!("sigma {:.3}, units {}", fm.sigma(), fm.units());
    if let Some(list) = &a.probe {
        for item in list.split(';') {
            let base: [f64; 3] = if item.trim() == "start" {
                [map.start.x, map.start.y, map.start.theta.to_degrees()]
            } else {
                let v: Vec<f64> = item.split(',').map(|x| x.trim().parse().expect("X,Y,THETA_DEG")).collect();
                [v[0], v[1], v[2]]
            };
            for off in [0.0, 2.0, -2.0, 5.0, -5.0, 10.0] {
                let th = (base[2] + off).to_radians();
                let (runs, stalled) = probe(&map, &cfg, &fm, [base[0] as f32, base[1] as f32, th as f32]);
                let total: f64 = runs.iter().map(|r| r.1).sum();
                let text: Vec<String> = runs.iter().take(12).map(|(w, m)| format!("{w}:{m:.2}")).collect();
                println!(
                    "probe ({:.1}, {:.1}, {:.0}°{:+.0}°): {:.1} m{} in {} runs, mean {:.2} m; runs (winner:m) {}",
                    base[0],
                    base[1],
                    base[2],
                    off,
                    total,
                    if stalled { " to a stall" } else { "" },
                    runs.len(),
                    total / runs.len().max(1) as f64,
                    text.join(" ")
                );
            }
        }
        return;
    }
    let agent: NavAgent = a.agent.parse().expect("an agent");
    let results = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for &trial in &a.trials {
            let (map, fm, cfg, field, results) = (map.clone(), fm.clone(), &cfg, field.clone(), &results);
            let print_all = a.all;
            s.spawn(move || {
                let slot = SlotSpec { trial, kind: AgentKind::Nav(agent), perception: PerceptionSlot::serve(fm) };
                let mut slots =
                    Slots::new(map, &cfg.sim, &cfg.agent, 0, cfg.seed, vec![slot], a.episodes).expect("slots");
                let mut d = Diag {
                    pairs: agent != NavAgent::Primitive,
                    use_tile: cfg.agent.nav.use_tile,
                    stall_rule: cfg.agent.tf.stall_terminates,
                    field,
                    goal_centre: goal,
                    ep: Ep::default(),
                    leg: None,
                    leg_len: 0,
                    stall_run: 0,
                    block_from: (0.0, 0.0),
                    block_len: 0,
                    out: Vec::new(),
                    trial,
                    print_all,
                    episodes: a.episodes,
                    tile_steps: BTreeMap::new(),
                    prev: None,
                };
                slots.run(&mut d);
                let states = slots.agents()[0].nav_learner().map_or(0, |l| l.states());
                println!("trial {trial}: nav table {states} states");
                results.lock().expect("lock").push((trial, d.out, d.tile_steps));
            });
        }
    });
    let mut results = results.into_inner().expect("lock");
    results.sort_by_key(|r| r.0);
    // Block summaries over all trials.
    let n = a.episodes as usize;
    let block = (n / 10).max(1);
    println!("\nblocks of {block} episodes, means over trials × episodes:");
    println!(
        "block | steps | goal % | dec | TF steps/leg | HC steps/leg | HC cut % | stall | still | geo-min m | tiles | states/ep | maxQ | path m | TF m/leg | fwd TF steps/leg | HC turn % | |Δf| turn | |Δf| fwd"
    );
    for b in (0..n).step_by(block) {
        let eps: Vec<&Ep> = results.iter().flat_map(|r| r.1[b..(b + block).min(r.1.len())].iter()).collect();
        let m = |f: &dyn Fn(&Ep) -> f64| mean(eps.iter().map(|e| f(e)));
        println!(
            "{b:4}- | {:7.0} | {:5.1} | {:6.1} | {:6.1} | {:6.1} | {:5.1} | {:5.0} | {:6.0} | {:5.1} | {:4.1} | {:6.0} | {:9.1} | {:5.0} | {:4.2} | {:5.1} | {:4.0} | {:.4} | {:.4}",
            m(&|e| e.steps as f64),
            100.0 * m(&|e| e.goal as u8 as f64),
            m(&|e| e.decisions as f64),
            m(&|e| e.tf_steps as f64 / e.tf_legs.max(1) as f64),
            m(&|e| e.hc_steps as f64 / e.hc_legs.max(1) as f64),
            100.0 * m(&|e| e.hc_cut as f64),
            m(&|e| e.stall_steps as f64),
            m(&|e| e.still_steps as f64),
            m(&|e| e.min_geo as f64),
            m(&|e| e.tiles.len() as f64),
            m(&|e| e.states.len() as f64),
            m(&|e| e.mean_max_q),
            m(&|e| e.path),
            m(&|e| e.tf_metres / e.tf_legs.max(1) as f64),
            m(&|e| e.tf_by_progress[0].1 as f64 / e.tf_by_progress[0].0.max(1) as f64),
            100.0 * m(&|e| e.hc_turn_steps as f64 / e.hc_steps.max(1) as f64),
            m(&|e| e.dturn.0 / e.dturn.1.max(1) as f64),
            m(&|e| e.dfwd.0 / e.dfwd.1.max(1) as f64),
        );
    }
    // Tiles: share of steps (and stalls) per tile, over all trials, first and last block of 50.
    let mut by_tile: BTreeMap<(u32, (u16, u16)), (u64, u64)> = BTreeMap::new();
    for r in &results {
        for (k, v) in &r.2 {
            let e = by_tile.entry(*k).or_default();
            e.0 += v.0;
            e.1 += v.1;
        }
    }
    let blocks: BTreeSet<u32> = by_tile.keys().map(|k| k.0).collect();
    for b in blocks {
        let total: u64 = by_tile.iter().filter(|(k, _)| k.0 == b).map(|(_, v)| v.0).sum();
        let mut row: Vec<_> = by_tile.iter().filter(|(k, _)| k.0 == b).collect();
        row.sort_by_key(|(_, v)| std::cmp::Reverse(v.0));
        let text: Vec<String> = row
            .iter()
            .map(|((_, t), (s, st))| {
                format!(
                    "{:?} {:.1}% (stall {:.1}%)",
                    t,
                    100.0 * *s as f64 / total as f64,
                    100.0 * *st as f64 / (*s).max(1) as f64
                )
            })
            .collect();
        println!("episodes {}-{}: steps by tile: {}", b * 50, b * 50 + 49, text.join(", "));
    }
    if let Some(path) = &a.csv {
        let mut w = std::io::BufWriter::new(std::fs::File::create(path).expect("csv"));
        writeln!(w, "trial,episode,{}", Ep::csv_header()).expect("write");
        for (trial, eps, _) in &results {
            for (k, e) in eps.iter().enumerate() {
                writeln!(w, "{trial},{k},{}", e.csv_row()).expect("write");
            }
        }
    }
}
