//! Validation: from the raw [`ScenarioFile`] to a typed [`Scenario`], every error with its path.

use engine::NS_PER_S;

use super::checker::Checker;
use super::error::ScenarioError;
use super::schema::{ScenarioFile, WorldSpec};
use super::validated::{Scenario, World};
use crate::detect::api::Registry;
use crate::phold::PholdParams;

/// Most PHOLD events pending at the start (memory: about 40 bytes each).
const PHOLD_INITIAL_EVENTS_MAX: u64 = 100_000_000;

/// Largest PHOLD mean increment, s: keeps every event time far inside the u64 ns range.
const MEAN_INCREMENT_S_MAX: f64 = 1e6;

pub(crate) fn validate(raw: &ScenarioFile, registry: &Registry) -> Result<Scenario, Vec<ScenarioError>> {
    let mut c = Checker::default();
    if raw.name.trim().is_empty() {
        c.fail("name", "must not be empty");
    }
    let duration = c.duration_s("duration_s", raw.duration_s);
    let world = match &raw.world {
        WorldSpec::Phold { lps, init_events, remote_prob, mean_increment_s } => {
            if *lps == 0 {
                c.out_of_range("world.Phold.lps", "must be at least 1");
            }
            if *init_events == 0 {
                c.out_of_range("world.Phold.init_events", "must be at least 1");
            }
            c.probability("world.Phold.remote_prob", *remote_prob);
            c.positive("world.Phold.mean_increment_s", *mean_increment_s);
            if *mean_increment_s > MEAN_INCREMENT_S_MAX {
                c.fail(
                    "world.Phold.mean_increment_s",
                    format!("must be at most {MEAN_INCREMENT_S_MAX} s, got {mean_increment_s}"),
                );
            }
            let initial = u64::from(*lps) * u64::from(*init_events);
            if initial > PHOLD_INITIAL_EVENTS_MAX {
                c.fail(
                    "world.Phold.init_events",
                    format!(
                        "lps × init_events = {initial} initial events, more than the {PHOLD_INITIAL_EVENTS_MAX} accepted"
                    ),
                );
            }
            World::Phold(PholdParams {
                lps: *lps,
                init_events: *init_events,
                remote_prob: *remote_prob,
                mean_increment_ns: mean_increment_s * NS_PER_S as f64,
            })
        }
        WorldSpec::Airships {
            time,
            plant,
            control,
            sensors,
            formations,
            metrics_from_s,
            threats,
            threat_margin_m,
            faults,
            network,
            detection,
            mission,
        } => {
            let mut w =
                super::airships::validate(&mut c, time, plant, control, sensors, formations, *metrics_from_s);
            w.threats = super::airships::threats(&mut c, threats, *threat_margin_m, duration, &w);
            w.threat_margin_m = *threat_margin_m;
            w.faults = super::airships::faults(&mut c, faults, duration, &w);
            w.network = super::airships::network(&mut c, network, &w);
            w.detection =
                detection.as_ref().and_then(|d| super::airships::detection(&mut c, d, &w, registry));
            w.registry = registry.clone();
            w.mission =
                mission.as_ref().and_then(|m| super::mission::mission(&mut c, m, formations, &w, duration));
            World::Airships(Box::new(w))
        }
    };
    c.finish(Scenario { name: raw.name.clone(), seed: raw.seed, duration, world })
}
