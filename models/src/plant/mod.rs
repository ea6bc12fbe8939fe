//! The physical world: the truth state of every airship, its actuators and its sensors.
//!
//! [`PlantCore`] holds the truth and does the math (integration, ground contact, sampling,
//! metrics); [`PlantModel`] is the thin event-handling shell around it:
//! - `Step` (lane DYNAMICS, every h): integrates every airship from t − h to t by RK4, the motor
//!   outputs held since the last command (ZOH);
//! - `Sample` (lane SENSOR, every T_s): updates the metrics from the truth at t, then sends each
//!   onboard computer its noisy measurements;
//! - `Command` (lane CONTROL): stores a vehicle's motor commands for the coming interval.
//!
//! Ground: a vehicle starts resting on the ground (z = 0). Once airborne (altitude above
//! [`AIRBORNE_ALTITUDE_M`]) a return to the ground is a crash: the vehicle is lost and stays put.
//! A lost vehicle is neither integrated nor sampled.
//!
//! Envelopes: after every step the live vehicles are checked for contact
//! ([`crate::contact`]); each new contact is sent to the plant itself as `Collision` (lane
//! DYNAMICS, the same instant), which by default loses both vehicles where they touched.
//!
//! Model mismatch: each vehicle integrates with its own [`VehiclePlant`] (dispersed mass,
//! buoyancy, drag and motor gains); the onboard computers keep the nominal parameters.

use engine::{Context, Model, ModelId, SimDuration};

use crate::airship::dispersion::VehiclePlant;
use crate::airship::dynamics::{
    Coefficients, PITCH, PITCH_RATE, ROLL, ROLL_RATE, State, VX, VY, VZ, X, Y, YAW, YAW_RATE, Z,
    first_non_finite, rk4_step,
};
use crate::airship::mixer::saturate;
use crate::airship::params::{PlantParams, SensorNoise};
use crate::contact::{Body, CollisionEffect, CollisionParams, ContactTracker};
use crate::event::{AbortCause, Contact, Ev, Measurement, NeighbourMeasurement, Reattachment};
use crate::faults::{Fault, FaultKind, actuator_output, buoyancy};
use crate::geom::Vec2;
use crate::sensors::{SensorStreams, in_sensor_layer};

mod metrics;

use metrics::Scoring;
pub use metrics::{
    Metrics, ReattachTrack, SEPARATION_ALTITUDE_M, SETTLED_ERROR_M, SETTLED_HOLD_S, SpacingPair,
    TAKEOFF_TOLERANCE_M,
};

/// Altitude above which a vehicle counts as airborne (and a ground contact as a crash), m.
pub const AIRBORNE_ALTITUDE_M: f64 = 0.5;

/// Health of a vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Status {
    /// Flying (or waiting on the ground to take off).
    Healthy,
    /// Lost at this time, s.
    Lost {
        /// When it was lost, s.
        at_s: f64,
    },
}

/// One airship in the plant.
#[derive(Clone, Debug)]
pub struct Vehicle {
    /// The paper's vehicle id.
    pub id: u32,
    /// Its formation id.
    pub formation: u32,
    /// Commanded altitude as z (down), m: for the take-off metric.
    pub z_ref_m: f64,
    /// Truth state.
    pub state: State,
    /// Its own plant parameters and motor gains (the nominal ones without dispersion).
    pub plant: VehiclePlant,
    coefficients: Coefficients,
    /// Radius of its envelope, m.
    pub envelope_radius_m: f64,
    /// Motor forces commanded until the next command (saturated, before the motor gains), N.
    pub forces_n: [f64; 4],
    /// Current buoyancy, N.
    pub buoyancy_n: f64,
    /// Health.
    pub status: Status,
    /// Whether it has left the ground.
    pub airborne: bool,
    /// First time within [`TAKEOFF_TOLERANCE_M`] of its commanded altitude, s.
    pub takeoff_s: Option<f64>,
    /// Indices of the vehicles its proximity sensors see.
    pub senses: Vec<u32>,
    streams: SensorStreams,
}

