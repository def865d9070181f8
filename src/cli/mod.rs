//! Command-line interface: flags are parsed here, validated into a scenario
//! and an output plan, then handed to the library.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use glam::DVec3;
use indicatif::{ProgressBar, ProgressStyle};

use cablespace::backend::{BackendChoice, Engine, EvalOptions, cpu, gpu};
use cablespace::error::Bytes;
use cablespace::config::{self, Override, Rig, Scenario, Source};
use cablespace::geometry::{Motion, Robot};
use cablespace::load::LoadCase;
use cablespace::output::OutputDir;
use cablespace::physics::{self, Degenerate, V3, Zonotope};
use cablespace::report::SectionOptions;
use cablespace::volume::Summary;

mod design;
mod path;

#[derive(Debug, Parser)]
#[command(
    name = "cablespace",
    version,
    about = "Workspace explorer for four-cable camera robots (Spidercam/Skycam-style)",
    long_about = "Computes the static and dynamic workspaces of a four-cable point-mass camera robot \
                  (Yu, Qiu & Su 2013) on a grid, as a bitmask volume plus a summary. With no --config \
                  every command uses the paper's Table 1 robot.",
    after_help = "Exit codes: 0 success; 1 a check that found a problem (check-path: an infeasible sample; min-mast-height: no height \
                  reaches the side) or a device failure; 2 invalid input (config, flags, grid too large, unwritable output); 130 interrupted."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Print nothing but errors (no progress bar, no summary).
    #[arg(long, short, global = true)]
    pub quiet: bool,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// The main job: volume, summary and every section figure of the robot (default: Table 1) into ./out.
    Run(SectionsArgs),
    /// Compute the workspace bitmask volume: writes DIR/workspace.{npy,vti,nrrd} and DIR/summary.json.
    Volume(VolumeArgs),
    /// Section figures and data: top surfaces, 3-D view, transversals, ground footprint versus mast height.
    Sections(SectionsArgs),
    /// Ground footprint (z = 0) of the static and dynamic workspaces for a range of mast heights.
    FootprintSweep(SweepArgs),
    /// Cable lengths, λ interval, minimum 2-norm tensions and margin at one pose, for each load case.
    Tensions(TensionsArgs),
    /// Print the effective configuration (file plus --set overrides) as TOML.
    Config(ScenarioArgs),
    /// List the GPU adapters found (name, backend, type, driver, limits) and the CPU backend.
    Info(InfoArgs),
    /// Throughput of the GPU backend, the CPU backend on all cores and on one core, in one run.
    Bench(BenchArgs),
    /// Run a study (base robot plus sweep axes or variants): one row per variant in results.csv/json; resumable.
    Batch(BatchArgs),
    /// Merge the variant results of batch output directories (shards) into results.csv/json.
    Merge(MergeArgs),
    /// Convert a CASPR cables file or a WireX .wcrfx into a cablespace robot config (TOML).
    Import(ImportArgs),
    /// Check a camera move (CSV of t,x,y,z): feasibility, tensions and margin per sample; exit 1 if infeasible.
    CheckPath(path::CheckPathArgs),
    /// The lowest mast height whose dynamic ground footprint reaches a required side (bisection over H).
    MinMastHeight(design::MinMastHeightArgs),
}

#[derive(Debug, Args)]
pub struct ImportArgs {
    /// CASPR `*_cables.xml` or WireX `.wcrfx`.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// CASPR bodies file (default: `<name>_bodies.xml` beside `<name>_cables.xml`).
    #[arg(long, value_name = "FILE")]
    pub bodies: Option<PathBuf>,
    /// Cable tension limits, N (required for .wcrfx; override the file's otherwise).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub tension_min: Option<f64>,
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub tension_max: Option<f64>,
    /// Platform mass, kg (overrides the file's).
    #[arg(long, value_name = "KG", allow_hyphen_values = true)]
    pub mass: Option<f64>,
    /// Acceleration of the six inertial cases, m/s² (default 2).
    #[arg(long, value_name = "M/S²", allow_hyphen_values = true)]
    pub acceleration: Option<f64>,
    /// Write the TOML here (default: standard output).
    #[arg(long, short, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct BatchArgs {
    /// The study file (TOML; see assets/studies/).
    #[arg(value_name = "STUDY.toml")]
    pub study: PathBuf,
    /// Output directory (default: results/<study name>).
    #[arg(long, short, value_name = "DIR")]
    pub out: Option<PathBuf>,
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
    /// Where to write results.csv and results.json (default: the first DIR).
    #[arg(long, short, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Approximate grid sizes (nodes) of Table 1 grids, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1e5,1e6,1e7,3e7")]
    pub sizes: Vec<f64>,
    /// Repeats per measurement (the best is reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub repeat: u32,
    /// auto: include the GPU when an adapter exists; cpu: CPU only; gpu: require it.
    #[arg(long, default_value = "auto", value_parser = backend_parser())]
    pub backend: BackendChoice,
    /// GPU adapter name (part of it), as for `volume`.
    #[arg(long, value_name = "NAME")]
    pub adapter: Option<String>,
    /// Also write the results as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// Robot config (TOML). Default: the built-in Table 1 robot (assets/table1.toml).
    #[arg(long, short, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Override one config key, e.g. --set robot.mast_height=4 --set grid.spacing=0.25 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<Override>,
}

/// Which backend evaluates the grids: shared by every command that computes volumes.
#[derive(Debug, Args)]
pub struct EngineArgs {
    /// Backend that evaluates the grid: auto uses a GPU adapter when one exists, else the CPU.
    #[arg(long, default_value = "auto", value_parser = backend_parser())]
    pub backend: BackendChoice,
    /// GPU adapter to use: a case-insensitive part of its name (see `cablespace info`; default: the best one, or WGPU_ADAPTER_NAME).
    #[arg(long, value_name = "NAME")]
    pub adapter: Option<String>,
}

