//! `idcfd sweep`: a campaign per cell of a grid of scenario values (`--vary PATH=VALUES`), every
//! cell validated before anything runs; and the merge of its shards.
//!
//! Invariants: every run is a function of (cell, seed) alone and is run by the campaign's
//! `run_seeds_each`; cells are written in cell order (first `--vary` slowest), runs in seed order;
//! each cell's aggregate is the campaign's. So the output does not depend on `--jobs`, and shards,
//! merged, are byte-identical to the sweep run in one piece. The runs are numbered cell by cell,
//! run k = cell · (number of seeds) + (seed − A), and run k goes to shard k mod N, so every
//! shard gets a share of every cell's seeds however few seeds there are. Every file records the
//! base scenario's hash, the engine version, the seed range and the `--vary` grid, which
//! `merge` checks. Each (cell, seed) run is also appended to the campaign's journal beside the
//! output as it ends, with its cell and the grid, so a killed sweep resumes where it stopped.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};
use clap::Args;
use engine::Fingerprint;
use models::Scenario;
use models::scenario::ScenarioFile;
use serde_json::{Map, Value, json};

use crate::campaign::journal::{Identity, Journal, RunKey};
use crate::campaign::{self, MergeArgs, record};
use crate::clock::Stopwatch;
use crate::exit::BadInput;
use grid::{Cell, Vary};

pub mod grid;

/// Arguments of `idcfd sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Base scenario file (RON).
    pub scenario: PathBuf,
    /// "PATH=VALUES": a field path as `idcfd check` prints it, and a list `1.5,2.0` or a range
    /// `A..B:STEP`; several make a grid, the first slowest.
    #[arg(long, required = true)]
    pub vary: Vec<String>,
    /// Seeds "A..B", both included, run in every cell.
    #[arg(long, value_parser = campaign::parse_range)]
    pub seeds: (u64, u64),
    /// Worker threads (each run is single-threaded; the output does not depend on this).
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// Which shard of the (cell, seed) runs to run.
    #[command(flatten)]
    pub shards: campaign::shard::ShardArgs,
    /// JSON output (per cell: its values, the aggregate, the per-seed summaries).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write one CSV line per (cell, seed), the cell's values first.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Finish an interrupted sweep: keep the runs in OUT.runs.jsonl and run only the others.
    #[arg(long)]
    pub resume: bool,
    /// The user detectors the scenario may name ([`crate::library`]).
    #[arg(skip)]
    pub registry: models::detect::api::Registry,
}

/// The seeds of `cell` that shard `index` of `count` runs.
fn shard_seeds(cell: usize, seeds: (u64, u64), (index, count): (u64, u64)) -> Vec<u64> {
    let per_cell = u128::from(seeds.1 - seeds.0) + 1;
    (seeds.0..=seeds.1)
        .filter(|s| {
            (cell as u128 * per_cell + u128::from(s - seeds.0)) % u128::from(count) == u128::from(index)
        })
        .collect()
}

/// A sweep file: what was run, and per cell its values, the campaign aggregate over its runs
/// and the runs themselves.
fn document(
    head: &Value,
    shard: (u64, u64),
    varies: &[Vary],
    cells: &[Cell],
    runs: Vec<Vec<Value>>,
) -> Result<Value> {
    let mut out = Vec::with_capacity(cells.len());
    for (cell, runs) in cells.iter().zip(runs) {
        let values: Map<String, Value> =
            varies.iter().zip(&cell.values).map(|(v, x)| (v.path.clone(), x.clone())).collect();
        let aggregate = campaign::aggregate::aggregate(&record::records(&runs)?);
        out.push(json!({ "values": values, "aggregate": aggregate, "runs": runs }));
    }
    let mut doc = head.clone();
    doc["shard"] = json!({ "index": shard.0, "count": shard.1 });
    doc["cells"] = Value::Array(out);
    Ok(doc)
}

/// The part of a sweep file that every shard shares and `merge` compares.
fn head(scenario: &str, hash: &str, seeds: (u64, u64), varies: &[Vary]) -> Value {
    let vary: Vec<Value> = varies.iter().map(|v| json!({ "path": v.path, "values": v.values })).collect();
    json!({
        "scenario": scenario,
        "scenario_hash": hash,
        "engine_version": crate::VERSION,
        "seeds": [seeds.0, seeds.1],
        "vary": vary,
    })
}

/// A cell's value in a CSV cell: a word as written, a number as JSON prints it.
fn csv_value(v: &Value) -> String {
    v.as_str().map_or_else(|| v.to_string(), str::to_owned)
}