/// A fault of the plant and, once its onset event has been delivered, the motor's output at
/// the onset (what a lock-in-place keeps).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultState {
    /// The fault.
    pub fault: Fault,
    /// `Some(F_jn(t_f))` once active (0 for buoyancy faults).
    pub at_onset_n: Option<f64>,
}

/// One collision: two envelopes touched.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionRecord {
    /// When (the end of the step in which they touched), s.
    pub time_s: f64,
    /// The two vehicles, by index, lower first.
    pub vehicles: [u32; 2],
    /// Whether each was faulty (a fault had begun) when they touched.
    pub faulty: [bool; 2],
    /// What the contact event carried.
    pub contact: Contact,
}

/// The truth of every airship and the math that moves and measures it.
#[derive(Clone, Debug)]
pub struct PlantCore {
    /// Nominal parameters (the motor range; each vehicle's own are in [`Vehicle::plant`]).
    pub params: PlantParams,
    noise: SensorNoise,
    /// Envelope size and what contact does.
    pub collision: CollisionParams,
    contacts: ContactTracker,
    bodies: Vec<Body>,
    /// Every collision so far, in time order.
    pub collisions: Vec<CollisionRecord>,
    /// The airships, by index.
    pub vehicles: Vec<Vehicle>,
    pairs: Vec<SpacingPair>,
    /// Formation figures so far.
    pub metrics: Metrics,
    order_scratch: Vec<u32>,
    /// Every fault of the scenario, active or pending.
    pub faults: Vec<FaultState>,
    /// Indices into `faults` by vehicle.
    faults_of: Vec<Vec<usize>>,
    /// Re-attachments so far, with how their spacing settles.
    pub reattached: Vec<ReattachTrack>,
}

/// How to build one vehicle of the plant.
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleInit {
    /// The paper's id.
    pub id: u32,
    /// Formation id.
    pub formation: u32,
    /// Commanded altitude as z, m.
    pub z_ref_m: f64,
    /// Start position on the ground, m.
    pub start_m: Vec2,
    /// Indices of the vehicles it senses.
    pub senses: Vec<u32>,
}

impl PlantCore {
    /// A plant with vehicles resting on the ground.
    pub fn new(
        params: PlantParams,
        noise: SensorNoise,
        seed: u64,
        vehicles: &[VehicleInit],
        pairs: Vec<SpacingPair>,
        metrics_from_s: f64,
    ) -> PlantCore {
        let vehicles = vehicles
            .iter()
            .map(|v| {
                let mut state = [0.0; 12];
                state[X] = v.start_m[0];
                state[Y] = v.start_m[1];
                Vehicle {
                    id: v.id,
                    formation: v.formation,
                    z_ref_m: v.z_ref_m,
                    state,
                    plant: VehiclePlant::nominal(&params),
                    coefficients: Coefficients::new(&params),
                    envelope_radius_m: crate::contact::envelope_radius_m(&params),
                    forces_n: [0.0; 4],
                    buoyancy_n: params.buoyancy_n,
                    status: Status::Healthy,
                    airborne: false,
                    takeoff_s: None,
                    senses: v.senses.clone(),
                    streams: SensorStreams::new(seed, v.id),
                }
            })
            .collect();
        let mut plant = PlantCore {
            collision: CollisionParams::of(&params),
            contacts: ContactTracker::default(),
            bodies: Vec::new(),
            collisions: Vec::new(),
            params,
            noise,
            vehicles,
            pairs,
            metrics: Metrics::new(metrics_from_s),
            order_scratch: Vec::new(),
            faults: Vec::new(),
            faults_of: Vec::new(),
            reattached: Vec::new(),
        };
        plant.widen_senses();
        plant
    }

