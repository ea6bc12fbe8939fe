//! Each vehicle's own computer: guidance, flight control, the course estimator, its detectors,
//! what it sends on the network, and re-attachment after an alarm.
//!
//! [`OnboardCore`] is the math; [`OnboardModel`] the shell:
//! - `Measured` (lane SENSOR): keeps the sample and asks itself, at the same instant, for a
//!   `DetectTick` (lane DETECT) when it has detectors, else directly for the `ControlTick`;
//! - `Deliver` (lane NETWORK): a packet from another vehicle, kept for the detectors;
//! - `DetectTick` (lane DETECT): DAFD, DNFD and the proximity check on this sample; an alarm is
//!   broadcast to every vehicle ([`alarm_latency`] later); then the `ControlTick`;
//! - `Alarm` (lane DETECT): applied to this vehicle's view of the formation graph, which may
//!   re-attach it (the plant is told with `Reattached`);
//! - `ControlTick` (lane CONTROL): guidance (leader law or follower law eq. (2)), the PID loops
//!   and the mixer, then sends the motor commands to the plant, held until the next tick, and
//!   every T_n hands its packets to the network (`Send`);
//! - `ThreatAppears`, `Route`, `Detached` (lane DECISION): re-plans and mission orders.
//!
//! Per tick: the heading ψ is the eq. (9) course estimate of the previous tick, frozen below
//! the speed floor; after the forces are computed the estimator advances with this sample's
//! attitude and these forces.

use engine::{Context, Model, ModelId, SimTime};

use crate::airship::control::{
    AlphaBeta, FlightControl, FollowerLaw, FormationTerm, HeadingHold, Ramp, alpha_beta_gains,
    formation_error, leader_tilt, plan_trim, ramp_slot, velocity_damping,
};
use crate::airship::heading::HeadingEstimator;
use crate::airship::params::{ControlGains, PlantParams, SensorNoise};
use crate::airship::separation::Separation;
use crate::detect::monitor::Detectors;
use crate::detect::view::Reattach;
use crate::event::{Alarm, Ev, Measurement, Packet, Payload, Reattachment, RouteOrder};
use crate::formation::Role;
use crate::geom::{Vec2, length};
use crate::ph::threat::Replan;
use crate::ph::{Threat, ThreatEvent};
use crate::reference::Reference;

/// The onboard computer of one vehicle.
#[derive(Clone, Debug)]
pub struct OnboardCore {
    /// Index of this vehicle.
    pub vehicle: u32,
    /// Its guidance role.
    pub role: Role,
    /// Commanded altitude as z (down), m.
    pub z_ref_m: f64,
    params: PlantParams,
    gains: ControlGains,
    flight: FlightControl,
    follower: FollowerLaw,
    estimator: HeadingEstimator,
    heading: HeadingHold,
    last: Option<Measurement>,
    terms: Vec<FormationTerm>,
    /// One tracker per followed vehicle, in the order of the role's list.
    trackers: Vec<AlphaBeta>,
    /// Keeps clear of every sensed vehicle, by more when closing on it.
    separation: Separation,
    threats: Vec<ThreatEvent>,
    threat_margin_m: f64,
    known_threats: Vec<Threat>,
    /// Re-plans so far.
    pub replans: Vec<Replan>,
    /// Vehicles this one sends its estimates to every T_n (the information graph).
    pub sends_to: Vec<u32>,
    network_period_samples: u64,
    samples: u64,
    sent_course_rad: f64,
    sent_velocity_mps: Vec2,
    /// The newest packet received from each sender.
    pub received: std::collections::BTreeMap<u32, Packet>,
    /// Packets dropped because a newer one from the same sender had arrived first.
    pub stale_dropped: u64,
    /// Detectors and the view of the formation (scenarios with `detection`).
    pub detectors: Option<Box<Detectors>>,
    /// The formation's reference: the course that lays out a follower's slot, and what a
    /// follower promoted to lead (leader lost) flies.
    pub backup_reference: Option<Reference>,
    /// A promoted leader tracks the reference this much behind, s.
    reference_delay_s: f64,
    /// How far this vehicle's slot lies behind the formation's leader along track, m.
    slot_behind_m: f64,
    /// |formation error| at the last control tick, m.
    slot_error_m: f64,
    /// After a re-attachment, the ramp under way: the slot offset (ρ cos λ, ρ sin λ) this vehicle
    /// is steered to, moving from where it was to the new slot at `reattach_speed_mps`, and how
    /// close to the new leader it may pass ([`ramp_slot`]); None: at the slot.
    slot_ramp_m: Option<Ramp>,
    /// A re-attachment happened and the ramp starts at the next control tick.
    ramp_pending: bool,
    /// Control period, s.
    period_s: f64,
    /// Re-attachments of this vehicle.
    pub reattachments: Vec<Reattachment>,
    /// The mission holds this vehicle's group at its target: the heading that lays out its slot
    /// stays where it is.
    heading_held: bool,
}