/// The CSV: the `--vary` paths, then the campaign's columns; one line per (cell, seed).
fn csv(varies: &[Vary], cells: &[Cell], runs: &[Vec<Value>]) -> Result<String> {
    let paths: Vec<&str> = varies.iter().map(|v| v.path.as_str()).collect();
    let mut text = format!("{},{}", paths.join(","), campaign::csv(&[]));
    for (cell, runs) in cells.iter().zip(runs) {
        let lead: Vec<String> = cell.values.iter().map(csv_value).collect();
        for line in campaign::csv(&record::records(runs)?).lines().skip(1) {
            text.push_str(&format!("{},{line}\n", lead.join(",")));
        }
    }
    Ok(text)
}

/// A sweep ready to run: every cell validated.
struct Prepared {
    /// The base scenario's name.
    name: String,
    /// The hash of the base scenario's text.
    hash: String,
    /// The `--vary` arguments, in order.
    varies: Vec<Vary>,
    /// The cells, in cell order.
    cells: Vec<Cell>,
    /// Each cell's validated scenario.
    scenarios: Vec<Scenario>,
}

/// Reads the base scenario and the grid, and builds and validates every cell's scenario.
fn prepare(a: &SweepArgs) -> Result<Prepared> {
    let (name, text, base) = crate::run::load_registered(Some(&a.scenario), &a.registry)?;
    let raw = ScenarioFile::parse(&text, &name)?;
    let json = serde_json::to_value(&raw).context("the scenario as JSON")?;
    let mut varies: Vec<Vary> = Vec::new();
    for arg in &a.vary {
        let v = grid::parse_vary(arg)?;
        if varies.iter().any(|w| w.path == v.path) {
            return Err(BadInput(format!("--vary {}: given twice", v.path)).into());
        }
        varies.push(v);
    }
    grid::check_paths(&json, &varies)?;
    let cells = grid::cells(&varies)?;
    let scenarios = cells
        .iter()
        .map(|c| grid::build(&json, &varies, c, &name, &a.registry))
        .collect::<Result<Vec<_>>>()?;
    let hash = Fingerprint::initial().chain(text.as_bytes()).to_string();
    Ok(Prepared { name: base.name, hash, varies, cells, scenarios })
}

/// `idcfd sweep`.
pub fn sweep(a: &SweepArgs, err: &mut dyn Write) -> Result<()> {
    sweep_doc(a, err).map(|_| ())
}