#[derive(Debug, Args)]
pub struct VolumeArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub engine: EngineArgs,
    /// Also write the margin volume: the dynamic capacity margin per node (N, f32; min over the six inertial cases).
    #[arg(long)]
    pub margin: bool,
    /// Volume formats, comma-separated: npy (numpy), vti (VTK/ParaView), nrrd (Slicer/ITK).
    #[arg(long, value_name = "LIST", default_value = "npy")]
    pub format: FormatList,
    #[command(flatten)]
    pub beyond: BeyondArgs,
    /// Output directory (created if missing).
    #[arg(long, short, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

/// Beyond the paper's six axis cases (`run` turns all of these on).
#[derive(Debug, Args, Clone, PartialEq, Default)]
pub struct BeyondArgs {
    /// Add bit 7, the isotropic dynamic workspace (poses that sustain |Ẍ| = a in every direction), to the volume and its counts to summary.json.
    #[arg(long)]
    pub isotropic: bool,
    /// Also write the capability map (capability.*: a_max, the acceleration sustained in every direction, m/s²) and the limit-code volume (limit.*: which cables bind).
    #[arg(long)]
    pub capability: bool,
    /// Also write the winch-sizing volume (winch.*: the largest minimum-2-norm tension any cable needs over the load cases, N).
    #[arg(long)]
    pub winch: bool,
    /// Winch drum radius, m: summary.json then gives the winch torque too.
    #[arg(long, value_name = "M")]
    pub drum_radius: Option<f64>,
    /// Load cases the winch sizing covers besides the static one: all (the six axis cases and the acceleration set), axis, set.
    #[arg(long, default_value = "all", value_parser = winch_cases_parser())]
    pub winch_cases: cablespace::backend::WinchCases,
    /// Add a camera move's accelerations (CSV as for check-path) to the acceleration set: set.* then marks the poses that can fly all of them.
    #[arg(long, value_name = "PATH.csv")]
    pub path_accelerations: Option<PathBuf>,
}

impl BeyondArgs {
    fn any(&self) -> bool {
        self.isotropic
            || self.capability
            || self.winch
            || self.drum_radius.is_some()
            || self.path_accelerations.is_some()
            || self.winch_cases != cablespace::backend::WinchCases::All
    }

    /// Everything on, for the main job.
    fn all(given: &BeyondArgs) -> Self {
        BeyondArgs { isotropic: true, capability: true, winch: true, ..given.clone() }
    }

    /// The scenario with the move's accelerations added to its set, if
    /// given; refuses winch sizing over a set the scenario lacks (before any
    /// output directory exists).
    fn apply(&self, scenario: &mut Scenario) -> Result<()> {
        if let Some(path) = &self.path_accelerations {
            let trajectory = cablespace::trajectory::Trajectory::read_csv(path)?;
            *scenario = cablespace::trajectory::with_move_accelerations(scenario, &trajectory)?.0;
        }
        if self.winch_cases == cablespace::backend::WinchCases::Set && scenario.motion.set.is_empty() {
            return Err(cablespace::Error::Invalid(
                "--winch-cases set needs an acceleration set: set motion.acceleration_box or motion.acceleration_list, or give --path-accelerations".into(),
            )
            .into());
        }
        Ok(())
    }

    fn validate(&self, main_job: bool) -> Result<()> {
        if let Some(r) = self.drum_radius {
            if !(r.is_finite() && r > 0.0) {
                return Err(cablespace::Error::Invalid(format!("--drum-radius {r} must be a positive number of metres")).into());
            }
            if !self.winch && !main_job {
                return Err(cablespace::Error::Invalid("--drum-radius sizes the winch: add --winch".into()).into());
            }
        }
        if self.winch_cases != cablespace::backend::WinchCases::All && !self.winch && !main_job {
            return Err(cablespace::Error::Invalid("--winch-cases chooses what the winch sizing covers: add --winch".into()).into());
        }
        Ok(())
    }
}

#[derive(Debug, Args)]
pub struct SectionsArgs {
    #[command(flatten)]
    pub volume: VolumeArgs,
    /// Mast heights of the footprint sweep, m: start:stop:step or a comma-separated list.
    #[arg(long, value_name = "RANGE", default_value = "1:15:0.5", allow_hyphen_values = true)]
    pub heights: ValueList,
    /// Ground grid spacing of the footprint sweep, m.
    #[arg(long, value_name = "M", default_value_t = 0.1)]
    pub footprint_spacing: f64,
}

#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Mast heights, m: start:stop:step or a comma-separated list.
    #[arg(long, value_name = "RANGE", default_value = "1:15:0.5", allow_hyphen_values = true)]
    pub heights: ValueList,
    /// Ground grid spacing, m.
    #[arg(long, value_name = "M", default_value_t = 0.1)]
    pub spacing: f64,
    #[command(flatten)]
    pub engine: EngineArgs,
    /// Output directory (created if missing).
    #[arg(long, short, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

/// `--backend`: one of the library's names, listed in --help.
fn backend_parser() -> impl clap::builder::TypedValueParser<Value = BackendChoice> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(BackendChoice::NAMES).map(|s| s.parse::<BackendChoice>().expect("a listed name"))
}

/// `--winch-cases`: one of the library's names, listed in --help.
fn winch_cases_parser() -> impl clap::builder::TypedValueParser<Value = cablespace::backend::WinchCases> {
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

#[derive(Debug, Args)]
pub struct TensionsArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Platform position x,y,z in metres, e.g. --at 0,0,5
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
    pub at: DVec3,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

fn parse_point(s: &str) -> Result<DVec3, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>().map_err(|_| format!("`{p}` is not a number")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(DVec3::new(x, y, z)),
        [_, _, _] => Err("coordinates must be finite".into()),
        _ => Err(format!("expected three comma-separated numbers x,y,z, got {}", v.len())),
    }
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

/// Write to standard output. A closed pipe (`| head`) ends output quietly;
/// any other failure (e.g. a full disk behind a redirect) is an error.
fn emit(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(cablespace::Error::Stdout(e).into()),
    }
}

