//! Validation of `world.Airships.mission`: names resolved to indices, every probability and
//! likelihood row checked, the route graph checked (acyclic, a path from the base to every
//! target, zones on known edges), and the game built.
//!
//! One function per section of the file, called in the order of its fields, so that errors are
//! reported in that order: the route graph (nodes, edges, base), the formations and their
//! targets, the zones, the probabilities and likelihood rows, the other settings, the losses;
//! then, only if all of that is valid, the game (which checks the graph as a whole) and the
//! truth (which needs the game's configurations).

use std::collections::BTreeMap;

use engine::SimDuration;

use super::airships::AirshipWorld;
use super::checker::Checker;
use super::schema::FormationSpec;
use crate::formation::Role;
use crate::mission::bayes::BayesError;
use crate::mission::bayes::Likelihood;
use crate::mission::config::{LossesSpec, MissionSpec, TargetSpec};
use crate::mission::game::{FormationDef, Game, GameDef, GameError, RedMoves, ZoneDef};
use crate::mission::world::{Losses, MissionFormation, MissionWorld};

/// The field path of the mission.
const BASE: &str = "world.Airships.mission";

/// Checks the mission against the formations; `None` after any error.
pub(crate) fn mission(
    c: &mut Checker,
    m: &MissionSpec,
    formations: &[FormationSpec],
    w: &AirshipWorld,
    duration: SimDuration,
) -> Option<MissionWorld> {
    let before = c.error_count();
    let nodes = Nodes::new(c, m);
    let edges = route_edges(c, m, &nodes);
    let base_node = nodes.find(c, format!("{BASE}.base"), &m.base);
    let mission_formations = mission_formations(c, m, formations, w, &nodes);
    let (zones, centres) = zones(c, m, &nodes, &edges);
    probabilities(c, m);
    settings(c, m);
    let losses = losses(c, &m.losses, formations, duration);
    if c.error_count() > before {
        return None;
    }
    let def = game_def(m, edges, base_node?, &mission_formations, zones, &centres);
    let game = game(c, m, def, &mission_formations)?;
    let truth = truth(c, m, &game);
    if c.error_count() > before {
        return None;
    }
    Some(MissionWorld {
        game,
        nodes: m.nodes.iter().map(|n| (n.name.clone(), [n.at_m.0, n.at_m.1])).collect(),
        zones: centres,
        formations: mission_formations,
        info: m.info,
        policy: m.policy,
        truth,
        losses,
        on_faulty: m.on_faulty,
        speed_mps: m.speed_mps,
        start_s: m.start_s,
    })
}

/// The route graph's node names, resolved to indices.
struct Nodes<'a> {
    index: BTreeMap<&'a str, usize>,
}

