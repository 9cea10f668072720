//! `--start` and `--goal`: where the robot starts and where it must go, for a map that lacks
//! them (a bare map_server grid) or to change them. Every command that runs robots or shows a
//! map takes the same two flags with the same syntax ([`Placement`]).
//!
//! Every process of a run opens its map by name or path, so a placed map reaches them as a
//! file: [`Placement::write`] writes `map.toml` into the run folder, a native map that loads as
//! the given map with the flags applied. It is the original map's own TOML (a built-in map's
//! embedded text, whose embedded grid files are written beside it; a native file's text with a
//! relative `grid` made absolute; or a wrapper naming a map_server grid by its absolute path),
//! with `start` replaced and the goals appended. It is read back and compared with the map
//! changed in memory before the path is returned, so the run folder alone repeats the run.

use super::{Map, Region, builtin};
use crate::error::MapError;
use crate::geom::Pose2;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The name of the placed map inside a run folder.
pub const MAP_FILE: &str = "map.toml";

/// A start pose as the user gives it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    /// East coordinate, m.
    pub x: f64,
    /// North coordinate, m.
    pub y: f64,
    /// Heading, degrees counter-clockwise from east.
    pub theta_deg: f64,
}

impl StartPose {
    pub fn pose(&self) -> Pose2 {
        Pose2::from_degrees(self.x, self.y, self.theta_deg)
    }
}

impl std::fmt::Display for StartPose {
    /// As `--start` takes it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{},{}", self.x, self.y, self.theta_deg)
    }
}

/// A goal region as `--goal` takes it: `X0,Y0,X1,Y1` for a rectangle, `X,Y,R` for a disc.
pub struct GoalFlag<'a>(pub &'a Region);

impl std::fmt::Display for GoalFlag<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self.0 {
            Region::Rect { min_x, min_y, max_x, max_y } => write!(f, "{min_x},{min_y},{max_x},{max_y}"),
            Region::Circle { x, y, r } => write!(f, "{x},{y},{r}"),
        }
    }
}

const START_FORM: &str =
    "give X,Y,THETA_DEG (metres east, metres north, degrees counter-clockwise from east), e.g. --start 1,5,0";
const GOAL_FORM: &str = "give a rectangle X0,Y0,X1,Y1 (two opposite corners, metres), e.g. --goal 4,0,6,1, \
                         or a disc X,Y,R (centre and radius, metres), e.g. --goal 5,0.5,0.5";

/// Comma-separated finite numbers, as many as one of `counts`.
fn numbers(s: &str, counts: &[usize], form: &str) -> Result<Vec<f64>, String> {
    let mut v = Vec::with_capacity(4);
    for part in s.split(',') {
        let part = part.trim();
        let x: f64 = part.parse().map_err(|_| format!("`{part}` in `{s}` is not a number; fix: {form}"))?;
        if !x.is_finite() {
            return Err(format!("`{part}` in `{s}` is not a finite number; fix: {form}"));
        }
        v.push(x);
    }
    if !counts.contains(&v.len()) {
        let want: Vec<String> = counts.iter().map(usize::to_string).collect();
        let plural = if v.len() == 1 { "" } else { "s" };
        return Err(format!("`{s}` has {} number{plural}, not {}; fix: {form}", v.len(), want.join(" or ")));
    }
    Ok(v)
}

/// Parses `--start X,Y,THETA_DEG` (a clap value parser).
pub fn parse_start(s: &str) -> Result<StartPose, String> {
    let v = numbers(s, &[3], START_FORM)?;
    Ok(StartPose { x: v[0], y: v[1], theta_deg: v[2] })
}