pub fn run(cli: Cli) -> Result<std::process::ExitCode> {
    if !cli.quiet {
        for w in cablespace::backend::environment_warnings() {
            eprintln!("warning: {w}");
        }
    }
    let done = |r: Result<()>| r.map(|()| std::process::ExitCode::SUCCESS);
    match cli.command {
        Command::CheckPath(args) => path::check_path(&args, cli.quiet),
        Command::MinMastHeight(args) => design::min_mast_height_cmd(&args),
        command => done(run_command(command, cli.quiet)),
    }
}

fn run_command(command: Command, quiet: bool) -> Result<()> {
    let cli_quiet = quiet;
    match command {
        Command::Volume(args) => volume(&args, cli_quiet),
        Command::Run(args) => sections(&args, true, cli_quiet),
        Command::Sections(args) => sections(&args, false, cli_quiet),
        Command::FootprintSweep(args) => footprint_sweep(&args, cli_quiet),
        Command::Tensions(args) => tensions(&args),
        Command::Config(args) => emit(&args.load()?.config().to_toml()),
        Command::Info(args) => info(&args),
        Command::Bench(args) => bench(&args, cli_quiet),
        Command::Batch(args) => batch(&args, cli_quiet),
        Command::Merge(args) => merge(&args, cli_quiet),
        Command::Import(args) => import(&args, cli_quiet),
        Command::CheckPath(_) | Command::MinMastHeight(_) => unreachable!("dispatched in run"),
    }
}

fn progress_bar(quiet: bool, what: &str) -> ProgressBar {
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

fn volume(args: &VolumeArgs, quiet: bool) -> Result<()> {
    let mut scenario = args.scenario.load()?;
    args.beyond.validate(false)?;
    args.beyond.apply(&mut scenario)?;
    // Fail on an unwritable destination before computing anything.
    let out = OutputDir::prepare(&args.out)?;
    out.remove_stale_temporaries();
    let result = select_engine(&args.engine, quiet)
        .and_then(|engine| compute_and_write(args, &args.beyond, &scenario, &engine, &out, quiet).map(|(text, ..)| text));
    finish(out, result, "summary.json", quiet)
}

/// Print the summary of a run that succeeded, then commit its outputs
/// (`marker` last); or clean up after one that failed.
///
/// The summary is printed first so that one rule covers every failure: a
/// run that exits non-zero for an error has committed nothing, and the
/// directory holds the previous results. An unwritable standard output
/// (`>/dev/full`) is such a failure (exit 2); a closed pipe (`| head`) is
/// not.
fn finish(out: OutputDir, result: Result<String>, marker: &str, quiet: bool) -> Result<()> {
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
            eprintln!("error: cannot write to standard output: {io}");
            std::process::ExitCode::from(2)
        }
        _ if informational => std::process::ExitCode::SUCCESS,
        _ => std::process::ExitCode::from(2),
    }
}

fn select_engine(args: &EngineArgs, quiet: bool) -> Result<Engine> {
    select_engine_for(args.backend, args.adapter.as_deref(), quiet)
}

fn select_engine_for(choice: BackendChoice, adapter: Option<&str>, quiet: bool) -> Result<Engine> {
    if let (BackendChoice::Cpu, Some(a), false) = (choice, adapter, quiet) {
        eprintln!("warning: --adapter {a} is ignored with --backend cpu");
    }
    let (engine, note) = Engine::select(choice, adapter)?;
    if let (Some(note), false) = (&note, quiet) {
        eprintln!("note: {note}");
    }
    Ok(engine)
}

fn sections(args: &SectionsArgs, with_volume: bool, quiet: bool) -> Result<()> {
    if !with_volume && (args.volume.margin || args.volume.format.0 != [cablespace::export::Format::Npy] || args.volume.beyond.any()) {
        return Err(cablespace::Error::Invalid(
            "--margin, --format, --isotropic, --capability, --winch, --drum-radius, --winch-cases and --path-accelerations choose volume files: they apply to `run` and `volume`, not to `sections`".into(),
        )
        .into());
    }
    args.volume.beyond.validate(true)?;
    let mut scenario = args.volume.scenario.load()?;
    args.volume.beyond.apply(&mut scenario)?;
    cablespace::sections::footprint::check_sweep_heights(&args.heights.0)?;
    if !(args.footprint_spacing.is_finite() && args.footprint_spacing > 0.0) {
        return Err(cablespace::Error::Invalid(format!("--footprint-spacing {} must be a positive number of metres", args.footprint_spacing)).into());
    }
    let out = OutputDir::prepare(&args.volume.out)?;
    out.remove_stale_temporaries();
    let result = (|| -> Result<String> {
        let mut beyond_maps = None;
        let engine = select_engine(&args.volume.engine, quiet)?;
        let (mut text, volume) = if with_volume {
            // The main job computes everything beyond the paper too.
            let beyond = BeyondArgs::all(&args.volume.beyond);
            let (text, volume, maps) = compute_and_write(&args.volume, &beyond, &scenario, &engine, &out, quiet)?;
            beyond_maps = Some(maps);
            (text, volume)
        } else {
            let bar = progress_bar(quiet, "workspace");
            let ev = engine.evaluate(&scenario, EvalOptions::default(), &bar)?;
            bar.finish_and_clear();
            (String::new(), ev.volume)
        };
        let bar = progress_bar(quiet, "sections");
        let options = SectionOptions { heights: args.heights.0.clone(), footprint_spacing: args.footprint_spacing };
        let findings = cablespace::report::write_sections(&scenario, &volume, &engine, &options, &out, &bar)?;
        bar.finish_and_clear();
        text.push_str(&findings_text(&findings, is_table1(&scenario)));
        if let Some(maps) = &beyond_maps {
            let b = cablespace::report::write_beyond(&scenario, &volume, maps, &engine, &out)?;
            text.push_str(&beyond_text(&b));
        }
        writeln!(text, "wrote the section figures and data to {}", out.path().display())?;
        Ok(text)
    })();
    finish(out, result, if with_volume { "summary.json" } else { "sections.json" }, quiet)
}

