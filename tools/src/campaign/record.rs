//! The typed view of one run's summary that campaign figures are computed from.
//!
//! A campaign file holds every run's `RunSummary` as JSON; `merge` reads them back from files, so
//! the aggregate reads them as JSON too, through these types, whether the runs were just
//! simulated or come from shards. Every field the aggregate uses is required: a summary without
//! it (a renamed `RunSummary` field, a hand-edited file) is an error naming the field, never a
//! figure of zeros. A nullable field (`Option`) must be present and may be null; only the
//! sections `RunSummary` omits when they do not apply (`formation`, `network`, `mission`,
//! `min_separation_after_reconfiguration_m`) may be absent. Field names are `RunSummary`'s;
//! `models/src/summary.rs` pins their meaning and units. Fields the aggregate does not use are
//! ignored.

use anyhow::{Context as _, Result};
use models::summary::{MonitorStats, NetworkSummary};
use serde::Deserialize;
use serde_json::Value;

/// One run, as the aggregate and the CSV read it.
#[derive(Clone, Debug, Deserialize)]
pub struct RunRecord {
    /// Master seed.
    pub seed: u64,
    /// Events delivered.
    pub events: u64,
    /// Final fingerprint.
    pub fingerprint: String,
    /// Every vehicle.
    pub vehicles: Vec<VehicleRecord>,
    /// Faults that have begun.
    pub faults: Vec<FaultRecord>,
    /// Envelope contacts.
    pub collisions: Vec<CollisionRecord>,
    /// Detections.
    pub detections: Vec<DetectionRecord>,
    /// Re-attachments.
    pub reconfigurations: Vec<ReconfigurationRecord>,
    /// Detector statistics per vehicle.
    pub detectors: Vec<MonitorStats>,
    /// Formation figures; absent in PHOLD worlds.
    #[serde(default)]
    pub formation: Option<FormationRecord>,
    /// Network counters; absent without a network.
    #[serde(default)]
    pub network: Option<NetworkSummary>,
    /// The mission's outcome; absent without a mission.
    #[serde(default)]
    pub mission: Option<MissionRecord>,
}

/// One vehicle at the end of a run.
#[derive(Clone, Debug, Deserialize)]
pub struct VehicleRecord {
    /// The paper's id (as faults and detections name it).
    pub id: u32,
    /// `"healthy"`, `"faulty"` or `"lost"`.
    pub status: String,
    /// When it was lost, s; null if it was not.
    #[serde(deserialize_with = "Option::deserialize")]
    pub lost_at_s: Option<f64>,
}

impl VehicleRecord {
    /// Whether the vehicle was lost.
    pub fn is_lost(&self) -> bool {
        self.status == "lost"
    }
}

/// One injected fault.
#[derive(Clone, Debug, Deserialize)]
pub struct FaultRecord {
    /// Faulty vehicle id.
    pub vehicle: u32,
    /// Onset, s.
    pub onset_s: f64,
}

/// One contact between two envelopes.
#[derive(Clone, Debug, Deserialize)]
pub struct CollisionRecord {
    /// When, s.
    pub time_s: f64,
    /// The two vehicles' ids.
    pub vehicles: [u32; 2],
    /// Of those, the ones that were faulty when they touched.
    pub faulty: Vec<u32>,
}

/// One detection.
#[derive(Clone, Debug, Deserialize)]
pub struct DetectionRecord {
    /// `"DAFD"`, `"DNFD"` or `"PROXIMITY"`.
    pub detector: String,
    /// The detecting vehicle.
    pub monitor: u32,
    /// The vehicle flagged.
    pub suspect: u32,
    /// When, s.
    pub time_s: f64,
}

/// One re-attachment.
#[derive(Clone, Debug, Deserialize)]
pub struct ReconfigurationRecord {
    /// Time until its spacing settled, s; null if it never did.
    #[serde(deserialize_with = "Option::deserialize")]
    pub settled_after_s: Option<f64>,
}

/// Formation figures over the run.
#[derive(Clone, Debug, Deserialize)]
pub struct FormationRecord {
    /// RMS spacing error, m; null when nothing was scored.
    #[serde(deserialize_with = "Option::deserialize")]
    pub spacing_error_rms_m: Option<f64>,
    /// Closest approach of two healthy airborne airships, m; null if none.
    #[serde(deserialize_with = "Option::deserialize")]
    pub min_separation_m: Option<f64>,
    /// When it was reached, s; null if none.
    #[serde(deserialize_with = "Option::deserialize")]
    pub min_separation_time_s: Option<f64>,
    /// The pair's ids; null if none.
    #[serde(deserialize_with = "Option::deserialize")]
    pub min_separation_pair: Option<[u32; 2]>,
    /// The same from the first re-attachment on; absent when nothing re-attached.
    #[serde(default)]
    pub min_separation_after_reconfiguration_m: Option<f64>,
}