/// Parses `--goal X0,Y0,X1,Y1` (two opposite corners in any order) or `--goal X,Y,R` (a disc)
/// (a clap value parser).
pub fn parse_goal(s: &str) -> Result<Region, String> {
    let v = numbers(s, &[4, 3], GOAL_FORM)?;
    if let [x, y, r] = v[..] {
        if r <= 0.0 {
            return Err(format!("`{s}`: the disc's radius {r} is not greater than 0; fix: {GOAL_FORM}"));
        }
        return Ok(Region::Circle { x, y, r });
    }
    let (x0, y0, x1, y1) = (v[0], v[1], v[2], v[3]);
    if x0 == x1 || y0 == y1 {
        let which = if x0 == x1 { "X0 = X1" } else { "Y0 = Y1" };
        return Err(format!("`{s}` is a rectangle of no area ({which}); fix: {GOAL_FORM}"));
    }
    Ok(Region::Rect { min_x: x0.min(x1), min_y: y0.min(y1), max_x: x0.max(x1), max_y: y0.max(y1) })
}

/// A placed map that cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum PlaceError {
    #[error(transparent)]
    Map(#[from] MapError),
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("map {path}: {problem}; fix: {fix}")]
    Toml { path: PathBuf, problem: String, fix: String },
    #[error("map {map}: placed and written as {path} it reads back as another map (a bug; please report it)")]
    ReadsBack { map: String, path: PathBuf },
}

/// `--start` and `--goal`, for every command that takes a map.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct Placement {
    /// Start pose X,Y,THETA_DEG (m, m, degrees counter-clockwise from east), replacing the map's.
    /// A bare occupancy grid (map_server .yaml) has none, so a run on it needs this.
    #[cfg_attr(feature = "clap", arg(long, value_name = "X,Y,THETA_DEG", value_parser = parse_start, allow_hyphen_values = true))]
    pub start: Option<StartPose>,
    /// A goal region added to the map's: a rectangle X0,Y0,X1,Y1 (two opposite corners, m) or a
    /// disc X,Y,R (m); repeatable. Navigation needs a goal; a bare occupancy grid has none.
    #[cfg_attr(feature = "clap", arg(long = "goal", value_name = "X0,Y0,X1,Y1|X,Y,R", value_parser = parse_goal, allow_hyphen_values = true))]
    pub goals: Vec<Region>,
}

impl Placement {
    /// No `--start` and no `--goal`.
    pub fn is_empty(&self) -> bool {
        self.start.is_none() && self.goals.is_empty()
    }

    /// The flags as a command line takes them: ` --start … --goal …` (empty without any).
    pub fn flags(&self) -> String {
        let start = self.start.map_or(String::new(), |s| format!(" --start {s}"));
        start + &self.goals.iter().map(|g| format!(" --goal {}", GoalFlag(g))).collect::<String>()
    }

    /// Applies the flags to `map`: the start replaces its start (free space is flooded again from
    /// it), each goal is added. Errors name `--start` or `--goal`, the map and the fix.
    pub fn apply(&self, map: &mut Map) -> Result<(), MapError> {
        if let Some(s) = self.start {
            map.set_start(s.pose())?;
        }
        for g in &self.goals {
            map.add_goal(*g)?;
        }
        Ok(())
    }

    /// Opens `map` (a built-in name or a map file) with the flags applied.
    pub fn open(&self, map: &str) -> Result<Map, MapError> {
        let mut m = Map::open(map)?;
        self.apply(&mut m)?;
        Ok(m)
    }