/// Altitude an expelled vehicle descends to, m above the ground: below every formation layer of
/// the shipped scenarios (the lowest flies at 5 m) by more than two envelope radii (1.5 m), and
/// clear of the ground (docs/model.md, "Collisions").
pub const EXPELLED_ALTITUDE_M: f64 = 2.0;

impl OnboardCore {
    /// A computer at rest, for control period `period_s`, with the formation's initial heading.
    /// The proximity trackers' gains follow from the sensor noise (`alpha_beta_gains`).
    #[allow(clippy::too_many_arguments)] // one constructor call, in assembly
    pub fn new(
        vehicle: u32,
        role: Role,
        z_ref_m: f64,
        params: PlantParams,
        gains: ControlGains,
        noise: &SensorNoise,
        period_s: f64,
        initial_heading_rad: f64,
    ) -> OnboardCore {
        let tracker_gains = if gains.proximity_tracker {
            alpha_beta_gains(gains.proximity_tracker_accel_mps2, noise.proximity_m, period_s)
        } else {
            (1.0, 0.0)
        };
        let followed = match &role {
            Role::Leader(_) => 0,
            Role::Follower(f) => f.len(),
        };
        OnboardCore {
            trackers: vec![AlphaBeta::new(tracker_gains, period_s); followed],
            separation: Separation::for_plant(tracker_gains, period_s, &params, &gains),
            threats: Vec::new(),
            threat_margin_m: 0.0,
            known_threats: Vec::new(),
            replans: Vec::new(),
            sends_to: Vec::new(),
            network_period_samples: 0,
            samples: 0,
            sent_course_rad: 0.0,
            sent_velocity_mps: Vec2::zeros(),
            received: std::collections::BTreeMap::new(),
            stale_dropped: 0,
            detectors: None,
            backup_reference: None,
            reference_delay_s: 0.0,
            slot_behind_m: 0.0,
            slot_error_m: 0.0,
            slot_ramp_m: None,
            ramp_pending: false,
            period_s,
            reattachments: Vec::new(),
            heading_held: false,
            vehicle,
            role,
            z_ref_m,
            params,
            gains,
            flight: FlightControl::new(period_s),
            follower: FollowerLaw::new(&gains, period_s),
            estimator: HeadingEstimator::new(&params, gains.heading_filter_tau_s, period_s),
            heading: HeadingHold::new(initial_heading_rad),
            last: None,
            terms: Vec::new(),
        }
    }

    /// The threats this computer will learn of, and the margin of its re-plans.
    pub fn with_threats(mut self, threats: Vec<ThreatEvent>, margin_m: f64) -> OnboardCore {
        self.threats = threats;
        self.threat_margin_m = margin_m;
        self
    }

    /// Threat `k` appears at `now_s`: a leader re-plans its PH reference from its current pose
    /// around every threat known so far; if no flyable path exists it keeps the old one.
    pub fn threat_appears(&mut self, k: u32, now_s: f64) -> Replan {
        self.known_threats.push(self.threats[k as usize].threat);
        let (detoured, ok) = match &mut self.role {
            Role::Leader(Reference::Ph(r)) => {
                match r.replanned(now_s, &self.known_threats, self.threat_margin_m) {
                    Ok((next, detoured)) => {
                        *r = next;
                        (detoured, true)
                    }
                    Err(_) => (false, false),
                }
            }
            Role::Leader(Reference::Polyline(_)) | Role::Follower(_) => (false, false),
        };
        let replan = Replan { time_s: now_s, threat: k, detoured, ok };
        self.replans.push(replan);
        replan
    }

    /// Threat `k` appears at `now_s` for a follower: its copy of the formation's reference is
    /// re-planned exactly as the leader re-plans its own (the same function of the same
    /// reference and threats), so that its slot keeps following the path the leader flies.
    pub fn threat_appears_follower(&mut self, k: u32, now_s: f64) {
        self.known_threats.push(self.threats[k as usize].threat);
        if let Some(Reference::Ph(r)) = &mut self.backup_reference
            && let Ok((next, _)) = r.replanned(now_s, &self.known_threats, self.threat_margin_m)
        {
            *r = next;
        }
    }