    /// Lets each proximity sensor see, besides the vehicles its computer follows, the
    /// followers of its vehicle and the leader of the vehicle it follows (two hops up), in the
    /// current spacing pairs: what the detectors need to judge a neighbour against a third
    /// vehicle rather than on its word (docs/detection.md, trust). Sensors only ever gain
    /// neighbours, so a measurement's list keeps its order.
    fn widen_senses(&mut self) {
        let leader = |v: u32| self.pairs.iter().find(|p| p.follower == v).map(|p| p.leader);
        let mut add: Vec<(u32, u32)> = Vec::new();
        for p in &self.pairs {
            add.push((p.leader, p.follower));
            if let Some(k) = leader(p.leader) {
                add.push((p.follower, k));
            }
        }
        for (v, other) in add {
            let senses = &mut self.vehicles[v as usize].senses;
            if v != other && !senses.contains(&other) {
                senses.push(other);
            }
        }
    }

    /// Each vehicle's own plant (`plants[i]` for vehicle index i; model mismatch).
    pub fn with_plants(mut self, plants: &[VehiclePlant]) -> PlantCore {
        for (v, p) in self.vehicles.iter_mut().zip(plants) {
            v.plant = *p;
            v.coefficients = Coefficients::new(&p.params);
            v.buoyancy_n = p.params.buoyancy_n;
        }
        self
    }

    /// The envelope size and what contact does.
    pub fn with_collisions(mut self, c: CollisionParams) -> PlantCore {
        for v in &mut self.vehicles {
            v.envelope_radius_m = c.envelope_radius_m;
        }
        self.collision = c;
        self
    }

    /// A follower re-attached: score its spacing against its new leader, let its proximity
    /// sensor see that leader, and track how the spacing settles.
    pub fn reattach(&mut self, r: &Reattachment) {
        self.pairs.retain(|p| p.follower != r.vehicle);
        if let Some(l) = r.to {
            self.pairs.push(SpacingPair { follower: r.vehicle, leader: l, range_m: r.range_m });
            self.pairs.sort_by_key(|p| p.follower);
            let senses = &mut self.vehicles[r.vehicle as usize].senses;
            if !senses.contains(&l) {
                senses.push(l);
            }
            self.widen_senses();
        }
        self.reattached.push(ReattachTrack {
            vehicle: r.vehicle,
            leader: r.to,
            range_m: r.range_m,
            at_s: r.time_s(),
            below_since_s: None,
            settled_after_s: None,
            error_m: None,
        });
        self.metrics.min_separation_after_reconfiguration_m.get_or_insert(f64::INFINITY);
    }

    /// The faults this plant will suffer.
    pub fn with_faults(mut self, faults: &[Fault]) -> PlantCore {
        self.faults = faults.iter().map(|f| FaultState { fault: *f, at_onset_n: None }).collect();
        self.faults_of = vec![Vec::new(); self.vehicles.len()];
        for (k, f) in faults.iter().enumerate() {
            self.faults_of[f.vehicle as usize].push(k);
        }
        self
    }

    /// Fault `k` begins now: from here on the vehicle's outputs follow it.
    pub fn fault_onset(&mut self, k: usize) {
        let f = self.faults[k].fault;
        let held = f.motor.map_or(0.0, |m| {
            let v = &self.vehicles[f.vehicle as usize];
            v.plant.motor_gain[m as usize] * v.forces_n[m as usize]
        });
        self.faults[k].at_onset_n = Some(held);
    }

    /// Body damage to `vehicle` at `now_s` (a mission hit): a sudden loss of all its buoyancy,
    /// added to its faults.
    pub fn hit(&mut self, vehicle: u32, now_s: f64) {
        self.buoyancy_loss(vehicle, 1.0, now_s);
    }

    /// A sudden loss of the fraction `fraction` of `vehicle`'s buoyancy from `now_s` on, added to
    /// its faults.
    fn buoyancy_loss(&mut self, vehicle: u32, fraction: f64, now_s: f64) {
        if (vehicle as usize) >= self.vehicles.len() {
            return;
        }
        self.faults_of.resize(self.vehicles.len(), Vec::new());
        let of = &mut self.faults_of[vehicle as usize];
        of.push(self.faults.len());
        self.faults.push(FaultState {
            fault: Fault {
                vehicle,
                motor: None,
                kind: FaultKind::BuoyancyLossSudden { fraction },
                onset_s: now_s,
            },
            at_onset_n: Some(0.0),
        });
    }