/// The mission's outcome.
#[derive(Clone, Debug, Deserialize)]
pub struct MissionRecord {
    /// Munitions delivered (−J of eq. (16)).
    pub munitions_delivered: f64,
    /// Munitions fired at zones.
    pub munitions_fired: u32,
    /// Vehicles hit.
    pub vehicles_lost: u32,
    /// Per formation.
    pub formations: Vec<MissionFormationRecord>,
    /// Every vehicle lost or taken for lost, and what the mission knew of it.
    pub known_losses: Vec<KnownLossRecord>,
    /// Every vehicle a DAFD or DNFD alarm named to the mission.
    pub known_faults: Vec<KnownFaultRecord>,
}

/// One vehicle a DAFD or DNFD alarm named to the mission.
#[derive(Clone, Debug, Deserialize)]
pub struct KnownFaultRecord {
    /// Vehicle id.
    pub vehicle: u32,
}

/// What the mission knew of one lost vehicle (or one it took for lost).
#[derive(Clone, Debug, Deserialize)]
pub struct KnownLossRecord {
    /// Vehicle id.
    pub vehicle: u32,
    /// When it was lost, s; null: it was not (a false alarm).
    #[serde(deserialize_with = "Option::deserialize")]
    pub lost_at_s: Option<f64>,
    /// When the mission had the alarm that named it, s; null: nobody detected it.
    #[serde(deserialize_with = "Option::deserialize")]
    pub known_at_s: Option<f64>,
    /// The detector of that alarm.
    #[serde(deserialize_with = "Option::deserialize")]
    pub by: Option<String>,
    /// From the loss to the re-plan it caused, s.
    #[serde(deserialize_with = "Option::deserialize")]
    pub replan_delay_s: Option<f64>,
}

/// One formation's mission.
#[derive(Clone, Debug, Deserialize)]
pub struct MissionFormationRecord {
    /// When its leading group reached the target, s; null if it did not.
    #[serde(deserialize_with = "Option::deserialize")]
    pub reached_target_at_s: Option<f64>,
}

impl RunRecord {
    /// Reads one run summary; the error names the field that is missing or mistyped.
    pub fn from_json(run: &Value) -> Result<RunRecord> {
        RunRecord::deserialize(run).with_context(|| match run.get("seed") {
            Some(seed) => format!("run summary of seed {seed}"),
            None => "a run summary without a seed".to_owned(),
        })
    }

    /// Vehicles lost in the run.
    pub fn vehicles_lost(&self) -> usize {
        self.vehicles.iter().filter(|v| v.is_lost()).count()
    }
}

/// Reads every run summary of a campaign, in order.
pub fn records(runs: &[Value]) -> Result<Vec<RunRecord>> {
    runs.iter().map(RunRecord::from_json).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run() -> Value {
        serde_json::json!({
            "seed": 4, "events": 10, "fingerprint": "00",
            "vehicles": [{ "id": 1, "status": "lost", "lost_at_s": 3.0 }],
            "faults": [], "collisions": [], "detections": [],
            "reconfigurations": [{ "settled_after_s": null }], "detectors": [],
            "formation": { "spacing_error_rms_m": 0.5, "min_separation_m": null,
                           "min_separation_time_s": null, "min_separation_pair": null },
        })
    }

    #[test]
    fn a_complete_summary_reads_with_its_absent_sections_as_none() {
        let r = RunRecord::from_json(&run()).unwrap();
        assert_eq!(r.vehicles_lost(), 1);
        assert!(r.network.is_none() && r.mission.is_none());
        let f = r.formation.unwrap();
        assert_eq!((f.spacing_error_rms_m, f.min_separation_m), (Some(0.5), None));
    }

    #[test]
    fn a_missing_field_is_an_error_naming_it_never_a_zero_or_a_null() {
        for (section, field) in [
            (None, "events"),
            (Some("vehicles"), "lost_at_s"),
            (Some("formation"), "spacing_error_rms_m"),
            (Some("formation"), "min_separation_m"),
            (Some("formation"), "min_separation_pair"),
            (None, "collisions"),
        ] {
            let mut v = run();
            let obj = match section {
                Some("vehicles") => v["vehicles"][0].as_object_mut().unwrap(),
                Some(s) => v[s].as_object_mut().unwrap(),
                None => v.as_object_mut().unwrap(),
            };
            obj.remove(field);
            let e = format!("{:#}", RunRecord::from_json(&v).unwrap_err());
            assert!(e.contains("seed 4") && e.contains(&format!("missing field `{field}`")), "{e}");
        }
        let mut v = run();
        v["reconfigurations"][0].as_object_mut().unwrap().remove("settled_after_s");
        assert!(RunRecord::from_json(&v).is_err());
    }
}