/// [`sweep`], returning the document it wrote (per cell: its values, the aggregate, the runs).
pub fn sweep_doc(a: &SweepArgs, err: &mut dyn Write) -> Result<Value> {
    let clock = Stopwatch::start();
    let Prepared { name, hash, varies, cells, scenarios } = prepare(a)?;
    let shard = a.shards.resolve()?;
    let head = head(&name, &hash, a.seeds, &varies);
    let identity = Identity {
        scenario: name.clone(),
        scenario_hash: hash.clone(),
        engine_version: crate::VERSION.to_owned(),
        grid: Some(head["vary"].clone()),
    };
    let seeds: Vec<Vec<u64>> = cells.iter().map(|c| shard_seeds(c.index, a.seeds, shard)).collect();
    let wanted: Vec<RunKey> =
        cells.iter().zip(&seeds).flat_map(|(c, s)| s.iter().map(|&s| (c.index, s))).collect();
    let (journal, mut done) = Journal::open(&a.out, a.resume, identity, &wanted)?;
    let resumed = done.len();
    for ((cell, scenario), seeds) in cells.iter().zip(&scenarios).zip(&seeds) {
        let missing: Vec<u64> =
            seeds.iter().copied().filter(|&s| !done.contains_key(&(cell.index, s))).collect();
        let kept = seeds.len() - missing.len();
        let from_journal = match kept {
            0 => String::new(),
            k => format!(", {k} from the journal"),
        };
        writeln!(err, "{}: {} seed(s){from_journal}", grid::describe(&varies, cell), seeds.len())?;
        let each = |seed, run: &Value| journal.append(cell.index, seed, run);
        let new = campaign::run_seeds_each(scenario, &missing, a.jobs, &each)?;
        done.extend(missing.into_iter().map(|s| (cell.index, s)).zip(new));
    }
    let mut runs: Vec<Vec<Value>> = vec![Vec::new(); cells.len()];
    for ((cell, _), run) in done {
        runs[cell].push(run);
    }
    if let Some(path) = &a.csv {
        let text = csv(&varies, &cells, &runs)?;
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    let doc = document(&head, shard, &varies, &cells, runs)?;
    campaign::write_json(&a.out, &doc)?;
    // The journal goes only once the document is written: a kill before this point loses nothing.
    journal.remove()?;
    writeln!(
        err,
        "sweep {name}: {} cell(s) × seeds {}..{} (shard {}/{}), {resumed} of {} runs from the journal, wall {:.1} s",
        cells.len(),
        a.seeds.0,
        a.seeds.1,
        shard.0,
        shard.1,
        wanted.len(),
        clock.seconds()
    )?;
    Ok(doc)
}

/// Reads the parts named on `idcfd merge`'s command line.
fn read_parts(paths: &[PathBuf]) -> Result<Vec<(String, Value)>> {
    let mut parts = Vec::with_capacity(paths.len());
    for p in paths {
        let text =
            std::fs::read_to_string(p).map_err(|e| BadInput(format!("{}: cannot read: {e}", p.display())))?;
        let v: Value = serde_json::from_str(&text).map_err(|e| {
            BadInput(format!(
                "{}:{}:{}: not a campaign or sweep file: {e}",
                p.display(),
                e.line(),
                e.column()
            ))
        })?;
        parts.push((p.display().to_string(), v));
    }
    Ok(parts)
}

/// `idcfd merge`: sweep parts (files with `cells`) merged here, campaign parts by the campaign.
pub fn merge(a: &MergeArgs) -> Result<()> {
    let parts = read_parts(&a.parts)?;
    match parts.first() {
        Some((_, first)) if first.get("cells").is_some() => merge_sweep(&parts, &a.out),
        Some(_) | None => campaign::merge(a),
    }
}

/// Checks that `parts` are the shards of one sweep, each once, and writes the sweep they make.
fn merge_sweep(parts: &[(String, Value)], out: &Path) -> Result<()> {
    let (first_name, first) = &parts[0];
    for key in ["scenario", "scenario_hash", "engine_version", "seeds", "vary"] {
        if let Some((name, v)) = parts.iter().find(|(_, v)| v[key] != first[key]) {
            let why = format!("{name}: {key} {} differs from {first_name}'s {}", v[key], first[key]);
            return Err(BadInput(why).into());
        }
    }
    let count =
        first["shard"]["count"].as_u64().ok_or_else(|| BadInput(format!("{first_name}: no shard count")))?;
    let mut seen: Vec<Vec<&str>> = vec![Vec::new(); usize::try_from(count).unwrap_or(0)];
    for (name, v) in parts {
        let (i, n) = (v["shard"]["index"].as_u64(), v["shard"]["count"].as_u64());
        match (i, n) {
            (Some(i), Some(n)) if n == count && i < count => seen[i as usize].push(name),
            _ => {
                return Err(BadInput(format!("{name}: not one of the {count} shards of {first_name}")).into());
            }
        }
    }
    if let Some(i) = seen.iter().position(Vec::is_empty) {
        return Err(BadInput(format!("shard {i} of {count} is missing")).into());
    }
    if let Some(names) = seen.iter().find(|n| n.len() > 1) {
        return Err(BadInput(format!("the same shard given twice: {}", names.join(", "))).into());
    }
    let head = first.clone();
    let seeds = (head["seeds"][0].as_u64().unwrap_or(0), head["seeds"][1].as_u64().unwrap_or(0));
    let varies: Vec<Vary> = head["vary"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|v| Vary {
            path: v["path"].as_str().unwrap_or("").to_owned(),
            values: v["values"].as_array().cloned().unwrap_or_default(),
        })
        .collect();
    let cells = grid::cells(&varies)?;
    let mut runs = Vec::with_capacity(cells.len());
    for cell in &cells {
        let mut r: Vec<Value> = Vec::new();
        for (name, v) in parts {
            let Some(c) = v["cells"].get(cell.index) else {
                return Err(BadInput(format!("{name}: no cell {}", cell.index)).into());
            };
            r.extend(c["runs"].as_array().cloned().unwrap_or_default());
        }
        r.sort_by_key(|x| x["seed"].as_u64());
        let got: Vec<u64> = r.iter().filter_map(|x| x["seed"].as_u64()).collect();
        if !got.iter().copied().eq(seeds.0..=seeds.1) {
            let why = format!(
                "{}: the shards do not cover seeds {}..{} once each",
                grid::describe(&varies, cell),
                seeds.0,
                seeds.1
            );
            return Err(BadInput(why).into());
        }
        runs.push(r);
    }
    let mut head = head;
    if let Some(m) = head.as_object_mut() {
        m.remove("shard");
        m.remove("cells");
    }
    let doc = document(&head, (0, 1), &varies, &cells, runs).map_err(|e| BadInput(format!("{e:#}")))?;
    campaign::write_json(out, &doc)
}
