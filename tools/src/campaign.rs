//! `idcfd campaign` and `idcfd merge`: many seeds of one scenario, on several threads, sharded
//! across a cluster's job array, merged back byte for byte.
//!
//! Invariants: every run is single-threaded and a function of (scenario, seed) alone; results are
//! written in seed order; so the output does not depend on `--jobs`, and the shards of a range,
//! merged, are byte-identical to the range run in one piece. Seed s of the range A..B goes to
//! shard (s − A) mod N. Every file records the scenario's hash, the engine version (with its
//! commit) and the full seed range, which `merge` checks.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context as _, Result, bail};
use clap::Args;
use engine::{Fingerprint, NoRecorder};
use models::{Built, Scenario};
use serde_json::{Value, json};

use crate::exit::BadInput;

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
    Fixed { index: u64, count: u64 },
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

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
}

/// Figures over a set of run summaries (as JSON values): the same function for a shard, an
/// unsharded run and a merge.
pub fn aggregate(runs: &[Value]) -> Value {
    let f = |r: &Value, path: &[&str]| path.iter().try_fold(r, |v, k| v.get(k)).and_then(Value::as_f64);
    let spacing: Vec<f64> = runs.iter().filter_map(|r| f(r, &["formation", "spacing_error_rms_m"])).collect();
    let separation: Vec<f64> = runs.iter().filter_map(|r| f(r, &["formation", "min_separation_m"])).collect();
    let lost: Vec<f64> = runs
        .iter()
        .map(|r| {
            r.get("vehicles")
                .and_then(Value::as_array)
                .map_or(0, |vs| vs.iter().filter(|v| v["status"] == "lost").count()) as f64
        })
        .collect();
    let (sent, lost_packets) = runs.iter().fold((0.0, 0.0), |(s, l), r| {
        (s + f(r, &["network", "sent"]).unwrap_or(0.0), l + f(r, &["network", "lost"]).unwrap_or(0.0))
    });
    json!({
        "runs": runs.len(),
        "vehicles_lost_mean": if runs.is_empty() { None } else { Some(lost.iter().sum::<f64>() / runs.len() as f64) },
        "spacing_error_rms_m_median": median(spacing.clone()),
        "spacing_error_rms_m_max": spacing.iter().copied().reduce(f64::max),
        "min_separation_m_median": median(separation.clone()),
        "min_separation_m_min": separation.iter().copied().reduce(f64::min),
        "network_lost_fraction": if sent > 0.0 { Some(lost_packets / sent) } else { None },
        "detection": detection_aggregate(runs),
        "mission": mission_aggregate(runs),
    })
}

/// Mission figures over the runs that have a mission: munitions delivered (mean and its normal
/// 95 % interval), vehicles lost, munitions fired, and the runs in which every formation reached
/// its target. Null without a mission.
fn mission_aggregate(runs: &[Value]) -> Value {
    let missions: Vec<&Value> = runs.iter().filter_map(|r| r.get("mission")).collect();
    if missions.is_empty() {
        return Value::Null;
    }
    let col = |k: &str| missions.iter().filter_map(|m| m[k].as_f64()).collect::<Vec<f64>>();
    let (delivered, ci) = models::mission::game::mean_ci95(&col("munitions_delivered"));
    let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let all_reached = missions
        .iter()
        .filter(|m| {
            m["formations"]
                .as_array()
                .is_some_and(|fs| fs.iter().all(|f| f["reached_target_at_s"].is_number()))
        })
        .count();
    json!({
        "runs": missions.len(),
        "munitions_delivered_mean": delivered,
        "munitions_delivered_ci95": ci,
        "vehicles_lost_mean": mean(col("vehicles_lost")),
        "munitions_fired_mean": mean(col("munitions_fired")),
        "runs_all_targets_reached": all_reached,
    })
}

