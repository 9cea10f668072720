//! `soda trace-report DIR`: the timing analysis of [`soda_pipeline::trace`], printed.

use anyhow::{Context, Result};
use soda_pipeline::trace::{parse, report, trace_files};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The folder a `--trace DIR` run wrote.
    pub dir: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    for f in trace_files(&a.dir)? {
        let text = std::fs::read_to_string(&f).with_context(|| format!("cannot read {}", f.display()))?;
        let stages = parse(&text).with_context(|| format!("trace {}", f.display()))?;
        let name = f.file_stem().and_then(|s| s.to_str()).unwrap_or("?");
        print!("{}", report(name, &stages));
    }
    Ok(())
}
