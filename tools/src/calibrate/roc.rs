//! The trade-off of DAFD thresholds: per candidate threshold, the false-alarm rate of
//! fault-free runs and the detection rate and delay of faulty runs, so that a threshold is
//! picked from a curve.
//!
//! Each (threshold, seed) is a real run at that threshold, not an extrapolation from one run's
//! residuals: after DAFD's first alarm the formation reconfigures and the rest of the run
//! depends on the threshold. One shortcut is exact: a threshold at or above the largest J_r of
//! the seed's DAFD-free run (threshold ignored) never alarms, and until DAFD's first alarm a run
//! does not depend on its threshold, so that run *is* the run at such a threshold and is reused.
//! The cost is therefore one DAFD-free run per seed plus one run per (threshold, seed) below
//! that seed's largest J_r. Rates are counts of runs with their exact two-sided 95 % intervals;
//! delays are in s from the named vehicle's first fault onset.

use std::io::Write;

use anyhow::{Result, bail};
use models::Scenario;
use serde_json::{Value, json};

use super::{CalibrateArgs, fault_count, seeds_of, with_threshold};
use crate::campaign::judge::{Named, delay_fields, judge, rate};
use crate::campaign::record::{RunRecord, records};
use crate::exit::BadInput;
use crate::stats::median;

/// At most this many candidate thresholds (each may cost a run per seed).
const THRESHOLDS_MAX: usize = 1000;

/// What the table runs, checked before anything runs.
pub struct Plan {
    thresholds_m: Vec<f64>,
    fault_free: (String, Scenario, (u64, u64)),
    faulty: Option<(String, Scenario, (u64, u64))>,
}

/// One scenario's runs at one threshold: runs, runs whose DAFD named a healthy vehicle, runs
/// whose DAFD named a faulty vehicle after its onset, and the delay of that first correct DAFD
/// detection in each.
#[derive(Default)]
struct Outcome {
    runs: u64,
    false_alarm_runs: u64,
    detected_runs: u64,
    delays_s: Vec<f64>,
}

impl Outcome {
    fn add(&mut self, r: &RunRecord) {
        let dafd: Vec<Named> =
            judge(r).iter().filter(|j| j.detection.detector == "DAFD").map(|j| j.named).collect();
        self.runs += 1;
        self.false_alarm_runs += u64::from(dafd.contains(&Named::Healthy));
        if let Some(delay_s) = dafd.iter().find_map(|n| match n {
            Named::Faulty { delay_s } => Some(*delay_s),
            Named::Lost | Named::Healthy => None,
        }) {
            self.detected_runs += 1;
            self.delays_s.push(delay_s);
        }
    }

    fn json(&self, faulty: bool) -> Value {
        let mut m = serde_json::Map::new();
        m.insert("runs".into(), json!(self.runs));
        m.insert("false_alarm".into(), rate(self.false_alarm_runs, self.runs));
        if faulty {
            m.insert("detected".into(), rate(self.detected_runs, self.runs));
            m.extend(delay_fields(&self.delays_s));
        }
        Value::Object(m)
    }
}

/// The table: one row per candidate threshold, in the order given.
pub struct Table {
    fault_free: (String, (u64, u64)),
    faulty: Option<(String, (u64, u64))>,
    rows: Vec<(f64, Outcome, Option<Outcome>)>,
    runs_simulated: u64,
    runs_reused: u64,
}