fn footprint_sweep(args: &SweepArgs, quiet: bool) -> Result<()> {
    let scenario = args.scenario.load()?;
    if !(args.spacing.is_finite() && args.spacing > 0.0) {
        return Err(cablespace::Error::Invalid(format!("--spacing {} must be a positive number of metres", args.spacing)).into());
    }
    // Validate every height before any work.
    cablespace::sections::footprint::check_sweep_heights(&args.heights.0)?;
    for h in &args.heights.0 {
        cablespace::sections::footprint::ground_scenario(&scenario, *h, args.spacing)?;
    }
    let out = OutputDir::prepare(&args.out)?;
    out.remove_stale_temporaries();
    let result = (|| -> Result<String> {
        let engine = select_engine(&args.engine, quiet)?;
        let raster = cablespace::report::Rasterizer::new(&engine)?;
        let bar = progress_bar(quiet, "footprints");
        let f = cablespace::report::write_footprint_sweep(&scenario, &args.heights.0, args.spacing, &engine, &raster, &out, &bar)?;
        bar.finish_and_clear();
        let mut text = String::new();
        writeln!(text, "{:>6} {:>14} {:>10} {:>9} {:>14} {:>11} {:>9}", "H (m)", "dyn area m²", "dyn side m", "dyn fill", "static area m²", "st. side m", "st. fill")?;
        let o = |v: Option<f64>, p: usize| v.map(|v| format!("{v:.p$}")).unwrap_or_else(|| "-".into());
        for r in &f.rows {
            writeln!(
                text,
                "{:>6} {:>14.1} {:>10} {:>9} {:>14.1} {:>11} {:>9}",
                r.h_m,
                r.dynamic.area_m2,
                o(r.dynamic.side_m, 2),
                o(r.dynamic.bbox_fill, 4),
                r.static_.area_m2,
                o(r.static_.side_m, 2),
                o(r.static_.bbox_fill, 4)
            )?;
        }
        text.push_str(&footprint_text(&f, is_table1(&scenario)));
        writeln!(text, "wrote footprint_sweep.csv, footprint_sweep.json, footprints.png, footprint_vs_height.png to {}", out.path().display())?;
        Ok(text)
    })();
    finish(out, result, "footprint_sweep.json", quiet)
}

fn footprint_text(f: &cablespace::report::FootprintFindings, table1: bool) -> String {
    let o = |v: Option<f64>| v.map(|v| format!("{v:.2}")).unwrap_or_else(|| "n/a".into());
    if !table1 {
        // The paper's questions (sides at H = 4 and 15 m) are about its rig.
        return format!("ground footprint, dynamic: area/bounding box ≥ 0.99 from H = {} m up\n", o(f.rectangular_from_m));
    }
    let paper = |s: &str| format!(" (paper: {s})");
    format!(
        "ground footprint, dynamic: side {} m at H = 4 m{}, {} m at H = 15 m{}; area change 4 → 15 m: {} %{}; area/bounding box ≥ 0.99 from H = {} m up{}\n",
        o(f.side_at_4_m),
        paper("48 m"),
        o(f.side_at_15_m),
        paper("45 m"),
        o(f.area_change_4_to_15_percent),
        paper("about −12 %"),
        o(f.rectangular_from_m),
        paper("a rectangle for H > 4 m, concave edges below")
    )
}

fn beyond_text(b: &cablespace::report::BeyondFindings) -> String {
    let ratio = b.isotropic_six_axis_ratio.map(|r| format!("{:.2} %", 100.0 * r)).unwrap_or_else(|| "-".into());
    let most = b.six_axis_only_by_height.iter().map(|(_, n)| *n).max().unwrap_or(0);
    let mut t = format!(
        "isotropic vs six-axis (a = {} m/s²): {} of {} six-axis nodes fail some other direction ({:.1} m³; isotropic / six-axis {ratio}); \
         the layer with the most is z = {} m ({most} nodes); {} isotropic nodes outside the six-axis workspace\n",
        b.acceleration_m_s2, b.six_axis_only_nodes, b.six_axis_nodes, b.six_axis_only_m3, b.difference_plane_z_m, b.isotropic_outside_six_axis_nodes
    );
    t.push_str("wrote isotropic_difference.png, isotropic_difference_top.png, isotropic_volume_vs_a.png, capability.png, limits.png, winch.png, beyond.json\n");
    t
}

fn findings_text(f: &cablespace::report::Findings, table1: bool) -> String {
    let mut t = String::new();
    let ts = &f.top_surface;
    let _ = writeln!(
        t,
        "top surface (dynamic): centre {} m, highest {:.2} m at ({}, {}), largest asymmetry under the square's mirrors {}",
        ts.centre_top_m.map(|v| format!("{v:.2}")).unwrap_or_else(|| "-".into()),
        ts.max_top_m,
        ts.max_top_at_m[0],
        ts.max_top_at_m[1],
        ts.max_asymmetry_m.map(|a| format!("{a:.2e} m")).unwrap_or_else(|| "n/a (the rig is not square)".into())
    );
    for tr in &f.transversals {
        let cases: Vec<String> = tr.binding_cases.iter().map(|(c, n)| format!("{c} at {n}")).collect();
        let fd = tr.finding;
        let _ = writeln!(
            t,
            "{} transversal: {} points, capped by {}; a cable at t_max at {} points, the shortest one at {} of them",
            tr.line.label(),
            fd.points,
            cases.join(", "),
            fd.at_t_max,
            fd.shortest_at_t_max
        );
    }
    if let Some(fp) = &f.footprint {
        t.push_str(&footprint_text(fp, table1));
    }
    let _ = writeln!(t, "rasters: {}", f.rasters);
    t
}