    /// The map a run's processes should open: `map` itself without flags, else the absolute path
    /// of `dir/map.toml`, written (with any embedded grid files beside it) as a native map that
    /// loads as `map` with the flags applied, checked by reading it back. The flags are checked
    /// on the map first, so nothing is written for a start on a wall or a goal outside free space.
    pub fn write(&self, map: &str, dir: &Path) -> Result<String, PlaceError> {
        if self.is_empty() {
            return Ok(map.to_owned());
        }
        let want = self.open(map)?;
        let (mut table, grid_files) = self.source_table(map, &want)?;
        if let Some(s) = self.start {
            let pose = toml::Table::from_iter([
                ("x".to_owned(), s.x.into()),
                ("y".to_owned(), s.y.into()),
                ("theta_deg".to_owned(), s.theta_deg.into()),
            ]);
            table.insert("start".into(), pose.into());
        }
        if !self.goals.is_empty() {
            let goals = table.entry("goals").or_insert_with(|| toml::Value::Array(Vec::new()));
            let toml::Value::Array(list) = goals else {
                return Err(PlaceError::Toml {
                    path: map.into(),
                    problem: "`goals` is not an array of tables".into(),
                    fix: "write each goal as a `[[goals]]` table (maps/README.md)".into(),
                });
            };
            list.extend(self.goals.iter().map(goal_value));
        }
        let text = format!(
            "# Written by soda: {map} with{}.\n{}",
            self.flags(),
            toml::to_string(&table).map_err(|e| PlaceError::Toml {
                path: dir.join(MAP_FILE),
                problem: e.to_string(),
                fix: "report this: the map could not be written back".into(),
            })?
        );
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        for (name, bytes) in grid_files {
            write_atomically(&dir.join(name), bytes)?;
        }
        let file = dir.join(MAP_FILE);
        write_atomically(&file, text.as_bytes())?;
        let file = std::path::absolute(&file).map_err(io(&file))?;
        if !same_map(&want, &Map::load(&file)?) {
            return Err(PlaceError::ReadsBack { map: map.to_owned(), path: file });
        }
        file.into_os_string().into_string().map_err(|p| PlaceError::Toml {
            path: p.into(),
            problem: "the path is not UTF-8".into(),
            fix: "write the run into a folder whose path is UTF-8".into(),
        })
    }

    /// The TOML table of `map` before the flags, and the grid files a copy of it needs beside it.
    fn source_table(&self, map: &str, opened: &Map) -> Result<(toml::Table, &'static [builtin::File]), PlaceError> {
        let parse = |text: &str, path: &Path| {
            toml::from_str::<toml::Table>(text).map_err(|e| PlaceError::Toml {
                path: path.to_owned(),
                problem: e.message().trim_end().to_owned(),
                fix: "check the map with `soda map check`".into(),
            })
        };
        if let Some(files) = builtin::builtin_files(map) {
            let (toml_file, grid) = files.split_first().expect("a built-in map has its TOML first");
            let text = std::str::from_utf8(toml_file.1).expect("the built-in TOML is UTF-8");
            return Ok((parse(text, Path::new(toml_file.0))?, grid));
        }
        let path = Path::new(map);
        let absolute = std::path::absolute(path).map_err(io(path))?;
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let mut t = if matches!(ext.as_deref(), Some("yaml" | "yml")) {
            // A map_server grid: a native wrapper naming it (unknown cells stay obstacles).
            let mut t = toml::Table::new();
            t.insert("name".into(), toml::Value::String(opened.name.clone()));
            t.insert("grid".into(), path_value(&absolute)?);
            t
        } else {
            let mut t = parse(&std::fs::read_to_string(path).map_err(io(path))?, path)?;
            // A relative grid is relative to the map file, which the copy is not beside.
            if let Some(g) = t.get("grid").and_then(toml::Value::as_str) {
                let dir = absolute.parent().unwrap_or(Path::new("/"));
                t.insert("grid".into(), path_value(&dir.join(g))?);
            }
            t
        };
        t.entry("name").or_insert_with(|| toml::Value::String(opened.name.clone()));
        Ok((t, &[]))
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> PlaceError + '_ {
    move |source| PlaceError::Io { path: path.to_owned(), source }
}

/// Writes `bytes` to `path` through a temporary file beside it, so no partial file is left.
fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), PlaceError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".tmp.{}", std::process::id()));
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path)).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        PlaceError::Io { path: path.to_owned(), source: e }
    })
}

fn path_value(p: &Path) -> Result<toml::Value, PlaceError> {
    p.to_str().map(|s| toml::Value::String(s.to_owned())).ok_or_else(|| PlaceError::Toml {
        path: p.to_owned(),
        problem: "the path is not UTF-8".into(),
        fix: "move the map to a folder whose path is UTF-8".into(),
    })
}