    /// `vehicle` leads a split-off sub-formation: its spacing is no longer scored.
    pub fn detached(&mut self, vehicle: u32) {
        self.pairs.retain(|p| p.follower != vehicle);
    }

    /// Whether any of the vehicle's faults has begun.
    pub fn is_faulty(&self, vehicle: usize) -> bool {
        self.faults_of.get(vehicle).is_some_and(|ks| ks.iter().any(|k| self.faults[*k].at_onset_n.is_some()))
    }

    /// The motor outputs and buoyancy of a vehicle over an interval that starts at `t_s`: its
    /// commands through its active faults (eq. (3)).
    fn actual(&self, vehicle: usize, t_s: f64) -> ([f64; 4], f64) {
        let v = &self.vehicles[vehicle];
        let (mut forces, mut fb) = (gained(v), v.plant.params.buoyancy_n);
        for &k in self.faults_of.get(vehicle).map_or(&[][..], Vec::as_slice) {
            let FaultState { fault, at_onset_n } = self.faults[k];
            let Some(at_onset) = at_onset_n else { continue };
            match fault.motor {
                Some(m) => {
                    let m = m as usize;
                    forces[m] = actuator_output(&fault.kind, forces[m], at_onset, t_s, fault.onset_s);
                }
                None => fb = buoyancy(&fault.kind, fb, t_s, fault.onset_s),
            }
        }
        (forces, fb)
    }

    /// Integrates every live airship over `h_s`, ending at `now_s`. Returns the first
    /// non-finite state as `(vehicle id, component)`.
    pub fn step(&mut self, h_s: f64, now_s: f64) -> Result<(), (u32, &'static str)> {
        for i in 0..self.vehicles.len() {
            if self.vehicles[i].status != Status::Healthy {
                continue;
            }
            let (forces, fb) = if self.faults.is_empty() {
                (gained(&self.vehicles[i]), self.vehicles[i].buoyancy_n)
            } else {
                self.actual(i, now_s - h_s)
            };
            let v = &mut self.vehicles[i];
            v.buoyancy_n = fb;
            let next = rk4_step(&v.state, &forces, fb, &v.coefficients, h_s);
            if let Some(field) = first_non_finite(&next) {
                return Err((v.id, field));
            }
            v.state = next;
            if -v.state[Z] > AIRBORNE_ALTITUDE_M {
                v.airborne = true;
            }
            if v.state[Z] >= 0.0 {
                v.state[Z] = 0.0;
                if v.airborne {
                    // A crash: the vehicle stays where it hit the ground.
                    v.status = Status::Lost { at_s: now_s };
                    for i in [VX, VY, VZ, YAW_RATE, PITCH_RATE, ROLL_RATE] {
                        v.state[i] = 0.0;
                    }
                } else {
                    // Resting on the ground before take-off: it can only go up.
                    v.state[VZ] = v.state[VZ].min(0.0);
                    for i in [VX, VY, YAW, PITCH, ROLL, YAW_RATE, PITCH_RATE, ROLL_RATE] {
                        v.state[i] = 0.0;
                    }
                }
            }
        }
        Ok(())
    }

    /// The envelope contacts that are new since the last check (after a step): live vehicles
    /// whose centres are closer than the sum of their radii.
    pub fn contacts(&mut self) -> Vec<Contact> {
        if self.collision.envelope_radius_m <= 0.0 {
            return Vec::new();
        }
        self.bodies.clear();
        self.bodies.extend(
            self.vehicles.iter().enumerate().filter(|(_, v)| v.status == Status::Healthy).map(|(i, v)| {
                Body {
                    vehicle: i as u32,
                    pos_m: [v.state[X], v.state[Y], v.state[Z]],
                    vel_m: [v.state[VX], v.state[VY], v.state[VZ]],
                    radius_m: v.envelope_radius_m,
                }
            }),
        );
        self.contacts.check(&self.bodies)
    }