/// Evaluate and write the volume outputs; returns the human summary, the
/// volume and its maps.
fn compute_and_write(
    args: &VolumeArgs,
    beyond: &BeyondArgs,
    scenario: &Scenario,
    engine: &Engine,
    out: &OutputDir,
    quiet: bool,
) -> Result<(String, cablespace::volume::WorkspaceVolume, cablespace::volume::NodeMaps)> {
    let bar = progress_bar(quiet, "workspace");
    let options = EvalOptions {
        margin: args.margin,
        isotropic: beyond.isotropic,
        capability: beyond.capability,
        winch: beyond.winch,
        winch_cases: beyond.winch_cases,
        ..Default::default()
    };
    let evaluation = engine.evaluate(scenario, options, &bar)?;
    bar.finish_and_clear();
    let volume = &evaluation.volume;
    let summary = Summary::new(scenario, volume, &evaluation.backend, evaluation.elapsed_s).with_maps(
        volume,
        &evaluation.maps,
        beyond.isotropic,
        scenario,
        beyond.winch_cases,
        beyond.drum_radius,
    );
    // Nothing lands before the commit, which puts summary.json (the
    // completion marker) last; volumes of formats not asked for this time go.
    let mut written = cablespace::export::stage_volumes(out, &volume.grid, &volume.data, &evaluation.maps, &args.format.0)
        .context("writing the volumes")?;
    written.push(out.write("summary.json", summary.to_json().as_bytes()).context("writing the summary")?);
    let mut text = summary_text(scenario, &summary);
    let names: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    writeln!(text, "wrote {}", names.join(", "))?;
    Ok((text, evaluation.volume, evaluation.maps))
}

