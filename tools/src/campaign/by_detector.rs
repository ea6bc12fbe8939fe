//! The aggregate's figures per detector name (`detection.by_detector`, docs/aggregate.md): for
//! every detector that raised an alarm in any run (DAFD, DNFD, PROXIMITY or a user's), how often it
//! named a faulty vehicle at or after its onset, how late, how often it made the first detection,
//! and how many runs it named a healthy vehicle in. A sweep's plots draw one curve per name from it.

use std::collections::BTreeMap;

use serde_json::{Value, json};

use super::judge::{Named, delay_fields, fault_onsets, judge, rate};
use super::record::RunRecord;

/// One detector's tally over runs.
#[derive(Default)]
struct Tally {
    alarms: u64,
    named: u64,
    delays_s: Vec<f64>,
    first: u64,
    healthy_runs: u64,
}

/// Per detector name, over `runs` (each faulty vehicle of each run is one trial):
/// - `alarms`: its alarms, all runs;
/// - `named_faulty`: the trials in which it named the faulty vehicle at or after the onset, from
///   any monitor, whether or not another detector did first, with the exact interval;
/// - `delay_s_*`: the delay of its first such naming in each of those trials;
/// - `first`: the trials in which its detection was the vehicle's first;
/// - `runs_naming_healthy`: runs in which it named a healthy vehicle, with the exact interval.
pub fn by_detector(runs: &[RunRecord]) -> Value {
    let mut tallies = BTreeMap::<String, Tally>::new();
    let mut trials = 0u64;
    for r in runs {
        let judged = judge(r);
        for j in &judged {
            tallies.entry(j.detection.detector.clone()).or_default().alarms += 1;
        }
        for (name, t) in &mut tallies {
            let healthy = judged.iter().any(|j| &j.detection.detector == name && j.named == Named::Healthy);
            t.healthy_runs += u64::from(healthy);
        }
        for &v in fault_onsets(r).keys() {
            trials += 1;
            let of_v = |j: &&super::judge::Judged<'_>| j.detection.suspect == v;
            let mut first = true;
            let mut seen = Vec::<&str>::new();
            for j in judged.iter().filter(of_v) {
                let Named::Faulty { delay_s } = j.named else { continue };
                let name = j.detection.detector.as_str();
                let t = tallies.entry(name.to_owned()).or_default();
                t.first += u64::from(first);
                first = false;
                if !seen.contains(&name) {
                    seen.push(name);
                    t.named += 1;
                    t.delays_s.push(delay_s);
                }
            }
        }
    }
    let rows: serde_json::Map<String, Value> = tallies
        .into_iter()
        .map(|(name, t)| {
            let mut row = delay_fields(&t.delays_s);
            row.insert("alarms".into(), json!(t.alarms));
            row.insert("named_faulty".into(), rate(t.named, trials));
            row.insert("first".into(), json!(t.first));
            row.insert("runs_naming_healthy".into(), rate(t.healthy_runs, runs.len() as u64));
            (name, Value::Object(row))
        })
        .collect();
    Value::Object(rows)
}