    /// Contact `c` at `now_s`: recorded, and both vehicles lost (stopped where they touched) or
    /// damaged (a sudden loss of a fraction of their buoyancy), as the plant's setting says. A
    /// vehicle lost by an earlier contact of the same step is not touched again.
    pub fn collide(&mut self, c: &Contact, now_s: f64) {
        let [a, b] = c.vehicles;
        self.collisions.push(CollisionRecord {
            time_s: now_s,
            vehicles: c.vehicles,
            faulty: [self.is_faulty(a as usize), self.is_faulty(b as usize)],
            contact: *c,
        });
        for i in [a, b] {
            match self.collision.effect {
                CollisionEffect::Lost => {
                    let v = &mut self.vehicles[i as usize];
                    if v.status == Status::Healthy {
                        v.status = Status::Lost { at_s: now_s };
                        for k in [VX, VY, VZ, YAW_RATE, PITCH_RATE, ROLL_RATE] {
                            v.state[k] = 0.0;
                        }
                    }
                }
                CollisionEffect::Damage { buoyancy_loss } => self.buoyancy_loss(i, buoyancy_loss, now_s),
            }
        }
    }

    /// Stores a vehicle's motor commands (clamped to the motor range) for the coming interval.
    pub fn command(&mut self, vehicle: u32, forces_n: [f64; 4]) {
        let max = self.params.thrust_n_max;
        self.vehicles[vehicle as usize].forces_n = saturate(&forces_n, max);
    }

    /// Updates the metrics at `now_s` and measures every live vehicle.
    pub fn sample(&mut self, now_s: f64) -> Vec<Measurement> {
        self.update_metrics(now_s);
        let mut out = Vec::with_capacity(self.vehicles.len());
        for i in 0..self.vehicles.len() {
            if self.vehicles[i].status != Status::Healthy {
                continue;
            }
            let me = self.vehicles[i].state;
            let senses = std::mem::take(&mut self.vehicles[i].senses);
            let mut neighbours = Vec::with_capacity(senses.len());
            for &j in &senses {
                let other = &self.vehicles[j as usize];
                if other.status == Status::Healthy {
                    let other_state = other.state;
                    let rel_m = self.vehicles[i].streams.relative(&me, &other_state, &self.noise);
                    let dz_m = self.vehicles[i].streams.elevation(&me, &other_state, &self.noise);
                    neighbours.push(NeighbourMeasurement { vehicle: j, rel_m, dz_m });
                }
            }
            // Others in range and in its layer, not followed: for separation only (docs/model.md).
            let (range, r_me) = (self.noise.proximity_range_m, self.vehicles[i].envelope_radius_m);
            let mut nearby = Vec::new();
            for j in (0..self.vehicles.len()).filter(|&j| j != i && !senses.contains(&(j as u32))) {
                let o = &self.vehicles[j];
                let (s, alive) = (o.state, o.status == Status::Healthy);
                if alive && in_sensor_layer(&me, r_me, &s, o.envelope_radius_m, range) {
                    let rel_m = self.vehicles[i].streams.nearby(&me, &s, &self.noise);
                    let dz_m = self.vehicles[i].streams.elevation(&me, &s, &self.noise);
                    nearby.push(NeighbourMeasurement { vehicle: j as u32, rel_m, dz_m });
                }
            }
            let v = &mut self.vehicles[i];
            v.senses = senses;
            let own = v.streams.own(&me, &self.noise);
            out.push(Measurement { vehicle: i as u32, own, neighbours, nearby });
        }
        out
    }

    fn update_metrics(&mut self, now_s: f64) {
        for v in &mut self.vehicles {
            if v.takeoff_s.is_none() && (v.state[Z] - v.z_ref_m).abs() <= TAKEOFF_TOLERANCE_M {
                v.takeoff_s = Some(now_s);
            }
        }
        // Healthy: neither lost nor faulty (a faulty vehicle is not part of the formation).
        let healthy: Vec<bool> = (0..self.vehicles.len())
            .map(|i| self.vehicles[i].status == Status::Healthy && !self.is_faulty(i))
            .collect();
        Scoring {
            vehicles: &self.vehicles,
            healthy: &healthy,
            pairs: &self.pairs,
            order: &mut self.order_scratch,
        }
        .update(&mut self.metrics, &mut self.reattached, now_s);
    }
}

