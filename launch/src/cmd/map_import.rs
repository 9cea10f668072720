//! `soda map import LOG --out DIR`: a laser log to a `map_server` grid (YAML + PGM), by
//! [`soda_sim::import`].

use anyhow::{Context, Result, bail};
use soda_sim::import::{ImportParams, import, parse_carmen};
use std::io::Read as _;
use std::path::{Path, PathBuf};

/// The log formats read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LogFormat {
    /// CARMEN text logs (`FLASER` lines with corrected laser poses); `.gz` is read as gzip.
    Carmen,
}

#[derive(Debug, clap::Args)]
pub struct ImportArgs {
    /// The laser log (plain text, or gzip-compressed when it ends in `.gz`).
    pub log: PathBuf,
    /// The folder to write `NAME.yaml` and `NAME.pgm` into (created if needed).
    #[arg(long)]
    pub out: PathBuf,
    /// The file name of the map (default: the log's name without extensions).
    #[arg(long)]
    pub name: Option<String>,
    /// The log's format.
    #[arg(long, value_enum, default_value_t = LogFormat::Carmen)]
    pub format: LogFormat,
    /// Cell side, metres.
    #[arg(long, default_value_t = 0.1, value_parser = crate::cmd::args::positive_f64)]
    pub resolution: f64,
    /// Hits a cell needs to be a wall.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..))]
    pub min_hits: u32,
    /// Share of the beams reaching a cell that must end there for it to be a wall (0 to 1);
    /// people walking by and speckle fall below it.
    #[arg(long, default_value_t = 0.25, value_parser = ratio)]
    pub min_hit_ratio: f64,
    /// Free strips narrower than 2·N + 1 cells are removed (0: keep every free cell).
    #[arg(long, default_value_t = 1)]
    pub open_cells: usize,
}

fn ratio(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number"))?;
    if !(v > 0.0 && v <= 1.0) {
        return Err(format!("`{s}` must be greater than 0 and at most 1"));
    }
    Ok(v)
}

fn read_log(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read log {}", path.display()))?;
    if path.extension().is_some_and(|e| e == "gz") {
        let mut text = String::new();
        flate2::read::GzDecoder::new(&bytes[..])
            .read_to_string(&mut text)
            .with_context(|| format!("log {}: not a gzip file of text", path.display()))?;
        Ok(text)
    } else {
        String::from_utf8(bytes).with_context(|| format!("log {}: not text", path.display()))
    }
}

pub fn run(a: ImportArgs) -> Result<()> {
    let name = match &a.name {
        Some(n) => n.clone(),
        None => {
            let f = a.log.file_name().and_then(|f| f.to_str()).unwrap_or("map");
            f.split('.').next().filter(|s| !s.is_empty()).unwrap_or("map").to_owned()
        }
    };
    if name.contains(['/', '\\']) {
        bail!("--name `{name}`: a file name, not a path; put the folder in --out");
    }
    let text = read_log(&a.log)?;
    let scans = match a.format {
        LogFormat::Carmen => parse_carmen(&text, &a.log)?,
    };
    let p = ImportParams {
        resolution: a.resolution,
        min_hits: a.min_hits,
        min_hit_ratio: a.min_hit_ratio,
        open_cells: a.open_cells,
        ..ImportParams::default()
    };
    let grid = import(&scans, &p);
    std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create {}", a.out.display()))?;
    let (yaml, pgm) = (a.out.join(format!("{name}.yaml")), a.out.join(format!("{name}.pgm")));
    let source = a.log.file_name().and_then(|f| f.to_str()).unwrap_or("a log");
    // Temporary files, then renames: an interrupted import leaves no half-written map.
    for (path, bytes) in [(&pgm, grid.pgm()), (&yaml, grid.yaml(&format!("{name}.pgm"), source, &p).into_bytes())] {
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
        std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
    }
    let map = soda_sim::Map::load(&yaml)?;
    let (x0, y0, x1, y1) = map.bounds();
    println!(
        "{} scans -> {} x {} cells of {} m: {} wall segments over {:.1} m x {:.1} m",
        scans.len(),
        grid.nx,
        grid.ny,
        a.resolution,
        map.walls().len(),
        x1 - x0,
        y1 - y0
    );
    println!("wrote {} and {}", yaml.display(), pgm.display());
    println!("next: wrap it in a native map with a start and goals (maps/README.md), or pass --start/--goal");
    Ok(())
}
