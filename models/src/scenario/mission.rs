//! Validation of `world.Airships.mission`: names resolved to indices, every probability and
//! likelihood row checked, the route graph checked (acyclic, a path from the base to every
//! target, zones on known edges), and the game built.

use std::collections::BTreeMap;

use engine::SimDuration;

use super::airships::AirshipWorld;
use super::schema::FormationSpec;
use super::validate::Checker;
use crate::mission::bayes::Likelihood;
use crate::mission::config::{LossesSpec, MissionSpec};
use crate::mission::game::{FormationDef, Game, GameDef, GameError, ZoneDef};
use crate::mission::world::{Losses, MissionFormation, MissionWorld};
use crate::onboard::Role;

/// Checks the mission against the formations; `None` after any error.
pub(crate) fn mission(
    c: &mut Checker,
    m: &MissionSpec,
    formations: &[FormationSpec],
    w: &AirshipWorld,
    duration: SimDuration,
) -> Option<MissionWorld> {
    let base = "world.Airships.mission";
    let before = c.error_count();
    let mut index: BTreeMap<&str, usize> = BTreeMap::new();
    for (i, n) in m.nodes.iter().enumerate() {
        if index.insert(n.name.as_str(), i).is_some() {
            c.fail(format!("{base}.nodes[{i}].name"), format!("duplicate node name {:?}", n.name));
        }
        if !(n.at_m.0.is_finite() && n.at_m.1.is_finite()) {
            c.fail(format!("{base}.nodes[{i}].at_m"), format!("node {:?}: position must be finite", n.name));
        }
    }
    let node = |c: &mut Checker, path: String, name: &str| -> Option<usize> {
        let found = index.get(name).copied();
        if found.is_none() {
            c.fail(path, format!("unknown node {name:?}"));
        }
        found
    };
    let mut edges = Vec::new();
    for (i, (a, b)) in m.edges.iter().enumerate() {
        let p = format!("{base}.edges[{i}]");
        let (ia, ib) = (node(c, format!("{p}.0"), a), node(c, format!("{p}.1"), b));
        if let (Some(ia), Some(ib)) = (ia, ib) {
            let (pa, pb) = (m.nodes[ia].at_m, m.nodes[ib].at_m);
            if ia == ib {
                c.fail(p, format!("edge ({a:?}, {b:?}) is a loop"));
            } else if libm::hypot(pb.0 - pa.0, pb.1 - pa.1) < 1.0 {
                c.fail(p, format!("edge ({a:?}, {b:?}): its nodes are less than 1 m apart"));
            } else if edges.contains(&(ia, ib)) {
                c.fail(p, format!("duplicate edge ({a:?}, {b:?})"));
            } else {
                edges.push((ia, ib));
            }
        }
    }
    let base_node = node(c, format!("{base}.base"), &m.base);
    // Formations: in scenario order, each with one target.
    let mut mission_formations = Vec::new();
    let vehicle_index = |id: u32| w.vehicles.iter().position(|v| v.id == id).map(|i| i as u32);
    for (fi, f) in formations.iter().enumerate() {
        let targets: Vec<(usize, &crate::mission::config::TargetSpec)> =
            m.targets.iter().enumerate().filter(|(_, t)| t.formation == f.id).collect();
        let [(ti, t)] = targets.as_slice() else {
            c.fail(
                format!("{base}.targets"),
                format!("formation {} needs exactly one target, has {}", f.id, targets.len()),
            );
            continue;
        };
        let target = node(c, format!("{base}.targets[{ti}].node"), &t.node);
        // The chain order: the leader, then whoever follows the previous one.
        let mut chain = vec![f.leader];
        while chain.len() < f.members.len() {
            let last = chain[chain.len() - 1];
            match f.edges.iter().find(|e| e.leader == last && !chain.contains(&e.follower)) {
                Some(e) => chain.push(e.follower),
                None => break,
            }
        }
        let chained = chain.len() == f.members.len()
            && f.edges.len() == f.members.len() - 1
            && f.edges.iter().all(|e| {
                chain.iter().position(|&v| v == e.follower).is_some_and(|k| k > 0 && chain[k - 1] == e.leader)
            });
        if !chained {
            c.fail(
                format!("world.Airships.formations[{fi}].edges"),
                format!("formation {}: a mission needs a chain (each member follows the one before)", f.id),
            );
            continue;
        }
        let members: Option<Vec<u32>> = chain.iter().map(|&id| vehicle_index(id)).collect();
        if let (Some(target), Some(members)) = (target, members) {
            mission_formations.push(MissionFormation { id: f.id, members, target });
        }
        if !w.vehicles.iter().any(|v| v.id == f.leader && matches!(v.role, Role::Leader(_))) {
            c.fail(format!("world.Airships.formations[{fi}].leader"), "the leader is not a member");
        }
    }
    for (ti, t) in m.targets.iter().enumerate() {
        if !formations.iter().any(|f| f.id == t.formation) {
            c.fail(format!("{base}.targets[{ti}].formation"), format!("unknown formation {}", t.formation));
        }
    }
    let mut zones = Vec::new();
    let mut centres = Vec::new();
    for (zi, z) in m.zones.iter().enumerate() {
        let p = format!("{base}.zones[{zi}]");
        let (a, b) = (&z.edge.0, &z.edge.1);
        let (ia, ib) = (node(c, format!("{p}.edge.0"), a), node(c, format!("{p}.edge.1"), b));
        let (Some(ia), Some(ib)) = (ia, ib) else { continue };
        let Some(e) = edges.iter().position(|&x| x == (ia, ib)) else {
            c.fail(format!("{p}.edge"), format!("zone {zi}: edge ({a:?}, {b:?}) is not in the route graph"));
            continue;
        };
        if let Some(other) = zones.iter().position(|x: &ZoneDef| x.edge == e) {
            c.fail(
                format!("{p}.edge"),
                format!("zones {other} and {zi} are on the same edge ({a:?}, {b:?})"),
            );
        }
        c.positive(&format!("{p}.radius_m"), z.radius_m);
        let pk = z.p_kill.unwrap_or(m.p_kill);
        if z.p_kill.is_some() {
            c.probability(&format!("{p}.p_kill"), pk);
        }
        let (pa, pb) = (m.nodes[ia].at_m, m.nodes[ib].at_m);
        centres.push(([(pa.0 + pb.0) / 2.0, (pa.1 + pb.1) / 2.0], z.radius_m));
        zones.push(ZoneDef { edge: e, p_kill: pk });
    }
    c.probability(&format!("{base}.p_kill"), m.p_kill);
    c.probability(&format!("{base}.p_suppress"), m.p_suppress);
    let rows = [("empty", m.reports.empty), ("decoy", m.reports.decoy), ("unit", m.reports.unit)];
    for (name, (p, q)) in rows {
        if let Err(e) = Likelihood::new(vec![vec![p, q]]) {
            let msg = e.to_string().replace("row 0, column ", "entry ").replace("row 0", "the row");
            c.fail(format!("{base}.reports.{name}"), format!("P(report | {name}): {msg}"));
        }
    }
    c.positive(&format!("{base}.report_range_m"), m.report_range_m);
    c.positive(&format!("{base}.speed_mps"), m.speed_mps);
    if !(m.start_s.is_finite() && m.start_s >= 0.0) {
        c.fail(format!("{base}.start_s"), format!("must be a finite time ≥ 0 s, got {}", m.start_s));
    }
    for (f, v) in [("units", m.units), ("decoys", m.decoys)] {
        if v as usize > m.zones.len() {
            c.fail(format!("{base}.{f}"), format!("{v} {f} but only {} zones", m.zones.len()));
        }
    }
    if m.shots_per_unit == 0 {
        c.fail(format!("{base}.shots_per_unit"), "must be at least 1");
    }
    let losses = match &m.losses {
        LossesSpec::Markov => Losses::Markov,
        LossesSpec::Scripted(hits) => {
            let mut out = Vec::new();
            for (hi, h) in hits.iter().enumerate() {
                let p = format!("{base}.losses.Scripted[{hi}]");
                let Some(fi) = formations.iter().position(|f| f.id == h.formation) else {
                    c.fail(format!("{p}.formation"), format!("unknown formation {}", h.formation));
                    continue;
                };
                match SimDuration::from_secs_f64(h.at_s) {
                    Ok(d) if d < duration => out.push((d, fi)),
                    Ok(_) => {
                        c.fail(format!("{p}.at_s"), format!("hit at {} s is not before the end", h.at_s))
                    }
                    Err(e) => c.fail(format!("{p}.at_s"), e.to_string()),
                }
            }
            Losses::Scripted(out)
        }
    };
    if c.error_count() > before {
        return None;
    }
    let base_node = base_node?;
    let def = GameDef {
        nodes: m.nodes.len(),
        edges,
        base: base_node,
        formations: mission_formations
            .iter()
            .map(|f| FormationDef { size: f.members.len().min(255) as u8, target: f.target })
            .collect(),
        zones,
        units: m.units as usize,
        decoys: m.decoys as usize,
        shots_per_unit: m.shots_per_unit.min(255) as u8,
        munitions_per_vehicle: m.munitions_per_vehicle,
        p_suppress: m.p_suppress,
        splits: m.splits,
        report_unit: [m.reports.empty.0, m.reports.decoy.0, m.reports.unit.0],
        reported: m
            .nodes
            .iter()
            .map(|n| {
                centres
                    .iter()
                    .enumerate()
                    .filter(|(_, (cz, _))| {
                        libm::hypot(cz[0] - n.at_m.0, cz[1] - n.at_m.1) <= m.report_range_m
                    })
                    .map(|(z, _)| z)
                    .collect()
            })
            .collect(),
    };
    let name = |i: usize| m.nodes.get(i).map_or("?", |n| n.name.as_str());
    let game = match Game::new(def) {
        Ok(g) => g,
        Err(e) => {
            let msg = match e {
                GameError::NoPath(v) => format!(
                    "formation {}: no path from base {:?} to its target {:?}",
                    mission_formations[v].id,
                    m.base,
                    name(mission_formations[v].target)
                ),
                GameError::Cycle(n) => format!("the route graph has a cycle through node {:?}", name(n)),
                GameError::TooLarge(..)
                | GameError::Node(..)
                | GameError::TwoZones(_)
                | GameError::Crowded
                | GameError::Probability(..) => e.to_string(),
            };
            c.fail(base, msg);
            return None;
        }
    };
    let truth = match &m.truth {
        None => None,
        Some(t) => {
            let t: Vec<_> = t.iter().map(|x| x.content()).collect();
            let found = game.configs.iter().position(|c| *c == t);
            if found.is_none() {
                c.fail(
                    format!("{base}.truth"),
                    format!(
                        "needs one entry per zone ({}) with exactly {} units and {} decoys",
                        m.zones.len(),
                        m.units,
                        m.decoys
                    ),
                );
                return None;
            }
            found
        }
    };
    Some(MissionWorld {
        game,
        nodes: m.nodes.iter().map(|n| (n.name.clone(), [n.at_m.0, n.at_m.1])).collect(),
        zones: centres,
        formations: mission_formations,
        info: m.info.info(),
        policy: m.policy.policy(),
        truth,
        losses,
        speed_mps: m.speed_mps,
        start_s: m.start_s,
    })
}
