//! Campaign figures over typed run records: the same functions for a shard, an unsharded run
//! and a merge, so the merged file is byte-identical to the range run in one piece.
//!
//! Runs are summed and sorted in seed order; maps are `BTreeMap`s; the output is a JSON value
//! whose keys serde_json sorts. Units are those of the summary fields (s, m, counts). Every
//! rate is a count of events over a count of trials with its exact two-sided 95 % interval
//! (`stats::clopper_pearson_95`); every field is documented in docs/aggregate.md.

use std::collections::BTreeMap;

use serde_json::{Map, Value, json};

use super::judge::{Named, delay_fields, fault_onsets, judge, rate};
use super::record::{MissionRecord, RunRecord};
use crate::stats::{clopper_pearson_95, clopper_pearson_upper_95, mean, mean_ci95_normal, median};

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
        "closest_approach": closest_approach(runs),
        "collisions": collision_aggregate(runs),
        "detection": detection_aggregate(runs),
        "mission": mission_aggregate(runs),
    })
}

/// The run with the smallest `min_separation_m`: its seed, the distance, when and between
/// whom (the first such run in seed order); null if no run has one.
fn closest_approach(runs: &[RunRecord]) -> Value {
    let mut best: Option<(&RunRecord, f64)> = None;
    for r in runs {
        if let Some(m) = r.formation.as_ref().and_then(|f| f.min_separation_m)
            && best.is_none_or(|(_, b)| m < b)
        {
            best = Some((r, m));
        }
    }
    best.map_or(Value::Null, |(r, m)| {
        let f = r.formation.as_ref();
        json!({
            "seed": r.seed,
            "min_separation_m": m,
            "time_s": f.and_then(|f| f.min_separation_time_s),
            "vehicles": f.and_then(|f| f.min_separation_pair),
        })
    })
}

/// Envelope contacts over runs: the runs with any collision and with one between two healthy
/// vehicles (neither faulty when they touched), each with its exact interval, the collisions
/// of each kind, and the seeds of the runs with a collision.
fn collision_aggregate(runs: &[RunRecord]) -> Value {
    let n = runs.len() as u64;
    let healthy = |r: &RunRecord| r.collisions.iter().filter(|c| c.faulty.is_empty()).count() as u64;
    let with = runs.iter().filter(|r| !r.collisions.is_empty()).count() as u64;
    let with_healthy = runs.iter().filter(|r| healthy(r) > 0).count() as u64;
    json!({
        "runs_with_collision": rate(with, n),
        "runs_with_collision_between_healthy": rate(with_healthy, n),
        "collisions": runs.iter().map(|r| r.collisions.len() as u64).sum::<u64>(),
        "collisions_between_healthy": runs.iter().map(healthy).sum::<u64>(),
        "seeds": runs.iter().filter(|r| !r.collisions.is_empty()).map(|r| r.seed).collect::<Vec<_>>(),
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
        "beliefs": beliefs_aggregate(&missions),
    })
}

