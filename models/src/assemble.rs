//! Assembly: a validated [`Scenario`] becomes a wired [`Simulation`].
//!
//! PHOLD: every LP may send to every LP, itself included.
//!
//! ```text
//!   phold/lp/0 ──┐             ┌──▶ phold/lp/0
//!   phold/lp/1 ──┼─ Ev::Phold ─┼──▶ phold/lp/1
//!      ...       │             │      ...
//!   phold/lp/N-1 ┘             └──▶ phold/lp/N-1
//! ```
//!
//! Airships: one plant holds the truth of every airship; each vehicle has its own onboard
//! computer; a network model carries their packets, and a mission model (scenarios with a
//! mission) decides routes and draws combat. Lanes in brackets.
//!
//! ```text
//!            ┌── Step every h [DYNAMICS] ──┐        FaultOnset [FAULT], Collision [DYNAMICS]
//!            │                             │        (to itself)
//!            │                             ▼
//!         ┌──┴──────────────────────────────────┐
//!         │ plant: truth, RK4, faults, ground,  │◀── Sample every T_s [SENSOR]
//!         │ envelope contacts, metrics          │◀── Reattached [CONTROL], Hit, Detached [DECISION]
//!         └──┬───────────────────────────▲──────┘
//!  Measured  │ [SENSOR]                  │ Command {forces} [CONTROL]
//!            ▼                           │
//!   airship/{id}/onboard ────────────────┘   DetectTick [DETECT], ControlTick [CONTROL] (to itself)
//!   (guidance, PID, mixer, eq. (9),          Alarm [DETECT] to every onboard and the mission
//!    DAFD, DNFD, proximity)
//!       │  ▲
//!  Send │  │ Deliver [NETWORK]
//!  [CONTROL] │
//!       ▼  │
//!   network: per-link loss, bursts, outages, delay
//!
//!   mission ── Route, Detached [DECISION] ──▶ onboards;  Hit [DECISION] ──▶ plant
//!   (epochs, the game's policy, Engage and ScriptedHit to itself; it knows of losses and
//!    faults only from the alarms)
//! ```

use engine::{InitError, ModelId, SimInit, SimTime, Simulation};

use crate::airship::dispersion::{VehiclePlant, disperse};
use crate::detect::api::{FaultDetector, Setup};
use crate::detect::monitor::Detectors;
use crate::detect::runtime::DetectionRuntime;
use crate::detect::view::FormationView;
use crate::event::Ev;
use crate::faults::Fault;
use crate::formation::Role;
use crate::mission::model::{MissionCore, MissionModel};
use crate::mission::summary::Truth;
use crate::network::NetworkModel;
use crate::network::alarm_latency;
use crate::onboard::{OnboardCore, OnboardModel};
use crate::ph::{C64, Pose};
use crate::phold::{PholdLp, lp_name};
use crate::plant::{PlantCore, PlantModel, Status, VehicleInit};
use crate::scenario::{AirshipWorld, Scenario, World};
use crate::summary::{
    DetectionSummary, DrawnSummary, MissionSummary, MonitorStats, NetworkSummary, ReconfigurationSummary,
    ReplanSummary, RunSummary, SuspectStats, collision_summaries, fault_summaries, formation_summary,
    vehicle_summaries,
};

