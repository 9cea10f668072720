//! `--start X,Y,THETA_DEG` and `--goal X0,Y0,X1,Y1`: a start pose and goal rectangles for a map
//! that has none (a bare map_server occupancy grid), or that replace its start and add to its
//! goals.
//!
//! Every process of a run opens its map by name ([`soda_runner::spec::RunSpec::map`]), so the
//! overrides reach them as a map file: [`MapOverrides::write_map`] writes a native map
//! (`maps/README.md`) that loads as the given map with the overrides applied: for a grid, a
//! wrapper naming it in `grid`; for a native map, a copy with its `start` replaced and its
//! `goals` extended. The overrides are checked on the map first ([`MapOverrides::open`]), so a
//! start on a wall or a goal outside free space is refused naming the flag and the fix.
//!
//! Any command with a `--map` can take these flags: `#[command(flatten)] MapOverrides`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use soda_sim::{Map, MapError, Pose2, Region};
use std::path::{Path, PathBuf};

/// A start pose from the command line.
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

/// A goal rectangle from the command line, `[min_x, max_x] × [min_y, max_y]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GoalRect {
    /// West edge, m.
    pub min_x: f64,
    /// South edge, m.
    pub min_y: f64,
    /// East edge, m.
    pub max_x: f64,
    /// North edge, m.
    pub max_y: f64,
}

impl GoalRect {
    pub fn region(&self) -> Region {
        Region::Rect { min_x: self.min_x, min_y: self.min_y, max_x: self.max_x, max_y: self.max_y }
    }
}

impl std::fmt::Display for GoalRect {
    /// As `--goal` takes it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{},{},{}", self.min_x, self.min_y, self.max_x, self.max_y)
    }
}

const START_FORM: &str = "give X,Y,THETA_DEG (metres east, metres north, degrees counter-clockwise from east), \
                          e.g. --start 1.0,5.0,0";
const GOAL_FORM: &str = "give two opposite corners X0,Y0,X1,Y1 in metres, e.g. --goal 4,0,6,1";

/// `n` finite numbers separated by commas.
fn numbers(s: &str, n: usize, form: &str) -> Result<Vec<f64>, String> {
    let mut v = Vec::with_capacity(n);
    for part in s.split(',') {
        let part = part.trim();
        let x: f64 = part.parse().map_err(|_| format!("`{part}` in `{s}` is not a number; fix: {form}"))?;
        if !x.is_finite() {
            return Err(format!("`{part}` in `{s}` is not a finite number; fix: {form}"));
        }
        v.push(x);
    }
    if v.len() != n {
        return Err(format!(
            "`{s}` has {} number{}, not {n}; fix: {form}",
            v.len(),
            if v.len() == 1 { "" } else { "s" }
        ));
    }
    Ok(v)
}

/// Parses `--start X,Y,THETA_DEG` (a clap value parser).
pub fn parse_start(s: &str) -> Result<StartPose, String> {
    let v = numbers(s, 3, START_FORM)?;
    Ok(StartPose { x: v[0], y: v[1], theta_deg: v[2] })
}

/// Parses `--goal X0,Y0,X1,Y1`, two opposite corners in any order (a clap value parser).
pub fn parse_goal(s: &str) -> Result<GoalRect, String> {
    let v = numbers(s, 4, GOAL_FORM)?;
    let (x0, y0, x1, y1) = (v[0], v[1], v[2], v[3]);
    if x0 == x1 || y0 == y1 {
        let which = if x0 == x1 { "X0 = X1" } else { "Y0 = Y1" };
        return Err(format!("`{s}` is a rectangle of no area ({which}); fix: {GOAL_FORM}"));
    }
    Ok(GoalRect { min_x: x0.min(x1), min_y: y0.min(y1), max_x: x0.max(x1), max_y: y0.max(y1) })
}

/// A map file for the overrides that cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum MapFileError {
    #[error(transparent)]
    Map(#[from] MapError),
    #[error(
        "--map {map}: --start and --goal take a map file, and `{map}` is a built-in map; fix: copy maps/{map}.toml, \
         change its start or goals there, and pass --map with that file"
    )]
    Builtin { map: String },
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("map {path}: {problem}; fix: {fix}")]
    Toml { path: PathBuf, problem: String, fix: String },
}

/// `--start` and `--goal`, for a command that takes a map.
#[derive(Debug, Clone, Default, PartialEq, clap::Args)]
pub struct MapOverrides {
    /// Start pose `X,Y,THETA_DEG` (m, m, degrees counter-clockwise from east), replacing the
    /// map's. A bare occupancy grid (map_server .yaml) has none, so a run on it needs this.
    #[arg(long, value_name = "X,Y,THETA_DEG", value_parser = parse_start, allow_hyphen_values = true)]
    pub start: Option<StartPose>,
    /// A goal rectangle `X0,Y0,X1,Y1` (two opposite corners, m), added to the map's goals; may
    /// be repeated. Navigation needs at least one goal; a bare occupancy grid has none.
    #[arg(long = "goal", value_name = "X0,Y0,X1,Y1", value_parser = parse_goal, allow_hyphen_values = true)]
    pub goals: Vec<GoalRect>,
}