fn batch(args: &BatchArgs, quiet: bool) -> Result<()> {
    // Every variant is validated, and every size checked, before any work
    // and before the output directory exists.
    let study = cablespace::study::load(&args.study)?;
    cablespace::batch::check(&study)?;
    let shard = args.shard.unwrap_or(cablespace::study::Shard::ALL);
    let dir = args.out.clone().unwrap_or_else(|| PathBuf::from("results").join(&study.name));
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
        let engine = select_engine(&args.engine, quiet)?;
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

fn import(args: &ImportArgs, quiet: bool) -> Result<()> {
    let options = cablespace::import::ImportOptions {
        bodies: args.bodies.clone(),
        tension_min: args.tension_min,
        tension_max: args.tension_max,
        mass: args.mass,
        acceleration: args.acceleration,
    };
    let imported = cablespace::import::import(&args.file, &options)?;
    let text = imported.to_toml(&args.file);
    match &args.out {
        None => emit(&text),
        Some(path) => {
            let name = path.file_name().map(|n| n.to_string_lossy().to_string()).filter(|_| !path.is_dir());
            let Some(name) = name else {
                let e = std::io::Error::new(std::io::ErrorKind::IsADirectory, "--out needs a file name");
                return Err(cablespace::Error::Output { path: path.clone(), source: e }.into());
            };
            let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
            let out = OutputDir::prepare(dir)?;
            out.write(&name, text.as_bytes())?;
            finish(out, Ok(format!("wrote {}\n", path.display())), &name, quiet)
        }
    }
}

fn merge(args: &MergeArgs, quiet: bool) -> Result<()> {
    let dir = args.out.clone().unwrap_or_else(|| args.dirs[0].clone());
    let out = OutputDir::prepare(&dir)?;
    let result = (|| -> Result<String> {
        let rows = cablespace::batch::merge(&args.dirs, &out)?;
        let dirs = if args.dirs.len() == 1 { "1 directory".to_string() } else { format!("{} directories", args.dirs.len()) };
        Ok(format!("merged {} variants from {dirs} into {}/results.csv and results.json\n", rows.len(), dir.display()))
    })();
    finish(out, result, "results.json", quiet)
}

fn bench(args: &BenchArgs, quiet: bool) -> Result<()> {
    if let Some(bad) = args.sizes.iter().find(|s| !(s.is_finite() && **s >= 1.0 && **s <= 2e9)) {
        return Err(cablespace::Error::Invalid(format!("--sizes: {bad} is not a grid size between 1 and 2e9 nodes")).into());
    }
    // Check the JSON destination before the benchmark, not after.
    let out = match &args.json {
        Some(path) => {
            let name = path.file_name().map(|n| n.to_string_lossy().to_string()).filter(|_| !path.is_dir());
            let Some(name) = name else {
                let e = std::io::Error::new(std::io::ErrorKind::IsADirectory, "--json needs a file name, not a directory");
                return Err(cablespace::Error::Output { path: path.clone(), source: e }.into());
            };
            let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
            Some((OutputDir::prepare(dir)?, name))
        }
        None => None,
    };
    let engine = select_engine_for(args.backend, args.adapter.as_deref(), quiet)?;
    let gpu = match &engine {
        Engine::Gpu(g) => Some(g.as_ref()),
        Engine::Cpu => None,
    };
    let bar = progress_bar(quiet, "bench");
    let report = cablespace::bench::run(&args.sizes, args.repeat as usize, gpu, &bar)?;
    bar.finish_and_clear();
    let mut t = String::new();
    writeln!(t, "CPU: {}", report.cpu)?;
    writeln!(t, "GPU: {}", report.gpu.as_deref().unwrap_or("none"))?;
    writeln!(t, "best of {} runs; 7 load cases per grid point\n", report.repeats)?;
    t.push_str(&report.to_markdown());
    if let Some(last) = report.sizes.last() {
        let fastest = last.measurements.iter().map(|m| m.points_per_second).fold(0.0, f64::max);
        let per_solve = 1.0 / (fastest * 7.0);
        writeln!(
            t,
            "\nlargest grid: fastest backend {:.3e} points/s = {:.2e} s per tension solve (one pose, one load case), {:.0}× faster than the paper's 0.39 ms",
            fastest,
            per_solve,
            cablespace::bench::PAPER_SOLVE_S / per_solve
        )?;
    }
    // The table first: a failing JSON write must not lose the measurements.
    emit(&t)?;
    if let Some((dir, name)) = out {
        dir.write(&name, (serde_json::to_string_pretty(&report)? + "\n").as_bytes())?;
        dir.commit(None)?;
    }
    Ok(())
}

fn info(args: &InfoArgs) -> Result<()> {
    let adapters = gpu::list_adapters();
    if args.json {
        let report = serde_json::json!({
            "cablespace_version": env!("CARGO_PKG_VERSION"),
            "cpu_backend": cpu::describe(),
            "gpu_adapters": adapters,
        });
        return emit(&(serde_json::to_string_pretty(&report)? + "\n"));
    }
    let mut t = String::new();
    writeln!(t, "cablespace {}", env!("CARGO_PKG_VERSION"))?;
    writeln!(t, "CPU backend: {}", cpu::describe())?;
    if adapters.is_empty() {
        writeln!(t, "GPU adapters: none found; {}", gpu::INSTALL_HINT)?;
    } else {
        writeln!(t, "GPU adapters (best first; --backend auto uses the first, --adapter NAME picks another):")?;
    }
    for (i, a) in adapters.iter().enumerate() {
        writeln!(t, "  {}. {}", i + 1, a.describe())?;
        writeln!(
            t,
            "     max storage binding {}, max buffer {}, {} workgroups per dimension, {} invocations per workgroup, f64 in shaders: {}, timestamp queries: {}",
            Bytes(a.max_storage_buffer_binding_size),
            Bytes(a.max_buffer_size),
            a.max_compute_workgroups_per_dimension,
            a.max_compute_invocations_per_workgroup,
            if a.shader_f64 { "yes" } else { "no" },
            if a.timestamp_query { "yes" } else { "no" },
        )?;
    }
    writeln!(t, "WGPU_BACKEND (e.g. vulkan, gl) restricts the backends searched.")?;
    emit(&t)
}

/// One line describing the robot.
pub fn describe_robot(rig: &Rig, robot: &Robot, motion: &Motion) -> String {
    format!("{}, a = {} m/s², g = {} m/s²", describe_rig(rig, robot), motion.acceleration, robot.gravity)
}

/// The rig, mass and tension limits (no motion requirement).
pub fn describe_rig(rig: &Rig, robot: &Robot) -> String {
    let rig = match rig {
        Rig::Square { mast_height, mast_spacing } => format!("square rig H = {mast_height} m, B = {mast_spacing} m"),
        Rig::Pulleys(_) => {
            let p: Vec<String> = robot.pulleys.iter().map(|b| format!("({}, {}, {})", b.x, b.y, b.z)).collect();
            format!("pulleys {}", p.join(" "))
        }
    };
    format!("{rig}, m = {} kg, t = [{}, {}] N", robot.mass, robot.tension_min, robot.tension_max)
}

/// Whether the scenario's rig, motion and grid bounds are the paper's Table 1
/// (any spacing), so that the paper's figures apply.
fn is_table1(s: &Scenario) -> bool {
    let g = &s.grid_spec;
    let default_bounds = g.x.is_none() && g.y.is_none() && g.z.is_none();
    default_bounds && config::load(Source::Default, &[]).is_ok_and(|t| t.robot == s.robot && t.motion == s.motion)
}

/// The configured acceleration set in words.
fn describe_set(m: &Motion) -> String {
    let mut parts = Vec::new();
    if let Some(b) = m.set.half_box {
        parts.push(format!("box ±{} × ±{} × ±{} m/s²", b.x, b.y, b.z));
    }
    match m.set.listed.len() {
        0 => {}
        1 => parts.push("1 listed acceleration".to_string()),
        n => parts.push(format!("{n} listed accelerations")),
    }
    let (all, tested) = (m.set.points().len(), m.set.hull_points().len());
    let tested = if tested < all { format!(" ({tested} of the {all} points tested: the rest lie inside their convex hull)") } else { String::new() };
    parts.join(" and ") + &tested
}

fn summary_text(s: &Scenario, summary: &Summary) -> String {
    let g = &summary.grid;
    let c = &summary.counts;
    let mut t = String::new();
    let _ = writeln!(t, "robot: {}", describe_robot(&s.rig, &s.robot, &s.motion));
    let _ = writeln!(
        t,
        "grid: {} × {} × {} = {} nodes at {} m spacing; backend {}",
        g.nx,
        g.ny,
        g.nz,
        g.nx * g.ny * g.nz,
        g.spacing_m,
        summary.backend
    );
    let _ = writeln!(t, "static workspace:  {:>10} nodes  {:>12.1} m³", c.static_, summary.volume_m3.static_);
    let _ = writeln!(t, "dynamic workspace: {:>10} nodes  {:>12.1} m³", c.dynamic, summary.volume_m3.dynamic);
    let paper = if is_table1(s) { "  (paper, Table 1: 81.4 %)" } else { "" };
    let _ = match summary.dynamic_static_ratio {
        Some(r) => writeln!(t, "dynamic / static:  {:.2} %{paper}", 100.0 * r),
        None => writeln!(t, "dynamic / static:  undefined (the static workspace is empty)"),
    };
    let per_case: Vec<String> =
        LoadCase::DYNAMIC.iter().map(|&case| format!("{} {}", case.label(), c.case(case))).collect();
    let _ = writeln!(t, "per load case:     {}", per_case.join(", "));
    let share = |n: u64| if c.static_ > 0 { format!("{:.2} % of static", 100.0 * n as f64 / c.static_ as f64) } else { "-".into() };
    if let (Some(n), Some(v)) = (c.isotropic, summary.volume_m3.isotropic) {
        let _ = writeln!(
            t,
            "isotropic (|Ẍ| = {} m/s² in every direction): {n} nodes  {v:.1} m³  ({}; {} nodes of the six-axis workspace fail some other direction)",
            s.motion.acceleration,
            share(n),
            c.dynamic.saturating_sub(n)
        );
    }
    if let (Some(n), Some(v)) = (c.set, summary.volume_m3.set) {
        let _ = writeln!(t, "acceleration set ({}): {n} nodes  {v:.1} m³  ({})", describe_set(&s.motion), share(n));
    }
    if let Some(cap) = &summary.capability {
        let top: Vec<String> = cap.limits.iter().take(2).map(|l| format!("{} ({} nodes)", l.cables, l.nodes)).collect();
        let _ = writeln!(
            t,
            "capability a_max: median {} m/s² over the static workspace, largest {:.3} m/s² at ({:.2}, {:.2}, {:.2}); most common limits: {}",
            cap.median_a_m_s2.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into()),
            cap.max_a_m_s2,
            cap.max_at_m[0],
            cap.max_at_m[1],
            cap.max_at_m[2],
            top.join("; ")
        );
    }
    if let Some(w) = &summary.winch {
        let torque = w.max_torque_nm.map(|q| format!(", {q:.1} N·m on a {} m drum", w.drum_radius_m.unwrap_or(0.0))).unwrap_or_default();
        let _ = writeln!(
            t,
            "winch sizing: {:.1} N at most{torque}, {}; median {:.1} N, 95th percentile {:.1} N ({}; {} nodes)",
            w.max_tension_n,
            if w.nodes_at_max > 1 {
                let limit = if (w.max_tension_n - s.robot.tension_max).abs() < 1e-3 { " (t_max, which bounds the workspace there)" } else { "" };
                format!("needed at {} nodes{limit}", w.nodes_at_max)
            } else {
                format!("at ({:.2}, {:.2}, {:.2})", w.max_at_m[0], w.max_at_m[1], w.max_at_m[2])
            },
            w.median_tension_n,
            w.p95_tension_n,
            w.load_cases,
            w.nodes
        );
    }
    let _ = writeln!(
        t,
        "evaluated in {:.3} s ({:.3e} grid points/s, 7 load cases each{})",
        summary.elapsed_s,
        summary.points_per_second,
        if c.isotropic.is_some() || c.set.is_some() || summary.capability.is_some() || summary.winch.is_some() {
            ", with the maps asked for"
        } else {
            ""
        }
    );
    t
}

