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

use engine::{Context, Model, ModelId, SimDuration};

use crate::airship::dynamics::{
    Coefficients, PITCH, PITCH_RATE, ROLL, ROLL_RATE, State, VX, VY, VZ, X, Y, YAW, YAW_RATE, Z,
    first_non_finite, rk4_step,
};
use crate::airship::mixer::saturate;
use crate::airship::params::{PlantParams, SensorNoise};
use crate::event::{AbortCause, Ev, Measurement, NeighbourMeasurement, Reattachment};
use crate::faults::{Fault, actuator_output, buoyancy};
use crate::geom::Vec2;
use crate::sensors::SensorStreams;

/// Altitude above which a vehicle counts as airborne (and a ground contact as a crash), m.
pub const AIRBORNE_ALTITUDE_M: f64 = 0.5;

/// Altitude a vehicle must have for its separations to count in `min_separation_m`, m.
pub const SEPARATION_ALTITUDE_M: f64 = 1.0;

/// Within this distance of its commanded altitude a vehicle has taken off, m.
pub const TAKEOFF_TOLERANCE_M: f64 = 0.5;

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
    /// Motor forces applied until the next command, N.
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

/// A follower–leader pair whose spacing is scored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpacingPair {
    /// Follower index.
    pub follower: u32,
    /// Index of the vehicle it follows.
    pub leader: u32,
    /// Prescribed range ρ*, m.
    pub range_m: f64,
}

/// Formation figures accumulated from the truth at every sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// Samples before this time are the initial transient and not scored, s.
    pub from_s: f64,
    spacing_sq_sum_m2: f64,
    spacing_count: u64,
    /// Smallest distance between two healthy airborne vehicles so far, m (∞ if none).
    pub min_separation_m: f64,
    /// The same since the first re-attachment (None before it).
    pub min_separation_after_reconfiguration_m: Option<f64>,
}

impl Metrics {
    /// RMS over healthy followers and samples after the transient of |distance| − ρ*, m.
    pub fn spacing_error_rms_m(&self) -> Option<f64> {
        (self.spacing_count > 0).then(|| (self.spacing_sq_sum_m2 / self.spacing_count as f64).sqrt())
    }
}

/// The truth of every airship and the math that moves and measures it.
#[derive(Clone, Debug)]
pub struct PlantCore {
    /// Parameters shared by all airships.
    pub params: PlantParams,
    coefficients: Coefficients,
    noise: SensorNoise,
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

/// A re-attached follower's spacing after its re-attachment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReattachTrack {
    /// Follower index.
    pub vehicle: u32,
    /// New leader index (None: it leads).
    pub leader: Option<u32>,
    /// New range, m.
    pub range_m: f64,
    /// When, s.
    pub at_s: f64,
    /// Start of the current run of samples with | |distance| − ρ* | < [`SETTLED_ERROR_M`], s.
    pub below_since_s: Option<f64>,
    /// Time from the re-attachment to the start of the first such run that lasted
    /// [`SETTLED_HOLD_S`], s.
    pub settled_after_s: Option<f64>,
    /// The spacing error at the last sample, m.
    pub error_m: Option<f64>,
}

/// Spacing error below which a re-attached follower counts as settled, m.
pub const SETTLED_ERROR_M: f64 = 1.5;