/// The exact (Clopper–Pearson) one-sided 95 % upper bound of a rate with `x` events in `n`
/// trials: the p with P(X ≤ x; n, p) = 0.05.
pub fn upper_bound_95(x: u64, n: u64) -> Option<f64> {
    if n == 0 {
        return None;
    }
    if x >= n {
        return Some(1.0);
    }
    let (n32, x) = (u32::try_from(n).ok()?, x as i64);
    let (mut lo, mut hi) = (x as f64 / n as f64, 1.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if models::detect::threshold::binomial_cdf(n32, mid, x) > 0.05 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(hi)
}

fn quantile(v: &[f64], q: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    // Nearest rank.
    let k = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
    Some(v[k - 1])
}

/// Detection figures over runs: per (detector, monitor, suspect) pair the runs that detected and
/// the delay quantiles from the suspect's first fault onset; the runs with a detection naming a
/// vehicle that was not faulty at that time; the rate of F = 1 episodes per monitor-hour on
/// never-faulty suspects; and the change test's false-alarm rate over disjoint windows of
/// never-faulty vehicles, with exact 95 % upper bounds, for the scenario's threshold and the
/// paper's.
pub fn detection_aggregate(runs: &[Value]) -> Value {
    use std::collections::BTreeMap;
    let mut pairs: BTreeMap<(String, u64, u64), Vec<Option<f64>>> = BTreeMap::new();
    let (mut false_runs, mut false_pairs) = (0u64, BTreeMap::<String, u64>::new());
    let (mut f1, mut monitored_s) = (0u64, 0.0f64);
    let (mut windows, mut changed, mut paper_windows, mut paper_changed) = (0u64, 0u64, 0u64, 0u64);
    let mut dafd_max = BTreeMap::<String, f64>::new();
    let (mut reattached, mut never_settled, mut settle_max) = (0u64, 0u64, None::<f64>);
    let (mut sep_after_min, mut sep_after_low) = (None::<f64>, 0u64);
    for r in runs {
        for x in r["reconfigurations"].as_array().map_or(&[][..], Vec::as_slice) {
            reattached += 1;
            match x["settled_after_s"].as_f64() {
                Some(t) => settle_max = Some(settle_max.map_or(t, |m: f64| m.max(t))),
                None => never_settled += 1,
            }
        }
        if let Some(m) = r["formation"]["min_separation_after_reconfiguration_m"].as_f64() {
            sep_after_min = Some(sep_after_min.map_or(m, |a: f64| a.min(m)));
            sep_after_low += u64::from(m < 1.5);
        }
        let onset: BTreeMap<u64, f64> = r["faults"].as_array().map_or_else(BTreeMap::new, |fs| {
            let mut m = BTreeMap::new();
            for f in fs {
                if let (Some(v), Some(t)) = (f["vehicle"].as_u64(), f["onset_s"].as_f64()) {
                    let e = m.entry(v).or_insert(t);
                    *e = f64::min(*e, t);
                }
            }
            m
        });
        let mut any_false = false;
        for d in r["detections"].as_array().map_or(&[][..], Vec::as_slice) {
            let (Some(det), Some(mon), Some(sus), Some(t)) =
                (d["detector"].as_str(), d["monitor"].as_u64(), d["suspect"].as_u64(), d["time_s"].as_f64())
            else {
                continue;
            };
            match onset.get(&sus) {
                Some(&t0) if t >= t0 => {
                    let runs_of = pairs.entry((det.to_owned(), mon, sus)).or_default();
                    runs_of.push(Some(t - t0));
                }
                Some(_) | None => {
                    any_false = true;
                    *false_pairs.entry(format!("{det} {mon}->{sus}")).or_default() += 1;
                }
            }
        }
        false_runs += u64::from(any_false);
        for m in r["detectors"].as_array().map_or(&[][..], Vec::as_slice) {
            let Some(v) = m["vehicle"].as_u64() else { continue };
            if !onset.contains_key(&v) {
                let g = |k: &str| m[k].as_u64().unwrap_or(0);
                windows += g("windows");
                changed += g("windows_changed");
                paper_windows += g("paper_windows");
                paper_changed += g("paper_windows_changed");
            }
            for s in m["suspects"].as_array().map_or(&[][..], Vec::as_slice) {
                let Some(sus) = s["suspect"].as_u64() else { continue };
                if !onset.contains_key(&sus) {
                    f1 += s["dnfd_f1_episodes"].as_u64().unwrap_or(0);
                    monitored_s += s["dnfd_monitored_s"].as_f64().unwrap_or(0.0);
                    let j = s["dafd_max_residual_m"].as_f64().unwrap_or(0.0);
                    let e = dafd_max.entry(format!("{v}->{sus}")).or_insert(0.0);
                    *e = e.max(j);
                }
            }
        }
    }
    let pair_rows: Vec<Value> = pairs
        .iter()
        .map(|((det, mon, sus), delays)| {
            let d: Vec<f64> = delays.iter().flatten().copied().collect();
            json!({
                "detector": det, "monitor": mon, "suspect": sus,
                "runs_detected": d.len(),
                "delay_s_median": quantile(&d, 0.5),
                "delay_s_p90": quantile(&d, 0.9),
                "delay_s_max": quantile(&d, 1.0),
            })
        })
        .collect();
    let rate = |x: u64, n: u64| if n > 0 { Some(x as f64 / n as f64) } else { None };
    json!({
        "true_detections": pair_rows,
        "runs_with_false_detection": false_runs,
        "false_detections": false_pairs,
        "dnfd_f1_per_monitor_hour_healthy": if monitored_s > 0.0 { Some(f1 as f64 / (monitored_s / 3600.0)) } else { None },
        "dnfd_monitor_hours_healthy": monitored_s / 3600.0,
        "dafd_max_residual_m_healthy": dafd_max.values().copied().reduce(f64::max),
        "reconfiguration": {
            "reattachments": reattached,
            "never_settled": never_settled,
            "settled_after_s_max": settle_max,
            "min_separation_after_m_min": sep_after_min,
            "runs_min_separation_after_below_1_5_m": sep_after_low,
        },
        "change_test": {
            "windows": windows, "changed": changed,
            "false_alarm_rate": rate(changed, windows), "upper_95": upper_bound_95(changed, windows),
            "paper_windows": paper_windows, "paper_changed": paper_changed,
            "paper_false_alarm_rate": rate(paper_changed, paper_windows), "paper_upper_95": upper_bound_95(paper_changed, paper_windows),
        },
    })
}

fn document(scenario: &str, hash: &str, seeds: (u64, u64), shard: (u64, u64), runs: Vec<Value>) -> Value {
    json!({
        "scenario": scenario,
        "scenario_hash": hash,
        "engine_version": crate::VERSION,
        "seeds": [seeds.0, seeds.1],
        "shard": { "index": shard.0, "count": shard.1 },
        "aggregate": aggregate(&runs),
        "runs": runs,
    })
}

fn write_json(path: &PathBuf, v: &Value) -> Result<()> {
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

fn csv_line(r: &Value) -> String {
    let lost = r["vehicles"].as_array().map_or(0, |vs| vs.iter().filter(|v| v["status"] == "lost").count());
    let num = |v: &Value| v.as_f64().map_or(String::new(), |x| x.to_string());
    format!(
        "{},{},{},{},{},{}",
        r["seed"],
        r["events"],
        r["fingerprint"].as_str().unwrap_or(""),
        lost,
        num(&r["formation"]["spacing_error_rms_m"]),
        num(&r["formation"]["min_separation_m"])
    )
}

/// `idcfd campaign`.
pub fn campaign(a: &CampaignArgs, err: &mut dyn Write) -> Result<()> {
    let (name, scenario) = crate::run::load(Some(&a.scenario))?;
    let text = std::fs::read(&a.scenario).with_context(|| format!("reading {name}"))?;
    let hash = Fingerprint::initial().chain(&text).to_string();
    let (index, count) = resolve_shard(a.shard)?;
    let seeds: Vec<u64> = (a.seeds.0..=a.seeds.1).filter(|s| (s - a.seeds.0) % count == index).collect();
    let runs = run_seeds(&scenario, &seeds, a.jobs)?;
    if let Some(csv) = &a.csv {
        let mut text =
            String::from("seed,events,fingerprint,vehicles_lost,spacing_error_rms_m,min_separation_m\n");
        for r in &runs {
            text.push_str(&csv_line(r));
            text.push('\n');
        }
        std::fs::write(csv, text).with_context(|| format!("writing {}", csv.display()))?;
    }
    let doc = document(&scenario.name, &hash, a.seeds, (index, count), runs);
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
    );
    let mut text = serde_json::to_string_pretty(&doc).context("serialising")?;
    text.push('\n');
    std::fs::write(&a.out, text).with_context(|| format!("writing {}", a.out.display()))
}