impl MapOverrides {
    /// No `--start` and no `--goal`.
    pub fn is_empty(&self) -> bool {
        self.start.is_none() && self.goals.is_empty()
    }

    /// Applies the overrides to `map`: the start replaces its start (free space is flooded
    /// again from it), each goal is added. Errors name `--start` or `--goal`, the map file and
    /// the fix.
    pub fn apply(&self, map: &mut Map) -> Result<(), MapError> {
        if let Some(s) = self.start {
            map.set_start(s.pose())?;
        }
        for g in &self.goals {
            map.add_goal(g.region())?;
        }
        Ok(())
    }

    /// Opens `map` (a built-in name or a map file) with the overrides applied.
    pub fn open(&self, map: &str) -> Result<Map, MapError> {
        let mut m = Map::open(map)?;
        self.apply(&mut m)?;
        Ok(m)
    }

    /// The map a run's processes should open: `map` itself when there are no overrides, else
    /// the path of `file`, written here as a native map that loads as `map` with the overrides
    /// applied (checked by loading it back). A built-in map is refused: copy its file instead.
    pub fn write_map(&self, map: &str, file: &Path) -> Result<String, MapFileError> {
        if self.is_empty() {
            return Ok(map.to_owned());
        }
        if Map::builtin(map).is_some() {
            return Err(MapFileError::Builtin { map: map.to_owned() });
        }
        let want = self.open(map)?;
        let source = Path::new(map);
        let io = |path: &Path| {
            let path = path.to_owned();
            move |source| MapFileError::Io { path, source }
        };
        let absolute = std::path::absolute(source).map_err(io(source))?;
        let stem = source.file_stem().and_then(|s| s.to_str()).unwrap_or("map").to_owned();
        let is_grid = matches!(
            source.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref(),
            Some("yaml" | "yml")
        );
        let mut table = if is_grid {
            let mut t = toml::Table::new();
            t.insert("grid".into(), path_value(&absolute)?);
            t
        } else {
            let text = std::fs::read_to_string(source).map_err(io(source))?;
            let mut t: toml::Table = toml::from_str(&text).map_err(|e| MapFileError::Toml {
                path: source.to_owned(),
                problem: e.message().trim_end().to_owned(),
                fix: "check the map with `soda map check`".into(),
            })?;
            // A relative grid is relative to the map file, which the copy is not beside.
            if let Some(g) = t.get("grid").and_then(toml::Value::as_str) {
                let dir = absolute.parent().unwrap_or(Path::new("/"));
                t.insert("grid".into(), path_value(&dir.join(g))?);
            }
            t
        };
        table.entry("name").or_insert_with(|| toml::Value::String(stem));
        if let Some(s) = self.start {
            let mut pose = toml::Table::new();
            pose.insert("x".into(), s.x.into());
            pose.insert("y".into(), s.y.into());
            pose.insert("theta_deg".into(), s.theta_deg.into());
            table.insert("start".into(), pose.into());
        }
        if !self.goals.is_empty() {
            let goals = table.entry("goals").or_insert_with(|| toml::Value::Array(Vec::new()));
            let toml::Value::Array(list) = goals else {
                return Err(MapFileError::Toml {
                    path: source.to_owned(),
                    problem: "`goals` is not an array of tables".into(),
                    fix: "write each goal as a `[[goals]]` table (maps/README.md)".into(),
                });
            };
            for g in &self.goals {
                let corners = toml::Value::Array(vec![
                    toml::Value::Array(vec![g.min_x.into(), g.min_y.into()]),
                    toml::Value::Array(vec![g.max_x.into(), g.max_y.into()]),
                ]);
                list.push(toml::Table::from_iter([("rect".to_owned(), corners)]).into());
            }
        }
        let text = format!(
            "# Written by soda: {map} with{}{} (see manifest.json).\n{}",
            self.start.map_or(String::new(), |s| format!(" --start {s}")),
            self.goals.iter().map(|g| format!(" --goal {g}")).collect::<String>(),
            toml::to_string(&table).map_err(|e| MapFileError::Toml {
                path: file.to_owned(),
                problem: e.to_string(),
                fix: "report this: the map could not be written back".into(),
            })?
        );
        let tmp = file.with_extension("toml.tmp");
        std::fs::write(&tmp, text).map_err(io(&tmp))?;
        std::fs::rename(&tmp, file).map_err(io(file))?;
        let got = Map::load(file)?;
        if !got.has_start() || got.start != want.start || got.goals != want.goals || got.walls() != want.walls() {
            return Err(MapFileError::Toml {
                path: file.to_owned(),
                problem: format!("does not load as {map} with the overrides"),
                fix: "report this; meanwhile write a native map with the start and goals yourself".into(),
            });
        }
        Ok(file.to_string_lossy().into_owned())
    }
}

