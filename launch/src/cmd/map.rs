//! `soda map check FILE` and `soda map render FILE --out PICTURE`.

use super::args::positive_f64;
use super::output::{one_line, picture_format, write_whole};
use crate::draw::{draw_map, picture_size};
use anyhow::{Result, bail};
use plotters::prelude::*;
use soda_sim::{Map, Placement, Pose2, Region};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The widths `soda map render --width` accepts, pixels; pictures are at most this tall too.
pub const WIDTHS: std::ops::RangeInclusive<u32> = 100..=8000;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// Validate a map (a .toml or map_server .yaml file, or a built-in name) and summarise it.
    Check {
        /// The map: a built-in name (tmaze, aces, aces3, aces3-traced) or the path of a .toml or map_server .yaml file.
        map: String,
        /// Radius of the robot the start and places must fit, m (greater than 0).
        #[arg(long, default_value_t = 0.2, value_parser = positive_f64, allow_negative_numbers = true)]
        radius: f64,
        #[command(flatten)]
        place: Placement,
    },
    /// Draw a map to an .svg or .png picture: walls, start (arrow), goals, named places.
    Render {
        /// The map: a built-in name (tmaze, aces, aces3, aces3-traced) or the path of a .toml or map_server .yaml file.
        map: String,
        /// The picture to write; its name must end in .svg or .png (written whole or not at all).
        #[arg(long)]
        out: PathBuf,
        /// Width in pixels, 100 to 8000 (the height follows the map's aspect ratio).
        #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u32).range(100..=8000), allow_negative_numbers = true)]
        width: u32,
        #[command(flatten)]
        place: Placement,
    },
    /// Make a map_server grid (YAML + PGM) from a laser log with corrected poses.
    Import(crate::cmd::map_import::ImportArgs),
}

pub fn run(args: Args) -> Result<()> {
    run_what(args.what).map_err(one_line)
}

fn run_what(what: What) -> Result<()> {
    match what {
        What::Check { map, radius, place } => {
            let m = place.open(&map)?;
            check_fits(&m, radius)?;
            println!("{}", summary(&m, radius));
            Ok(())
        }
        What::Render { map, out, width, place } => {
            picture_format(&out, &["svg", "png"], "--out")?;
            let m = place.open(&map)?;
            render(&m, &out, width)?;
            println!("wrote {}", out.display());
            Ok(())
        }
        What::Import(a) => crate::cmd::map_import::run(a),
    }
}

/// The commands that run on a map and take `--start X,Y,THETA_DEG` (and `--goal`).
const START_TAKEN_BY: &str = "`soda babble`, `soda train` or `soda experiment`";
/// The commands that need a goal and take `--goal`.
const GOAL_TAKEN_BY: &str = "`soda train` or `soda experiment`";

/// The start and every place must fit a robot of `radius`.
fn check_fits(m: &Map, radius: f64) -> Result<()> {
    let src = m.source.display();
    if !m.has_start() {
        eprintln!(
            "note: {src} has no start pose (a bare occupancy grid); to run on it, pass --start X,Y,THETA_DEG to {START_TAKEN_BY}"
        );
    } else if !m.is_free(m.start.x, m.start.y, radius) {
        bail!(
            "map {src}: `start` ({:.3}, {:.3}) is closer than the robot radius {radius} m to a wall; fix: move it at least {radius} m from every wall",
            m.start.x,
            m.start.y
        );
    }
    for (name, p) in &m.places {
        if !m.is_free(p.x, p.y, radius) {
            bail!(
                "map {src}: `places.{name}` ({:.3}, {:.3}) is closer than the robot radius {radius} m to a wall; fix: move it at least {radius} m from every wall",
                p.x,
                p.y
            );
        }
    }
    if m.goals.is_empty() {
        eprintln!(
            "note: {src} has no goal region; navigation runs need one: pass --goal X0,Y0,X1,Y1 (a rectangle) or --goal X,Y,R (a disc) to {GOAL_TAKEN_BY}"
        );
    }
    Ok(())
}

fn pose_text(p: &Pose2) -> String {
    format!("({:.2}, {:.2}) facing {:.0}°", p.x, p.y, p.theta.to_degrees())
}

fn region_text(g: &Region) -> String {
    match *g {
        Region::Rect { min_x, min_y, max_x, max_y } => format!("rectangle [{min_x}, {max_x}] × [{min_y}, {max_y}]"),
        Region::Circle { x, y, r } => format!("disc of radius {r} about ({x}, {y})"),
    }
}