    /// How far this vehicle's slot lies behind the formation's leader along track, m: the delay
    /// of its reference, should it be promoted to lead.
    pub fn with_slot_behind(mut self, m: f64) -> OnboardCore {
        self.slot_behind_m = m;
        self
    }

    /// The receivers of this vehicle's packets and the network period in samples (0: no network).
    pub fn with_network(mut self, sends_to: Vec<u32>, period_samples: u32) -> OnboardCore {
        self.sends_to = sends_to;
        self.network_period_samples = u64::from(period_samples);
        self
    }

    /// After a control tick: every p-th sample, a packet for each receiver with this sample's
    /// course and velocity estimates (and a leader's reference).
    pub fn outgoing(&mut self, now_s: f64) -> Vec<Packet> {
        self.samples += 1;
        if self.network_period_samples == 0 || !(self.samples - 1).is_multiple_of(self.network_period_samples)
        {
            return Vec::new();
        }
        let reference = match &self.role {
            Role::Leader(r) => {
                let s = r.sample(now_s);
                Some((s.pos_m, s.vel_mps))
            }
            Role::Follower(_) => None,
        };
        let payload = Payload {
            course_rad: self.sent_course_rad,
            velocity_mps: self.sent_velocity_mps,
            reference,
            slot_error_m: self.slot_error_m,
        };
        self.sends_to
            .iter()
            .map(|&to| Packet { from: self.vehicle, to, seq: 0, sent_ns: 0, payload })
            .collect()
    }

    /// A packet arrives: kept if it is the newest from its sender.
    pub fn receive(&mut self, p: Packet) {
        match self.received.get(&p.from) {
            Some(old) if old.seq >= p.seq => self.stale_dropped += 1,
            Some(_) | None => {
                let plan = match &self.role {
                    Role::Leader(r) => Some(r),
                    Role::Follower(_) => self.backup_reference.as_ref(),
                };
                if let Some(d) = self.detectors.as_mut() {
                    d.packet(&p, plan);
                }
                self.received.insert(p.from, p);
            }
        }
    }

    /// The detectors and the formation view of this vehicle.
    pub fn with_detectors(mut self, d: Detectors) -> OnboardCore {
        self.detectors = Some(Box::new(d));
        self
    }

    /// The formation's reference (its leader's): a follower lays its slot out along it and
    /// leads with it if promoted.
    pub fn with_formation_reference(mut self, r: Option<Reference>) -> OnboardCore {
        self.backup_reference = r;
        self
    }

    /// DETECT at `now_ns`, on the sample kept by [`Self::measured`]: the alarms raised.
    pub fn detect(&mut self, now_ns: u64) -> Vec<Alarm> {
        let (Some(d), Some(m)) = (self.detectors.as_mut(), self.last.as_ref()) else { return Vec::new() };
        let e = &self.estimator;
        let plan = match &self.role {
            Role::Leader(r) => Some(r),
            Role::Follower(_) => self.backup_reference.as_ref(),
        };
        let estimates = (e.course_rad(), e.speed_mps(), e.velocity_mps());
        let tilt_rad = m.own.att_rad[1].abs().max(m.own.att_rad[2].abs());
        d.sample(now_ns, m, estimates, tilt_rad, plan, &self.received, &self.params)
    }

