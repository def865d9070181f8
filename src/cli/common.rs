//! What every command shares: the robot and backend flags, value lists,
//! printing to standard output, committing an output directory, progress
//! bars, and the binary's own usage errors.

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use glam::DVec3;
use indicatif::{ProgressBar, ProgressStyle};

use cablespace::backend::{BackendChoice, Engine};
use cablespace::config::{self, Override, Rig, Scenario, Source};
use cablespace::geometry::{Motion, Robot};
use cablespace::output::OutputDir;

#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    /// Robot config (TOML). Default: the built-in Table 1 robot (assets/table1.toml).
    #[arg(long, short, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Override one config key, e.g. --set robot.mast_height=4 --set grid.spacing=0.25 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<Override>,
}

impl ScenarioArgs {
    fn source(&self) -> Source<'_> {
        match &self.config {
            Some(p) => Source::File(p),
            None => Source::Default,
        }
    }

    pub fn load(&self) -> Result<Scenario> {
        Ok(config::load(self.source(), &self.set)?)
    }

    /// The rig and motion only (commands that need no grid).
    pub fn load_rig(&self) -> Result<(Rig, Robot, Motion)> {
        Ok(config::load_rig(self.source(), &self.set)?)
    }
}

/// A command whose answer depends on the wind's direction, and that does
/// not hold the wind yet, refuses a configuration with a wind (exit 2)
/// rather than answer as if there were none.
pub fn refuse_wind(motion: &Motion, command: &str, what: &str) -> Result<()> {
    match motion.wind {
        Some(w) => Err(anyhow::Error::from(cablespace::error::Error::ConfigInvalid {
            origin: format!("[wind] with {command}"),
            message: format!(
                "{command} does not take the wind into account yet ({what} depend on the wind's direction); \
                 the wind ({:.1} N) is held by run, volume, sections, coverage, footprint-sweep, design, min-mast-height and check-path, \
                 or remove [wind] (or set wind.speed = 0) to check without it",
                w.force_n
            ),
        })),
        None => Ok(()),
    }
}

/// Which backend evaluates the grids: shared by every command that computes volumes.
#[derive(Debug, Clone, Args)]
pub struct EngineArgs {
    /// Backend that evaluates the grid: auto takes a hardware GPU adapter, else the CPU backend (faster than a software adapter); gpu takes any adapter.
    #[arg(long, default_value = "auto", value_parser = backend_parser())]
    pub backend: BackendChoice,
    /// GPU adapter to use: a case-insensitive part of its name (see `cablespace info`; default: the best one, or WGPU_ADAPTER_NAME).
    #[arg(long, value_name = "NAME")]
    pub adapter: Option<String>,
}

/// `--backend`: one of the library's names, listed in --help.
pub(super) fn backend_parser() -> impl clap::builder::TypedValueParser<Value = BackendChoice> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(BackendChoice::NAMES).map(|s| s.parse::<BackendChoice>().expect("a listed name"))
}

/// `--winch-cases`: one of the library's names, listed in --help.
pub(super) fn winch_cases_parser() -> impl clap::builder::TypedValueParser<Value = cablespace::backend::WinchCases> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(cablespace::backend::WinchCases::NAMES)
        .map(|s| s.parse::<cablespace::backend::WinchCases>().expect("a listed name"))
}

/// Export formats given as one flag: `npy,vti,nrrd`.
#[derive(Debug, Clone, PartialEq)]
pub struct FormatList(pub Vec<cablespace::export::Format>);

impl std::str::FromStr for FormatList {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        cablespace::export::parse_formats(s).map(FormatList)
    }
}

/// A list of values given as one flag: `start:stop:step` or `a,b,c`.
#[derive(Debug, Clone, PartialEq)]
pub struct ValueList(pub Vec<f64>);

impl std::str::FromStr for ValueList {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        config::parse_values(s).map(ValueList)
    }
}

pub(super) fn parse_point(s: &str) -> Result<DVec3, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>().map_err(|_| format!("`{p}` is not a number")))
        .collect::<Result<_, _>>()?;
    let limit = cablespace::config::MAX_COORDINATE_M;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite() && c.abs() <= limit) => Ok(DVec3::new(x, y, z)),
        [_, _, _] if v.iter().all(|c| c.is_finite()) => Err("the point is too far from any rig: coordinates within 10 km (10000 m) of the origin".into()),
        [_, _, _] => Err("coordinates must be finite".into()),
        _ => Err(format!("expected three comma-separated numbers x,y,z, got {}", v.len())),
    }
}

/// Write to standard output. A closed pipe (`| head`) ends output quietly;
/// any other failure (e.g. a full disk behind a redirect) is an error.
pub(super) fn emit(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(cablespace::Error::Stdout(e).into()),
    }
}

/// Write one line to standard error (a note, a warning, progress). A
/// closed pipe is ignored; any other failure (`2>/dev/full`) fails the
/// command with exit 2 before it commits anything: a run whose warnings
/// nobody could see does not quietly leave results behind.
pub(crate) fn note(line: impl std::fmt::Display) -> Result<()> {
    let mut err = std::io::stderr().lock();
    match writeln!(err, "{line}").and_then(|()| err.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(cablespace::Error::Stderr(e).into()),
    }
}

