//! `soda results [DIR]`: the experiment folders under DIR, finished or not, with what each
//! holds and the command that repeats (or continues) it.

use anyhow::Result;
use soda_experiments::listing::{self, Listed};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The folder to look in (and up to two levels below it).
    #[arg(default_value = "results")]
    pub dir: PathBuf,
    /// One JSON array of the folders, for scripts.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> Result<()> {
    let all = listing::list(&a.dir)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&all)?);
        return Ok(());
    }
    if all.is_empty() {
        println!(
            "no experiment folders in {} (an experiment folder holds manifest.json; `soda experiment` writes them)",
            a.dir.display()
        );
        return Ok(());
    }
    for l in &all {
        print!("{}", block(l));
    }
    let finished = all.iter().filter(|l| l.finished).count();
    println!("{finished} finished, {} unfinished", all.len() - finished);
    Ok(())
}

/// One folder as lines of text.
fn block(l: &Listed) -> String {
    let dash = |s: &Option<String>| s.clone().unwrap_or_else(|| "?".into());
    let rows = match l.planned_rows {
        Some(p) if !l.finished => format!("{} of {p} rows", l.rows),
        _ => format!("{} rows", l.rows),
    };
    let state = if l.finished {
        match l.wall_seconds {
            Some(s) => format!("finished in {s:.0} s{}", if l.resumed { " (last invocation, resumed)" } else { "" }),
            None => "finished".into(),
        }
    } else {
        match l.seen_seconds {
            // Running still, or cut off: the file cannot tell which.
            Some(s) => format!("unfinished (its last invocation had run {s:.0} s at its latest row)"),
            None => "unfinished".into(),
        }
    };
    let mut s = format!(
        "{}\n  {} scale {} seed {}: {rows}, {state}\n",
        l.folder.display(),
        dash(&l.experiment),
        dash(&l.scale),
        l.seed.map_or_else(|| "?".into(), |s| s.to_string())
    );
    if let Some(c) = &l.command {
        s += &format!("  {}: {c}\n", if l.finished { "repeat" } else { "continue" });
    }
    if let Some(p) = &l.problem {
        s += &format!("  problem: {p}\n");
    }
    s
}
