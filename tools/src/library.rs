//! The library entry point: a program of its own builds simulations from scenario files, registers
//! its own detectors by name (a scenario's `detection.custom` then names them), and runs a run, a
//! campaign or a sweep, getting the summaries and aggregates `idcfd` prints, with the same
//! determinism (docs/writing-a-detector.md).
//!
//! Three steps:
//! 1. implement `models::detect::api::FaultDetector` (what it sees each sample, what it claims);
//! 2. [`Bench::register`] a factory under a name, which builds one instance per vehicle from the
//!    scenario's `params` and the detector's own random stream;
//! 3. [`Bench::run`], [`Bench::campaign`], [`Bench::sweep`], or the whole command line with
//!    [`Bench::main`] (`run`, `campaign`, `sweep` accept the registered names; `plot` and
//!    `merge` read their files as always).
//!
//! ```text
//!   your program ── Bench::register("CHI2", factory) ──▶ Registry
//!        │                                                  │ (validates detection.custom)
//!        └── Bench::campaign(file, seeds) ──▶ Scenario ─────┘──▶ Built (one CHI2 per vehicle,
//!                                             stream airship/{id}/detector/CHI2) ──▶ aggregate
//! ```

use std::path::{Path, PathBuf};

use anyhow::Result;
use models::Scenario;
use models::assemble::Built;
use models::detect::api::{FaultDetector, Registry, Setup};
use models::summary::RunSummary;
use serde_json::Value;

use crate::campaign::CampaignArgs;
use crate::campaign::shard::ShardArgs;
use crate::sweep::SweepArgs;

/// Scenarios, runs, campaigns and sweeps with user detectors registered.
#[derive(Debug, Default, Clone)]
pub struct Bench {
    registry: Registry,
}

impl Bench {
    /// No user detectors yet.
    pub fn new() -> Bench {
        Bench::default()
    }

    /// Registers `factory` under `name` (not one of `DAFD`, `DNFD`, `PROXIMITY`; each name
    /// once: a repeat panics, it is a bug of the program).
    pub fn register(
        &mut self,
        name: &'static str,
        factory: impl Fn(Setup<'_>) -> Box<dyn FaultDetector> + Send + Sync + 'static,
    ) -> &mut Bench {
        self.registry.register(name, factory);
        self
    }

    /// The registered detectors.
    pub fn registry(&self) -> &Registry {
        &self.registry
    }

    /// Reads and validates a scenario file; its `detection.custom` may name the registered
    /// detectors (an unknown name is a field-path error, exit code 3 through [`Bench::main`]).
    pub fn load(&self, path: impl AsRef<Path>) -> Result<Scenario> {
        let path = path.as_ref().to_path_buf();
        Ok(crate::run::load_registered(Some(&path), &self.registry)?.2)
    }

    /// Validates scenario text (`file` names it in errors), as [`Bench::load`] does a file.
    pub fn parse(&self, text: &str, file: &str) -> Result<Scenario> {
        Ok(Scenario::parse_with(text, file, &self.registry)?)
    }

    /// The simulation of `scenario` under master seed `seed`, wired and not yet run.
    pub fn build(&self, scenario: &Scenario, seed: u64) -> Result<Built> {
        Ok(Built::new(scenario, seed)?)
    }

    /// One run to the scenario's end: the deterministic summary (`idcfd run --json` without its
    /// wall-clock figures).
    pub fn run(&self, scenario: &Scenario, seed: u64) -> Result<RunSummary> {
        let mut built = self.build(scenario, seed)?;
        let end = built.end();
        built.sim.run_until(end, &mut engine::NoRecorder)?;
        Ok(built.summary())
    }

    /// `idcfd campaign FILE --seeds A..B --jobs J --out OUT`: writes OUT and returns its document
    /// (`runs` and `aggregate`, docs/aggregate.md); progress goes to stderr.
    pub fn campaign(
        &self,
        file: impl AsRef<Path>,
        seeds: (u64, u64),
        jobs: usize,
        out: &Path,
    ) -> Result<Value> {
        let a = CampaignArgs {
            scenario: file.as_ref().to_path_buf(),
            seeds,
            jobs,
            shards: ShardArgs { shard: None, shards: None },
            out: out.to_path_buf(),
            csv: None,
            resume: false,
            registry: self.registry.clone(),
        };
        crate::campaign::campaign_doc(&a, &mut std::io::stderr())
    }

    /// `idcfd sweep FILE --vary V... --seeds A..B --jobs J --out OUT`: writes OUT and returns its
    /// document (per cell its values and aggregate); progress goes to stderr.
    pub fn sweep(
        &self,
        file: impl AsRef<Path>,
        vary: &[&str],
        seeds: (u64, u64),
        jobs: usize,
        out: &Path,
    ) -> Result<Value> {
        let a = SweepArgs {
            scenario: PathBuf::from(file.as_ref()),
            vary: vary.iter().map(|v| (*v).to_owned()).collect(),
            seeds,
            jobs,
            shards: ShardArgs { shard: None, shards: None },
            out: out.to_path_buf(),
            csv: None,
            resume: false,
            registry: self.registry.clone(),
        };
        crate::sweep::sweep_doc(&a, &mut std::io::stderr())
    }

    /// The whole `idcfd` command line (`args` with the program's name first) with the
    /// registered detectors, on stdout and stderr; returns the exit code.
    pub fn main<I, T>(&self, args: I) -> i32
    where
        I: IntoIterator<Item = T>,
        T: Into<std::ffi::OsString> + Clone,
    {
        crate::main_registered(args, &mut std::io::stdout(), &mut std::io::stderr(), &self.registry)
    }
}