/// A one-paragraph summary of a valid map.
pub fn summary(m: &Map, radius: f64) -> String {
    // A grid's bounds are sums of cell sides: shown to the micrometre, not to the last bit.
    let um = |x: f64| (x * 1e6).round() / 1e6;
    let (x0, y0, x1, y1) = m.bounds();
    let (x0, y0, x1, y1) = (um(x0), um(y0), um(x1), um(y1));
    let mut s = format!(
        "map `{}` ({}): {} wall segments; bounds [{x0}, {x1}] × [{y0}, {y1}] m ({:.1} m × {:.1} m); free space {:.1} m², {:.1} m² of it open to the centre of a {radius} m robot; ",
        m.name,
        m.source.display(),
        m.walls().len(),
        x1 - x0,
        y1 - y0,
        m.free_area(0.0),
        m.free_area(radius),
    );
    if m.has_start() {
        let _ = write!(s, "start {}; ", pose_text(&m.start));
    } else {
        s.push_str("no start; ");
    }
    match m.goals.len() {
        0 => s.push_str("no goals; "),
        n => {
            let list: Vec<String> = m.goals.iter().map(region_text).collect();
            let _ = write!(s, "{n} goal{}: {}; ", if n == 1 { "" } else { "s" }, list.join(", "));
        }
    }
    if m.places.is_empty() {
        s.push_str("no named places");
    } else {
        let list: Vec<String> = m.places.iter().map(|(k, p)| format!("{k} {}", pose_text(p))).collect();
        let _ = write!(s, "{} places: {}", m.places.len(), list.join(", "));
    }
    if let Some(t) = m.tile_size {
        let _ = write!(s, "; position tiles of {t} m");
    }
    s.push('.');
    s
}

/// Draws `m` to `out`, SVG or PNG by extension, `width` pixels wide (see [`WIDTHS`]).
pub fn render(m: &Map, out: &Path, width: u32) -> Result<()> {
    let ext = picture_format(out, &["svg", "png"], "--out")?;
    if !WIDTHS.contains(&width) {
        bail!("--width {width}: use {} to {} pixels", WIDTHS.start(), WIDTHS.end());
    }
    let size = picture_size(m, width);
    if !WIDTHS.contains(&size.1) {
        let (x0, y0, x1, y1) = m.bounds();
        bail!(
            "map {}: a picture {width} px wide would be {} px tall (the map is {:.1} m × {:.1} m); fix: pick a --width that makes it {} to {} px tall",
            m.source.display(),
            size.1,
            x1 - x0,
            y1 - y0,
            WIDTHS.start(),
            WIDTHS.end()
        );
    }
    let fail = |e: String| {
        let fonts = if ext == "png" { " (PNG text needs fonts: install fonts-dejavu-core)" } else { "" };
        anyhow::anyhow!("cannot draw {}: {e}{fonts}", out.display())
    };
    write_whole(out, |tmp| {
        if ext == "svg" {
            let root = SVGBackend::new(tmp, size).into_drawing_area();
            draw_map(&root, m).map_err(|e| fail(e.to_string()))?;
            root.present().map_err(|e| fail(e.to_string()))?;
        } else {
            let root = BitMapBackend::new(tmp, size).into_drawing_area();
            draw_map(&root, m).map_err(|e| fail(e.to_string()))?;
            root.present().map_err(|e| fail(e.to_string()))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_names_walls_start_goals_and_places() {
        let m = Map::builtin("tmaze").unwrap();
        check_fits(&m, 0.2).unwrap();
        let s = summary(&m, 0.2);
        for want in [
            "`tmaze`",
            "8 wall segments",
            "(10.0 m × 6.0 m)",
            "start (1.00, 5.00) facing 0°",
            "1 goal",
            "tf_stem (5.00, 3.40) facing -90°",
        ] {
            assert!(s.contains(want), "`{want}` not in: {s}");
        }
    }

    #[test]
    fn a_robot_too_big_for_the_start_fails_the_check() {
        let m = Map::builtin("tmaze").unwrap();
        // The start is 1 m from three walls, tf_top_left 0.6 m from the west wall.
        let e = check_fits(&m, 0.7).unwrap_err().to_string();
        assert!(e.contains("places.tf_top_left") && e.contains("fix"), "{e}");
        let e = check_fits(&m, 1.0).unwrap_err().to_string();
        assert!(e.contains("`start`") && e.contains("fix"), "{e}");
    }

    #[test]
    fn overrides_apply_and_render_writes_both_formats() {
        let o = Placement {
            start: Some(soda_sim::map::StartPose { x: 5.0, y: 2.0, theta_deg: 0.0 }),
            goals: vec![Region::Circle { x: 9.0, y: 5.0, r: 0.5 }],
        };
        let m = o.open("tmaze").unwrap();
        assert_eq!(m.start.x, 5.0);
        assert_eq!(m.goals.len(), 2);
        let dir = tempfile::tempdir().unwrap();
        for ext in ["svg", "png"] {
            let p = dir.path().join(format!("t.{ext}"));
            render(&m, &p, 400).unwrap();
            assert!(std::fs::metadata(&p).unwrap().len() > 1000);
        }
        assert!(render(&m, &dir.path().join("t.gif"), 400).unwrap_err().to_string().contains(".svg or .png"));
        // Only the two pictures: no temporary file is left beside them.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }
}
