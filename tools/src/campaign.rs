//! `idcfd campaign` and `idcfd merge`: many seeds of one scenario, on several threads, sharded
//! across a cluster's job array, merged back byte for byte.
//!
//! Invariants: every run is single-threaded and a function of (scenario, seed) alone; results are
//! written in seed order; so the output does not depend on `--jobs`, and the shards of a range,
//! merged, are byte-identical to the range run in one piece. Seed s of the range A..B goes to
//! shard (s − A) mod N. Every file records the scenario's hash, the engine version (with its
//! commit) and the full seed range, which `merge` checks.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context as _, Result, bail};
use clap::Args;
use engine::{Fingerprint, NoRecorder};
use models::{Built, Scenario};
use serde_json::{Value, json};

use crate::exit::BadInput;
use record::RunRecord;

pub(crate) mod aggregate;
pub mod record;

/// Arguments of `idcfd campaign`.
#[derive(Debug, Args)]
pub struct CampaignArgs {
    /// Scenario file (RON).
    pub scenario: PathBuf,
    /// Seeds "A..B", both included.
    #[arg(long, value_parser = parse_range)]
    pub seeds: (u64, u64),
    /// Worker threads (each run is single-threaded; the output does not depend on this).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// "I/N": run shard I of N (0-based); "auto": from SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<ShardArg>,
    /// JSON output (per-seed summaries and an aggregate).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write one CSV line per seed.
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// Arguments of `idcfd merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard files of one campaign.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The merged JSON output.
    #[arg(long)]
    pub out: PathBuf,
}

/// A shard request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardArg {
    /// Shard `index` of `count`.
    Fixed {
        /// 0-based shard number, below `count`.
        index: u64,
        /// Number of shards the seed range is cut into.
        count: u64,
    },
    /// From the SLURM array environment.
    Auto,
}

pub(crate) fn parse_range(s: &str) -> Result<(u64, u64), String> {
    let (a, b) = s.split_once("..").ok_or_else(|| format!("`{s}`: expected A..B"))?;
    let a: u64 = a.trim().parse().map_err(|e| format!("`{a}`: {e}"))?;
    let b: u64 = b.trim_start_matches('=').trim().parse().map_err(|e| format!("`{b}`: {e}"))?;
    if b < a {
        return Err(format!("`{s}`: the range is empty"));
    }
    Ok((a, b))
}

fn parse_shard(s: &str) -> Result<ShardArg, String> {
    if s == "auto" {
        return Ok(ShardArg::Auto);
    }
    let (i, n) = s.split_once('/').ok_or_else(|| format!("`{s}`: expected I/N or auto"))?;
    let index: u64 = i.parse().map_err(|e| format!("`{i}`: {e}"))?;
    let count: u64 = n.parse().map_err(|e| format!("`{n}`: {e}"))?;
    if count == 0 || index >= count {
        return Err(format!("`{s}`: need 0 ≤ I < N"));
    }
    Ok(ShardArg::Fixed { index, count })
}

fn resolve_shard(s: Option<ShardArg>) -> Result<(u64, u64)> {
    match s {
        None => Ok((0, 1)),
        Some(ShardArg::Fixed { index, count }) => Ok((index, count)),
        Some(ShardArg::Auto) => {
            let var = |k: &str| -> Result<u64> {
                std::env::var(k)
                    .with_context(|| format!("--shard auto needs {k}"))?
                    .parse()
                    .with_context(|| format!("{k} is not a whole number"))
            };
            let (index, count) = (var("SLURM_ARRAY_TASK_ID")?, var("SLURM_ARRAY_TASK_COUNT")?);
            if count == 0 || index >= count {
                bail!("SLURM_ARRAY_TASK_ID = {index} is not below SLURM_ARRAY_TASK_COUNT = {count}");
            }
            Ok((index, count))
        }
    }
}

