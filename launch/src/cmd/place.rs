//! `--start` and `--goal`: where the robot starts and where it must go, for maps that lack them
//! (a bare map_server grid) or to change them. `soda map check|render`, `soda babble` and
//! `soda train` take the same two flags ([`Place`]).
//!
//! The workers open the run's map by the name or path in `spec.json` themselves. A run with
//! `--start` or `--goal` therefore writes the changed map as a native map file, `map.toml`, into
//! its run folder and names that file in the spec ([`Placed::write`]): the run folder alone
//! repeats the run, and the spec's format does not change. The file is the original map's own
//! TOML (a built-in map's embedded text, a native file's text with a relative `grid` made
//! absolute, or a wrapper naming a map_server grid by its absolute path) with `start` replaced
//! and the goals appended; it is checked to give the same walls, start, goals and free space as
//! the map changed in memory before it is written.

use anyhow::{Context, Result, bail};
use soda_sim::map::builtin_text;
use soda_sim::{Map, Pose2, Region};
use std::path::{Path, PathBuf};

/// The name of the changed map inside a run folder.
pub const MAP_FILE: &str = "map.toml";

/// A `--start` value as the user wrote it: metres, metres, degrees from east.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    pub x: f64,
    pub y: f64,
    pub theta_deg: f64,
}

impl Start {
    pub fn pose(&self) -> Pose2 {
        Pose2::from_degrees(self.x, self.y, self.theta_deg)
    }
}

/// Parses `--start X,Y,THETA_DEG` (clap value parser).
pub fn parse_start(s: &str) -> Result<Start, String> {
    let v = numbers(s, &[3])
        .map_err(|e| format!("{e}; expected X,Y,THETA_DEG (metres, metres, degrees from east), e.g. 1,5,0"))?;
    Ok(Start { x: v[0], y: v[1], theta_deg: v[2] })
}

/// Parses `--goal X0,Y0,X1,Y1` (a rectangle given by two opposite corners) or `--goal X,Y,R` (a
/// disc) (clap value parser).
pub fn parse_goal(s: &str) -> Result<Region, String> {
    let expected = "expected X0,Y0,X1,Y1 (two opposite corners of a rectangle, metres), e.g. 4,0,6,1, or X,Y,R (a disc), e.g. 5,0.5,0.5";
    let v = numbers(s, &[4, 3]).map_err(|e| format!("{e}; {expected}"))?;
    if let [x, y, r] = v[..] {
        if r <= 0.0 {
            return Err(format!("the radius {r} of the disc must be greater than 0; {expected}"));
        }
        return Ok(Region::Circle { x, y, r });
    }
    let (x0, y0, x1, y1) = (v[0], v[1], v[2], v[3]);
    if x0 == x1 || y0 == y1 {
        return Err(format!("the rectangle has no area (its corners share an x or a y); {expected}"));
    }
    Ok(Region::Rect { min_x: x0.min(x1), min_y: y0.min(y1), max_x: x0.max(x1), max_y: y0.max(y1) })
}

/// Comma-separated finite numbers, as many as one of `counts`.
fn numbers(s: &str, counts: &[usize]) -> Result<Vec<f64>, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| {
            let p = p.trim();
            match p.parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                Ok(_) => Err(format!("`{p}` is not a finite number")),
                Err(_) => Err(format!("`{p}` is not a number")),
            }
        })
        .collect::<Result<_, _>>()?;
    if !counts.contains(&v.len()) {
        let want: Vec<String> = counts.iter().map(usize::to_string).collect();
        return Err(format!("{} numbers instead of {}", v.len(), want.join(" or ")));
    }
    Ok(v)
}

/// The start and goal flags every command that takes a map shares.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct Place {
    /// Start pose X,Y,THETA_DEG (metres, metres, degrees counter-clockwise from east), replacing
    /// the map's; a bare map_server grid has none.
    #[arg(long, value_name = "X,Y,THETA_DEG", value_parser = parse_start, allow_hyphen_values = true)]
    pub start: Option<Start>,
    /// A goal region added to the map's: a rectangle X0,Y0,X1,Y1 (two opposite corners, metres)
    /// or a disc X,Y,R; repeatable.
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = parse_goal, allow_hyphen_values = true)]
    pub goal: Vec<Region>,
}

/// A map opened with the flags applied, and the native text to write when they changed it.
#[derive(Debug)]
pub struct Placed {
    pub map: Map,
    /// The changed map as native TOML; `None` if no flag was given (the run names the map itself).
    pub native: Option<String>,
}

