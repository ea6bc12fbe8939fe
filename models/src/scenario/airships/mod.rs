//! Validation of the airship world: time settings, parameters, formation graphs, references,
//! and the initial layout on the ground.
//!
//! One file per section of the schema; [`validate`] checks the sections every world has and
//! lays the vehicles out, the callers in `scenario::validate` add faults, threats, the network,
//! detection and the mission.

mod detection;
mod faults;
mod graph;
mod network;
mod physics;
mod reference;
mod world;

pub(crate) use detection::detection;
pub(crate) use faults::{faults, threats};
pub(crate) use network::network;
pub use world::{AirshipWorld, START_SEPARATION_M_MIN, VEHICLES_MAX, VehicleSetup};

use std::collections::BTreeMap;

use crate::airship::params::{ControlGains, SensorNoise};
use crate::formation::{FollowEdge, Role};
use crate::geom::{Vec2, polar};
use crate::ordered::IdSet;
use crate::plant::SpacingPair;
use crate::scenario::checker::Checker;
use crate::scenario::schema::{EdgeSpec, FormationSpec, PlantSpec, TimeSpec};
use graph::graph;
use physics::{collision_and_dispersion, gains, noise, plant, reattach_speed, time};
use reference::reference;

pub(crate) fn validate(
    c: &mut Checker,
    time_spec: &TimeSpec,
    plant_spec: &PlantSpec,
    control: &ControlGains,
    sensors: &SensorNoise,
    formations: &[FormationSpec],
    metrics_from_s: f64,
) -> AirshipWorld {
    let (step, sample, p) = time(c, time_spec);
    let params = plant(c, plant_spec);
    let (collision, dispersion_pct) = collision_and_dispersion(c, plant_spec, &params);
    gains(c, control);
    reattach_speed(c, control);
    noise(c, sensors);
    if !(metrics_from_s.is_finite() && metrics_from_s >= 0.0) {
        c.out_of_range(
            "world.Airships.metrics_from_s",
            format!("must be a finite time ≥ 0 s, got {metrics_from_s}"),
        );
    }
    if formations.is_empty() {
        c.fail("world.Airships.formations", "needs at least one formation");
    }
    // Vehicle ids are unique across the whole scenario.
    // Declaration order gives the index: the set's position of an id is its vehicle index.
    let mut index_of: IdSet<u32> = IdSet::default();
    let mut too_many = false;
    let mut formation_ids: Vec<u32> = Vec::new();
    for (fi, f) in formations.iter().enumerate() {
        let path = format!("world.Airships.formations[{fi}]");
        if formation_ids.contains(&f.id) {
            c.fail(format!("{path}.id"), format!("duplicate formation id {}", f.id));
        }
        formation_ids.push(f.id);
        if f.members.is_empty() {
            c.fail(format!("{path}.members"), format!("formation {} has no members", f.id));
        }
        for (mi, m) in f.members.iter().enumerate() {
            if index_of.contains(m) {
                c.fail(format!("{path}.members[{mi}]"), format!("duplicate vehicle id {m}"));
            } else if index_of.len() < VEHICLES_MAX {
                index_of.insert(*m);
            } else {
                too_many = true;
            }
        }
        c.positive(&format!("{path}.altitude_m"), f.altitude_m);
    }
    if too_many {
        c.fail("world.Airships.formations", format!("more than {VEHICLES_MAX} vehicles"));
    }
    let mut vehicles: Vec<Option<VehicleSetup>> = vec![None; index_of.len()];
    let mut pairs = Vec::new();
    for (fi, f) in formations.iter().enumerate() {
        let path = format!("world.Airships.formations[{fi}]");
        let reference = reference(c, &format!("{path}.reference"), &f.reference);
        let (Some(first), Some(reference)) = (graph(c, &path, f), reference) else { continue };
        let heading = reference.initial_heading_rad();
        let start = layout(f, &first, reference.start_m(), heading);
        // Each follower's edges in file order, gathered once.
        let mut edges_of: BTreeMap<u32, Vec<&EdgeSpec>> = BTreeMap::new();
        for e in &f.edges {
            edges_of.entry(e.follower).or_default().push(e);
        }
        for m in &f.members {
            let Some(idx) = index_of.get_index_of(m).map(|i| i as u32) else { continue };
            let follows: Vec<FollowEdge> = edges_of
                .get(m)
                .into_iter()
                .flatten()
                .filter_map(|e| {
                    Some(FollowEdge {
                        vehicle: index_of.get_index_of(&e.leader)? as u32,
                        range_m: e.range_m,
                        los_rad: e.los_deg.to_radians(),
                    })
                })
                .collect();
            // (A leader missing from the index is a member past VEHICLES_MAX, already an error.)
            if let Some((e, leader)) = first.get(m).and_then(|e| Some((e, index_of.get_index_of(&e.leader)?)))
            {
                pairs.push(SpacingPair { follower: idx, leader: leader as u32, range_m: e.range_m });
            }
            let senses = follows.iter().map(|f| f.vehicle).collect();
            let role = if *m == f.leader { Role::Leader(reference.clone()) } else { Role::Follower(follows) };
            let ahead = start[&f.leader] - start[m];
            let slot_behind_m = ahead[0] * libm::cos(heading) + ahead[1] * libm::sin(heading);
            vehicles[idx as usize] = Some(VehicleSetup {
                id: *m,
                formation: f.id,
                z_ref_m: -f.altitude_m,
                start_m: start[m],
                role,
                initial_heading_rad: heading,
                senses,
                slot_behind_m,
            });
        }
    }
    let vehicles: Vec<VehicleSetup> = vehicles.into_iter().flatten().collect();
    start_clashes(c, &vehicles, START_SEPARATION_M_MIN.max(2.0 * collision.envelope_radius_m));
    pairs.sort_by_key(|p| p.follower);
    let declared_ids = index_of.iter().copied().collect();
    let mut index_of_id = BTreeMap::new();
    for (i, v) in vehicles.iter().enumerate() {
        index_of_id.entry(v.id).or_insert(i);
    }
    AirshipWorld {
        step,
        sample,
        network_period_samples: p,
        plant: params,
        collision,
        dispersion_pct,
        gains: *control,
        noise: *sensors,
        vehicles,
        pairs,
        metrics_from_s,
        threats: Vec::new(),
        threat_margin_m: 2.0,
        faults: Vec::new(),
        network: None,
        detection: None,
        mission: None,
        registry: crate::detect::api::Registry::new(),
        index_of_id,
        declared_ids,
    }
}