/// What the mission knew of its losses, pooled over the runs: how many were lost, known (by
/// detector), never known, taken for lost without being lost; the faults reported (DAFD, DNFD),
/// and those on vehicles not lost; the delay from a loss to the mission knowing and to the re-plan
/// it caused (median and range).
fn beliefs_aggregate(missions: &[&MissionRecord]) -> Value {
    let all: Vec<_> = missions.iter().flat_map(|m| m.known_losses.iter()).collect();
    let lost: Vec<_> = all.iter().filter(|k| k.lost_at_s.is_some()).collect();
    let mut by: BTreeMap<String, u64> = BTreeMap::new();
    for k in &lost {
        if let (Some(_), Some(d)) = (k.known_at_s, &k.by) {
            *by.entry(d.clone()).or_default() += 1;
        }
    }
    let spread = |xs: Vec<f64>| {
        let lo = xs.iter().copied().reduce(f64::min);
        let hi = xs.iter().copied().reduce(f64::max);
        json!({ "n": xs.len(), "median": median(&xs), "min": lo, "max": hi })
    };
    let known: Vec<f64> = lost.iter().filter_map(|k| Some(k.known_at_s? - k.lost_at_s?)).collect();
    json!({
        "losses": lost.len(),
        "known": known.len(),
        "known_by": by,
        "never_known": lost.len() - known.len(),
        "taken_for_lost_not_lost": all.len() - lost.len(),
        "faults_reported": missions.iter().map(|m| m.known_faults.len()).sum::<usize>(),
        "faults_reported_not_lost": missions
            .iter()
            .flat_map(|m| {
                let lost = |v: u32| m.known_losses.iter().any(|k| k.vehicle == v && k.lost_at_s.is_some());
                m.known_faults.iter().filter(move |f| !lost(f.vehicle))
            })
            .count(),
        "known_after_loss_s": spread(known),
        "replan_after_loss_s": spread(lost.iter().filter_map(|k| k.replan_delay_s).collect()),
    })
}

/// Per faulty vehicle (pooled over runs, and by vehicle id): its first detection after onset,
/// split by whether a healthy vehicle had already been expelled, or its miss.
#[derive(Default)]
struct FaultTally {
    faulty: u64,
    clean: u64,
    after_healthy: u64,
    delays_s: Vec<f64>,
    by_detector: BTreeMap<String, u64>,
}

impl FaultTally {
    fn json(&self) -> Map<String, Value> {
        let mut m = delay_fields(&self.delays_s);
        let missed = self.faulty - self.clean - self.after_healthy;
        m.insert("faulty".into(), json!(self.faulty));
        m.insert("detected_first".into(), rate(self.clean, self.faulty));
        m.insert("detected_after_healthy_expelled".into(), rate(self.after_healthy, self.faulty));
        m.insert("detected".into(), rate(self.clean + self.after_healthy, self.faulty));
        m.insert("missed".into(), rate(missed, self.faulty));
        m.insert("first_detector".into(), json!(self.by_detector));
        m
    }
}

/// Change-test windows of never-faulty vehicles: the scenario's test and the paper's.
#[derive(Default)]
struct Windows {
    windows: u64,
    changed: u64,
    paper_windows: u64,
    paper_changed: u64,
}

impl Windows {
    fn json(&self) -> Map<String, Value> {
        let frac = |x: u64, n: u64| if n > 0 { Some(x as f64 / n as f64) } else { None };
        let mut m = Map::new();
        m.insert("windows".into(), json!(self.windows));
        m.insert("changed".into(), json!(self.changed));
        m.insert("changed_per_window".into(), json!(frac(self.changed, self.windows)));
        m.insert("changed_per_window_ci95".into(), json!(clopper_pearson_95(self.changed, self.windows)));
        m.insert("upper_95".into(), json!(clopper_pearson_upper_95(self.changed, self.windows)));
        m.insert("paper_windows".into(), json!(self.paper_windows));
        m.insert("paper_changed".into(), json!(self.paper_changed));
        m.insert("paper_changed_per_window".into(), json!(frac(self.paper_changed, self.paper_windows)));
        m.insert(
            "paper_changed_per_window_ci95".into(),
            json!(clopper_pearson_95(self.paper_changed, self.paper_windows)),
        );
        m.insert(
            "paper_upper_95".into(),
            json!(clopper_pearson_upper_95(self.paper_changed, self.paper_windows)),
        );
        m
    }
}