    /// An alarm arrives: update the view; if this vehicle must re-attach, change its role and
    /// return the re-attachment.
    pub fn alarm(&mut self, a: &Alarm, now_ns: u64) -> Option<Reattachment> {
        let d = self.detectors.as_mut()?;
        let was_excluded = d.view.excluded[self.vehicle as usize];
        let change = d.alarm(a, now_ns);
        if !was_excluded && d.view.excluded[self.vehicle as usize] {
            // Expelled: leave the formation's layer, so that whoever re-attaches into this
            // vehicle's slot does not fly into it (it keeps following horizontally).
            self.z_ref_m = self.z_ref_m.max(-EXPELLED_ALTITUDE_M);
        }
        let change = change?;
        let receivers = d.view.receivers(self.vehicle);
        if self.network_period_samples > 0 {
            self.sends_to = receivers;
        }
        let (from, to, range_m, los_rad) = match (&mut self.role, change) {
            (Role::Follower(follows), Reattach::Follow(next)) => {
                let from = follows.first().map(|f| f.vehicle);
                // Replace every edge to the suspect (the first edge is the one the view tracks).
                let mut replaced = false;
                for f in follows.iter_mut() {
                    if f.vehicle == a.suspect || (!replaced && Some(f.vehicle) == from) {
                        *f = next;
                        replaced = true;
                    }
                }
                follows.dedup_by_key(|f| f.vehicle);
                self.ramp_pending = true;
                (from, Some(next.vehicle), next.range_m, next.los_rad)
            }
            (Role::Follower(follows), Reattach::Lead) => {
                let from = follows.first().map(|f| f.vehicle);
                let reference = self.backup_reference.clone()?;
                // The slot stays where it was: its whole along-track offset behind the reference
                // (the leader's slot), not the first edge's range, which after a second
                // promotion would put two vehicles on one point.
                // At the reference's cruise speed, so that a promotion before the start or in a
                // slow turn delays it as much as one on a straight.
                let speed = reference.cruise_speed_mps();
                self.reference_delay_s = if speed > 0.0 { self.slot_behind_m / speed } else { 0.0 };
                self.role = Role::Leader(reference);
                (from, None, 0.0, 0.0)
            }
            (Role::Leader(_), Reattach::Follow(_) | Reattach::Lead) => return None,
        };
        let followed = match &self.role {
            Role::Follower(f) => f.len(),
            Role::Leader(_) => 0,
        };
        let template = self.trackers.first().copied();
        self.trackers.truncate(followed);
        for t in &mut self.trackers {
            t.reset();
        }
        while self.trackers.len() < followed {
            let Some(mut t) = template else { break };
            t.reset();
            self.trackers.push(t);
        }
        let r = Reattachment { vehicle: self.vehicle, from, to, range_m, los_rad, time_ns: now_ns };
        self.reattachments.push(r);
        Some(r)
    }

    /// A route leg from the mission: a leader flies it (keeping any promotion delay), a
    /// follower keeps it as the reference it would lead with, and a split's tail leader starts
    /// leading with it.
    pub fn route(&mut self, r: RouteOrder) {
        if r.lead && matches!(self.role, Role::Follower(_)) {
            // The tail leader keeps its slot along track, as a promoted leader does: its route
            // starts where the head's does, and flown without the delay it would take the
            // tail leader through the vehicles between (measured: into vehicle 2 at 4.2 s).
            let speed = r.reference.cruise_speed_mps();
            self.reference_delay_s = if speed > 0.0 { self.slot_behind_m / speed } else { 0.0 };
            self.role = Role::Leader(r.reference.clone());
            self.trackers.clear();
        } else if let Role::Leader(reference) = &mut self.role {
            *reference = r.reference.clone();
        }
        self.heading_held = r.hold;
        self.backup_reference = Some(r.reference);
    }

    /// Vehicle `v` leads a split-off sub-formation: the view no longer has it follow anybody.
    pub fn detached(&mut self, v: u32) {
        if let Some(d) = self.detectors.as_mut()
            && let Some(l) = d.view.leader_of.get_mut(v as usize)
        {
            *l = None;
        }
    }

    /// Keeps the measurement of this sample.
    pub fn measured(&mut self, m: Measurement) {
        self.last = Some(m);
    }

    /// The eq. (9) estimator (course and velocity).
    pub fn estimator(&self) -> &HeadingEstimator {
        &self.estimator
    }

    /// The speed and course that rotate a follower's slots at `now_s`, the trim and the velocity
    /// damping (docs/model.md): its own eq. (9) estimate, held (speed 0) while the reference at
    /// its slot (`slot_behind_m / V` earlier) is at rest, or the plan's course there.
    fn formation_course(&self, now_s: f64) -> (f64, f64, Vec2, Vec2) {
        let own = (self.estimator.speed_mps(), self.estimator.course_rad(), Vec2::zeros(), Vec2::zeros());
        if let Role::Leader(r) = &self.role {
            let d = self.reference_delay_s;
            let trim = plan_trim(&self.params, &self.gains, r, now_s, d, self.period_s);
            return (own.0, own.1, trim, Vec2::zeros());
        }
        let (Role::Follower(_), Some(r)) = (&self.role, &self.backup_reference) else { return own };
        let speed = r.cruise_speed_mps();
        let delay_s = if speed > 0.0 { self.slot_behind_m / speed } else { 0.0 };
        let trim = plan_trim(&self.params, &self.gains, r, now_s, delay_s, self.period_s);
        let v = r.sample(now_s - delay_s).vel_mps;
        let damping = velocity_damping(&self.gains, r, now_s, delay_s, self.estimator.velocity_mps());
        let planned = libm::hypot(v[0], v[1]);
        if self.gains.slot_heading_from_plan {
            (planned, libm::atan2(v[1], v[0]), trim, damping)
        } else if planned < self.gains.heading_speed_mps_min {
            (0.0, own.1, trim, damping)
        } else {
            (own.0, own.1, trim, damping)
        }
    }