/// How long the spacing error must stay below [`SETTLED_ERROR_M`] to count as settled, s.
pub const SETTLED_HOLD_S: f64 = 10.0;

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
            coefficients: Coefficients::new(&params),
            params,
            noise,
            vehicles,
            pairs,
            metrics: Metrics {
                from_s: metrics_from_s,
                spacing_sq_sum_m2: 0.0,
                spacing_count: 0,
                min_separation_m: f64::INFINITY,
                min_separation_after_reconfiguration_m: None,
            },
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
        let held = f.motor.map_or(0.0, |m| self.vehicles[f.vehicle as usize].forces_n[m as usize]);
        self.faults[k].at_onset_n = Some(held);
    }

    /// Body damage to `vehicle` at `now_s` (a mission hit): a sudden loss of all its buoyancy,
    /// added to its faults.
    pub fn hit(&mut self, vehicle: u32, now_s: f64) {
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
                kind: crate::faults::FaultKind::BuoyancyLossSudden { fraction: 1.0 },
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
        let (mut forces, mut fb) = (v.forces_n, self.params.buoyancy_n);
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
                (self.vehicles[i].forces_n, self.vehicles[i].buoyancy_n)
            } else {
                self.actual(i, now_s - h_s)
            };
            let v = &mut self.vehicles[i];
            v.buoyancy_n = fb;
            let next = rk4_step(&v.state, &forces, fb, &self.coefficients, h_s);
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
                    neighbours.push(NeighbourMeasurement { vehicle: j, rel_m });
                }
            }
            let v = &mut self.vehicles[i];
            v.senses = senses;
            let own = v.streams.own(&me, &self.noise);
            out.push(Measurement { vehicle: i as u32, own, neighbours });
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
        for t in &mut self.reattached {
            let Some(l) = t.leader else { continue };
            let (f, l) = (&self.vehicles[t.vehicle as usize], &self.vehicles[l as usize]);
            let d = libm::hypot(l.state[X] - f.state[X], l.state[Y] - f.state[Y]);
            let e = (d - t.range_m).abs();
            t.error_m = Some(e);
            if e >= SETTLED_ERROR_M {
                t.below_since_s = None;
            } else {
                let since = *t.below_since_s.get_or_insert(now_s);
                if t.settled_after_s.is_none() && now_s - since >= SETTLED_HOLD_S {
                    t.settled_after_s = Some((since - t.at_s).max(0.0));
                }
            }
        }
        if now_s >= self.metrics.from_s {
            for p in &self.pairs {
                let (f, l) = (&self.vehicles[p.follower as usize], &self.vehicles[p.leader as usize]);
                if healthy[p.follower as usize] && healthy[p.leader as usize] {
                    let d = libm::hypot(l.state[X] - f.state[X], l.state[Y] - f.state[Y]);
                    self.metrics.spacing_sq_sum_m2 += (d - p.range_m) * (d - p.range_m);
                    self.metrics.spacing_count += 1;
                }
            }
        }
        // Closest approach: a sweep along x over healthy airborne vehicles, stopping each scan
        // once the x gap alone exceeds the best distance so far.
        let order = &mut self.order_scratch;
        order.clear();
        let vs = &self.vehicles;
        order.extend(
            (0..vs.len() as u32)
                .filter(|&i| healthy[i as usize] && -vs[i as usize].state[Z] >= SEPARATION_ALTITUDE_M),
        );
        order.sort_by(|a, b| vs[*a as usize].state[X].total_cmp(&vs[*b as usize].state[X]).then(a.cmp(b)));
        let mut best = self.metrics.min_separation_m;
        // Since the first re-attachment: the current sample's own closest pair.
        let mut here = f64::INFINITY;
        let since_reconfiguration = self.metrics.min_separation_after_reconfiguration_m.is_some();
        for (k, &i) in order.iter().enumerate() {
            let a = &vs[i as usize].state;
            for &j in &order[k + 1..] {
                let b = &vs[j as usize].state;
                let dx = b[X] - a[X];
                if dx >= best && (!since_reconfiguration || dx >= here) {
                    break;
                }
                let d = (dx * dx + (b[Y] - a[Y]) * (b[Y] - a[Y]) + (b[Z] - a[Z]) * (b[Z] - a[Z])).sqrt();
                best = best.min(d);
                here = here.min(d);
            }
        }
        if let Some(m) = self.metrics.min_separation_after_reconfiguration_m.as_mut() {
            *m = m.min(here);
        }
        self.metrics.min_separation_m = best;
    }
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
                cx.schedule_in(self.step, me, Ev::Step);
            }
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
