//! `idcfd paired`: the mission outcomes of a sweep's cells compared run by run, paired by seed
//! (issue 17, the paper's comparison of policies over full simulations).
//!
//! For every cell: the mean and 95 % interval of munitions delivered (−J of eq. (16)), vehicles
//! lost and targets reached (formations whose leading group reached its target);
//! then for every pair of cells (b after a, in grid order) the mean of the per-seed differences
//! b − a with its 95 % interval (normal approximation: the differences of one seed share the
//! red configuration's draw, the network's and the detectors' streams, so the pairing removes
//! what the cells have in common). Only seeds run in both cells of a pair are paired; a sweep
//! whose cells hold different seeds is refused, so that no pair silently drops runs.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use clap::Args;
use serde_json::Value;

use crate::campaign::record::RunRecord;
use crate::exit::BadInput;
use crate::stats::mean_ci95_normal;

/// Arguments of `idcfd paired`.
#[derive(Debug, Args)]
pub struct PairedArgs {
    /// A sweep's JSON output (`idcfd sweep --out`) whose runs have a mission.
    pub sweep: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// One run's figures: munitions delivered, vehicles lost, targets reached.
fn figures(r: &RunRecord) -> Result<[f64; 3]> {
    let m = r.mission.as_ref().with_context(|| format!("seed {}: the run has no mission", r.seed))?;
    let reached = m.formations.iter().filter(|f| f.reached_target_at_s.is_some()).count();
    Ok([m.munitions_delivered, f64::from(m.vehicles_lost), reached as f64])
}

/// The names of the figures, in [`figures`] order.
const NAMES: [&str; 3] = ["munitions_delivered", "vehicles_lost", "targets_reached"];

/// A cell's label: its values as the sweep wrote them.
fn label(cell: &Value) -> String {
    match cell.get("values").and_then(Value::as_object) {
        Some(values) => values
            .iter()
            .map(|(k, v)| {
                format!(
                    "{}={}",
                    k.rsplit('.').next().unwrap_or(k),
                    v.as_str().map_or(v.to_string(), str::to_owned)
                )
            })
            .collect::<Vec<_>>()
            .join(","),
        None => "?".to_owned(),
    }
}

/// `idcfd paired`.
pub fn paired(a: &PairedArgs, out: &mut dyn Write) -> Result<()> {
    let text =
        std::fs::read_to_string(&a.sweep).map_err(|e| BadInput(format!("{}: {e}", a.sweep.display())))?;
    let doc: Value =
        serde_json::from_str(&text).map_err(|e| BadInput(format!("{}: not JSON: {e}", a.sweep.display())))?;
    let Some(cells) = doc.get("cells").and_then(Value::as_array) else {
        bail!(BadInput(format!("{}: no `cells`: not a sweep's output", a.sweep.display())));
    };
    // Per cell: its label and its runs' figures by seed.
    let mut table: Vec<(String, std::collections::BTreeMap<u64, [f64; 3]>)> = Vec::new();
    for cell in cells {
        let runs = cell.get("runs").and_then(Value::as_array).context("a cell without `runs`")?;
        let mut by_seed = std::collections::BTreeMap::new();
        for run in runs {
            let r = RunRecord::from_json(run)?;
            by_seed.insert(r.seed, figures(&r)?);
        }
        table.push((label(cell), by_seed));
    }
    if table.len() < 2 {
        bail!(BadInput(format!("{}: {} cell(s): nothing to pair", a.sweep.display(), table.len())));
    }
    let seeds: Vec<u64> = table[0].1.keys().copied().collect();
    for (name, runs) in &table {
        if runs.keys().copied().ne(seeds.iter().copied()) {
            bail!(BadInput(format!(
                "{}: cell {name} holds other seeds than the first cell",
                a.sweep.display()
            )));
        }
    }
    let column = |runs: &std::collections::BTreeMap<u64, [f64; 3]>, k: usize| -> Vec<f64> {
        runs.values().map(|f| f[k]).collect()
    };
    let mut json_cells = Vec::new();
    let mut lines =
        vec![format!("paired over {} seeds ({}..{})", seeds.len(), seeds[0], seeds[seeds.len() - 1])];
    for (name, runs) in &table {
        let mut line = format!("{name}:");
        let mut figs = serde_json::Map::new();
        for (k, what) in NAMES.iter().enumerate() {
            let (m, ci) = mean_ci95_normal(&column(runs, k));
            line += &format!(" {what} {m:.3} [{:.3}, {:.3}]", ci[0], ci[1]);
            figs.insert((*what).to_owned(), serde_json::json!({ "mean": m, "ci95": ci }));
        }
        lines.push(line);
        json_cells.push(serde_json::json!({ "cell": name, "figures": figs }));
    }
    let mut json_pairs = Vec::new();
    for i in 0..table.len() {
        for j in i + 1..table.len() {
            let mut line = format!("{} - {}:", table[j].0, table[i].0);
            let mut figs = serde_json::Map::new();
            for (k, what) in NAMES.iter().enumerate() {
                let d: Vec<f64> =
                    column(&table[j].1, k).iter().zip(column(&table[i].1, k)).map(|(b, a)| b - a).collect();
                let (m, ci) = mean_ci95_normal(&d);
                line += &format!(" {what} {m:+.3} [{:+.3}, {:+.3}]", ci[0], ci[1]);
                figs.insert((*what).to_owned(), serde_json::json!({ "mean": m, "ci95": ci }));
            }
            lines.push(line);
            json_pairs.push(serde_json::json!({ "a": table[i].0, "b": table[j].0, "b_minus_a": figs }));
        }
    }
    if a.json {
        let v = serde_json::json!({ "seeds": seeds, "cells": json_cells, "pairs": json_pairs });
        writeln!(out, "{v}")?;
    } else {
        for line in lines {
            writeln!(out, "{line}")?;
        }
    }
    Ok(())
}