/// Parses "LO..HI:STEP" (both ends included) or "A,B,C" into positive finite thresholds, m.
pub fn parse_thresholds(s: &str) -> Result<Vec<f64>, String> {
    let num = |t: &str| -> Result<f64, String> {
        let x: f64 = t.trim().parse().map_err(|e| format!("`{t}`: {e}"))?;
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(format!("`{t}`: a threshold must be finite and > 0"))
        }
    };
    let values = match s.split_once("..") {
        Some((lo, rest)) => {
            let (hi, step) = rest.split_once(':').ok_or_else(|| format!("`{s}`: expected LO..HI:STEP"))?;
            let (lo, hi, step) = (num(lo)?, num(hi)?, num(step)?);
            if hi < lo {
                return Err(format!("`{s}`: the range is empty"));
            }
            // The tolerance keeps HI when (HI − LO)/STEP is a whole number written in decimals.
            let steps = libm::floor((hi - lo) / step + 1e-9);
            if steps >= THRESHOLDS_MAX as f64 {
                return Err(format!("`{s}`: more than {THRESHOLDS_MAX} thresholds"));
            }
            // Rounded to 1e-12 m so that 0.2 + 3 × 0.02 prints and runs as 0.26.
            (0..=steps as u64).map(|i| libm::round((lo + i as f64 * step) * 1e12) / 1e12).collect()
        }
        None => s.split(',').map(num).collect::<Result<Vec<f64>, String>>()?,
    };
    if values.len() > THRESHOLDS_MAX {
        return Err(format!("`{s}`: more than {THRESHOLDS_MAX} thresholds"));
    }
    Ok(values)
}

impl Plan {
    /// The table's plan from the arguments (`None` without `--thresholds`); bad arguments are
    /// errors naming them.
    pub fn from_args(a: &CalibrateArgs, name: &str, fault_free: &Scenario) -> Result<Option<Plan>> {
        let Some(text) = &a.thresholds else {
            for (flag, given) in [
                ("--eval-seeds", a.eval_seeds.is_some()),
                ("--faulty", a.faulty.is_some()),
                ("--faulty-seeds", a.faulty_seeds.is_some()),
            ] {
                if given {
                    bail!(BadInput(format!("{flag} needs --thresholds (the table it is for)")));
                }
            }
            return Ok(None);
        };
        let thresholds_m = parse_thresholds(text).map_err(|e| BadInput(format!("--thresholds: {e}")))?;
        let eval_seeds = a.eval_seeds.unwrap_or(a.seeds);
        let faulty = match &a.faulty {
            Some(path) => {
                let (fname, loaded) = crate::run::load(Some(path))?;
                let s = with_threshold(&fname, &loaded, None)?;
                if fault_count(&s) == 0 {
                    bail!(BadInput(format!(
                        "{fname}: world.Airships.faults: --faulty needs a scenario with faults"
                    )));
                }
                Some((fname, s, a.faulty_seeds.unwrap_or(eval_seeds)))
            }
            None if a.faulty_seeds.is_some() => bail!(BadInput("--faulty-seeds needs --faulty".to_owned())),
            None => None,
        };
        Ok(Some(Plan { thresholds_m, fault_free: (name.to_owned(), fault_free.clone(), eval_seeds), faulty }))
    }

    /// Runs the table. `calibration` holds the DAFD-free runs of the rule's seeds, reused when
    /// the evaluation seeds are the same.
    pub fn evaluate(self, jobs: usize, calibration: ((u64, u64), &[RunRecord])) -> Result<Table> {
        let mut cost = (0u64, 0u64);
        let (ff_name, ff_scenario, ff_seeds) = &self.fault_free;
        let ff_base = if *ff_seeds == calibration.0 {
            calibration.1.to_vec()
        } else {
            run_records(ff_scenario, &seeds_of(*ff_seeds), jobs, &mut cost)?
        };
        let ff = outcomes(ff_scenario, &ff_base, &self.thresholds_m, jobs, &mut cost)?;
        let faulty = match &self.faulty {
            Some((_, s, seeds)) => {
                let base = run_records(s, &seeds_of(*seeds), jobs, &mut cost)?;
                Some(outcomes(s, &base, &self.thresholds_m, jobs, &mut cost)?)
            }
            None => None,
        };
        let mut faulty = faulty.map(Vec::into_iter);
        let rows = self
            .thresholds_m
            .iter()
            .zip(ff)
            .map(|(&th, o)| (th, o, faulty.as_mut().and_then(Iterator::next)))
            .collect();
        Ok(Table {
            fault_free: (ff_name.clone(), *ff_seeds),
            faulty: self.faulty.as_ref().map(|(n, _, seeds)| (n.clone(), *seeds)),
            rows,
            runs_simulated: cost.0,
            runs_reused: cost.1,
        })
    }
}