/// A vehicle's commanded forces through its motor gains: what its motors produce, N.
fn gained(v: &Vehicle) -> [f64; 4] {
    let (f, k) = (v.forces_n, v.plant.motor_gain);
    [k[0] * f[0], k[1] * f[1], k[2] * f[2], k[3] * f[3]]
}

/// The plant as an event-handling model.
#[derive(Debug)]
pub struct PlantModel {
    /// The truth and its math.
    pub core: PlantCore,
    onboards: Vec<ModelId>,
    step: SimDuration,
    sample: SimDuration,
}

impl PlantModel {
    /// A plant that integrates every `step` and samples every `sample`, sending measurement `i`
    /// to `onboards[i]`.
    pub fn new(
        core: PlantCore,
        onboards: Vec<ModelId>,
        step: SimDuration,
        sample: SimDuration,
    ) -> PlantModel {
        PlantModel { core, onboards, step, sample }
    }
}

impl Model<Ev> for PlantModel {
    fn init(&mut self, cx: &mut Context<'_, Ev>) {
        let me = cx.me();
        cx.schedule_in(self.step, me, Ev::Step);
        cx.send(me, Ev::Sample);
        for (k, f) in self.core.faults.iter().enumerate() {
            // Validated: finite, ≥ 0 and inside the run.
            if let Ok(at) = SimDuration::from_secs_f64(f.fault.onset_s) {
                cx.schedule_in(at, me, Ev::FaultOnset { fault: k as u32 });
            }
        }
    }

    fn handle(&mut self, event: Ev, cx: &mut Context<'_, Ev>) {
        let me = cx.me();
        match event {
            Ev::Step => {
                if let Err((vehicle_id, field)) =
                    self.core.step(self.step.as_secs_f64(), cx.now().as_secs_f64())
                {
                    cx.send(me, Ev::RunAborted(Box::new(AbortCause { vehicle_id, field })));
                    return;
                }
                for c in self.core.contacts() {
                    cx.send(me, Ev::Collision(Box::new(c)));
                }
                cx.schedule_in(self.step, me, Ev::Step);
            }
            Ev::Collision(c) => self.core.collide(&c, cx.now().as_secs_f64()),
            Ev::Sample => {
                for m in self.core.sample(cx.now().as_secs_f64()) {
                    let to = self.onboards[m.vehicle as usize];
                    cx.send(to, Ev::Measured(Box::new(m)));
                }
                cx.schedule_in(self.sample, me, Ev::Sample);
            }
            Ev::Command { vehicle, forces_n } => self.core.command(vehicle, *forces_n),
            Ev::FaultOnset { fault } => self.core.fault_onset(fault as usize),
            Ev::Reattached(r) => self.core.reattach(&r),
            Ev::Hit { vehicle } => self.core.hit(vehicle, cx.now().as_secs_f64()),
            Ev::Detached { vehicle } => self.core.detached(vehicle),
            Ev::RunAborted(c) => {
                cx.abort(format!(
                    "vehicle {}: non-finite {} at t = {} s",
                    c.vehicle_id,
                    c.field,
                    cx.now().as_secs_f64()
                ));
            }
            Ev::DetectTick | Ev::Alarm(_) => panic!("plant: unexpected event {event:?}"),
            Ev::Phold
            | Ev::Measured(_)
            | Ev::ControlTick
            | Ev::ThreatAppears { .. }
            | Ev::Replanned { .. }
            | Ev::Send(_)
            | Ev::Deliver(_)
            | Ev::Epoch { .. }
            | Ev::Engage { .. }
            | Ev::ScriptedHit { .. }
            | Ev::Route(_) => {
                panic!("plant: unexpected event {event:?}")
            }
        }
    }
}