fn path_value(p: &Path) -> Result<toml::Value, MapFileError> {
    p.to_str().map(|s| toml::Value::String(s.to_owned())).ok_or_else(|| MapFileError::Toml {
        path: p.to_owned(),
        problem: "the path is not UTF-8".into(),
        fix: "move the map to a folder whose path is UTF-8".into(),
    })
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
        assert_eq!(
            parse_goal("6,1,4,0").unwrap(),
            GoalRect { min_x: 4.0, min_y: 0.0, max_x: 6.0, max_y: 1.0 },
            "corners in any order"
        );
        let e = parse_start("1,2").unwrap_err();
        assert!(e.contains("has 2 numbers, not 3") && e.contains("fix: give X,Y,THETA_DEG"), "{e}");
        let e = parse_start("1,x,0").unwrap_err();
        assert!(e.contains("`x` in `1,x,0` is not a number"), "{e}");
        assert!(parse_start("1,inf,0").unwrap_err().contains("not a finite number"));
        let e = parse_goal("4,0,4,1").unwrap_err();
        assert!(e.contains("no area (X0 = X1)") && e.contains("fix: give two opposite corners"), "{e}");
        assert!(parse_goal("1,2,3").unwrap_err().contains("has 3 numbers, not 4"));
        let s = parse_start("1,2.5,-90").unwrap();
        assert_eq!(parse_start(&s.to_string()).unwrap(), s, "printed as the flag takes it");
        let g = parse_goal("4,0,6,1").unwrap();
        assert_eq!(parse_goal(&g.to_string()).unwrap(), g);
    }

    #[test]
    fn a_bare_grid_gets_its_start_and_goal_through_a_written_map() {
        let dir = tempfile::tempdir().unwrap();
        let yaml = grid_room(dir.path());
        let yaml = yaml.to_str().unwrap();
        assert!(!Map::open(yaml).unwrap().has_start());
        let o = MapOverrides {
            start: Some(parse_start("1,1,90").unwrap()),
            goals: vec![parse_goal("3,2,3.5,2.5").unwrap()],
        };
        let file = dir.path().join("run").join("map.toml");
        std::fs::create_dir_all(file.parent().unwrap()).unwrap();
        let opened = o.write_map(yaml, &file).unwrap();
        let m = Map::open(&opened).unwrap();
        assert!(m.has_start() && m.start == Pose2::from_degrees(1.0, 1.0, 90.0));
        assert_eq!(m.goals, vec![Region::Rect { min_x: 3.0, min_y: 2.0, max_x: 3.5, max_y: 2.5 }]);
        assert_eq!((m.name.as_str(), m.walls()), ("room", o.open(yaml).unwrap().walls()), "the grid's own walls");
        // No overrides: the map itself.
        assert_eq!(MapOverrides::default().write_map(yaml, &file).unwrap(), yaml);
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
        let o = MapOverrides {
            start: Some(parse_start("2,1,0").unwrap()),
            goals: vec![parse_goal("0.5,2,1,2.5").unwrap()],
        };
        let file = dir.path().join("out.toml");
        let m = Map::open(&o.write_map(native.to_str().unwrap(), &file).unwrap()).unwrap();
        assert_eq!(m.start, Pose2::from_degrees(2.0, 1.0, 0.0));
        assert_eq!(m.goals.len(), 2, "the map's goal and the added one");
        assert!(m.places.contains_key("door") && m.name == "room");
    }

    #[test]
    fn bad_overrides_and_built_in_maps_are_refused_naming_the_flag_and_the_fix() {
        let dir = tempfile::tempdir().unwrap();
        let yaml = grid_room(dir.path());
        let yaml = yaml.to_str().unwrap();
        let file = dir.path().join("map.toml");
        let on_wall = MapOverrides { start: Some(parse_start("9,9,0").unwrap()), goals: vec![] };
        let e = on_wall.write_map(yaml, &file).unwrap_err().to_string();
        assert!(e.contains("room.yaml") && e.contains("`--start`") && e.contains("fix:"), "{e}");
        let outside =
            MapOverrides { start: Some(parse_start("1,1,0").unwrap()), goals: vec![parse_goal("8,8,9,9").unwrap()] };
        let e = outside.write_map(yaml, &file).unwrap_err().to_string();
        assert!(e.contains("`--goal`") && e.contains("fix:"), "{e}");
        let e = on_wall.write_map("tmaze", &file).unwrap_err().to_string();
        assert!(e.contains("built-in") && e.contains("copy maps/tmaze.toml"), "{e}");
        assert!(!file.exists(), "nothing is written for a refused override");
    }
}
