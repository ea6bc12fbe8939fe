//! `idcfd calibrate`: the DAFD threshold from fault-free runs (docs/model-reference.md §1.4, A9).
//!
//! Runs the seeds of a fault-free scenario with DAFD recording only (its threshold ignored),
//! takes the largest evaluation J_r over every monitor, suspect and run, and prints
//! `threshold_m = factor × max` (factor 1.3 by default), the line to store in the scenario's
//! `detection.dafd`. Seeds in seed order, threads as in `campaign`: the result does not depend on
//! `--jobs`.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;
use models::World;

use crate::exit::BadInput;

/// Arguments of `idcfd calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// A fault-free scenario with `detection.dafd`.
    pub scenario: PathBuf,
    /// Seeds "A..B", both included (use seeds the evaluation does not).
    #[arg(long, value_parser = crate::campaign::parse_range)]
    pub seeds: (u64, u64),
    /// Worker threads.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// J_th = factor × the largest fault-free J_r.
    #[arg(long, default_value_t = 1.3)]
    pub factor: f64,
}

/// `idcfd calibrate`.
pub fn calibrate(a: &CalibrateArgs, out: &mut dyn Write) -> Result<()> {
    let (name, mut scenario) = crate::run::load(Some(&a.scenario))?;
    let World::Airships(w) = &mut scenario.world else {
        bail!(BadInput(format!("{name}: calibration needs an airship scenario")));
    };
    if !w.faults.is_empty() {
        bail!(BadInput(format!(
            "{name}: world.Airships.faults: calibration needs a fault-free scenario ({} faults)",
            w.faults.len()
        )));
    }
    let Some(dafd) = w.detection.as_mut().and_then(|(d, _)| d.dafd.as_mut()) else {
        bail!(BadInput(format!("{name}: world.Airships.detection.dafd: no abrupt detector to calibrate")));
    };
    dafd.threshold_m = None;
    if !(a.factor.is_finite() && a.factor >= 1.0) {
        bail!(BadInput(format!("--factor must be a finite number ≥ 1, got {}", a.factor)));
    }
    let seeds: Vec<u64> = (a.seeds.0..=a.seeds.1).collect();
    let runs = crate::campaign::run_seeds(&scenario, &seeds, a.jobs)?;
    // (J_r, seed, monitor, suspect) of the largest; and each run's largest.
    let mut best: Option<(f64, u64, u32, u32)> = None;
    let mut per_run = Vec::new();
    for r in crate::campaign::record::records(&runs)? {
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
    writeln!(
        out,
        "calibrate {}: {} fault-free runs (seeds {}..{}): J_r max {max:.4} m (seed {seed}, monitor {monitor} on {suspect}), median of run maxima {median:.4} m",
        scenario.name,
        runs.len(),
        a.seeds.0,
        a.seeds.1
    )?;
    writeln!(out, "threshold_m: {:.4}  // {} × {max:.4}", a.factor * max, a.factor)?;
    Ok(())
}