impl Place {
    /// Whether neither flag was given.
    pub fn is_empty(&self) -> bool {
        self.start.is_none() && self.goal.is_empty()
    }

    /// Opens `map` (a built-in name or a file) and applies the flags.
    pub fn open(&self, map: &str) -> Result<Map> {
        let mut m = Map::open(map)?;
        if let Some(s) = self.start {
            m.set_start(s.pose())?;
        }
        for g in &self.goal {
            m.add_goal(*g)?;
        }
        Ok(m)
    }

    /// Opens `map`, applies the flags and, if they changed it, makes its native text (checked to
    /// give the same map).
    pub fn resolve(&self, map: &str) -> Result<Placed> {
        let changed = self.open(map)?;
        if self.is_empty() {
            return Ok(Placed { map: changed, native: None });
        }
        let text = self.native_text(map, &changed)?;
        let reread = Map::from_toml_str(&text, Path::new(MAP_FILE), Some(Path::new(".")))
            .with_context(|| format!("the map {map} changed by --start/--goal, written as native TOML"))?;
        same_map(&changed, &reread)?;
        Ok(Placed { map: changed, native: Some(text) })
    }

    fn native_text(&self, map: &str, opened: &Map) -> Result<String> {
        let mut table: toml::Table = match builtin_text(map) {
            Some(text) => text.parse()?,
            // A built-in grid map's image is inside the binary: the changed copy could not name it.
            None if Map::builtin(map).is_some() => bail!(
                "map {map}: a built-in grid map cannot take --start or --goal; fix: copy maps/{map}.toml, \
                 maps/{map}.yaml and maps/{map}.pgm from the repository and pass the copy's .toml"
            ),
            None => {
                let path = Path::new(map);
                let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
                if ext == "toml" {
                    let text =
                        std::fs::read_to_string(path).with_context(|| format!("cannot read map {}", path.display()))?;
                    let mut t: toml::Table = text.parse().with_context(|| format!("map {}", path.display()))?;
                    if let Some(toml::Value::String(g)) = t.get("grid") {
                        let dir = path.parent().unwrap_or(Path::new(""));
                        t.insert("grid".into(), toml::Value::String(absolute(&dir.join(g))?));
                    }
                    t
                } else {
                    // A map_server grid: a native wrapper naming it (unknown cells stay obstacles).
                    let mut t = toml::Table::new();
                    t.insert("name".into(), toml::Value::String(opened.name.clone()));
                    t.insert("grid".into(), toml::Value::String(absolute(path)?));
                    t
                }
            }
        };
        if let Some(s) = self.start {
            let pose = toml::Table::from_iter([
                ("x".to_owned(), toml::Value::Float(s.x)),
                ("y".to_owned(), toml::Value::Float(s.y)),
                ("theta_deg".to_owned(), toml::Value::Float(s.theta_deg)),
            ]);
            table.insert("start".into(), toml::Value::Table(pose));
        }
        if !self.goal.is_empty() {
            let goals = table.entry("goals").or_insert_with(|| toml::Value::Array(Vec::new()));
            let Some(list) = goals.as_array_mut() else { bail!("map {map}: `goals` is not a list") };
            list.extend(self.goal.iter().map(goal_value));
        }
        Ok(toml::to_string(&table)?)
    }
}

impl Placed {
    /// Writes the changed map into `dir` (atomically) and returns the absolute path the run's
    /// spec names; without a change, returns `map` as it was given.
    pub fn write(&self, map: &str, dir: &Path) -> Result<String> {
        let Some(text) = &self.native else { return Ok(map.to_owned()) };
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create run folder {}", dir.display()))?;
        let path = dir.join(MAP_FILE);
        let tmp = dir.join(format!(".{MAP_FILE}.tmp.{}", std::process::id()));
        std::fs::write(&tmp, text)
            .and_then(|()| std::fs::rename(&tmp, &path))
            .inspect_err(|_| {
                let _ = std::fs::remove_file(&tmp);
            })
            .with_context(|| format!("cannot write {}", path.display()))?;
        absolute(&path)
    }
}

fn absolute(p: &Path) -> Result<String> {
    let a = std::path::absolute(p).with_context(|| format!("cannot make {} absolute", p.display()))?;
    a.into_os_string()
        .into_string()
        .map_err(|a| anyhow::anyhow!("the path {} is not UTF-8", PathBuf::from(a).display()))
}

