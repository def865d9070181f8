//! `cablespace report DIR`: the report page of an existing results
//! directory (what `run` writes as its last file), e.g. after a newer
//! cablespace or for a directory written by `volume` and `sections`.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use cablespace::output::OutputDir;

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A results directory with a summary.json (from `run`, or `volume` plus `sections`).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
}

pub fn run(args: &ReportArgs, quiet: bool) -> Result<()> {
    if !args.dir.is_dir() {
        let why = if args.dir.exists() { "it is a file; give the directory `run --out` wrote" } else { "no such directory" };
        return Err(cablespace::Error::Results { path: args.dir.clone(), why: why.into() }.into());
    }
    let page = cablespace::report::workspace_report(args.dir.as_path())?;
    let out = OutputDir::prepare(&args.dir)?;
    out.write(cablespace::report::REPORT_PAGE, page.as_bytes())?;
    // Said before the commit: an unwritable standard output fails the
    // command with the page not written, as for every other command.
    let text = format!("wrote {}\n", args.dir.join(cablespace::report::REPORT_PAGE).display());
    super::common::finish(out, Ok(text), cablespace::report::REPORT_PAGE, quiet)
}
