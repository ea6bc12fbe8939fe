//! Detections judged against a run's faults and losses (what each named, whether it expelled its
//! suspect), and the rate and delay fields every figure of the aggregate writes (docs/aggregate.md).

use std::collections::BTreeMap;

use serde_json::{Map, Value, json};

use super::record::{DetectionRecord, RunRecord};
use crate::stats::{clopper_pearson_95, median, quantile_linear};

/// A rate as the aggregate writes it: `count` events in `of` trials, the fraction (null for no
/// trials) and its exact two-sided 95 % interval (null for no trials).
pub fn rate(count: u64, of: u64) -> Value {
    json!({
        "count": count,
        "of": of,
        "rate": if of > 0 { Some(count as f64 / of as f64) } else { None },
        "ci95": clopper_pearson_95(count, of),
    })
}

/// The delay figures of a sample, s: the true median, the linear (type 7) quantiles p10 and
/// p90, and the maximum, under `delay_s_*` keys (all null for an empty sample).
pub fn delay_fields(d: &[f64]) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("delay_s_median".into(), json!(median(d)));
    m.insert("delay_s_p10".into(), json!(quantile_linear(d, 0.1)));
    m.insert("delay_s_p90".into(), json!(quantile_linear(d, 0.9)));
    m.insert("delay_s_max".into(), json!(quantile_linear(d, 1.0)));
    m
}

/// What a detection named, read against the run's faults and losses at its time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Named {
    /// A vehicle whose (first) fault had begun: the delay from that onset, s.
    Faulty {
        /// Time from the suspect's first fault onset to the detection, s.
        delay_s: f64,
    },
    /// A vehicle with no fault begun that was already lost (a proximity sensor saw it fall).
    Lost,
    /// A healthy vehicle: no fault of it had begun and it was not lost.
    Healthy,
}

/// One detection of a run, judged.
#[derive(Clone, Copy, Debug)]
pub struct Judged<'a> {
    /// The detection as the summary lists it.
    pub detection: &'a DetectionRecord,
    /// What it named.
    pub named: Named,
    /// Whether it expelled its suspect: neither the suspect nor the monitor had been expelled
    /// by an earlier detection of the list (the rule of `Detectors::alarm`, which ignores
    /// alarms from or about excluded vehicles), in the summary's order (time, then monitor).
    pub expelled: bool,
}

/// The first fault onset of each faulty vehicle of a run, s, by vehicle id.
pub fn fault_onsets(r: &RunRecord) -> BTreeMap<u32, f64> {
    let mut onset = BTreeMap::<u32, f64>::new();
    for f in &r.faults {
        let e = onset.entry(f.vehicle).or_insert(f.onset_s);
        *e = f64::min(*e, f.onset_s);
    }
    onset
}

/// Every detection of a run, in the summary's order, with what it named and whether it
/// expelled its suspect.
pub fn judge(r: &RunRecord) -> Vec<Judged<'_>> {
    let onset = fault_onsets(r);
    let lost: BTreeMap<u32, f64> = r.vehicles.iter().filter_map(|v| Some((v.id, v.lost_at_s?))).collect();
    let mut expelled = std::collections::BTreeSet::<u32>::new();
    r.detections
        .iter()
        .map(|d| {
            let named = match (onset.get(&d.suspect), lost.get(&d.suspect)) {
                (Some(&t0), _) if d.time_s >= t0 => Named::Faulty { delay_s: d.time_s - t0 },
                (_, Some(&tl)) if d.time_s >= tl => Named::Lost,
                (Some(_) | None, Some(_) | None) => Named::Healthy,
            };
            let expels = !expelled.contains(&d.suspect) && !expelled.contains(&d.monitor);
            if expels {
                expelled.insert(d.suspect);
            }
            Judged { detection: d, named, expelled: expels }
        })
        .collect()
}
