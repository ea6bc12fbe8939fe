//! `idcfd campaign` and `idcfd merge`: many seeds of one scenario, on several threads, sharded
//! across a cluster's job array, merged back byte for byte.
//!
//! Invariants: every run is single-threaded and a function of (scenario, seed) alone; results are
//! written in seed order; so the output does not depend on `--jobs`, and the shards of a range,
//! merged, are byte-identical to the range run in one piece. Seed s of the range A..B goes to
//! shard (s − A) mod N. Every file records the scenario's hash, the engine version (with its
//! commit) and the full seed range, which `merge` checks. Each run is also appended to a journal
//! beside the output as it ends (`journal`), so a killed campaign resumes where it stopped.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context as _, Result, bail};
use clap::Args;
use engine::{Fingerprint, NoRecorder};
use models::{Built, Scenario};
use serde_json::{Value, json};

use crate::clock::Stopwatch;
use crate::exit::BadInput;
use journal::{Identity, Journal};
use record::RunRecord;
pub use shard::ShardArg;

pub(crate) mod aggregate;
pub mod by_detector;
pub mod journal;
pub mod judge;
pub mod record;
pub mod shard;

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
    /// Which shard of the seed range to run.
    #[command(flatten)]
    pub shards: shard::ShardArgs,
    /// JSON output (per-seed summaries and an aggregate).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write one CSV line per seed.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Finish an interrupted campaign: keep the runs in OUT.runs.jsonl and run only the others.
    #[arg(long)]
    pub resume: bool,
    /// The user detectors the scenario may name ([`crate::library`]).
    #[arg(skip)]
    pub registry: models::detect::api::Registry,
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
    /// Also write the merged CSV (one line per seed, as `campaign --csv` writes it).
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// Reads a seed range "A..B" (both included, A ≤ B).
pub fn parse_range(s: &str) -> Result<(u64, u64), String> {
    let (a, b) = s.split_once("..").ok_or_else(|| format!("`{s}`: expected A..B"))?;
    let a: u64 = a.trim().parse().map_err(|e| format!("`{a}`: {e}"))?;
    let b: u64 = b.trim_start_matches('=').trim().parse().map_err(|e| format!("`{b}`: {e}"))?;
    if b < a {
        return Err(format!("`{s}`: the range is empty"));
    }
    Ok((a, b))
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
pub(crate) fn write_json(path: &Path, v: &Value) -> Result<()> {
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
const CSV_COLUMNS: [CsvColumn; 7] = [
    ("seed", |r| r.seed.to_string()),
    ("events", |r| r.events.to_string()),
    ("fingerprint", |r| r.fingerprint.clone()),
    ("vehicles_lost", |r| r.vehicles_lost().to_string()),
    ("spacing_error_rms_m", |r| cell(r.formation.as_ref().and_then(|f| f.spacing_error_rms_m))),
    ("min_separation_m", |r| cell(r.formation.as_ref().and_then(|f| f.min_separation_m))),
    ("collisions", |r| r.collisions.len().to_string()),
];

/// A number, or an empty cell for null.
fn cell(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| x.to_string())
}

/// The per-seed CSV: a header line, then one line per run.
pub(crate) fn csv(runs: &[RunRecord]) -> String {
    let line = |cells: Vec<String>| cells.join(",") + "\n";
    let mut text = line(CSV_COLUMNS.iter().map(|(name, _)| (*name).to_owned()).collect());
    for r in runs {
        text.push_str(&line(CSV_COLUMNS.iter().map(|(_, cell)| cell(r)).collect()));
    }
    text
}

/// `idcfd campaign`.
pub fn campaign(a: &CampaignArgs, err: &mut dyn Write) -> Result<()> {
    campaign_doc(a, err).map(|_| ())
}

/// [`campaign`], returning the document it wrote (the runs and the aggregate).
pub fn campaign_doc(a: &CampaignArgs, err: &mut dyn Write) -> Result<Value> {
    let clock = Stopwatch::start();
    let (name, _, scenario) = crate::run::load_registered(Some(&a.scenario), &a.registry)?;
    let text = std::fs::read(&a.scenario).with_context(|| format!("reading {name}"))?;
    let hash = Fingerprint::initial().chain(&text).to_string();
    let (index, count) = a.shards.resolve()?;
    let seeds: Vec<u64> = (a.seeds.0..=a.seeds.1).filter(|s| (s - a.seeds.0) % count == index).collect();
    let identity = Identity {
        scenario: scenario.name.clone(),
        scenario_hash: hash.clone(),
        engine_version: crate::VERSION.to_owned(),
        grid: None,
    };
    let wanted: Vec<(usize, u64)> = seeds.iter().map(|&s| (0, s)).collect();
    let (journal, mut done) = Journal::open(&a.out, a.resume, identity, &wanted)?;
    let resumed = done.len();
    let missing: Vec<u64> = seeds.iter().copied().filter(|&s| !done.contains_key(&(0, s))).collect();
    let new = run_seeds_each(&scenario, &missing, a.jobs, &|seed, run| journal.append(0, seed, run))?;
    done.extend(missing.into_iter().map(|s| (0, s)).zip(new));
    let runs: Vec<Value> = done.into_values().collect();
    if let Some(path) = &a.csv {
        let text = csv(&record::records(&runs)?);
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    let doc = document(&scenario.name, &hash, a.seeds, (index, count), runs)?;
    write_json(&a.out, &doc)?;
    // The journal goes only once the document is written: a kill before this point loses nothing.
    journal.remove()?;
    writeln!(
        err,
        "campaign {}: {} seeds of {}..{} (shard {index}/{count}), {resumed} of them from the journal, wall {:.1} s",
        scenario.name,
        seeds.len(),
        a.seeds.0,
        a.seeds.1,
        clock.seconds()
    )?;
    Ok(doc)
}

/// Runs `seeds` of `scenario` on `jobs` threads, with a progress bar on stderr: the summaries in
/// seed order.
pub fn run_seeds(scenario: &Scenario, seeds: &[u64], jobs: usize) -> Result<Vec<Value>> {
    run_seeds_each(scenario, seeds, jobs, &|_, _| Ok(()))
}

/// [`run_seeds`], calling `each(seed, summary)` on the worker thread as soon as a run ends (in the
/// order runs end). An error from `each` stops the workers taking new seeds and is returned; a
/// failed run is returned after the others have run, the first in seed order.
pub fn run_seeds_each(
    scenario: &Scenario,
    seeds: &[u64],
    jobs: usize,
    each: &(dyn Fn(u64, &Value) -> Result<()> + Sync),
) -> Result<Vec<Value>> {
    let jobs = jobs.clamp(1, 256);
    let results: Vec<Mutex<Option<Result<Value>>>> = seeds.iter().map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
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
                while !stop.load(Ordering::Relaxed) {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&seed) = seeds.get(i) else { break };
                    let r = run_one(scenario, seed).and_then(|v| match each(seed, &v) {
                        Ok(()) => Ok(v),
                        Err(e) => {
                            stop.store(true, Ordering::Relaxed);
                            Err(e)
                        }
                    });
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
    let mut unrun = None;
    for (seed, slot) in seeds.iter().zip(results) {
        match slot.into_inner().ok().flatten() {
            Some(Ok(v)) => runs.push(v),
            Some(Err(e)) => return Err(e.context(format!("campaign seed {seed}"))),
            // Seeds left when an error stopped the workers; that error is reported above.
            None => _ = unrun.get_or_insert(*seed),
        }
    }
    match unrun {
        Some(seed) => bail!("seed {seed} produced no result"),
        None => Ok(runs),
    }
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
    let shard_of = |name: &str, v: &Value| -> Result<(u64, u64)> {
        match (v["shard"]["index"].as_u64(), v["shard"]["count"].as_u64()) {
            (Some(i), Some(n)) if i < n => Ok((i, n)),
            (Some(i), Some(n)) => {
                Err(BadInput(format!("{name}: shard {i} of {n} is not below its count")).into())
            }
            _ => Err(BadInput(format!("{name}: no shard index and count (not a campaign file?)")).into()),
        }
    };
    let (_, count) = shard_of(first_name, first)?;
    let mut seen = vec![Vec::new(); count as usize];
    for (name, v) in &parts {
        let (i, n) = shard_of(name, v)?;
        if n != count {
            return Err(
                BadInput(format!("{name}: shard {i} of {n}, but {first_name} is one of {count}")).into()
            );
        }
        seen[i as usize].push(name.clone());
    }
    let missing: Vec<String> =
        (0..count).filter(|i| seen[*i as usize].is_empty()).map(|i| i.to_string()).collect();
    // A duplicate is named first: a part copied over another, or run with the wrong --shard, both
    // duplicates one shard and leaves another missing, and the duplicate is the cause.
    if let Some((i, names)) = seen.iter().enumerate().find(|(_, n)| n.len() > 1) {
        let also = match missing.is_empty() {
            true => String::new(),
            false => format!("; missing shard(s) {} of {count}", missing.join(", ")),
        };
        return Err(BadInput(format!(
            "shard {i} given twice: {} is a duplicate of {}{also}",
            names[1..].join(", "),
            names[0]
        ))
        .into());
    }
    if !missing.is_empty() {
        return Err(BadInput(format!("missing shard(s) {} of {count}", missing.join(", "))).into());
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
    if let Some(path) = &a.csv {
        let text = csv(&record::records(doc["runs"].as_array().map_or(&[][..], Vec::as_slice))?);
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    write_json(&a.out, &doc)
}