/// The plant and onboard cores of an airship world: what the engine wires, and what a plain
/// loop (the `bench airship` baseline) drives directly.
pub fn airship_cores(w: &AirshipWorld, seed: u64) -> (PlantCore, Vec<OnboardCore>) {
    let inits: Vec<VehicleInit> = w
        .vehicles
        .iter()
        .map(|v| VehicleInit {
            id: v.id,
            formation: v.formation,
            z_ref_m: v.z_ref_m,
            start_m: v.start_m,
            senses: v.senses.clone(),
        })
        .collect();
    let plants: Vec<VehiclePlant> =
        w.vehicles.iter().map(|v| disperse(&w.plant, w.dispersion_pct, seed, v.id)).collect();
    let plant = PlantCore::new(w.plant, w.noise, seed, &inits, w.pairs.clone(), w.metrics_from_s)
        .with_plants(&plants)
        .with_collisions(w.collision)
        .with_faults(&draw_faults(w, seed).0);
    let period_s = w.sample.as_secs_f64();
    let references = formation_references(w);
    let detection = w.detection.as_ref().map(|(spec, monitors)| {
        let cruise = w
            .vehicles
            .iter()
            .map(|v| references.get(&v.formation).map_or(1.0, |r| r.cruise_speed_mps()))
            .collect();
        let mut rt = DetectionRuntime::new(
            spec.clone(),
            &w.plant,
            w.sample.as_ns(),
            w.network_period_samples,
            cruise,
            monitors.clone(),
        );
        rt.separation_m = w.gains.separation_m;
        let rt = std::sync::Arc::new(rt);
        let view = FormationView {
            leader_of: w
                .vehicles
                .iter()
                .map(|v| match &v.role {
                    Role::Follower(f) => f.first().copied(),
                    Role::Leader(_) => None,
                })
                .collect(),
            excluded: vec![false; w.vehicles.len()],
            formation: w.vehicles.iter().map(|v| v.formation).collect(),
        };
        (rt, view)
    });
    let onboards = w
        .vehicles
        .iter()
        .enumerate()
        .map(|(i, v)| {
            OnboardCore::new(
                i as u32,
                v.role.clone(),
                v.z_ref_m,
                w.plant,
                w.gains,
                &w.noise,
                period_s,
                v.initial_heading_rad,
            )
            .with_threats(w.threats.clone(), w.threat_margin_m)
            .with_slot_behind(v.slot_behind_m)
            .with_network(receivers(w, i as u32), w.network.as_ref().map_or(0, |n| n.period_samples))
        })
        .enumerate()
        .map(|(i, core)| {
            let core = core.with_formation_reference(references.get(&w.vehicles[i].formation).cloned());
            match &detection {
                Some((rt, view)) => {
                    let user = user_detectors(w, rt, i as u32, seed);
                    core.with_detectors(Detectors::new(
                        i as u32,
                        std::sync::Arc::clone(rt),
                        view.clone(),
                        user,
                    ))
                }
                None => core,
            }
        })
        .collect();
    (plant, onboards)
}

/// Vehicle `i`'s instances of the user detectors the scenario names (`detection.custom`), each
/// with its own stream `airship/{id}/detector/{name}` under `seed`.
fn user_detectors(w: &AirshipWorld, rt: &DetectionRuntime, i: u32, seed: u64) -> Vec<Box<dyn FaultDetector>> {
    let id = w.vehicles[i as usize].id;
    rt.spec
        .custom
        .iter()
        .map(|u| {
            // Validated: every name is registered.
            let Some((name, factory)) = w.registry.get(&u.name) else {
                panic!("assembly: detector {} is not registered", u.name)
            };
            let stream = engine::Stream::new(seed, &format!("airship/{id}/detector/{name}"));
            factory(Setup { vehicle: i, id, rt, params: &u.params, stream })
        })
        .collect()
}

/// The reference of each formation's leader, by formation id.
fn formation_references(w: &AirshipWorld) -> std::collections::BTreeMap<u32, crate::reference::Reference> {
    w.vehicles
        .iter()
        .filter_map(|v| match &v.role {
            Role::Leader(r) => Some((v.formation, r.clone())),
            Role::Follower(_) => None,
        })
        .collect()
}

/// The faults of the run with master seed `seed`, each drawn from its plan (nothing is drawn,
/// and no stream created, for a fault given by plain values), and every drawn value with its
/// field path, a vehicle as its id.
pub fn draw_faults(w: &AirshipWorld, seed: u64) -> (Vec<Fault>, Vec<DrawnSummary>) {
    let mut faults = Vec::with_capacity(w.faults.len());
    let mut drawn = Vec::new();
    for (k, plan) in w.faults.iter().enumerate() {
        let (fault, values) = plan.draw(k, seed);
        faults.push(fault);
        drawn.extend(values.into_iter().map(|d| DrawnSummary {
            value: match d.field.as_str() {
                "vehicle" => f64::from(w.vehicles[fault.vehicle as usize].id),
                _ => d.value,
            },
            path: format!("world.Airships.faults[{k}].{}", d.field),
        }));
    }
    (faults, drawn)
}

