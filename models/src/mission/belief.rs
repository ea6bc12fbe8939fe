//! What the mission believes of its vehicles, learnt only from the alarms they broadcast.
//!
//! The mission layer never reads the plant's truth, nor its own hit draws, to know who is lost or
//! faulty: it receives every vehicle's alarms (DAFD, DNFD, PROXIMITY) on the same reliable channel
//! as the onboard computers, the network's alarm latency after they were raised
//! ([`crate::network::alarm_latency`]), and applies the trust rule of the formation views
//! ([`crate::detect::monitor::Detectors::alarm`]): an alarm raised by a vehicle already excluded, or
//! about one already excluded, is ignored. So the mission accepts exactly the alarms every view
//! accepts, in the same order.
//!
//! A PROXIMITY alarm says the suspect is lost (its follower's sensor lost it, or the vehicle ahead
//! of a tail saw it missing or far out of its slot: docs/detection.md); a DAFD or DNFD alarm says
//! it is faulty, and the mission's [`OnFaulty`] setting says what then becomes of it. A false
//! alarm misleads the mission as it misleads the views; a loss that no alarm names is never known.
//! Times in s.

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};

use crate::event::{Alarm, Detector};

/// What the mission does with a vehicle a DAFD or DNFD alarm names (the scenario's
/// `mission.on_faulty`; a PROXIMITY alarm always means lost).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
pub enum OnFaulty {
    /// It stays in its group and counts in the game state (the detection layer still takes it out
    /// of the formation graph: it follows at the expelled altitude).
    Keep,
    /// It leaves its group: it is detached and flies a leg back to the base; the game state no
    /// longer counts it.
    SendHome,
    /// It leaves its group and the game state counts it as lost (the paper's N^v counts healthy
    /// vehicles only).
    CountAsLost,
}

impl OnFaulty {
    /// Its name in summaries.
    pub fn name(self) -> &'static str {
        match self {
            OnFaulty::Keep => "keep",
            OnFaulty::SendHome => "send_home",
            OnFaulty::CountAsLost => "count_as_lost",
        }
    }
}

/// What an accepted alarm made of its suspect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Taken {
    /// Lost (PROXIMITY).
    Lost,
    /// Faulty (DAFD, DNFD).
    Faulty,
}

impl Taken {
    /// What a detector's alarm says of its suspect.
    pub fn of(d: Detector) -> Taken {
        match d {
            Detector::Proximity => Taken::Lost,
            Detector::Dafd | Detector::Dnfd | Detector::User(_) => Taken::Faulty,
        }
    }

    /// Its name in summaries: `"lost"` or `"faulty"`.
    pub fn name(self) -> &'static str {
        match self {
            Taken::Lost => "lost",
            Taken::Faulty => "faulty",
        }
    }
}

/// One alarm the mission accepted: the first, and only, word it gets on its suspect.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Report {
    /// The suspect (vehicle index).
    pub vehicle: u32,
    /// The monitor that raised it (vehicle index).
    pub monitor: u32,
    /// Its detector.
    pub by: Detector,
    /// When the monitor raised it, s.
    pub raised_s: f64,
    /// When the mission had it, s.
    pub known_s: f64,
    /// What it says of the suspect.
    pub taken: Taken,
    /// Whether the suspect left its group's game state (lost, or faulty and not kept).
    pub removed: bool,
    /// When the group re-derived its choice because of it, s (None: it did not, for instance at its
    /// target, or the suspect was kept).
    pub replan_s: Option<f64>,
}

/// The mission's beliefs: the suspects so far, and every accepted alarm in arrival order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Beliefs {
    excluded: BTreeSet<u32>,
    /// Every accepted alarm, in the order the mission had them.
    pub reports: Vec<Report>,
}

impl Beliefs {
    /// An alarm reaches the mission at `now_s`: the report it makes, if the trust rule accepts it
    /// (the suspect is then excluded, as in every view).
    pub fn accept(&mut self, a: &Alarm, now_s: f64, on_faulty: OnFaulty) -> Option<Report> {
        if self.excluded.contains(&a.monitor) || self.excluded.contains(&a.suspect) {
            return None;
        }
        self.excluded.insert(a.suspect);
        let taken = Taken::of(a.detector);
        let r = Report {
            vehicle: a.suspect,
            monitor: a.monitor,
            by: a.detector,
            raised_s: a.time_ns as f64 * 1e-9,
            known_s: now_s,
            taken,
            removed: taken == Taken::Lost || on_faulty != OnFaulty::Keep,
            replan_s: None,
        };
        self.reports.push(r);
        Some(r)
    }

    /// The report on vehicle `v`, if any.
    pub fn report(&self, v: u32) -> Option<&Report> {
        self.reports.iter().find(|r| r.vehicle == v)
    }

    /// Notes that the last report made its group re-derive its choice at `now_s`.
    pub fn replanned(&mut self, now_s: f64) {
        if let Some(r) = self.reports.last_mut() {
            r.replan_s = Some(now_s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn alarm(detector: Detector, monitor: u32, suspect: u32) -> Alarm {
        Alarm { detector, monitor, suspect, time_ns: 2_000_000_000, score: 0.0 }
    }

    #[test]
    fn alarms_from_or_about_excluded_vehicles_are_ignored_as_the_views_ignore_them() {
        let mut b = Beliefs::default();
        let r = b.accept(&alarm(Detector::Proximity, 2, 1), 2.5, OnFaulty::Keep).unwrap();
        assert_eq!((r.vehicle, r.taken, r.removed, r.raised_s, r.known_s), (1, Taken::Lost, true, 2.0, 2.5));
        assert!(
            b.accept(&alarm(Detector::Dafd, 1, 0), 3.0, OnFaulty::Keep).is_none(),
            "from an excluded monitor"
        );
        assert!(
            b.accept(&alarm(Detector::Dafd, 0, 1), 3.0, OnFaulty::Keep).is_none(),
            "about an excluded suspect"
        );
        assert_eq!(b.reports.len(), 1);
    }

    #[test]
    fn a_faulty_vehicle_is_removed_unless_it_is_kept() {
        for (on, removed) in
            [(OnFaulty::Keep, false), (OnFaulty::SendHome, true), (OnFaulty::CountAsLost, true)]
        {
            let mut b = Beliefs::default();
            let r = b.accept(&alarm(Detector::Dnfd, 2, 1), 2.5, on).unwrap();
            assert_eq!((r.taken, r.removed), (Taken::Faulty, removed), "{on:?}");
        }
    }
}
