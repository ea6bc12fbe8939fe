//! Campaign figures over typed run records: the same functions for a shard, an unsharded run
//! and a merge, so the merged file is byte-identical to the range run in one piece.
//!
//! Runs are summed and sorted in seed order; maps are `BTreeMap`s; the output is a JSON value
//! whose keys serde_json sorts. Units are those of the summary fields (s, m, counts).

use std::collections::BTreeMap;

use serde_json::{Value, json};

use super::record::{MissionRecord, RunRecord};
use crate::stats::{clopper_pearson_upper_95, mean, mean_ci95_normal, median, nearest_rank_quantile};

/// Figures over a set of runs: vehicles lost, spacing and separation, the network's loss, and
/// the detection and mission figures.
pub fn aggregate(runs: &[RunRecord]) -> Value {
    let formation = || runs.iter().filter_map(|r| r.formation.as_ref());
    let spacing: Vec<f64> = formation().filter_map(|f| f.spacing_error_rms_m).collect();
    let separation: Vec<f64> = formation().filter_map(|f| f.min_separation_m).collect();
    let lost: Vec<f64> = runs.iter().map(|r| r.vehicles_lost() as f64).collect();
    let (sent, lost_packets) = runs
        .iter()
        .filter_map(|r| r.network.as_ref())
        .fold((0.0, 0.0), |(s, l), n| (s + n.sent as f64, l + n.lost as f64));
    json!({
        "runs": runs.len(),
        "vehicles_lost_mean": mean(&lost),
        "spacing_error_rms_m_median": median(&spacing),
        "spacing_error_rms_m_max": spacing.iter().copied().reduce(f64::max),
        "min_separation_m_median": median(&separation),
        "min_separation_m_min": separation.iter().copied().reduce(f64::min),
        "network_lost_fraction": if sent > 0.0 { Some(lost_packets / sent) } else { None },
        "detection": detection_aggregate(runs),
        "mission": mission_aggregate(runs),
    })
}

/// Mission figures over the runs that have a mission: munitions delivered (mean and its normal
/// 95 % interval), vehicles lost, munitions fired, and the runs in which every formation reached
/// its target. Null without a mission.
fn mission_aggregate(runs: &[RunRecord]) -> Value {
    let missions: Vec<&MissionRecord> = runs.iter().filter_map(|r| r.mission.as_ref()).collect();
    if missions.is_empty() {
        return Value::Null;
    }
    let col = |f: fn(&MissionRecord) -> f64| missions.iter().map(|&m| f(m)).collect::<Vec<f64>>();
    let (delivered, ci) = mean_ci95_normal(&col(|m| m.munitions_delivered));
    let all_reached =
        missions.iter().filter(|m| m.formations.iter().all(|f| f.reached_target_at_s.is_some())).count();
    json!({
        "runs": missions.len(),
        "munitions_delivered_mean": delivered,
        "munitions_delivered_ci95": ci,
        "vehicles_lost_mean": mean(&col(|m| f64::from(m.vehicles_lost))),
        "munitions_fired_mean": mean(&col(|m| f64::from(m.munitions_fired))),
        "runs_all_targets_reached": all_reached,
    })
}

/// Detection figures over runs: per (detector, monitor, suspect) pair the runs that detected and
/// the delay's nearest-rank quantiles from the suspect's first fault onset; the runs with a
/// detection naming a vehicle that was not faulty at that time; the rate of F = 1 episodes per
/// monitor-hour on never-faulty suspects; and the change test's false-alarm rate over disjoint
/// windows of never-faulty vehicles, with exact 95 % upper bounds, for the scenario's threshold
/// and the paper's.
fn detection_aggregate(runs: &[RunRecord]) -> Value {
    let mut pairs: BTreeMap<(&str, u32, u32), Vec<f64>> = BTreeMap::new();
    let (mut false_runs, mut false_pairs) = (0u64, BTreeMap::<String, u64>::new());
    let (mut f1, mut monitored_s) = (0u64, 0.0f64);
    let (mut windows, mut changed, mut paper_windows, mut paper_changed) = (0u64, 0u64, 0u64, 0u64);
    let mut dafd_max = BTreeMap::<String, f64>::new();
    let (mut reattached, mut never_settled, mut settle_max) = (0u64, 0u64, None::<f64>);
    let (mut sep_after_min, mut sep_after_low) = (None::<f64>, 0u64);
    for r in runs {
        for x in &r.reconfigurations {
            reattached += 1;
            match x.settled_after_s {
                Some(t) => settle_max = Some(settle_max.map_or(t, |m: f64| m.max(t))),
                None => never_settled += 1,
            }
        }
        if let Some(m) = r.formation.as_ref().and_then(|f| f.min_separation_after_reconfiguration_m) {
            sep_after_min = Some(sep_after_min.map_or(m, |a: f64| a.min(m)));
            sep_after_low += u64::from(m < 1.5);
        }
        // The first onset of each faulty vehicle.
        let mut onset = BTreeMap::<u32, f64>::new();
        for f in &r.faults {
            let e = onset.entry(f.vehicle).or_insert(f.onset_s);
            *e = f64::min(*e, f.onset_s);
        }
        let mut any_false = false;
        for d in &r.detections {
            match onset.get(&d.suspect) {
                Some(&t0) if d.time_s >= t0 => {
                    pairs.entry((&d.detector, d.monitor, d.suspect)).or_default().push(d.time_s - t0);
                }
                Some(_) | None => {
                    any_false = true;
                    *false_pairs
                        .entry(format!("{} {}->{}", d.detector, d.monitor, d.suspect))
                        .or_default() += 1;
                }
            }
        }
        false_runs += u64::from(any_false);
        for m in &r.detectors {
            if !onset.contains_key(&m.vehicle) {
                windows += m.windows;
                changed += m.windows_changed;
                paper_windows += m.paper_windows;
                paper_changed += m.paper_windows_changed;
            }
            for s in m.suspects.iter().filter(|s| !onset.contains_key(&s.suspect)) {
                f1 += s.dnfd_f1_episodes;
                monitored_s += s.dnfd_monitored_s;
                let e = dafd_max.entry(format!("{}->{}", m.vehicle, s.suspect)).or_insert(0.0);
                *e = e.max(s.dafd_max_residual_m);
            }
        }
    }
    // The JSON field `delay_s_median` has always been the nearest-rank quantile at 0.5 (the lower
    // median of an even number of runs); the figure is kept, its computation named here.
    let pair_rows: Vec<Value> = pairs
        .iter()
        .map(|((det, mon, sus), d)| {
            json!({
                "detector": det, "monitor": mon, "suspect": sus,
                "runs_detected": d.len(),
                "delay_s_median": nearest_rank_quantile(d, 0.5),
                "delay_s_p90": nearest_rank_quantile(d, 0.9),
                "delay_s_max": nearest_rank_quantile(d, 1.0),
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
            "false_alarm_rate": rate(changed, windows), "upper_95": clopper_pearson_upper_95(changed, windows),
            "paper_windows": paper_windows, "paper_changed": paper_changed,
            "paper_false_alarm_rate": rate(paper_changed, paper_windows), "paper_upper_95": clopper_pearson_upper_95(paper_changed, paper_windows),
        },
    })
}