fn goal_value(g: &Region) -> toml::Value {
    let f = toml::Value::Float;
    let t = match *g {
        Region::Rect { min_x, min_y, max_x, max_y } => toml::Table::from_iter([(
            "rect".to_owned(),
            toml::Value::Array(vec![
                toml::Value::Array(vec![f(min_x), f(min_y)]),
                toml::Value::Array(vec![f(max_x), f(max_y)]),
            ]),
        )]),
        Region::Circle { x, y, r } => toml::Table::from_iter([(
            "circle".to_owned(),
            toml::Value::Table(toml::Table::from_iter([
                ("x".to_owned(), f(x)),
                ("y".to_owned(), f(y)),
                ("r".to_owned(), f(r)),
            ])),
        )]),
    };
    toml::Value::Table(t)
}

/// Fails unless `a` and `b` are the same map to every question a run asks.
fn same_map(a: &Map, b: &Map) -> Result<()> {
    let same = a.name == b.name
        && a.walls() == b.walls()
        && a.bounds() == b.bounds()
        && a.start == b.start
        && a.has_start() == b.has_start()
        && a.goals == b.goals
        && a.places == b.places
        && a.tile_size == b.tile_size
        && a.free_area(0.0) == b.free_area(0.0);
    if !same {
        bail!(
            "map {}: written as native TOML it reads back as another map (a bug; please report it)",
            a.source.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_and_goals_parse_with_their_ranges() {
        assert_eq!(parse_start("1, -2.5, 90").unwrap(), Start { x: 1.0, y: -2.5, theta_deg: 90.0 });
        assert!(parse_start("1,2").unwrap_err().contains("2 numbers instead of 3"));
        assert!(parse_start("1,nan,0").unwrap_err().contains("`nan` is not a finite number"));
        assert_eq!(parse_goal("6,1,4,0").unwrap(), Region::Rect { min_x: 4.0, min_y: 0.0, max_x: 6.0, max_y: 1.0 });
        assert_eq!(parse_goal("5,0.5,0.5").unwrap(), Region::Circle { x: 5.0, y: 0.5, r: 0.5 });
        assert!(parse_goal("4,0,4,1").unwrap_err().contains("no area"));
        assert!(parse_goal("5,0.5,-1").unwrap_err().contains("greater than 0"));
        assert!(parse_goal("1,2").unwrap_err().contains("instead of 4 or 3"));
    }

    #[test]
    fn a_changed_builtin_map_reads_back_the_same() {
        // Every built-in map but the grid (aces3, whose image is embedded) has its text here.
        for name in soda_sim::map::BUILTIN_NAMES.iter().filter(|n| **n != "aces3") {
            assert!(builtin_text(name).is_some(), "{name} has no embedded text here");
            let m = Map::builtin(name).unwrap();
            same_map(&m, &Map::from_toml_str(builtin_text(name).unwrap(), Path::new("x.toml"), None).unwrap()).unwrap();
        }
        let p = Place {
            start: Some(Start { x: 5.0, y: 2.0, theta_deg: 90.0 }),
            goal: vec![Region::Rect { min_x: 8.0, min_y: 4.5, max_x: 9.0, max_y: 5.5 }],
        };
        let placed = p.resolve("tmaze").unwrap();
        assert_eq!(placed.map.start, Pose2::from_degrees(5.0, 2.0, 90.0));
        assert_eq!(placed.map.goals.len(), 2);
        let dir = tempfile::tempdir().unwrap();
        let written = placed.write("tmaze", dir.path()).unwrap();
        assert!(Path::new(&written).is_absolute() && written.ends_with(MAP_FILE));
        same_map(&placed.map, &Map::open(&written).unwrap()).unwrap();
        let on_aces3 = Place { start: Some(Start { x: 23.5, y: -18.6, theta_deg: 180.0 }), goal: vec![] };
        let e = on_aces3.resolve("aces3").map(|_| ()).unwrap_err().to_string();
        assert!(e.contains("copy maps/aces3.toml"), "{e}");
        // Without a flag nothing is written and the run names the map itself.
        let plain = Place::default().resolve("tmaze").unwrap();
        assert!(plain.native.is_none());
        assert_eq!(plain.write("tmaze", &dir.path().join("none")).unwrap(), "tmaze");
        assert!(!dir.path().join("none").exists());
    }

    #[test]
    fn a_start_on_a_wall_is_refused_before_anything_is_written() {
        let p = Place { start: Some(Start { x: 2.0, y: 2.0, theta_deg: 0.0 }), goal: vec![] };
        let e = format!("{:#}", p.resolve("tmaze").unwrap_err());
        assert!(e.contains("--start") && e.contains("fix"), "{e}");
    }
}
