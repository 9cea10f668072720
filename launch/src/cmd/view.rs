//! `soda view DIR`: a finished experiment folder in a browser ([`soda_web::folder`]).

use anyhow::Result;
use soda_pipeline::ipc;
use std::net::SocketAddr;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The experiment folder (or a run folder): its figures, episodes.csv and summary.md.
    pub dir: PathBuf,
    /// The address to serve on (port 0 lets the system choose).
    #[arg(long, default_value = super::web::DEFAULT_ADDR, value_parser = super::web::parse_addr)]
    pub web: SocketAddr,
    /// Let --web listen on an address other than loopback, and answer any Host name.
    #[arg(long)]
    pub public: bool,
}

pub fn run(a: Args) -> Result<()> {
    soda_web::check_addr(a.web, a.public)?;
    let quit = ipc::signals::install();
    soda_web::folder::serve(&a.dir, a.web, a.public, quit, |at| {
        eprintln!("serving {} at http://{at}/ (Ctrl-C to stop)", a.dir.display());
    })?;
    Ok(())
}