#[derive(serde::Serialize)]
struct CaseReport {
    case: &'static str,
    acceleration_m_s2: [f64; 3],
    required_force_n: [f64; 3],
    feasible: bool,
    lambda_interval: Option<[f64; 2]>,
    min_norm_tensions_n: Option<[f64; 4]>,
    margin_n: Option<f64>,
    /// margin / m: the acceleration the pose can add in every direction.
    margin_acceleration_m_s2: Option<f64>,
}

#[derive(serde::Serialize)]
struct PoseReport {
    position_m: [f64; 3],
    cable_lengths_m: [f64; 4],
    degenerate: Option<String>,
    cases: Vec<CaseReport>,
    /// a_max: the acceleration the pose sustains in every direction, m/s².
    capability_m_s2: Option<f64>,
    /// The cables at a limit where a_max is reached.
    limiting_cables: Option<String>,
    /// Whether the pose is in the isotropic dynamic workspace at a.
    isotropic: Option<bool>,
    /// The direction of Ẍ in which a_max is reached (unit vector).
    weakest_direction: Option<[f64; 3]>,
}

fn tensions(args: &TensionsArgs) -> Result<()> {
    // A single pose needs no grid: validate only the rig and the motion.
    let (rig, robot, motion) = config::load_rig(args.scenario.source(), &args.scenario.set)?;
    let x = args.at;
    let lengths = physics::structure::cable_lengths(&physics::structure::cable_vectors(&robot.pulleys.map(V3::from), x.into()));
    if lengths.iter().any(|l| !l.is_finite()) {
        return Err(cablespace::Error::Invalid(format!(
            "--at {},{},{} is too far from the rig for its cable lengths to be represented",
            x.x, x.y, x.z
        ))
        .into());
    }
    let structure = physics::StructureMatrix::at(&robot.pulleys, x);
    let zonotope = structure.map(|j| Zonotope::new(&j, robot.tension_min, robot.tension_max));
    let mut degenerate = None;
    let cases = LoadCase::ALL
        .iter()
        .map(|&case| {
            let acc = case.acceleration(motion.acceleration);
            let force = physics::required_force(&robot, acc);
            let margin = zonotope.map(|z| z.margin(force.into())).filter(|m| m.is_finite());
            let (feasible, interval, t) = match physics::solve(&robot, x, acc) {
                Ok(sol) => (
                    sol.is_feasible(),
                    Some([sol.interval.lower, sol.interval.upper]),
                    sol.min_norm_tensions(),
                ),
                Err(d) => {
                    degenerate = Some(match d {
                        Degenerate::AtPulley(i) => format!("the platform is at pulley {}", i + 1),
                        Degenerate::RankDeficient => "rank J < 3 (all cables in one plane through the platform)".into(),
                    });
                    (false, None, None)
                }
            };
            CaseReport {
                case: case.label(),
                acceleration_m_s2: acc.to_array(),
                required_force_n: force.to_array(),
                feasible,
                lambda_interval: interval,
                min_norm_tensions_n: t,
                margin_n: margin,
                margin_acceleration_m_s2: margin.map(|m| m / robot.mass),
            }
        })
        .collect::<Vec<_>>();
    let capability = zonotope
        .map(|z| z.capability(physics::required_force(&robot, DVec3::ZERO).into()))
        .filter(|c| c.margin.is_finite());
    let report = PoseReport {
        position_m: x.to_array(),
        cable_lengths_m: lengths,
        degenerate,
        cases,
        capability_m_s2: capability.map(|c| c.margin / robot.mass),
        limiting_cables: capability.map(|c| physics::capability::LimitCode(c.code as u8).describe()),
        isotropic: capability.map(|c| c.margin >= robot.mass * motion.acceleration),
        weakest_direction: zonotope.and_then(|z| {
            let (_, slab, upper) = z.binding_slab(physics::required_force(&robot, DVec3::ZERO).into())?;
            let n = DVec3::from(slab.unit_normal()) * if upper { 1.0 } else { -1.0 };
            Some(n.to_array())
        }),
    };
    if args.json {
        return emit(&(serde_json::to_string_pretty(&report)? + "\n"));
    }
    let mut t = String::new();
    writeln!(t, "robot: {}", describe_robot(&rig, &robot, &motion))?;
    writeln!(t, "pose X = ({}, {}, {}) m", x.x, x.y, x.z)?;
    let cables: Vec<String> = lengths.iter().enumerate().map(|(i, l)| format!("L{} = {l:.4} m", i + 1)).collect();
    writeln!(t, "cable lengths: {}", cables.join(", "))?;
    if let Some(d) = &report.degenerate {
        writeln!(t, "degenerate pose: {d}; infeasible for every load case")?;
        return emit(&t);
    }
    writeln!(
        t,
        "{:<7} {:<9} {:>12} {:>12} {:>9} {:>9} {:>9} {:>9} {:>10} {:>10}",
        "case", "feasible", "λ_l", "λ_u", "t1 N", "t2 N", "t3 N", "t4 N", "margin N", "a_add m/s²"
    )?;
    for c in &report.cases {
        let [lo, hi] = c.lambda_interval.unwrap_or([f64::NAN; 2]);
        let dash = || "-".to_string();
        let t4 = c.min_norm_tensions_n.map(|t| t.map(|v| format!("{v:.2}"))).unwrap_or_else(|| [dash(), dash(), dash(), dash()]);
        writeln!(
            t,
            "{:<7} {:<9} {:>12.5e} {:>12.5e} {:>9} {:>9} {:>9} {:>9} {:>10.3} {:>10.3}",
            c.case,
            if c.feasible { "yes" } else { "no" },
            lo,
            hi,
            t4[0],
            t4[1],
            t4[2],
            t4[3],
            c.margin_n.unwrap_or(f64::NAN),
            c.margin_acceleration_m_s2.unwrap_or(f64::NAN)
        )?;
    }
    if let Some(a) = report.capability_m_s2.filter(|a| *a < 0.0) {
        writeln!(
            t,
            "capability: the platform cannot hover here (a_max = {a:.3} m/s²: the static load lies {:.3} N outside the forces the cables can supply)",
            -a * robot.mass
        )?;
    } else if let (Some(a), Some(cables), Some(iso), Some(d)) = (report.capability_m_s2, &report.limiting_cables, report.isotropic, report.weakest_direction) {
        let verdict = if iso { "in" } else { "outside" };
        writeln!(
            t,
            "capability a_max = {a:.3} m/s² in every direction, reached along Ẍ ∥ ({:.3}, {:.3}, {:.3}) with {cables}: {verdict} the isotropic workspace for a = {} m/s²",
            d[0],
            d[1],
            d[2],
            motion.acceleration
        )?;
    }
    writeln!(t, "cables: 1 → pulley ({}), 2 → ({}), 3 → ({}), 4 → ({})", pulley(&robot, 0), pulley(&robot, 1), pulley(&robot, 2), pulley(&robot, 3))?;
    writeln!(
        t,
        "tensions: minimum 2-norm distribution (λ* = clamp(0, λ_l, λ_u)); margin: hyperplane-shifting capacity margin \
         (negative when infeasible); a_add = margin / m, the acceleration the pose can add in every direction"
    )?;
    emit(&t)
}

fn pulley(robot: &Robot, i: usize) -> String {
    let b = robot.pulleys[i];
    format!("{}, {}, {}", b.x, b.y, b.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 1024, ..ProptestConfig::default() })]

        /// Any command line parses or is a clap error (exit 2); none panics.
        #[test]
        fn any_command_line_parses_or_is_an_error(args in prop::collection::vec(prop::sample::select(vec![
            "run", "volume", "tensions", "config", "info", "bench", "batch", "merge", "sections", "footprint-sweep",
            "--set", "robot.mass=2", "grid.spacing=nan", "=", "--at", "1,2,3", "-1,2", "--backend", "gpu", "cpu",
            "--format", "npy,vti", "nrrd,stl", "--heights", "1:15:0.5", "15:1", "--shard", "0/2", "3/2", "--out",
            "x", "--margin", "-q", "--repeat", "0", "--sizes", "1e5,abc", "--json", "--adapter", "", "\u{0}", "--",
        ]), 0..8)) {
            let mut argv = vec!["cablespace"];
            argv.extend(args.iter().copied());
            let _ = Cli::try_parse_from(argv);
        }
    }
}