/// Runs `seeds` of `scenario` and reads their records, counting them in `cost.0`.
fn run_records(
    scenario: &Scenario,
    seeds: &[u64],
    jobs: usize,
    cost: &mut (u64, u64),
) -> Result<Vec<RunRecord>> {
    if seeds.is_empty() {
        return Ok(Vec::new());
    }
    cost.0 += seeds.len() as u64;
    records(&crate::campaign::run_seeds(scenario, seeds, jobs)?)
}

/// Per threshold, the outcome over the seeds of `base` (the DAFD-free runs): reused where the
/// threshold is at or above the run's largest J_r, run again at the threshold elsewhere.
fn outcomes(
    scenario: &Scenario,
    base: &[RunRecord],
    thresholds_m: &[f64],
    jobs: usize,
    cost: &mut (u64, u64),
) -> Result<Vec<Outcome>> {
    let largest = |r: &RunRecord| {
        r.detectors.iter().flat_map(|m| &m.suspects).map(|s| s.dafd_max_residual_m).fold(0.0, f64::max)
    };
    let mut out = Vec::with_capacity(thresholds_m.len());
    for &th in thresholds_m {
        let again: Vec<u64> = base.iter().filter(|r| largest(r) > th).map(|r| r.seed).collect();
        let rerun = run_records(&with_threshold(&scenario.name, scenario, Some(th))?, &again, jobs, cost)?;
        let mut rerun = rerun.iter().peekable();
        let mut o = Outcome::default();
        for r in base {
            match rerun.next_if(|x| x.seed == r.seed) {
                Some(x) => o.add(x),
                None => {
                    cost.1 += 1;
                    o.add(r);
                }
            }
        }
        out.push(o);
    }
    Ok(out)
}

/// "k/n rate [lo, hi]" of a rate value.
fn rate_text(v: &Value) -> String {
    let f = |x: &Value| x.as_f64().map_or("-".to_owned(), |x| format!("{x:.3}"));
    format!("{}/{} {} [{}, {}]", v["count"], v["of"], f(&v["rate"]), f(&v["ci95"][0]), f(&v["ci95"][1]))
}

impl Table {
    /// The table as JSON: what ran, its cost, and one row per threshold.
    pub fn json(&self) -> Value {
        let src = |(n, s): &(String, (u64, u64))| json!({ "scenario": n, "seeds": [s.0, s.1] });
        json!({
            "fault_free": src(&self.fault_free),
            "faulty": self.faulty.as_ref().map(src),
            "runs_simulated": self.runs_simulated,
            "runs_reused": self.runs_reused,
            "rows": self.rows.iter().map(|(th, ff, f)| json!({
                "threshold_m": th,
                "fault_free": ff.json(false),
                "faulty": f.as_ref().map(|f| f.json(true)),
            })).collect::<Vec<_>>(),
        })
    }

    /// The table as text, one line per threshold.
    pub fn write_text(&self, out: &mut dyn Write) -> Result<()> {
        let (n, s) = &self.fault_free;
        write!(out, "thresholds: fault-free {n} (seeds {}..{})", s.0, s.1)?;
        if let Some((n, s)) = &self.faulty {
            write!(out, ", faulty {n} (seeds {}..{})", s.0, s.1)?;
        }
        writeln!(
            out,
            "; {} runs simulated, {} reused from the DAFD-free run (threshold ≥ its largest J_r)",
            self.runs_simulated, self.runs_reused
        )?;
        write!(out, "{:>11}  {:<30}", "threshold_m", "fault-free false alarm [95 %]")?;
        if self.faulty.is_some() {
            write!(
                out,
                "  {:<30}  {:>14}  {:<30}",
                "faulty detected [95 %]", "delay median s", "faulty false alarm [95 %]"
            )?;
        }
        writeln!(out)?;
        for (th, ff, f) in &self.rows {
            write!(out, "{th:>11.4}  {:<30}", rate_text(&ff.json(false)["false_alarm"]))?;
            if let Some(f) = f {
                let v = f.json(true);
                let delay = median(&f.delays_s).map_or("-".to_owned(), |d| format!("{d:.2}"));
                write!(
                    out,
                    "  {:<30}  {delay:>14}  {:<30}",
                    rate_text(&v["detected"]),
                    rate_text(&v["false_alarm"])
                )?;
            }
            writeln!(out)?;
        }
        Ok(())
    }
}