/// A campaign file: what was run, the aggregate over `runs` (read through [`RunRecord`], so a
/// summary without a field the aggregate needs is an error), and the runs themselves.
fn document(
    scenario: &str,
    hash: &str,
    seeds: (u64, u64),
    shard: (u64, u64),
    runs: Vec<Value>,
) -> Result<Value> {
    let aggregate = aggregate::aggregate(&record::records(&runs)?);
    Ok(json!({
        "scenario": scenario,
        "scenario_hash": hash,
        "engine_version": crate::VERSION,
        "seeds": [seeds.0, seeds.1],
        "shard": { "index": shard.0, "count": shard.1 },
        "aggregate": aggregate,
        "runs": runs,
    }))
}

/// Writes a campaign file: pretty JSON and a final newline.
fn write_json(path: &Path, v: &Value) -> Result<()> {
    let mut text = serde_json::to_string_pretty(v).context("serialising the campaign")?;
    text.push('\n');
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// One run's summary as a JSON value (the deterministic part only: no wall-clock figures).
pub fn run_one(scenario: &Scenario, seed: u64) -> Result<Value> {
    let mut built = Built::new(scenario, seed)?;
    let end = built.end();
    built.sim.run_until(end, &mut NoRecorder).with_context(|| format!("seed {seed}"))?;
    serde_json::to_value(built.summary()).context("summary")
}

/// A CSV column: its header and how a run fills its cell.
type CsvColumn = (&'static str, fn(&RunRecord) -> String);

/// The CSV's columns: each header beside the cell it heads, so the two cannot drift apart.
const CSV_COLUMNS: [CsvColumn; 6] = [
    ("seed", |r| r.seed.to_string()),
    ("events", |r| r.events.to_string()),
    ("fingerprint", |r| r.fingerprint.clone()),
    ("vehicles_lost", |r| r.vehicles_lost().to_string()),
    ("spacing_error_rms_m", |r| cell(r.formation.as_ref().and_then(|f| f.spacing_error_rms_m))),
    ("min_separation_m", |r| cell(r.formation.as_ref().and_then(|f| f.min_separation_m))),
];

/// A number, or an empty cell for null.
fn cell(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| x.to_string())
}

/// The per-seed CSV: a header line, then one line per run.
fn csv(runs: &[RunRecord]) -> String {
    let line = |cells: Vec<String>| cells.join(",") + "\n";
    let mut text = line(CSV_COLUMNS.iter().map(|(name, _)| (*name).to_owned()).collect());
    for r in runs {
        text.push_str(&line(CSV_COLUMNS.iter().map(|(_, cell)| cell(r)).collect()));
    }
    text
}

/// `idcfd campaign`.
pub fn campaign(a: &CampaignArgs, err: &mut dyn Write) -> Result<()> {
    let (name, scenario) = crate::run::load(Some(&a.scenario))?;
    let text = std::fs::read(&a.scenario).with_context(|| format!("reading {name}"))?;
    let hash = Fingerprint::initial().chain(&text).to_string();
    let (index, count) = resolve_shard(a.shard)?;
    let seeds: Vec<u64> = (a.seeds.0..=a.seeds.1).filter(|s| (s - a.seeds.0) % count == index).collect();
    let runs = run_seeds(&scenario, &seeds, a.jobs)?;
    if let Some(path) = &a.csv {
        let text = csv(&record::records(&runs)?);
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    let doc = document(&scenario.name, &hash, a.seeds, (index, count), runs)?;
    writeln!(
        err,
        "campaign {}: {} seeds of {}..{} (shard {index}/{count})",
        scenario.name,
        seeds.len(),
        a.seeds.0,
        a.seeds.1
    )?;
    write_json(&a.out, &doc)
}

/// Runs `seeds` of `scenario` on `jobs` threads, with a progress bar on stderr: the summaries in
/// seed order.
pub fn run_seeds(scenario: &Scenario, seeds: &[u64], jobs: usize) -> Result<Vec<Value>> {
    let jobs = jobs.clamp(1, 256);
    let results: Vec<Mutex<Option<Result<Value>>>> = seeds.iter().map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(seeds.len() as u64),
        indicatif::ProgressDrawTarget::stderr(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} seeds, {elapsed} elapsed, eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&seed) = seeds.get(i) else { break };
                    let r = run_one(scenario, seed);
                    if let Ok(mut slot) = results[i].lock() {
                        *slot = Some(r);
                    }
                    bar.inc(1);
                }
            });
        }
    });
    bar.finish_and_clear();
    let mut runs = Vec::with_capacity(seeds.len());
    for (seed, slot) in seeds.iter().zip(results) {
        match slot.into_inner().ok().flatten() {
            Some(Ok(v)) => runs.push(v),
            Some(Err(e)) => return Err(e.context(format!("campaign seed {seed}"))),
            None => bail!("seed {seed} produced no result"),
        }
    }
    Ok(runs)
}