    /// Guidance and flight control at `now_s` from the last sample: motor force commands.
    pub fn control(&mut self, now_s: f64) -> Option<[f64; 4]> {
        let m = self.last.take()?;
        let g = &self.gains;
        let (speed, course, trim, damping) = self.formation_course(now_s);
        let speed = if self.heading_held { 0.0 } else { speed };
        let heading = self.heading.update(speed, course, g.heading_speed_mps_min);
        let pos = Vec2::new(m.own.pos_m[0], m.own.pos_m[1]);
        // Every vehicle sensed, but those this one knows to be expelled (they left the layer),
        // unless it is expelled itself: the expelled share the layer below and keep clear of
        // each other (issue 16, eighth pass; two of them flew into each other there).
        let me = self.vehicle as usize;
        let excluded = (self.detectors.as_ref().map(|d| &d.view.excluded))
            .filter(|x| !x.get(me).copied().unwrap_or(false));
        let near: Vec<(u32, Vec2, f64)> = (m.neighbours.iter().chain(&m.nearby))
            .filter(|n| !excluded.is_some_and(|x| x.get(n.vehicle as usize).copied().unwrap_or(false)))
            .map(|n| (n.vehicle, n.rel_m, n.dz_m))
            .collect();
        let v = self.estimator.velocity_mps();
        let tilt = match &self.role {
            Role::Leader(reference) => {
                // A leader keeps clear too: one that overshot an open path's end came back into
                // its follower (docs/model.md "Separation").
                let r = reference.sample_behind(now_s, self.reference_delay_s);
                self.slot_error_m = length(r.pos_m - pos);
                let (e, trim) =
                    self.separation.apply(r.pos_m - pos, trim, v, near.iter().copied(), g.separation_m);
                leader_tilt(g, pos + e, r.vel_mps, pos, v, trim, self.separation.away())
            }
            Role::Follower(follows) => {
                self.terms.clear();
                for (f, tracker) in follows.iter().zip(&mut self.trackers) {
                    if let Some(n) = m.neighbours.iter().find(|n| n.vehicle == f.vehicle) {
                        self.terms.push(FormationTerm {
                            rel_meas_m: tracker.update(n.rel_m),
                            range_m: f.range_m,
                            los_rad: f.los_rad,
                            weight: 1.0,
                        });
                    }
                }
                if let Some(first) = self.terms.first_mut() {
                    let pending = std::mem::take(&mut self.ramp_pending);
                    let step_m = g.reattach_speed_mps * self.period_s;
                    self.slot_ramp_m = ramp_slot(first, self.slot_ramp_m, pending, heading, step_m);
                }
                if self.terms.is_empty() {
                    Vec2::zeros()
                } else {
                    let e = formation_error(&self.terms, heading);
                    self.slot_error_m = libm::hypot(e[0], e[1]);
                    let (e, trim) = self.separation.apply(e, trim, v, near.iter().copied(), g.separation_m);
                    // Not damped towards the plan while it keeps clear (docs/model.md).
                    let trim = if self.separation.pushing() { trim } else { trim + damping };
                    self.follower.tilt(g, e, trim, self.separation.away())
                }
            }
        };
        let forces = self.flight.forces(&self.params, g, &m.own, self.z_ref_m, tilt);
        // What this sample's packets carry: the estimate this tick used.
        self.sent_course_rad = self.estimator.course_rad();
        self.sent_velocity_mps = self.estimator.velocity_mps();
        self.estimator.advance(m.own.att_rad[1], m.own.att_rad[2], forces.iter().sum());
        Some(forces)
    }
}

