//! `tools`: the `idcfd` command line. The only crate (with `tests`) that touches files, the
//! clock and the terminal. Main entry: [`main_with`], which runs one command line and returns
//! its exit code, so tests can drive the binary's logic in-process.
//!
//! Commands: `run`, `check`, `path`, `where`, `campaign`, `sweep`, `merge`, `calibrate`, `replay`, `diff`, `plot`,
//! `game`, `paired`, `bench phold`, `bench airship`, `bench check`, `bench trace`, `bench game`. Errors are `anyhow` values here; [`exit::code_of`]
//! maps them to the exit codes of DESIGN.md.

pub mod bench;
pub mod calibrate;
pub mod campaign;
pub mod clock;
pub mod exit;
pub mod game;
pub mod library;
pub mod locate;
pub mod paired;
pub mod palette;
pub mod path;
pub mod plot;
pub mod plot_summary;
pub mod run;
pub mod stats;
pub mod sweep;
pub mod trace;

use std::ffi::OsString;
use std::io::Write;

use clap::{Parser, Subcommand};

/// `idcfd --version`: the crate version and the commit it was built from.
pub const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), " (commit ", env!("IDCFD_GIT_COMMIT"), ")");

/// The built-in default scenario of a bare `idcfd run`.
pub const DEFAULT_SCENARIO: (&str, &str) = ("<built-in case_b>", include_str!("../../scenarios/case_b.ron"));

#[derive(Debug, Parser)]
#[command(name = "idcfd", version = VERSION, about = "Deterministic co-simulation of cooperating airship formations (I-DCFD).")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Arguments of `idcfd replay`.
#[derive(Debug, clap::Args)]
struct ReplayArgs {
    /// A trace written by `idcfd run --trace`.
    trace: std::path::PathBuf,
    /// Replay a trace recorded by another engine version.
    #[arg(long)]
    force: bool,
}

/// Arguments of `idcfd diff`.
#[derive(Debug, clap::Args)]
struct DiffArgs {
    /// First trace.
    a: std::path::PathBuf,
    /// Second trace.
    b: std::path::PathBuf,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scenario (the built-in default when none is given) and print a summary.
    Run(run::RunArgs),
    /// Validate a scenario file without running it.
    Check(run::CheckArgs),
    /// Plan a PH path through poses, optionally around threats.
    Path(path::PathArgs),
    /// Where the references and vehicles of a scenario are at one time: pose, leg, slots.
    Where(locate::WhereArgs),
    /// Run many seeds of a scenario (threads, shards), per-seed summaries and an aggregate.
    Campaign(campaign::CampaignArgs),
    /// Run a campaign in every cell of a grid of scenario values.
    Sweep(sweep::SweepArgs),
    /// Merge the shard files of one campaign or sweep, checking that they are complete.
    Merge(campaign::MergeArgs),
    /// The DAFD threshold from fault-free runs of a scenario.
    Calibrate(calibrate::CalibrateArgs),
    /// Re-simulate a trace from its embedded scenario and seed, and compare event by event.
    Replay(ReplayArgs),
    /// The first divergent event of two traces.
    Diff(DiffArgs),
    /// Figures (SVG and PNG) from a trace, a sweep or a campaign file.
    Plot(plot::PlotArgs),
    /// Play the mission game of a scenario (built-in case A) under a policy, or compare two.
    Game(game::GameArgs),
    /// A sweep's mission outcomes compared between cells, paired by seed, with 95 % intervals.
    Paired(paired::PairedArgs),
    /// Benchmarks that print `key=value` figures.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
}

/// Runs one `idcfd` command line, writing to `out` and `err`; returns the exit code.
pub fn main_with<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    main_registered(args, out, err, &models::detect::api::Registry::new())
}

/// [`main_with`] with user detectors: `run`, `campaign` and `sweep` accept scenarios whose
/// `detection.custom` names those in `registry` ([`library`]).
pub fn main_registered<I, T>(
    args: I,
    out: &mut dyn Write,
    err: &mut dyn Write,
    registry: &models::detect::api::Registry,
) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let text = e.render().ansi().to_string();
            return if e.use_stderr() {
                let _ = write!(err, "{text}");
                exit::USAGE
            } else {
                let _ = write!(out, "{text}");
                exit::OK
            };
        }
    };
    let result = match cli.command {
        Command::Run(mut a) => {
            a.registry = registry.clone();
            run::run(&a, out, err)
        }
        Command::Check(a) => run::check(&a, out),
        Command::Path(a) => path::path(&a, out),
        Command::Where(a) => locate::locate(&a, out),
        Command::Campaign(mut a) => {
            a.registry = registry.clone();
            campaign::campaign(&a, err)
        }
        Command::Sweep(mut a) => {
            a.registry = registry.clone();
            sweep::sweep(&a, err)
        }
        Command::Merge(a) => sweep::merge(&a),
        Command::Calibrate(a) => calibrate::calibrate(&a, out),
        Command::Replay(a) => trace::replay(&a.trace, a.force).and_then(|r| Ok(writeln!(out, "{r}")?)),
        Command::Diff(a) => trace::diff(&a.a, &a.b).and_then(|r| Ok(writeln!(out, "{r}")?)),
        Command::Plot(a) => plot::plot(&a).and_then(|files| {
            for f in files {
                writeln!(out, "wrote {}", f.display())?;
            }
            Ok(())
        }),
        Command::Game(a) => game::game(&a, out),
        Command::Paired(a) => paired::paired(&a, out),
        Command::Bench(b) => bench::bench(&b, out, err),
    };
    match result {
        Ok(()) => exit::OK,
        Err(e) => {
            let _ = writeln!(err, "error: {e:#}");
            exit::code_of(&e)
        }
    }
}