/// Print the summary of a run that succeeded, then commit its outputs
/// (`marker` last); or clean up after one that failed.
///
/// The summary is printed first so that one rule covers every failure: a
/// run that exits non-zero for an error has committed nothing, and the
/// directory holds the previous results. An unwritable standard output
/// (`>/dev/full`) is such a failure (exit 2); a closed pipe (`| head`) is
/// not.
pub(super) fn finish(out: OutputDir, result: Result<String>, marker: &str, quiet: bool) -> Result<()> {
    let printed = result.and_then(|text| if quiet { Ok(()) } else { emit(&text) });
    match printed {
        Ok(()) => {
            out.commit(Some(marker))?;
            Ok(())
        }
        Err(e) => {
            out.abandon();
            Err(e)
        }
    }
}

/// A command line clap refused, or `--help`/`--version`: print what clap
/// has to say, with exit 2 when that cannot be written (e.g. `--help
/// >/dev/full`), clap's own status otherwise.
pub fn parse_failure(e: clap::Error) -> std::process::ExitCode {
    use clap::error::ErrorKind;
    let informational = matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion);
    let printed = e.print().and_then(|()| std::io::stdout().flush());
    match printed {
        Err(io) if io.kind() != std::io::ErrorKind::BrokenPipe => {
            let _ = writeln!(std::io::stderr(), "error: cannot write to standard output: {io}");
            std::process::ExitCode::from(2)
        }
        _ if informational => std::process::ExitCode::SUCCESS,
        _ => std::process::ExitCode::from(2),
    }
}

pub(super) fn progress_bar(quiet: bool, what: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    // indicatif draws only when stderr is a terminal.
    let bar = ProgressBar::new(0).with_message(what.to_string());
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3}% ({elapsed} / eta {eta})")
            .expect("static template")
            .progress_chars("=> "),
    );
    bar
}

pub(super) fn select_engine(args: &EngineArgs, quiet: bool) -> Result<Engine> {
    select_engine_for(args.backend, args.adapter.as_deref(), quiet)
}

pub(super) fn select_engine_for(choice: BackendChoice, adapter: Option<&str>, quiet: bool) -> Result<Engine> {
    if let (BackendChoice::Cpu, Some(a), false) = (choice, adapter, quiet) {
        note(format!("warning: --adapter {a} is ignored with --backend cpu"))?;
    }
    let engine = Engine::select(choice, adapter)?;
    // Say why when auto did not take the adapter one might expect.
    if choice == BackendChoice::Auto && matches!(engine.device, cablespace::backend::Device::Cpu) && !quiet {
        note(format!("note: using the CPU backend ({})", engine.chosen_because))?;
    }
    Ok(engine)
}

/// A command line the library never sees: flags that contradict each other
/// or values out of range. Exit code 2, like the library's user errors.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Usage(pub String);

pub(super) fn usage(message: impl Into<String>) -> anyhow::Error {
    Usage(message.into()).into()
}

/// Whether `e` is the user's to fix (exit code 2).
pub fn is_user_error(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.downcast_ref::<Usage>().is_some() || c.downcast_ref::<cablespace::Error>().is_some_and(|e| e.is_user_error()))
}

/// The command-line flags that fix a library error, when there are some:
/// the library names config keys and values, the binary its flags.
pub fn hint(e: &anyhow::Error) -> Option<&'static str> {
    use cablespace::Error;
    let e = e.chain().find_map(|c| c.downcast_ref::<Error>())?;
    if let Error::Variant { cause, .. } = e {
        // Studies are changed in their file, not with flags.
        return matches!(cause.as_ref(), Error::GridTooLarge { .. })
            .then_some("a coarser grid.spacing (or study.footprint_spacing) in the study file, or smaller grid bounds");
    }
    Some(match e {
        Error::GridTooLarge { .. } => "--set grid.spacing=… for the volume; --spacing (footprint-sweep) or --footprint-spacing (run, sections) for footprint grids",
        Error::NoGpuAdapter(_) => "--backend cpu needs no adapter",
        Error::AdapterNotFound { .. } => "--adapter takes a case-insensitive part of an adapter's name",
        Error::BeyondGpu(_) => "--backend cpu (f64) takes it, or --backend auto",
        Error::NotWithSag(_) => "leave out --margin, --isotropic and --capability for heavy cables, or set cables.linear_density = 0 for straight ones",
        Error::Request(_) => "--path-accelerations PATH.csv adds a camera move's accelerations to the set",
        Error::OtherStudy { .. } => "--out DIR for another directory, or --replace",
        Error::ModelIncomplete { .. } => "--bodies FILE, --mass KG and --tension-min N --tension-max N give what a model file lacks",
        Error::Merge(m) if m.contains("no result yet") => "rerun `cablespace batch STUDY --shard I/N --out DIR` for the shards named; finished variants are skipped",
        _ => return None,
    })
}
