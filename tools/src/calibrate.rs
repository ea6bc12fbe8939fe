//! `idcfd calibrate`: the DAFD threshold from fault-free runs (docs/model-reference.md §1.4, A9),
//! and the trade-off of candidate thresholds (`calibrate/roc.rs`).
//!
//! Runs the seeds of a fault-free scenario with DAFD recording only (its threshold ignored),
//! takes the largest evaluation J_r over every monitor, suspect and run, and prints
//! `threshold_m = factor × max` (factor 1.3 by default), the line to store in the scenario's
//! `detection.dafd`. With `--thresholds`, it also tabulates, per candidate threshold, the
//! false-alarm rate of fault-free runs and the detection rate and delay of `--faulty` runs, each
//! on seeds of its own. Seeds in seed order, threads as in `campaign`: the result does not
//! depend on `--jobs`.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use clap::Args;
use models::{Scenario, World};
use serde_json::json;

use crate::exit::BadInput;

mod roc;

/// Arguments of `idcfd calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// A fault-free scenario with `detection.dafd`.
    pub scenario: PathBuf,
    /// Seeds "A..B", both included, of the threshold rule (use seeds the evaluation does not).
    #[arg(long, value_parser = crate::campaign::parse_range)]
    pub seeds: (u64, u64),
    /// Worker threads.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// J_th = factor × the largest fault-free J_r.
    #[arg(long, default_value_t = 1.3)]
    pub factor: f64,
    /// Candidate thresholds of the trade-off table, m: "LO..HI:STEP" or "A,B,C".
    #[arg(long)]
    pub thresholds: Option<String>,
    /// Seeds "A..B" of the table's fault-free runs (default: `--seeds`).
    #[arg(long, value_parser = crate::campaign::parse_range)]
    pub eval_seeds: Option<(u64, u64)>,
    /// A scenario with faults and `detection.dafd`, for the table's detection rate and delay.
    #[arg(long)]
    pub faulty: Option<PathBuf>,
    /// Seeds "A..B" of the `--faulty` runs (default: the fault-free evaluation seeds).
    #[arg(long, value_parser = crate::campaign::parse_range)]
    pub faulty_seeds: Option<(u64, u64)>,
    /// Print the result as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The scenario's DAFD threshold set to `threshold_m` (`None`: record only, never alarm); an
/// error naming the field when it has no DAFD.
fn with_threshold(name: &str, scenario: &Scenario, threshold_m: Option<f64>) -> Result<Scenario> {
    let mut s = scenario.clone();
    let World::Airships(w) = &mut s.world else {
        bail!(BadInput(format!("{name}: calibration needs an airship scenario")));
    };
    let Some(dafd) = w.detection.as_mut().and_then(|(d, _)| d.dafd.as_mut()) else {
        bail!(BadInput(format!("{name}: world.Airships.detection.dafd: no abrupt detector to calibrate")));
    };
    dafd.threshold_m = threshold_m;
    Ok(s)
}

/// The number of faults of an airship scenario (0 for PHOLD, which `with_threshold` refuses).
fn fault_count(scenario: &Scenario) -> usize {
    match &scenario.world {
        World::Airships(w) => w.faults.len(),
        World::Phold(_) => 0,
    }
}

/// The seeds of a range, both ends included.
fn seeds_of((a, b): (u64, u64)) -> Vec<u64> {
    (a..=b).collect()
}

/// `idcfd calibrate`.
pub fn calibrate(a: &CalibrateArgs, out: &mut dyn Write) -> Result<()> {
    let (name, loaded) = crate::run::load(Some(&a.scenario))?;
    let scenario = with_threshold(&name, &loaded, None)?;
    if fault_count(&scenario) > 0 {
        bail!(BadInput(format!(
            "{name}: world.Airships.faults: calibration needs a fault-free scenario ({} faults)",
            fault_count(&scenario)
        )));
    }
    if !(a.factor.is_finite() && a.factor >= 1.0) {
        bail!(BadInput(format!("--factor must be a finite number ≥ 1, got {}", a.factor)));
    }
    // Every argument is checked before anything runs.
    let plan = roc::Plan::from_args(a, &name, &scenario)?;
    let runs = crate::campaign::run_seeds(&scenario, &seeds_of(a.seeds), a.jobs)?;
    let records = crate::campaign::record::records(&runs)?;
    // (J_r, seed, monitor, suspect) of the largest; and each run's largest.
    let mut best: Option<(f64, u64, u32, u32)> = None;
    let mut per_run = Vec::new();
    for r in &records {
        let mut run_max = 0.0f64;
        for m in &r.detectors {
            for s in &m.suspects {
                let j = s.dafd_max_residual_m;
                run_max = run_max.max(j);
                if best.is_none_or(|b| j > b.0) {
                    best = Some((j, r.seed, m.vehicle, s.suspect));
                }
            }
        }
        per_run.push(run_max);
    }
    let Some((max, seed, monitor, suspect)) = best.filter(|b| b.0 > 0.0) else {
        bail!(
            "{name}: DAFD never evaluated in {} runs (check detection.start_s and the run length)",
            runs.len()
        );
    };
    // Printed as the "median of run maxima" since calibrate was written: the upper median (the
    // larger middle value of an even number of runs).
    let median = crate::stats::upper_median(&per_run).unwrap_or(max);
    let table = match plan {
        Some(p) => Some(p.evaluate(a.jobs, (a.seeds, &records)).context("the threshold table")?),
        None => None,
    };
    if a.json {
        let doc = json!({
            "scenario": scenario.name,
            "seeds": [a.seeds.0, a.seeds.1],
            "runs": runs.len(),
            "j_r_max_m": max,
            "j_r_max_at": { "seed": seed, "monitor": monitor, "suspect": suspect },
            "run_maxima_upper_median_m": median,
            "factor": a.factor,
            "threshold_m": a.factor * max,
            "thresholds": table.as_ref().map(roc::Table::json),
        });
        writeln!(out, "{}", serde_json::to_string_pretty(&doc).context("serialising the calibration")?)?;
        return Ok(());
    }
    writeln!(
        out,
        "calibrate {}: {} fault-free runs (seeds {}..{}): J_r max {max:.4} m (seed {seed}, monitor {monitor} on {suspect}), median of run maxima {median:.4} m",
        scenario.name,
        runs.len(),
        a.seeds.0,
        a.seeds.1
    )?;
    writeln!(out, "threshold_m: {:.4}  // {} × {max:.4}", a.factor * max, a.factor)?;
    if let Some(t) = &table {
        t.write_text(out)?;
    }
    Ok(())
}