impl<'a> Nodes<'a> {
    /// Indexes the nodes; a duplicate name or a non-finite position fails.
    fn new(c: &mut Checker, m: &'a MissionSpec) -> Nodes<'a> {
        let mut index = BTreeMap::new();
        for (i, n) in m.nodes.iter().enumerate() {
            if index.insert(n.name.as_str(), i).is_some() {
                c.fail(format!("{BASE}.nodes[{i}].name"), format!("duplicate node name {:?}", n.name));
            }
            if !(n.at_m.0.is_finite() && n.at_m.1.is_finite()) {
                c.fail(
                    format!("{BASE}.nodes[{i}].at_m"),
                    format!("node {:?}: position must be finite", n.name),
                );
            }
        }
        Nodes { index }
    }

    /// The index of the node `name`; an unknown name fails at `path`.
    fn find(&self, c: &mut Checker, path: String, name: &str) -> Option<usize> {
        let found = self.index.get(name).copied();
        if found.is_none() {
            c.fail(path, format!("unknown node {name:?}"));
        }
        found
    }
}

/// The edges (from, to) by node index, in file order; loops, edges shorter than 1 m and
/// duplicates fail and are left out.
fn route_edges(c: &mut Checker, m: &MissionSpec, nodes: &Nodes<'_>) -> Vec<(usize, usize)> {
    let mut edges = Vec::new();
    for (i, (a, b)) in m.edges.iter().enumerate() {
        let p = format!("{BASE}.edges[{i}]");
        let (ia, ib) = (nodes.find(c, format!("{p}.0"), a), nodes.find(c, format!("{p}.1"), b));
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
    edges
}

/// The formations in scenario order, each with its one target and its members in chain order;
/// then every target must name a known formation.
fn mission_formations(
    c: &mut Checker,
    m: &MissionSpec,
    formations: &[FormationSpec],
    w: &AirshipWorld,
    nodes: &Nodes<'_>,
) -> Vec<MissionFormation> {
    let mut out = Vec::new();
    let vehicle_index = |id: u32| w.vehicle_index(id).map(|i| i as u32);
    for (fi, f) in formations.iter().enumerate() {
        let targets: Vec<(usize, &TargetSpec)> =
            m.targets.iter().enumerate().filter(|(_, t)| t.formation == f.id).collect();
        let [(ti, t)] = targets.as_slice() else {
            c.fail(
                format!("{BASE}.targets"),
                format!("formation {} needs exactly one target, has {}", f.id, targets.len()),
            );
            continue;
        };
        let target = nodes.find(c, format!("{BASE}.targets[{ti}].node"), &t.node);
        let Some(chain) = chain(f) else {
            c.fail(
                format!("world.Airships.formations[{fi}].edges"),
                format!("formation {}: a mission needs a chain (each member follows the one before)", f.id),
            );
            continue;
        };
        let members: Option<Vec<u32>> = chain.iter().map(|&id| vehicle_index(id)).collect();
        if let (Some(target), Some(members)) = (target, members) {
            out.push(MissionFormation { id: f.id, members, target });
        }
        // A formation set aside (its graph or reference is invalid) has its error already.
        let set_aside = f.members.iter().any(|&m| w.set_aside(m));
        if !set_aside && !w.vehicles.iter().any(|v| v.id == f.leader && matches!(v.role, Role::Leader(_))) {
            c.fail(format!("world.Airships.formations[{fi}].leader"), "the leader is not a member");
        }
    }
    for (ti, t) in m.targets.iter().enumerate() {
        if !formations.iter().any(|f| f.id == t.formation) {
            c.fail(format!("{BASE}.targets[{ti}].formation"), format!("unknown formation {}", t.formation));
        }
    }
    out
}

/// The members of `f` (ids) in chain order, the leader first and each following the one before;
/// `None` if its graph is not such a chain.
fn chain(f: &FormationSpec) -> Option<Vec<u32>> {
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
    chained.then_some(chain)
}

/// The zones on their edges, with their centres (the edge's midpoint, m) and radii, m; a zone
/// off the route graph is left out, one on an edge that already has a zone fails.
fn zones(
    c: &mut Checker,
    m: &MissionSpec,
    nodes: &Nodes<'_>,
    edges: &[(usize, usize)],
) -> (Vec<ZoneDef>, Vec<([f64; 2], f64)>) {
    let mut zones = Vec::new();
    let mut centres = Vec::new();
    for (zi, z) in m.zones.iter().enumerate() {
        let p = format!("{BASE}.zones[{zi}]");
        let (a, b) = (&z.edge.0, &z.edge.1);
        let (ia, ib) = (nodes.find(c, format!("{p}.edge.0"), a), nodes.find(c, format!("{p}.edge.1"), b));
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
    (zones, centres)
}

/// The game's probabilities and the classification likelihood rows (blue's information).
fn probabilities(c: &mut Checker, m: &MissionSpec) {
    c.probability(&format!("{BASE}.p_kill"), m.p_kill);
    c.probability(&format!("{BASE}.p_suppress"), m.p_suppress);
    let rows = [("empty", m.reports.empty), ("decoy", m.reports.decoy), ("unit", m.reports.unit)];
    for (name, (p, q)) in rows {
        if let Err(e) = Likelihood::new(vec![vec![p, q]]) {
            let msg = e.to_string().replace("row 0, column ", "entry ").replace("row 0", "the row");
            c.fail(format!("{BASE}.reports.{name}"), format!("P(report | {name}): {msg}"));
        }
    }
    if let RedMoves::Relocate(p) = m.red_moves {
        c.probability(&format!("{BASE}.red_moves.Relocate"), p);
    }
}

/// The report range, the leaders' speed and departure, red's forces.
fn settings(c: &mut Checker, m: &MissionSpec) {
    c.positive(&format!("{BASE}.report_range_m"), m.report_range_m);
    c.positive(&format!("{BASE}.speed_mps"), m.speed_mps);
    if !(m.start_s.is_finite() && m.start_s >= 0.0) {
        c.out_of_range(format!("{BASE}.start_s"), format!("must be a finite time ≥ 0 s, got {}", m.start_s));
    }
    for (f, v) in [("units", m.units), ("decoys", m.decoys)] {
        if v as usize > m.zones.len() {
            c.fail(format!("{BASE}.{f}"), format!("{v} {f} but only {} zones", m.zones.len()));
        }
    }
    if m.shots_per_unit == 0 {
        c.out_of_range(format!("{BASE}.shots_per_unit"), "must be at least 1");
    }
}

/// How vehicles are lost: a scripted hit needs a known formation and a time before the end.
fn losses(
    c: &mut Checker,
    losses: &LossesSpec,
    formations: &[FormationSpec],
    duration: SimDuration,
) -> Losses {
    match losses {
        LossesSpec::Markov => Losses::Markov,
        LossesSpec::Scripted(hits) => {
            let mut out = Vec::new();
            for (hi, h) in hits.iter().enumerate() {
                let p = format!("{BASE}.losses.Scripted[{hi}]");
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
    }
}

/// The game's definition from the checked sections.
fn game_def(
    m: &MissionSpec,
    edges: Vec<(usize, usize)>,
    base: usize,
    formations: &[MissionFormation],
    zones: Vec<ZoneDef>,
    centres: &[([f64; 2], f64)],
) -> GameDef {
    GameDef {
        nodes: m.nodes.len(),
        edges,
        base,
        formations: formations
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
        reported: reported(m, centres),
        red_moves: m.red_moves.clone(),
    }
}

/// By node: the zones whose centre is within the report range of it.
fn reported(m: &MissionSpec, centres: &[([f64; 2], f64)]) -> Vec<Vec<usize>> {
    m.nodes
        .iter()
        .map(|n| {
            centres
                .iter()
                .enumerate()
                .filter(|(_, (cz, _))| libm::hypot(cz[0] - n.at_m.0, cz[1] - n.at_m.1) <= m.report_range_m)
                .map(|(z, _)| z)
                .collect()
        })
        .collect()
}

/// The game, or its error at the mission's path with node and formation indices named.
fn game(c: &mut Checker, m: &MissionSpec, def: GameDef, formations: &[MissionFormation]) -> Option<Game> {
    let name = |i: usize| m.nodes.get(i).map_or("?", |n| n.name.as_str());
    match Game::new(def) {
        Ok(g) => Some(g),
        Err(e) => {
            let msg = match e {
                GameError::NoPath(v) => format!(
                    "formation {}: no path from base {:?} to its target {:?}",
                    formations[v].id,
                    m.base,
                    name(formations[v].target)
                ),
                GameError::Cycle(n) => format!("the route graph has a cycle through node {:?}", name(n)),
                GameError::Transition(n, e) => {
                    let (path, msg) = transition_error(n, &e);
                    c.fail(path, msg);
                    return None;
                }
                GameError::TooLarge(..)
                | GameError::Node(..)
                | GameError::TwoZones(_)
                | GameError::Crowded
                | GameError::Probability(..) => e.to_string(),
            };
            c.fail(BASE, msg);
            None
        }
    }
}

/// The field path and message of an unusable transition matrix over `n` configurations.
fn transition_error(n: usize, e: &BayesError) -> (String, String) {
    let path = format!("{BASE}.red_moves.Matrix");
    match *e {
        BayesError::OutOfRange(r, col, p) => {
            (format!("{path}[{r}][{col}]"), format!("{p} is not a probability in [0, 1]"))
        }
        BayesError::RowSum(r, sum) => {
            (format!("{path}[{r}]"), format!("the row sums to {sum}, not 1 (T(c, c') of configuration {r})"))
        }
        BayesError::Shape | BayesError::Impossible(_) => {
            (path, format!("needs {n} rows of {n} entries, one per configuration in lexicographic order"))
        }
    }
}

/// The configuration the file fixes (index into the game's; `None`: drawn from the seed); one
/// that is not a configuration of the game fails.
fn truth(c: &mut Checker, m: &MissionSpec, game: &Game) -> Option<usize> {
    let t = m.truth.as_ref()?;
    let found = game.configs.iter().position(|x| x == t);
    if found.is_none() {
        c.fail(
            format!("{BASE}.truth"),
            format!(
                "needs one entry per zone ({}) with exactly {} units and {} decoys",
                m.zones.len(),
                m.units,
                m.decoys
            ),
        );
    }
    found
}