/// Lays a formation out on the ground: the leader at the reference start, each follower at its
/// offset behind the vehicle it follows, along the initial heading. A follower's place depends
/// only on its chain, so members are placed in any order; each is placed once, after walking up
/// to the nearest placed ancestor (linear in the members).
fn layout(
    f: &FormationSpec,
    first: &BTreeMap<u32, &EdgeSpec>,
    leader_start_m: Vec2,
    heading_rad: f64,
) -> BTreeMap<u32, Vec2> {
    let mut start: BTreeMap<u32, Vec2> = BTreeMap::new();
    start.insert(f.leader, leader_start_m);
    for m in &f.members {
        let mut chain = Vec::new();
        let mut at = *m;
        while !start.contains_key(&at) {
            chain.push(at);
            at = first[&at].leader;
        }
        for v in chain.into_iter().rev() {
            let e = first[&v];
            let l = start[&e.leader];
            let a = e.los_deg.to_radians() + heading_rad;
            start.insert(v, l - polar(e.range_m, a));
        }
    }
    start
}

/// Most start clashes reported.
const CLASHES_MAX: usize = 5;

/// A grid cell's coordinate, `floor(x / side)` kept as a float, ordered by
/// `total_cmp`: any finite start position has a cell, however far out (an integer cell index
/// would overflow, and saturating it would pile distant vehicles into one cell).
#[derive(Clone, Copy, Debug)]
struct Cell(f64);

impl PartialEq for Cell {
    fn eq(&self, other: &Self) -> bool {
        self.0.total_cmp(&other.0).is_eq()
    }
}
impl Eq for Cell {}
impl PartialOrd for Cell {
    fn partial_cmp(&self, other: &Self) -> Option<core::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Cell {
    fn cmp(&self, other: &Self) -> core::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Nobody starts on top of anybody else: the first [`CLASHES_MAX`] pairs (i, j), i < j in
/// vehicle order, that start closer than `min_m` ([`START_SEPARATION_M_MIN`] or, if larger,
/// two envelope radii: envelopes must not touch on the ground). Vehicles are binned in
/// square cells of that side, so only the 3 × 3 cells around each are compared (far from the
/// origin, where k ± 1 rounds to k, the neighbours are the cell itself, and a pair of vehicles
/// is seen once: `dedup`).
fn start_clashes(c: &mut Checker, vehicles: &[VehicleSetup], min_m: f64) {
    let cell = |p: Vec2| {
        // + 0.0 turns −0.0 into +0.0, which total_cmp would tell apart.
        let k = |x: f64| Cell(libm::floor(x / min_m) + 0.0);
        (k(p[0]), k(p[1]))
    };
    let mut bins: BTreeMap<(Cell, Cell), Vec<usize>> = BTreeMap::new();
    for (i, v) in vehicles.iter().enumerate() {
        bins.entry(cell(v.start_m)).or_default().push(i);
    }
    let mut clashes = 0;
    for (i, a) in vehicles.iter().enumerate() {
        let (cx, cy) = cell(a.start_m);
        let around = |k: Cell| [Cell(k.0 - 1.0), k, Cell(k.0 + 1.0)];
        let mut near: Vec<usize> = around(cx)
            .into_iter()
            .flat_map(|x| around(cy).map(move |y| (x, y)))
            .filter_map(|k| bins.get(&k))
            .flatten()
            .copied()
            .filter(|&j| j > i)
            .collect();
        near.sort_unstable();
        near.dedup();
        for j in near {
            let b = &vehicles[j];
            let d = libm::hypot(a.start_m[0] - b.start_m[0], a.start_m[1] - b.start_m[1]);
            if d < min_m {
                c.fail(
                    "world.Airships.formations",
                    format!(
                        "vehicles {} and {} start {d:.3} m apart (at least {min_m:.3} m needed: their envelopes must not touch)",
                        a.id, b.id
                    ),
                );
                clashes += 1;
                if clashes == CLASHES_MAX {
                    return;
                }
            }
        }
    }
}