fn goal_value(g: &Region) -> toml::Value {
    let t = match *g {
        Region::Rect { min_x, min_y, max_x, max_y } => {
            let corners = vec![
                toml::Value::Array(vec![min_x.into(), min_y.into()]),
                toml::Value::Array(vec![max_x.into(), max_y.into()]),
            ];
            toml::Table::from_iter([("rect".to_owned(), toml::Value::Array(corners))])
        }
        Region::Circle { x, y, r } => {
            let disc =
                toml::Table::from_iter([("x".to_owned(), x.into()), ("y".into(), y.into()), ("r".into(), r.into())]);
            toml::Table::from_iter([("circle".to_owned(), toml::Value::Table(disc))])
        }
    };
    toml::Value::Table(t)
}

/// Whether `a` and `b` are the same map to every question a run asks.
fn same_map(a: &Map, b: &Map) -> bool {
    a.name == b.name
        && a.walls() == b.walls()
        && a.bounds() == b.bounds()
        && a.start == b.start
        && a.has_start() == b.has_start()
        && a.goals == b.goals
        && a.places == b.places
        && a.tile_size == b.tile_size
        && a.free_area(0.0) == b.free_area(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 m × 3 m room as a map_server grid: a one-pixel black border, white inside.
    fn grid_room(dir: &Path) -> PathBuf {
        let (w, h) = (40usize, 30usize);
        let mut pgm = format!("P5 {w} {h} 255\n").into_bytes();
        for y in 0..h {
            for x in 0..w {
                let border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
                pgm.push(if border { 0 } else { 255 });
            }
        }
        std::fs::write(dir.join("room.pgm"), pgm).unwrap();
        let yaml = "image: room.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n\
                    occupied_thresh: 0.65\nfree_thresh: 0.196\n";
        std::fs::write(dir.join("room.yaml"), yaml).unwrap();
        dir.join("room.yaml")
    }

    #[test]
    fn start_and_goal_parse_and_name_the_form_on_error() {
        assert_eq!(parse_start("1, 2.5, -90").unwrap(), StartPose { x: 1.0, y: 2.5, theta_deg: -90.0 });
        let rect = Region::Rect { min_x: 4.0, min_y: 0.0, max_x: 6.0, max_y: 1.0 };
        assert_eq!(parse_goal("6,1,4,0").unwrap(), rect, "corners in any order");
        assert_eq!(parse_goal("5,0.5,0.5").unwrap(), Region::Circle { x: 5.0, y: 0.5, r: 0.5 });
        let e = parse_start("1,2").unwrap_err();
        assert!(e.contains("has 2 numbers, not 3") && e.contains("fix: give X,Y,THETA_DEG"), "{e}");
        assert!(parse_start("1,x,0").unwrap_err().contains("`x` in `1,x,0` is not a number"));
        assert!(parse_start("1,nan,0").unwrap_err().contains("not a finite number"));
        let e = parse_goal("4,0,4,1").unwrap_err();
        assert!(e.contains("no area (X0 = X1)") && e.contains("fix: give a rectangle"), "{e}");
        assert!(parse_goal("5,0.5,-1").unwrap_err().contains("radius -1 is not greater than 0"));
        assert!(parse_goal("1,2").unwrap_err().contains("has 2 numbers, not 4 or 3"));
        // Printed as the flags take them.
        let s = parse_start("1,2.5,-90").unwrap();
        assert_eq!(parse_start(&s.to_string()).unwrap(), s);
        for g in [rect, Region::Circle { x: 5.0, y: 0.5, r: 0.5 }] {
            assert_eq!(parse_goal(&GoalFlag(&g).to_string()).unwrap(), g);
        }
        let p = Placement { start: Some(s), goals: vec![rect] };
        assert_eq!(p.flags(), " --start 1,2.5,-90 --goal 4,0,6,1");
    }

    #[test]
    fn every_built_in_map_takes_a_start_and_a_goal_through_a_written_copy() {
        let dir = tempfile::tempdir().unwrap();
        for name in builtin::BUILTIN_NAMES {
            let original = Map::builtin(name).unwrap();
            let (x, y, theta) = (original.start.x, original.start.y, original.start.theta);
            let start = StartPose { x, y, theta_deg: theta.to_degrees() };
            let p = Placement { start: Some(start), goals: vec![Region::Circle { x, y, r: 0.5 }] };
            let want = p.open(name).unwrap();
            let written = p.write(name, &dir.path().join(name)).unwrap();
            assert!(Path::new(&written).is_absolute() && written.ends_with(MAP_FILE), "{written}");
            let got = Map::open(&written).unwrap();
            assert!(same_map(&want, &got), "{name}");
            assert_eq!(got.goals.len(), original.goals.len() + 1, "{name}: the map's goals and the added one");
        }
        assert!(dir.path().join("aces3/aces3.pgm").is_file(), "the embedded grid is written beside the copy");
        assert!(dir.path().join("tmaze/map.toml").is_file());
    }

    #[test]
    fn a_bare_grid_gets_its_start_and_goal_through_a_written_map() {
        let dir = tempfile::tempdir().unwrap();
        let yaml = grid_room(dir.path());
        let yaml = yaml.to_str().unwrap();
        assert!(!Map::open(yaml).unwrap().has_start());
        let p =
            Placement { start: Some(parse_start("1,1,90").unwrap()), goals: vec![parse_goal("3,2,3.5,2.5").unwrap()] };
        let m = Map::open(&p.write(yaml, &dir.path().join("run")).unwrap()).unwrap();
        assert!(m.has_start() && m.start == Pose2::from_degrees(1.0, 1.0, 90.0));
        assert_eq!(m.goals, vec![Region::Rect { min_x: 3.0, min_y: 2.0, max_x: 3.5, max_y: 2.5 }]);
        assert_eq!((m.name.as_str(), m.walls()), ("room", p.open(yaml).unwrap().walls()), "the grid's own walls");
        // No flags: the map itself, and nothing written.
        assert_eq!(Placement::default().write(yaml, &dir.path().join("none")).unwrap(), yaml);
        assert!(!dir.path().join("none").exists());
    }

    #[test]
    fn a_native_map_keeps_its_walls_and_places_and_its_grid_path() {
        let dir = tempfile::tempdir().unwrap();
        grid_room(dir.path());
        let native = dir.path().join("room.toml");
        std::fs::write(
            &native,
            "grid = \"room.yaml\"\nstart = { x = 1, y = 1 }\n[[goals]]\ncircle = { x = 3, y = 2, r = 0.3 }\n\
             [places]\ndoor = { x = 2, y = 2 }\n",
        )
        .unwrap();
        let p =
            Placement { start: Some(parse_start("2,1,0").unwrap()), goals: vec![parse_goal("0.5,2,1,2.5").unwrap()] };
        let m = Map::open(&p.write(native.to_str().unwrap(), &dir.path().join("elsewhere")).unwrap()).unwrap();
        assert_eq!(m.start, Pose2::from_degrees(2.0, 1.0, 0.0));
        assert_eq!(m.goals.len(), 2, "the map's goal and the added one");
        assert!(m.places.contains_key("door") && m.name == "room");
    }

    #[test]
    fn a_bad_start_or_goal_is_refused_naming_the_flag_and_nothing_is_written() {
        let dir = tempfile::tempdir().unwrap();
        let yaml = grid_room(dir.path());
        let yaml = yaml.to_str().unwrap();
        let out = dir.path().join("run");
        let on_wall = Placement { start: Some(parse_start("9,9,0").unwrap()), goals: vec![] };
        let e = on_wall.write(yaml, &out).unwrap_err().to_string();
        assert!(e.contains("room.yaml") && e.contains("`--start`") && e.contains("fix:"), "{e}");
        let outside =
            Placement { start: Some(parse_start("1,1,0").unwrap()), goals: vec![parse_goal("8,8,9,9").unwrap()] };
        let e = outside.write(yaml, &out).unwrap_err().to_string();
        assert!(e.contains("`--goal`") && e.contains("fix:"), "{e}");
        let e = on_wall.write("tmaze", &out).unwrap_err().to_string();
        assert!(e.contains("`--start`"), "{e}");
        assert!(!out.exists(), "nothing is written for a refused placement");
    }
}