/// `idcfd merge`.
pub fn merge(a: &MergeArgs) -> Result<()> {
    let mut parts = Vec::new();
    for p in &a.parts {
        let text =
            std::fs::read_to_string(p).map_err(|e| BadInput(format!("{}: cannot read: {e}", p.display())))?;
        let v: Value = serde_json::from_str(&text).map_err(|e| {
            BadInput(format!("{}:{}:{}: not a campaign file: {e}", p.display(), e.line(), e.column()))
        })?;
        parts.push((p.display().to_string(), v));
    }
    let (first_name, first) = &parts[0];
    let same = |key: &str| -> Result<()> {
        for (name, v) in &parts {
            if v[key] != first[key] {
                return Err(BadInput(format!(
                    "{name}: {key} {} differs from {first_name}'s {}",
                    v[key], first[key]
                ))
                .into());
            }
        }
        Ok(())
    };
    for key in ["scenario", "scenario_hash", "engine_version", "seeds"] {
        same(key)?;
    }
    let count =
        first["shard"]["count"].as_u64().ok_or_else(|| BadInput(format!("{first_name}: no shard count")))?;
    let mut seen = vec![Vec::new(); count as usize];
    for (name, v) in &parts {
        let (i, n) = (v["shard"]["index"].as_u64(), v["shard"]["count"].as_u64());
        match (i, n) {
            (Some(i), Some(n)) if n == count && i < count => seen[i as usize].push(name.clone()),
            _ => {
                return Err(
                    BadInput(format!("{name}: shard {:?} of {:?}, expected one of {count}", i, n)).into()
                );
            }
        }
    }
    let missing: Vec<String> =
        (0..count).filter(|i| seen[*i as usize].is_empty()).map(|i| i.to_string()).collect();
    if !missing.is_empty() {
        return Err(BadInput(format!("missing shard(s) {} of {count}", missing.join(", "))).into());
    }
    if let Some((i, names)) = seen.iter().enumerate().find(|(_, n)| n.len() > 1) {
        return Err(BadInput(format!("shard {i} given twice: {}", names.join(", "))).into());
    }
    let mut runs: Vec<Value> =
        parts.iter().flat_map(|(_, v)| v["runs"].as_array().cloned().unwrap_or_default()).collect();
    runs.sort_by_key(|r| r["seed"].as_u64());
    let (a0, b0) = (first["seeds"][0].as_u64().unwrap_or(0), first["seeds"][1].as_u64().unwrap_or(0));
    let got: Vec<u64> = runs.iter().filter_map(|r| r["seed"].as_u64()).collect();
    let want: Vec<u64> = (a0..=b0).collect();
    if got != want {
        let missing: Vec<String> =
            want.iter().filter(|s| !got.contains(s)).map(u64::to_string).take(10).collect();
        return Err(BadInput(format!(
            "the shards do not cover seeds {a0}..{b0} once each (missing: {})",
            missing.join(", ")
        ))
        .into());
    }
    let doc = document(
        first["scenario"].as_str().unwrap_or(""),
        first["scenario_hash"].as_str().unwrap_or(""),
        (a0, b0),
        (0, 1),
        runs,
    )
    .map_err(|e| BadInput(format!("{e:#}")))?;
    write_json(&a.out, &doc)
}
