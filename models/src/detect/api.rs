//! The detector interface: what a detector sees each sample ([`Sample`]), what it may emit
//! ([`Claim`]), the evidence every detector of one vehicle shares ([`Evidence`]), and the
//! [`Registry`] of user detectors by name.
//!
//! DAFD, DNFD and PROXIMITY are implementations of [`FaultDetector`] (`dafd_detector.rs`,
//! `dnfd_detector.rs`, `proximity.rs`); a user's detector is one more, registered by name and
//! named in a scenario's `detection.custom`. The monitor ([`super::monitor::Detectors`]) runs
//! them in a fixed order (PROXIMITY, DAFD, DNFD, then the user's in the scenario's order) and
//! applies the same trust rules to every claim (docs/writing-a-detector.md):
//!
//! - an excluded monitor claims nothing, and nobody claims against an excluded vehicle or
//!   itself;
//! - one alarm per suspect is on its way at a time;
//! - nothing before `detection.start_s`;
//! - a claim that is not a loss needs the monitor inside its own envelope (the self-gate) and
//!   not holding its tests after a reconfiguration near it.
//!
//! The first claim the rules admit in a sample becomes the [`Alarm`]; the rest of the sample's
//! detectors do not run. Reconfiguration ([`super::monitor::Detectors::alarm`]) then ignores an
//! excluded monitor's alarms and alarms against excluded vehicles, whichever detector raised them.
//!
//! Determinism: a detector sees time only as `now_ns`, draws only from the stream it was built
//! with (`airship/{id}/detector/{name}` under the run's seed), and keeps ordered maps.

use std::collections::BTreeMap;
use std::sync::Arc;

use super::change::{ChangeEval, HeadingSequence};
use super::dnfd::DecisionLog;
use super::runtime::DetectionRuntime;
use super::slots::Slots;
use super::view::FormationView;
use crate::airship::params::PlantParams;
use crate::event::{Alarm, Detector, Measurement, Packet};
use crate::formation::FollowEdge;
use crate::geom::Vec2;
use crate::reference::Reference;

/// Statistics of one monitor on one suspect (for campaigns).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairStats {
    /// DAFD samples evaluated (gates open).
    pub dafd_samples: u64,
    /// Largest J_r seen while evaluating, m.
    pub dafd_max_m: f64,
    /// DNFD evaluations of F (gates open).
    pub dnfd_evaluations: u64,
    /// Episodes of F = 1 (rising edges).
    pub dnfd_f1_episodes: u64,
}

/// Disjoint-window false-alarm statistics of one vehicle's own change test.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WindowStats {
    /// Disjoint windows evaluated.
    pub windows: u64,
    /// Of those, "changed" under the scenario's threshold (subsampled own sequence).
    pub changed: u64,
    /// Windows evaluated by the paper's test (full rate, binomial n_s, ν floor 0.5°).
    pub paper_windows: u64,
    /// Of those, "changed".
    pub paper_changed: u64,
}

/// The newest values of one vehicle's detectors, for traces and plots.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Telemetry {
    /// DAFD's J_r at the last sample it evaluated, m.
    pub dafd_residual_m: Option<f64>,
    /// DNFD's own change test at its last evaluation.
    pub own_test: Option<ChangeEval>,
    /// The change test on k's sequence at its last packet.
    pub k_test: Option<ChangeEval>,
    /// F of eq. (15) at the last evaluation.
    pub f: bool,
}

/// The change test on k's heading sequence (eqs. (10)–(13) at T_n), fed by k's packets: DNFD
/// decides on it, and PROXIMITY's "leaving" rule asks it whether k changed.
#[derive(Clone, Debug, Default)]
pub struct KTest {
    /// k's headings (plan-relative when the settings say so).
    pub seq: HeadingSequence,
    /// k's decisions over t_dc.
    pub log: DecisionLog,
    /// The k these were collected from (DNFD clears them when it changes).
    pub source: Option<(u32, bool)>,
}

/// What the detectors of one vehicle share: k's change test and the records campaigns and
/// traces read.
#[derive(Clone, Debug, Default)]
pub struct Evidence {
    /// k's change test.
    pub k: KTest,
    /// Per suspect (vehicle index) statistics.
    pub pairs: BTreeMap<u32, PairStats>,
    /// Own change-test windows.
    pub windows: WindowStats,
    /// The newest detector values.
    pub telemetry: Telemetry,
}

/// The monitor's gates at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gates {
    /// At or after `detection.start_s`.
    pub started: bool,
    /// Holding its tests after a reconfiguration within two hops (`detection.hold_s`).
    pub held: bool,
    /// Inside its own attitude envelope for the last T_w (the self-gate).
    pub self_ok: bool,
    /// Consecutive samples inside the envelope.
    pub attitude_ok_samples: u32,
    /// A DNFD subsampling instant (every `dnfd.stride_samples`-th sample).
    pub subsample: bool,
}