/// The information graph: vehicle `k` sends to the vehicles that follow it and to the ones that
/// follow those (what the nonabrupt detector of a vehicle two places behind needs: its leader's
/// leader's heading), in index order.
pub fn receivers(w: &AirshipWorld, k: u32) -> Vec<u32> {
    let follows = |j: usize| -> Vec<u32> {
        match &w.vehicles[j].role {
            Role::Follower(f) => f.iter().map(|s| s.vehicle).collect(),
            Role::Leader(_) => Vec::new(),
        }
    };
    let direct: Vec<u32> =
        (0..w.vehicles.len()).filter(|&j| follows(j).contains(&k)).map(|j| j as u32).collect();
    let mut out: Vec<u32> = direct.clone();
    for j in 0..w.vehicles.len() {
        if follows(j).iter().any(|m| direct.contains(m)) {
            out.push(j as u32);
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The lateral acceleration mission legs are planned for, m/s² (the PH references' default:
/// T̄ sin 0.25 / M, docs/model-reference.md §4.3).
pub const MISSION_LATERAL_ACCEL_MPS2: f64 = 0.36;

/// Which models a built simulation has, to read its results.
#[derive(Debug, Clone, PartialEq)]
enum Wiring {
    Phold { lps: Vec<ModelId> },
    Airships { plant: ModelId, onboards: Vec<ModelId>, network: Option<ModelId>, mission: Option<ModelId> },
}

/// A wired simulation and the ids needed to read its results.
#[derive(Debug)]
pub struct Built {
    /// The simulation, initialised at t = 0.
    pub sim: Simulation<Ev>,
    /// The scenario it was built from.
    pub scenario: Scenario,
    /// The master seed used.
    pub seed: u64,
    wiring: Wiring,
    /// The values drawn for this seed (scenarios with distributions).
    drawn: Vec<DrawnSummary>,
}

impl Built {
    /// Wires `scenario` under the master seed `seed`.
    pub fn new(scenario: &Scenario, seed: u64) -> Result<Built, InitError> {
        Built::with_options(scenario, seed, false)
    }

    /// [`Built::new`], with the test switch `reverse_ties`
    /// ([`SimInit::reverse_same_instant_order`]): for showing that determinism checks can fail.
    pub fn with_options(scenario: &Scenario, seed: u64, reverse_ties: bool) -> Result<Built, InitError> {
        let mut init = SimInit::new(seed);
        if reverse_ties {
            init = init.reverse_same_instant_order();
        }
        let mut drawn = Vec::new();
        let wiring = match &scenario.world {
            World::Phold(p) => {
                let lps = (0..p.lps).map(|i| init.declare(lp_name(i))).collect::<Result<Vec<_>, _>>()?;
                for (i, id) in lps.iter().enumerate() {
                    init.install(*id, PholdLp::new(i as u32, lps[0], *p))?;
                }
                Wiring::Phold { lps }
            }
            World::Airships(w) => {
                let plant = init.declare("plant")?;
                let onboards = w
                    .vehicles
                    .iter()
                    .map(|v| init.declare(format!("airship/{}/onboard", v.id)))
                    .collect::<Result<Vec<_>, _>>()?;
                let network = w.network.as_ref().map(|_| init.declare("network")).transpose()?;
                let mission = w.mission.as_ref().map(|_| init.declare("mission")).transpose()?;
                drawn = draw_faults(w, seed).1;
                let (plant_core, onboard_cores) = airship_cores(w, seed);
                init.install(plant, PlantModel::new(plant_core, onboards.clone(), w.step, w.sample))?;
                let (delay_ms, tick_ns) =
                    w.network.as_ref().map_or((0.0, 1_000_000), |n| (n.delay_ms, n.tick_ns));
                let latency = alarm_latency(w.sample, w.network_period_samples, delay_ms, tick_ns);
                // Alarms go to every onboard computer and, last, to the mission: the decisions
                // learn of losses and faults from them alone (mission::belief).
                let listeners: Vec<ModelId> = onboards.iter().copied().chain(mission).collect();
                for (id, core) in onboards.iter().zip(onboard_cores) {
                    let model =
                        OnboardModel::new(core, plant, network).with_peers(listeners.clone(), latency);
                    init.install(*id, model)?;
                }
                if let (Some(id), Some(options)) = (network, &w.network) {
                    let ids = w.vehicles.iter().map(|v| v.id).collect();
                    init.install(id, NetworkModel::new(options.clone(), seed, ids, onboards.clone()))?;
                }
                if let (Some(id), Some(m)) = (mission, &w.mission) {
                    let starts: Vec<Pose> = m
                        .formations
                        .iter()
                        .map(|f| {
                            let v = &w.vehicles[f.members[0] as usize];
                            Pose {
                                pos: C64::new(v.start_m[0], v.start_m[1]),
                                heading_rad: v.initial_heading_rad,
                            }
                        })
                        .collect();
                    let core = MissionCore::new(m.clone(), seed, &starts, MISSION_LATERAL_ACCEL_MPS2);
                    init.install(id, MissionModel::new(core, plant, onboards.clone()))?;
                }
                Wiring::Airships { plant, onboards, network, mission }
            }
        };
        let sim = init.init(SimTime::ZERO)?;
        Ok(Built { sim, scenario: scenario.clone(), seed, wiring, drawn })
    }

    /// The end time of the scenario.
    pub fn end(&self) -> SimTime {
        SimTime::ZERO + self.scenario.duration
    }

    /// Events handled by each PHOLD LP, in LP order (empty for other worlds).
    pub fn phold_handled(&self) -> Vec<u64> {
        match &self.wiring {
            Wiring::Phold { lps } => {
                lps.iter().filter_map(|id| self.sim.model::<PholdLp>(*id).map(PholdLp::handled)).collect()
            }
            Wiring::Airships { .. } => Vec::new(),
        }
    }

    /// The plant's truth and metrics (airship worlds only).
    pub fn plant(&self) -> Option<&PlantCore> {
        match &self.wiring {
            Wiring::Airships { plant, .. } => self.sim.model::<PlantModel>(*plant).map(|m| &m.core),
            Wiring::Phold { .. } => None,
        }
    }

    /// The network model (airship worlds with a network).
    pub fn network(&self) -> Option<&NetworkModel> {
        match &self.wiring {
            Wiring::Airships { network: Some(id), .. } => self.sim.model::<NetworkModel>(*id),
            Wiring::Airships { network: None, .. } | Wiring::Phold { .. } => None,
        }
    }

    /// The model id of vehicle index `i`'s onboard computer (airship worlds only).
    pub fn onboard_model_id(&self, i: usize) -> Option<u32> {
        match &self.wiring {
            Wiring::Airships { onboards, .. } => onboards.get(i).map(|m| m.0),
            Wiring::Phold { .. } => None,
        }
    }

    /// The onboard computer of vehicle index `i` (airship worlds only).
    pub fn onboard(&self, i: usize) -> Option<&OnboardCore> {
        match &self.wiring {
            Wiring::Airships { onboards, .. } => {
                self.sim.model::<OnboardModel>(*onboards.get(i)?).map(|m| &m.core)
            }
            Wiring::Phold { .. } => None,
        }
    }

    /// The mission model (scenarios with a mission).
    pub fn mission(&self) -> Option<&MissionCore> {
        match &self.wiring {
            Wiring::Airships { mission: Some(id), .. } => {
                self.sim.model::<MissionModel>(*id).map(|m| &m.core)
            }
            Wiring::Airships { mission: None, .. } | Wiring::Phold { .. } => None,
        }
    }

    /// The mission model, to impose actions ([`MissionCore::overrides`]).
    pub fn mission_mut(&mut self) -> Option<&mut MissionCore> {
        match &self.wiring {
            Wiring::Airships { mission: Some(id), .. } => {
                let id = *id;
                self.sim.model_mut::<MissionModel>(id).map(|m| &mut m.core)
            }
            Wiring::Airships { mission: None, .. } | Wiring::Phold { .. } => None,
        }
    }

    /// The mission part of the summary, against the plant's losses.
    pub fn mission_summary(&self) -> Option<MissionSummary> {
        let m = self.mission()?;
        let truth = self.plant().map_or_else(Truth::default, |p| Truth {
            ids: p.vehicles.iter().map(|v| v.id).collect(),
            lost_at_s: p
                .vehicles
                .iter()
                .map(|v| match v.status {
                    Status::Lost { at_s } => Some(at_s),
                    Status::Healthy => None,
                })
                .collect(),
        });
        Some(MissionSummary::of(m, &truth))
    }

    /// Every alarm raised, by time then monitor, with the paper's ids.
    pub fn detections(&self) -> Vec<DetectionSummary> {
        let Some(p) = self.plant() else { return Vec::new() };
        let id = |i: u32| p.vehicles[i as usize].id;
        let mut out: Vec<(u64, DetectionSummary)> = (0..p.vehicles.len())
            .filter_map(|i| self.onboard(i)?.detectors.as_ref())
            .flat_map(|d| d.raised.iter())
            .map(|a| {
                (
                    a.time_ns,
                    DetectionSummary {
                        detector: a.detector.name(),
                        monitor: id(a.monitor),
                        suspect: id(a.suspect),
                        time_s: a.time_ns as f64 * 1e-9,
                        score: a.score,
                    },
                )
            })
            .collect();
        out.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.monitor.cmp(&b.1.monitor)));
        out.into_iter().map(|(_, d)| d).collect()
    }

    /// Every re-attachment, in time order, with how its spacing settled.
    pub fn reconfigurations(&self) -> Vec<ReconfigurationSummary> {
        let Some(p) = self.plant() else { return Vec::new() };
        let id = |i: u32| p.vehicles[i as usize].id;
        let mut out: Vec<ReconfigurationSummary> = (0..p.vehicles.len())
            .filter_map(|i| self.onboard(i))
            .flat_map(|o| o.reattachments.iter())
            .map(|r| {
                let track = p.reattached.iter().find(|t| t.vehicle == r.vehicle && t.at_s == r.time_s());
                let settled_s = track.and_then(|t| t.settled_after_s);
                ReconfigurationSummary {
                    vehicle: id(r.vehicle),
                    from: r.from.map(id),
                    to: r.to.map(id),
                    time_s: r.time_s(),
                    range_m: r.range_m,
                    settled_after_s: settled_s,
                }
            })
            .collect();
        out.sort_by(|a, b| a.time_s.total_cmp(&b.time_s).then(a.vehicle.cmp(&b.vehicle)));
        out
    }

    /// Per-monitor detector statistics (for calibration and campaigns).
    pub fn detector_stats(&self) -> Vec<MonitorStats> {
        let Some(p) = self.plant() else { return Vec::new() };
        let id = |i: u32| p.vehicles[i as usize].id;
        let period_s = match &self.scenario.world {
            World::Airships(w) => w.sample.as_secs_f64(),
            World::Phold(_) => 0.0,
        };
        let stride = match &self.scenario.world {
            World::Airships(w) => {
                w.detection.as_ref().and_then(|d| d.0.dnfd.as_ref()).map_or(1, |n| n.stride_samples)
            }
            World::Phold(_) => 1,
        };
        (0..p.vehicles.len())
            .filter_map(|i| Some((i, self.onboard(i)?.detectors.as_ref()?)))
            .map(|(i, d)| MonitorStats {
                vehicle: id(i as u32),
                windows: d.evidence.windows.windows,
                windows_changed: d.evidence.windows.changed,
                paper_windows: d.evidence.windows.paper_windows,
                paper_windows_changed: d.evidence.windows.paper_changed,
                suspects: d
                    .evidence
                    .pairs
                    .iter()
                    .map(|(s, st)| SuspectStats {
                        suspect: id(*s),
                        dafd_monitored_s: st.dafd_samples as f64 * period_s,
                        dafd_max_residual_m: st.dafd_max_m,
                        dnfd_monitored_s: st.dnfd_evaluations as f64 * period_s * f64::from(stride),
                        dnfd_f1_episodes: st.dnfd_f1_episodes,
                    })
                    .collect(),
            })
            .collect()
    }

    /// The summary of the run so far (the deterministic part of `idcfd run --json`).
    pub fn summary(&self) -> RunSummary {
        let stats = self.sim.stats();
        let (world, vehicles, formation) = match self.plant() {
            None => ("phold", Vec::new(), None),
            Some(p) => ("airships", vehicle_summaries(p), Some(formation_summary(p))),
        };
        let n_vehicles = vehicles.len();
        let mut replans = Vec::new();
        for (i, v) in vehicles.iter().enumerate() {
            for r in self.onboard(i).map(|o| o.replans.as_slice()).unwrap_or(&[]) {
                replans.push(ReplanSummary {
                    vehicle: v.id,
                    time_s: r.time_s,
                    threat: r.threat,
                    detoured: r.detoured,
                    ok: r.ok,
                });
            }
        }
        RunSummary {
            scenario: self.scenario.name.clone(),
            seed: self.seed,
            sim_time_s: stats.now.as_secs_f64(),
            events: stats.delivered,
            fingerprint: self.sim.fingerprint().to_string(),
            world,
            vehicles,
            faults: self.plant().map(fault_summaries).unwrap_or_default(),
            collisions: self.plant().map(collision_summaries).unwrap_or_default(),
            detections: self.detections(),
            reconfigurations: self.reconfigurations(),
            detectors: self.detector_stats(),
            formation,
            replans,
            network: self.network().map(|n| {
                let t = n.totals();
                let stale = (0..n_vehicles).filter_map(|i| self.onboard(i)).map(|o| o.stale_dropped).sum();
                NetworkSummary {
                    sent: t.sent,
                    delivered: t.delivered,
                    lost: t.lost_random + t.lost_outage,
                    lost_outage: t.lost_outage,
                    stale_dropped: stale,
                }
            }),
            mission: self.mission_summary(),
            drawn: self.drawn.clone(),
        }
    }
}