/// Detection figures over runs (docs/aggregate.md names every field): per (detector, monitor,
/// suspect) pair the runs that detected, of the runs whose suspect was faulty, and the delay
/// from the suspect's first fault onset; per faulty vehicle its first detection, split into
/// those before and after a healthy vehicle was expelled, and its misses, listed with their
/// seeds; the runs naming and expelling a healthy vehicle, and how many healthy vehicles each
/// run expelled; F = 1 episodes per monitor-hour on never-faulty suspects; and the change
/// test's "changed" windows of never-faulty vehicles (corners included: a corner is a real
/// heading change, so this is a false-alarm rate only on straights), pooled and per monitor.
fn detection_aggregate(runs: &[RunRecord]) -> Value {
    let mut pairs: BTreeMap<(&str, u32, u32), Vec<f64>> = BTreeMap::new();
    let mut suspect_faulty_runs = BTreeMap::<u32, u64>::new();
    let (mut false_runs, mut expelling_runs, mut false_pairs) = (0u64, 0u64, BTreeMap::<String, u64>::new());
    let mut expelled_per_run = Vec::<u64>::new();
    let mut lost_detections = 0u64;
    let (mut pooled, mut by_vehicle) = (FaultTally::default(), BTreeMap::<u32, FaultTally>::new());
    let mut misses = Vec::new();
    let (mut f1, mut monitored_s) = (0u64, 0.0f64);
    let (mut windows, mut windows_by_monitor) = (Windows::default(), BTreeMap::<u32, Windows>::new());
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
        let onset = fault_onsets(r);
        let judged = judge(r);
        let mut run_pairs = BTreeMap::<(&str, u32, u32), f64>::new();
        let (mut any_false, mut healthy_expelled, mut first_healthy_expelled_s) = (false, 0u64, None::<f64>);
        for j in &judged {
            let d = j.detection;
            match j.named {
                Named::Faulty { delay_s } => {
                    run_pairs.entry((&d.detector, d.monitor, d.suspect)).or_insert(delay_s);
                }
                Named::Lost => lost_detections += 1,
                Named::Healthy => {
                    any_false = true;
                    *false_pairs
                        .entry(format!("{} {}->{}", d.detector, d.monitor, d.suspect))
                        .or_default() += 1;
                    if j.expelled {
                        healthy_expelled += 1;
                        first_healthy_expelled_s.get_or_insert(d.time_s);
                    }
                }
            }
        }
        for (k, delay_s) in run_pairs {
            pairs.entry(k).or_default().push(delay_s);
        }
        false_runs += u64::from(any_false);
        expelling_runs += u64::from(healthy_expelled > 0);
        let slot = healthy_expelled as usize;
        if expelled_per_run.len() <= slot {
            expelled_per_run.resize(slot + 1, 0);
        }
        expelled_per_run[slot] += 1;
        for (&v, &t0) in &onset {
            *suspect_faulty_runs.entry(v).or_default() += 1;
            let first =
                judged.iter().find(|j| j.detection.suspect == v && matches!(j.named, Named::Faulty { .. }));
            for tally in [&mut pooled, by_vehicle.entry(v).or_default()] {
                tally.faulty += 1;
                let Some(j) = first else { continue };
                let d = j.detection;
                if first_healthy_expelled_s.is_some_and(|t| t < d.time_s) {
                    tally.after_healthy += 1;
                } else {
                    tally.clean += 1;
                }
                tally.delays_s.push(d.time_s - t0);
                *tally.by_detector.entry(d.detector.clone()).or_default() += 1;
            }
            if first.is_none() {
                misses.push(json!({ "seed": r.seed, "vehicle": v, "onset_s": t0 }));
            }
        }
        for m in r.detectors.iter().filter(|m| !onset.contains_key(&m.vehicle)) {
            for w in [&mut windows, windows_by_monitor.entry(m.vehicle).or_default()] {
                w.windows += m.windows;
                w.changed += m.windows_changed;
                w.paper_windows += m.paper_windows;
                w.paper_changed += m.paper_windows_changed;
            }
        }
        for m in &r.detectors {
            for s in m.suspects.iter().filter(|s| !onset.contains_key(&s.suspect)) {
                f1 += s.dnfd_f1_episodes;
                monitored_s += s.dnfd_monitored_s;
                let e = dafd_max.entry(format!("{}->{}", m.vehicle, s.suspect)).or_insert(0.0);
                *e = e.max(s.dafd_max_residual_m);
            }
        }
    }
    let n_runs = runs.len() as u64;
    let pair_rows: Vec<Value> = pairs
        .iter()
        .map(|(&(det, mon, sus), d)| {
            let of = suspect_faulty_runs.get(&sus).copied().unwrap_or(0);
            let mut row = delay_fields(d);
            row.insert("detector".into(), json!(det));
            row.insert("monitor".into(), json!(mon));
            row.insert("suspect".into(), json!(sus));
            row.insert("runs_detected".into(), json!(d.len()));
            row.insert("detected".into(), rate(d.len() as u64, of));
            Value::Object(row)
        })
        .collect();
    let mut faults = pooled.json();
    faults.insert("misses".into(), Value::Array(misses));
    faults.insert(
        "by_vehicle".into(),
        Value::Array(
            by_vehicle
                .iter()
                .map(|(v, t)| {
                    let mut row = t.json();
                    row.insert("vehicle".into(), json!(v));
                    Value::Object(row)
                })
                .collect(),
        ),
    );
    let mut change_test = windows.json();
    change_test.insert(
        "by_monitor".into(),
        Value::Array(
            windows_by_monitor
                .iter()
                .map(|(v, w)| {
                    let mut row = w.json();
                    row.insert("vehicle".into(), json!(v));
                    Value::Object(row)
                })
                .collect(),
        ),
    );
    json!({
        "true_detections": pair_rows,
        "faults": faults,
        "runs_with_false_detection": false_runs,
        "runs_naming_healthy": rate(false_runs, n_runs),
        "runs_expelling_healthy": rate(expelling_runs, n_runs),
        "healthy_expelled_runs": expelled_per_run,
        "false_detections": false_pairs,
        "detections_of_lost_vehicles": lost_detections,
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
        "change_test": change_test,
        "by_detector": super::by_detector::by_detector(runs),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run of vehicles 1–4: `faults` as (vehicle, onset s), `detections` as (detector,
    /// monitor, suspect, time s), vehicle 4 lost at `lost_4_s`; the change test of vehicles 3
    /// and 4 saw 100 windows each, 3 changed on vehicle 3.
    fn run(
        seed: u64,
        faults: &[(u32, f64)],
        detections: &[(&str, u32, u32, f64)],
        lost_4_s: Option<f64>,
    ) -> RunRecord {
        let vehicles: Vec<Value> = (1..=4u32)
            .map(|id| {
                let lost = if id == 4 { lost_4_s } else { None };
                json!({ "id": id, "status": if lost.is_some() { "lost" } else { "healthy" }, "lost_at_s": lost })
            })
            .collect();
        let stats = |v: u32, changed: u64| {
            json!({ "vehicle": v, "windows": 100, "windows_changed": changed, "paper_windows": 10,
                    "paper_windows_changed": 1, "suspects": [] })
        };
        RunRecord::from_json(&json!({
            "seed": seed, "events": 1, "fingerprint": "00", "vehicles": vehicles,
            "faults": faults.iter().map(|(v, t)| json!({ "vehicle": v, "onset_s": t })).collect::<Vec<_>>(),
            "collisions": [],
            "detections": detections.iter()
                .map(|(d, m, s, t)| json!({ "detector": d, "monitor": m, "suspect": s, "time_s": t }))
                .collect::<Vec<_>>(),
            "reconfigurations": [],
            "detectors": [stats(2, 0), stats(3, 3), stats(4, 0)],
        }))
        .unwrap()
    }

    #[test]
    fn by_detector_counts_every_name_s_namings_first_detections_delays_and_healthy_runs() {
        let runs = [
            run(
                1,
                &[(2, 100.0)],
                &[("DAFD", 3, 2, 101.8), ("CHI2", 3, 2, 102.0), ("CHI2", 4, 3, 150.0)],
                None,
            ),
            run(2, &[(2, 100.0)], &[("CHI2", 3, 2, 100.5), ("PROXIMITY", 3, 2, 110.0)], None),
            run(3, &[], &[], None),
        ];
        let b = aggregate(&runs)["detection"]["by_detector"].clone();
        let names: Vec<&String> = b.as_object().unwrap().keys().collect();
        assert_eq!(names, ["CHI2", "DAFD", "PROXIMITY"]);
        let row = |d: &str| {
            let r = &b[d];
            (
                r["alarms"].as_u64().unwrap(),
                r["named_faulty"]["count"].as_u64().unwrap(),
                r["named_faulty"]["of"].as_u64().unwrap(),
                r["first"].as_u64().unwrap(),
                r["delay_s_median"].as_f64().unwrap(),
                r["runs_naming_healthy"]["count"].as_u64().unwrap(),
                r["runs_naming_healthy"]["of"].as_u64().unwrap(),
            )
        };
        assert_eq!(row("CHI2"), (3, 2, 2, 1, 1.25, 1, 3));
        let d = row("DAFD");
        assert_eq!((d.0, d.1, d.2, d.3, d.5, d.6), (1, 1, 2, 1, 0, 3));
        assert!((d.4 - 1.8).abs() < 1e-9, "{}", d.4);
        assert_eq!(row("PROXIMITY"), (1, 1, 2, 0, 10.0, 0, 3));
    }

    #[test]
    fn each_faulty_vehicle_is_detected_first_after_a_healthy_expulsion_or_listed_as_missed() {
        let runs = [
            // 2 faulty at 100 s, flagged by 3 at 102 s: a clean first detection.
            run(1, &[(2, 100.0)], &[("DAFD", 3, 2, 102.0)], None),
            // 3 flags its healthy leader 2 first; 4 then flags the faulty 3.
            run(2, &[(3, 100.0)], &[("DNFD", 3, 2, 101.0), ("DAFD", 4, 3, 104.0)], None),
            // 2 faulty, never flagged; 4 lost at 50 s and flagged by proximity.
            run(3, &[(2, 100.0)], &[("PROXIMITY", 3, 4, 51.0)], Some(50.0)),
            // A flag of 2 before its fault is a false one, and two healthy vehicles expelled.
            run(4, &[(2, 100.0)], &[("DNFD", 3, 2, 90.0), ("DNFD", 4, 3, 95.0)], None),
        ];
        let d = &aggregate(&runs)["detection"];
        let f = &d["faults"];
        assert_eq!(f["faulty"], 4);
        assert_eq!(f["detected_first"]["count"], 1);
        assert_eq!(f["detected_after_healthy_expelled"]["count"], 1);
        assert_eq!(f["missed"]["count"], 2);
        assert_eq!(f["missed"]["of"], 4);
        assert_eq!(
            f["misses"],
            json!([
                { "seed": 3, "vehicle": 2, "onset_s": 100.0 },
                { "seed": 4, "vehicle": 2, "onset_s": 100.0 },
            ])
        );
        assert_eq!(f["delay_s_median"], 3.0, "the true median of 2 s and 4 s");
        assert_eq!(f["first_detector"], json!({ "DAFD": 2 }));
        let by_2 = &f["by_vehicle"][0];
        assert_eq!((by_2["vehicle"].clone(), by_2["faulty"].clone()), (json!(2), json!(3)));
        assert_eq!(by_2["missed"]["count"], 2);
        assert_eq!(d["runs_with_false_detection"], 2);
        assert_eq!(d["runs_naming_healthy"]["count"], 2);
        assert_eq!(d["runs_expelling_healthy"]["count"], 2);
        assert_eq!(d["healthy_expelled_runs"], json!([2, 1, 1]), "runs with 0, 1 and 2 expelled");
        assert_eq!(d["detections_of_lost_vehicles"], 1);
        let pair = &d["true_detections"][0];
        assert_eq!((pair["detector"].clone(), pair["suspect"].clone()), (json!("DAFD"), json!(2)));
        assert_eq!(pair["runs_detected"], 1);
        assert_eq!(pair["detected"]["of"], 3, "of the runs in which 2 was faulty");
    }

    #[test]
    fn a_detection_from_or_about_an_expelled_vehicle_expels_nobody() {
        let r = run(1, &[], &[("DNFD", 3, 2, 10.0), ("DNFD", 2, 1, 11.0), ("DAFD", 4, 2, 12.0)], None);
        let expelled: Vec<bool> = judge(&r).iter().map(|j| j.expelled).collect();
        assert_eq!(expelled, [true, false, false]);
        assert_eq!(aggregate(&[r])["detection"]["healthy_expelled_runs"], json!([0, 1]));
    }

    /// Collisions count per run and between healthy vehicles; the closest approach names its
    /// run, time and pair.
    #[test]
    fn collisions_and_the_closest_approach_are_counted_per_run() {
        let with = |seed: u64, collisions: Value, sep: f64| {
            let v = json!({
                "seed": seed, "events": 1, "fingerprint": "00", "vehicles": [], "faults": [],
                "collisions": collisions, "detections": [], "reconfigurations": [], "detectors": [],
                "formation": { "spacing_error_rms_m": 0.5, "min_separation_m": sep,
                               "min_separation_time_s": 12.5, "min_separation_pair": [3, 4] },
            });
            RunRecord::from_json(&v).unwrap()
        };
        let runs = [
            with(1, json!([]), 2.0),
            with(2, json!([{ "time_s": 5.0, "vehicles": [1, 2], "faulty": [2] }]), 1.2),
            with(
                3,
                json!([{ "time_s": 5.0, "vehicles": [1, 2], "faulty": [] },
                           { "time_s": 6.0, "vehicles": [3, 4], "faulty": [] }]),
                1.4,
            ),
        ];
        let a = aggregate(&runs);
        let c = &a["collisions"];
        assert_eq!(c["runs_with_collision"]["count"], 2);
        assert_eq!(c["runs_with_collision_between_healthy"]["count"], 1);
        assert_eq!(c["runs_with_collision_between_healthy"]["ci95"], json!(clopper_pearson_95(1, 3)));
        assert_eq!((c["collisions"].clone(), c["collisions_between_healthy"].clone()), (json!(3), json!(2)));
        assert_eq!(c["seeds"], json!([2, 3]));
        assert_eq!(
            a["closest_approach"],
            json!({ "seed": 2, "min_separation_m": 1.2, "time_s": 12.5, "vehicles": [3, 4] })
        );
    }

    #[test]
    fn every_rate_has_its_exact_interval_and_the_change_test_counts_windows_per_monitor() {
        let runs = [run(1, &[(2, 100.0)], &[], None), run(2, &[], &[], None)];
        let c = &aggregate(&runs)["detection"]["change_test"];
        // Vehicle 2 was faulty in run 1: its windows count only in run 2.
        assert_eq!((c["windows"].clone(), c["changed"].clone()), (json!(500), json!(6)));
        assert_eq!(c["changed_per_window"], 6.0 / 500.0);
        let [lo, hi] = clopper_pearson_95(6, 500).unwrap();
        assert_eq!(c["changed_per_window_ci95"], json!([lo, hi]));
        let by: Vec<(u64, u64)> = c["by_monitor"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| (m["vehicle"].as_u64().unwrap(), m["windows"].as_u64().unwrap()))
            .collect();
        assert_eq!(by, [(2, 100), (3, 200), (4, 200)]);
        assert_eq!(c["by_monitor"][1]["changed"], 6);
        assert_eq!(rate(0, 0), json!({ "count": 0, "of": 0, "rate": null, "ci95": null }));
        assert_eq!(rate(1, 10)["ci95"], json!(clopper_pearson_95(1, 10)));
    }
}