/// What a detector sees at one sample of its vehicle (the monitor).
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// Now, ns.
    pub now_ns: u64,
    /// The monitor (vehicle index).
    pub me: u32,
    /// Its own noisy state and the proximity ranges to the neighbours it senses (`neighbours`;
    /// `nearby` is for separation only and no detector reads it, docs/model.md "Separation").
    pub measurement: &'a Measurement,
    /// Its eq. (9) course estimate, rad.
    pub course_rad: f64,
    /// Its eq. (9) speed estimate, m/s.
    pub speed_mps: f64,
    /// Its eq. (9) velocity estimate, m/s.
    pub velocity_mps: Vec2,
    /// Its measured tilt, the larger of |γ| and |φ|, rad.
    pub tilt_rad: f64,
    /// The formation's plan (reference) as it knows it.
    pub plan: Option<&'a Reference>,
    /// Its view of the formation graph.
    pub view: &'a FormationView,
    /// The newest packet received from each sender.
    pub received: &'a BTreeMap<u32, Packet>,
    /// The nominal airship model (the plant's parameters before dispersion).
    pub nominal: &'a PlantParams,
    /// The settings every vehicle's detectors share.
    pub rt: &'a DetectionRuntime,
    /// The slots' geometry (slot errors measured by this monitor).
    pub slots: &'a Slots,
    /// The monitor's gates.
    pub gates: Gates,
    /// Alarms this monitor raised so far (those on their way included).
    pub raised: &'a [Alarm],
}

impl Sample<'_> {
    /// The relative position of vehicle `v` as the proximity sensor measures it, m (None: not sensed).
    pub fn rel_m(&self, v: u32) -> Option<Vec2> {
        self.measurement.neighbours.iter().find(|n| n.vehicle == v).map(|n| n.rel_m)
    }

    /// Whether this monitor has already raised an alarm on `v`.
    pub fn pending(&self, v: u32) -> bool {
        self.raised.iter().any(|a| a.suspect == v)
    }
}

/// What a detector claims at a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Claim {
    /// The suspect (vehicle index).
    pub suspect: u32,
    /// The detector's score (its statistic at the decision).
    pub score: f64,
    /// A loss (the suspect is gone from the sensors), not a fault: admitted while the monitor
    /// holds its tests or is outside its own envelope.
    pub loss: bool,
}

/// One fault detector of one vehicle. Every method has a default that does nothing, but
/// [`FaultDetector::name`] and [`FaultDetector::clone_box`].
pub trait FaultDetector: std::fmt::Debug + Send {
    /// The name alarms carry.
    fn name(&self) -> Detector;

    /// Every sample, before any claim, even when the monitor is excluded (state that must see
    /// every sample: a window, a sequence).
    fn observe(&mut self, _s: &Sample<'_>, _ev: &mut Evidence) {}

    /// A packet arrived (the newest from its sender), after k's test took it.
    fn packet(&mut self, _p: &Packet) {}

    /// The claim, if any, on one of this vehicle's followers. Runs before
    /// [`FaultDetector::watch_followed`], for every detector in order.
    fn watch_followers(&mut self, _s: &Sample<'_>, _ev: &mut Evidence) -> Option<Claim> {
        None
    }

    /// The claim, if any, on `j`, the vehicle this one follows (first edge of its view). Not
    /// called when j is excluded or already accused by this monitor.
    fn watch_followed(&mut self, _s: &Sample<'_>, _ev: &mut Evidence, _j: FollowEdge) -> Option<Claim> {
        None
    }

    /// A reconfiguration within two hops: the monitor holds its tests; restart confirmations.
    fn hold(&mut self) {}

    /// A copy (the onboard computer is cloned by the benchmark's plain loop).
    fn clone_box(&self) -> Box<dyn FaultDetector>;
}

impl Clone for Box<dyn FaultDetector> {
    fn clone(&self) -> Box<dyn FaultDetector> {
        self.clone_box()
    }
}

/// What a user detector's factory gets for one vehicle.
#[derive(Debug)]
pub struct Setup<'a> {
    /// The vehicle (index).
    pub vehicle: u32,
    /// Its id in the scenario.
    pub id: u32,
    /// The settings every vehicle's detectors share.
    pub rt: &'a DetectionRuntime,
    /// The scenario's `params` for this detector.
    pub params: &'a BTreeMap<String, f64>,
    /// The detector's own random stream, `airship/{id}/detector/{name}` under the run's seed.
    pub stream: engine::Stream,
}

/// Builds one vehicle's instance of a user detector.
pub type Factory = dyn Fn(Setup<'_>) -> Box<dyn FaultDetector> + Send + Sync;

/// User detectors by name, in name order. Cloning shares the factories.
#[derive(Clone, Default)]
pub struct Registry {
    factories: BTreeMap<&'static str, Arc<Factory>>,
}

impl Registry {
    /// No user detectors (the `idcfd` binary's).
    pub fn new() -> Registry {
        Registry::default()
    }

    /// Registers `factory` under `name`. Panics on a name taken, or one of the shipped three.
    pub fn register(
        &mut self,
        name: &'static str,
        factory: impl Fn(Setup<'_>) -> Box<dyn FaultDetector> + Send + Sync + 'static,
    ) -> &mut Registry {
        assert!(!["DAFD", "DNFD", "PROXIMITY"].contains(&name), "registry: {name} is a shipped detector");
        assert!(
            self.factories.insert(name, Arc::new(factory)).is_none(),
            "registry: {name} registered twice"
        );
        self
    }

    /// The factory and the static name registered as `name`.
    pub fn get(&self, name: &str) -> Option<(&'static str, &Factory)> {
        self.factories.get_key_value(name).map(|(k, f)| (*k, f.as_ref()))
    }

    /// The registered names, in order.
    pub fn names(&self) -> Vec<&'static str> {
        self.factories.keys().copied().collect()
    }
}

impl std::fmt::Debug for Registry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.factories.keys()).finish()
    }
}

impl PartialEq for Registry {
    fn eq(&self, other: &Registry) -> bool {
        self.names() == other.names()
    }
}
