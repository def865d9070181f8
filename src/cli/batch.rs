//! `cablespace batch` and `cablespace merge`: studies.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use cablespace::output::OutputDir;

use super::common::{EngineArgs, emit, finish, progress_bar, select_engine};

#[derive(Debug, Args)]
pub struct BatchArgs {
    /// The study file (TOML; see assets/studies/).
    #[arg(value_name = "STUDY.toml")]
    pub study: PathBuf,
    /// Output directory (default: results/<study name>).
    #[arg(long, short, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Override one config key of every variant's base, e.g. --set grid.spacing=0.25 (repeatable; a key the study varies is refused).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<cablespace::config::Override>,
    #[command(flatten)]
    pub engine: EngineArgs,
    /// Run only variants i, i+n, i+2n, … (0-based; e.g. $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT); merge the shards with `cablespace merge`.
    #[arg(long, value_name = "I/N", conflicts_with = "plan")]
    pub shard: Option<cablespace::study::Shard>,
    /// Do no work: write DIR/study.json and print `variants V` and `incomplete S1 S2 …`, the shards (of N) with unfinished variants.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=100000))]
    pub plan: Option<u32>,
    /// Start this study in a directory that holds another study's results (its results files go; finished variants the two share are kept).
    #[arg(long)]
    pub replace: bool,
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Batch output directories (shards of one study; one directory may hold them all).
    #[arg(value_name = "DIR", required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write results.csv, results.json and the study's figure (default: the first DIR).
    #[arg(long, short, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

pub fn run(args: &BatchArgs, quiet: bool) -> Result<()> {
    // Every variant is validated, and every size checked, before any work
    // and before the output directory exists.
    let study = cablespace::study::load_with(&args.study, &args.set)?;
    cablespace::batch::check(&study)?;
    let shard = args.shard.unwrap_or(cablespace::study::Shard::ALL);
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("results").join(&study.name));
    // Said before the directory exists: a batch commits each variant as it
    // finishes (so that it resumes), and an unwritable standard output
    // must stop it before the first.
    if !quiet && args.plan.is_none() {
        emit(&format!("study {}: {} variants into {}\n", study.name, study.variants.len(), dir.display()))?;
    }
    // The engine (and its note on standard error) before the directory,
    // which holds study.json as soon as the batch starts.
    let engine = if args.plan.is_none() { Some(select_engine(&args.engine, quiet)?) } else { None };
    let out = OutputDir::prepare(&dir)?;
    let lock = match cablespace::batch::lock(&dir, shard) {
        Ok(lock) => lock,
        Err(e) => {
            out.abandon();
            return Err(e.into());
        }
    };
    if let Some(count) = args.plan {
        let planned = cablespace::batch::write_index(&study, &dir, args.replace).map(|()| {
            let incomplete = cablespace::batch::incomplete_shards(&study, &dir, count as usize);
            let list: Vec<String> = incomplete.iter().map(|i| i.to_string()).collect();
            format!("variants {}\nincomplete {}\n", study.variants.len(), list.join(" "))
        });
        // Printed whatever --quiet says: submit-study.sh reads it.
        return match planned {
            Ok(text) => {
                out.commit(None)?;
                emit(&text)
            }
            Err(e) => {
                out.abandon();
                Err(e.into())
            }
        };
    }
    if shard == cablespace::study::Shard::ALL {
        // Shards may share the directory; an unsharded run owns it.
        out.remove_stale_temporaries();
    }
    let result = (|| -> Result<String> {
        cablespace::batch::write_index(&study, &dir, args.replace)?;
        let engine = engine.ok_or_else(|| anyhow::anyhow!("no engine was selected"))?;
        let bar = if quiet { ProgressBar::hidden() } else { progress_bar(false, "variants") };
        if !quiet {
            bar.set_style(
                ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({elapsed} / eta {eta})").expect("static template").progress_chars("=> "),
            );
        }
        let report = cablespace::batch::run(&study, &engine, &out, &lock, shard, &bar)?;
        bar.finish_and_clear();
        let mut t = String::new();
        let of = study.variants.iter().filter(|v| shard.contains(v.index)).count();
        let shard_text = if shard == cablespace::study::Shard::ALL { String::new() } else { format!(" (shard {}/{})", shard.index, shard.count) };
        writeln!(
            t,
            "study {}: {of} of {} variants{shard_text}: ran {}, skipped {} already finished; backend {}",
            study.name,
            study.variants.len(),
            report.ran,
            report.skipped,
            engine.describe()
        )?;
        let names: Vec<String> = report.written.iter().map(|p| p.display().to_string()).collect();
        writeln!(t, "wrote {}", names.join(", "))?;
        Ok(t)
    })();
    let marker = if shard == cablespace::study::Shard::ALL { "results.json".to_string() } else { format!("shard-{}-of-{}.json", shard.index, shard.count) };
    finish(out, result, &marker, quiet)
}

pub fn merge(args: &MergeArgs, quiet: bool) -> Result<()> {
    let dir = args.out.clone().unwrap_or_else(|| args.dirs[0].clone());
    let out = OutputDir::prepare(&dir)?;
    let result = (|| -> Result<String> {
        let rows = cablespace::batch::merge(&args.dirs, &out)?;
        let dirs = if args.dirs.len() == 1 { "1 directory".to_string() } else { format!("{} directories", args.dirs.len()) };
        Ok(format!("merged {} variants from {dirs} into {}/results.csv, results.json, study.png, study.svg and study_series.json\n", rows.len(), dir.display()))
    })();
    finish(out, result, "results.json", quiet)
}