/// The onboard computer as an event-handling model.
#[derive(Debug)]
pub struct OnboardModel {
    /// The computer's math.
    pub core: OnboardCore,
    plant: ModelId,
    network: Option<ModelId>,
    /// Where alarms go: every onboard computer (by vehicle index), then the mission if any.
    peers: Vec<ModelId>,
    /// How long an alarm takes to reach every vehicle.
    alarm_latency: engine::SimDuration,
}

impl OnboardModel {
    /// A computer that sends its commands to `plant` and its packets to `network`.
    pub fn new(core: OnboardCore, plant: ModelId, network: Option<ModelId>) -> OnboardModel {
        OnboardModel { core, plant, network, peers: Vec::new(), alarm_latency: engine::SimDuration::ZERO }
    }

    /// The models that receive this one's alarms (every vehicle, itself included, and the mission),
    /// `latency` after they are raised ([`crate::network::alarm_latency`]; positive, so that every vehicle
    /// applies an alarm after the DETECT lane of the instant that raised it).
    pub fn with_peers(mut self, peers: Vec<ModelId>, latency: engine::SimDuration) -> OnboardModel {
        assert!(latency > engine::SimDuration::ZERO, "onboard: the alarm latency must be positive");
        self.peers = peers;
        self.alarm_latency = latency;
        self
    }
}

impl Model<Ev> for OnboardModel {
    fn init(&mut self, cx: &mut Context<'_, Ev>) {
        // Leaders re-plan their reference; followers their copy of it.
        let me = cx.me();
        for (k, t) in self.core.threats.iter().enumerate() {
            // Validated: inside the run, so never in the past.
            let _ = cx.schedule_at(SimTime::ZERO + t.at, me, Ev::ThreatAppears { threat: k as u32 });
        }
    }

    fn handle(&mut self, event: Ev, cx: &mut Context<'_, Ev>) {
        match event {
            Ev::ThreatAppears { threat } if matches!(self.core.role, Role::Follower(_)) => {
                self.core.threat_appears_follower(threat, cx.now().as_secs_f64());
            }
            Ev::ThreatAppears { threat } => {
                let r = self.core.threat_appears(threat, cx.now().as_secs_f64());
                let me = cx.me();
                cx.send(
                    me,
                    Ev::Replanned { vehicle: self.core.vehicle, threat, detoured: r.detoured, ok: r.ok },
                );
            }
            Ev::Replanned { .. } => {}
            Ev::Deliver(p) => self.core.receive(*p),
            Ev::Measured(m) => {
                self.core.measured(*m);
                let me = cx.me();
                if self.core.detectors.is_some() {
                    cx.send(me, Ev::DetectTick);
                } else {
                    cx.send(me, Ev::ControlTick);
                }
            }
            Ev::DetectTick => {
                let me = cx.me();
                for a in self.core.detect(cx.now().as_ns()) {
                    // Alarms go on a reliable (acknowledged) channel: every vehicle has them
                    // one network period and the network's fixed delay later.
                    for &peer in &self.peers {
                        cx.schedule_in(self.alarm_latency, peer, Ev::Alarm(Box::new(a)));
                    }
                }
                cx.send(me, Ev::ControlTick);
            }
            Ev::Alarm(a) => {
                if let Some(r) = self.core.alarm(&a, cx.now().as_ns()) {
                    cx.send(self.plant, Ev::Reattached(Box::new(r)));
                }
            }
            Ev::ControlTick => {
                let now_s = cx.now().as_secs_f64();
                if let Some(forces_n) = self.core.control(now_s) {
                    cx.send(
                        self.plant,
                        Ev::Command { vehicle: self.core.vehicle, forces_n: Box::new(forces_n) },
                    );
                    if let Some(net) = self.network {
                        for p in self.core.outgoing(now_s) {
                            cx.send(net, Ev::Send(Box::new(p)));
                        }
                    }
                }
            }
            Ev::Route(r) => self.core.route(*r),
            Ev::Detached { vehicle } => self.core.detached(vehicle),
            Ev::Phold
            | Ev::Step
            | Ev::Sample
            | Ev::Command { .. }
            | Ev::FaultOnset { .. }
            | Ev::Send(_)
            | Ev::Reattached(_)
            | Ev::Epoch { .. }
            | Ev::Engage { .. }
            | Ev::ScriptedHit { .. }
            | Ev::Hit { .. }
            | Ev::RunAborted(_)
            | Ev::Collision(_) => {
                panic!("onboard {}: unexpected event {event:?}", self.core.vehicle)
            }
        }
    }
}
